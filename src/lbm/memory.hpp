// Large arrays of the lbm module on transparent huge pages. Internal to the lbm module.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <new>
#include <sys/mman.h>

namespace runout::lbm::detail {

// Memory for the distributions: 2 MB aligned and, where the kernel leaves transparent huge
// pages to the program (Debian's default "madvise"), backed by them. With 4 KB pages the
// links' gathers from nine arrays tens of MB apart and the solid map's lookups miss the TLB
// all the time; with 2 MB pages a whole lattice is a few dozen entries.
inline void* huge_page_alloc(std::size_t bytes) {
  constexpr std::size_t huge = std::size_t(2) << 20;
  const std::size_t size = (bytes + huge - 1) / huge * huge;
  void* mem = std::aligned_alloc(bytes >= huge ? huge : 64, size);
  if (!mem) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  if (bytes >= huge) madvise(mem, size, MADV_HUGEPAGE);  // advice only: a refusal changes nothing
#endif
  return mem;
}

// a std::vector allocator on huge_page_alloc, for the solid map (8 MB at 2000 x 1000, read
// at random around each disc that moved)
template <class U>
struct HugePages {
  using value_type = U;
  HugePages() = default;
  template <class V>
  HugePages(const HugePages<V>&) {}
  U* allocate(std::size_t n) { return static_cast<U*>(huge_page_alloc(n * sizeof(U))); }
  void deallocate(U* p, std::size_t) { std::free(p); }
  template <class V>
  bool operator==(const HugePages<V>&) const { return true; }
};

}  // namespace runout::lbm::detail
