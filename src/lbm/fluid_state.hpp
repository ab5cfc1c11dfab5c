// The fluid's state as plain data: the lattice and its node types, the parameters, the nine
// population arrays of the AA pattern (shifted, g_i = f_i - w_i) and the counters. The fluid
// solver (fluid.cpp) and its moving discs (moving_discs.hpp) both work on it; a second
// backend mirrors it.
#pragma once
#include <array>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "lbm/fluid.hpp"
#include "lbm/geometry.hpp"
#include "lbm/lattice.hpp"
#include "lbm/memory.hpp"

namespace runout::lbm::detail {

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};

template <class T>
struct FluidState {
  Geometry geo;
  FluidParams p;
  std::int64_t stride = 0;              // values per population array (padded nodes, to 16)
  std::unique_ptr<void, FreeDeleter> mem;
  std::array<T*, Q> f{};                // the population arrays, in mem
  std::array<std::int64_t, Q> off{};    // index offset of each lattice direction
  long steps = 0;                       // its parity says where each population sits (AA)
  std::array<T, Q> add{};               // the mass correction the next sweep adds to what it reads (zeros: none)
  int hold_every = 0;                   // steps between mass corrections (0: none)
  double mass_target = 0;               // the total mass they hold
  double mass_corrected = 0;            // the mass they added so far

  FluidState(Geometry g, const FluidParams& params) : geo(std::move(g)), p(params) {
    geo.finalize();
    const std::int64_t n = geo.padded_size();
    stride = (n + 15) / 16 * 16;
    void* m = huge_page_alloc(sizeof(T) * Q * stride);
    mem.reset(m);
    for (int k = 0; k < Q; ++k) f[k] = static_cast<T*>(m) + k * stride;
    for (int k = 0; k < Q; ++k) off[k] = cx[k] + std::int64_t(cy[k]) * geo.stride();
    // first touch with the sweep's thread layout, then the rest state (g = 0)
    const std::int64_t total = Q * stride;
    T* base = static_cast<T*>(m);
#pragma omp parallel for schedule(static) num_threads(p.threads)
    for (std::int64_t i = 0; i < total; ++i) base[i] = T(0);
  }

  // where the next sweep reads population k of node i
  T& in_slot(int k, std::int64_t i) const { return (steps & 1) ? f[opp[k]][i - off[k]] : f[k][i]; }
  // population k of node i with the pending mass correction, as the next sweep will read it
  T corrected(int k, std::int64_t i) const { return T(in_slot(k, i) + add[std::size_t(k)]); }
  // in_slot(k, i) is a[k][i - shift[k]]: the arrays and shifts of the coming sweep's inputs
  template <class P>
  void in_arrays(P* a, std::int64_t* shift) const {
    const bool odd = (steps & 1) != 0;
    for (int k = 0; k < Q; ++k) {
      a[k] = odd ? f[opp[k]] : f[k];
      shift[k] = odd ? off[k] : 0;
    }
  }
};

}  // namespace runout::lbm::detail
