// 64-bit FNV-1a over bytes: the state hashes (grains, fluid), the deposit cache key and
// name suffixes. Stable across platforms of the same byte order; not cryptographic.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace runout {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
  // the bytes of a trivially copyable value
  template <class T>
  void value(const T& v) {
    bytes(&v, sizeof v);
  }
  void text(std::string_view s) { bytes(s.data(), s.size()); }
};

// a hash as 16 lower-case hex digits (cache file names, the state hashes in summaries)
inline std::string hash_hex(std::uint64_t h) {
  static const char* d = "0123456789abcdef";
  std::string s(16, '0');
  for (int k = 15; k >= 0; --k) {
    s[std::size_t(k)] = d[h & 15];
    h >>= 4;
  }
  return s;
}

// h2 folded into h1 as one more FNV-1a round on a 64-bit word (the coupled state's hash)
inline std::uint64_t hash_combine(std::uint64_t h1, std::uint64_t h2) { return (h1 ^ h2) * 1099511628211ull; }

}  // namespace runout
