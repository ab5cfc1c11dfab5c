// The nodes near a disc: its bounding box, and the ring of nodes between two distances
// from its centre, row by row. Internal to the lbm module (the solid map and the links in
// fluid.cpp, disc_links.hpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "lbm/disc.hpp"
#include "lbm/geometry.hpp"

namespace runout::lbm::detail {

// call fn(padded index, squared distance to the centre) for the domain nodes of the disc's
// bounding box grown by `margin` cells
template <class Fn>
void for_box(const Geometry& geo, const Disc& d, int margin, Fn&& fn) {
  const int nx = geo.nx(), ny = geo.ny();
  const int x0 = std::max(0, int(std::floor(d.x - d.r)) - margin), x1 = std::min(nx - 1, int(std::ceil(d.x + d.r)) + margin);
  const int y0 = std::max(0, int(std::floor(d.y - d.r)) - margin), y1 = std::min(ny - 1, int(std::ceil(d.y + d.r)) + margin);
  for (int y = y0; y <= y1; ++y) {
    const double ddy = y - d.y;
    for (int x = x0; x <= x1; ++x) {
      const double ddx = x - d.x;
      fn(geo.index(x, y), ddx * ddx + ddy * ddy);
    }
  }
}

// call fn(padded index, squared distance to the centre) for the domain nodes whose distance
// to the disc's centre may lie in [lo, hi] (a few outside it too: fn filters exactly); rows
// beyond hi and the part of a row inside lo are skipped without a test
inline std::pair<int, int> ring_rows(const Geometry& geo, const Disc& d, double hi) {
  return {std::max(0, int(std::floor(d.y - hi))), std::min(geo.ny() - 1, int(std::ceil(d.y + hi)))};
}
// the part of the ring in row y
template <class Fn>
void ring_row(const Geometry& geo, const Disc& d, double lo, double hi, int y, Fn&& fn) {
  const double ddy = y - d.y, rest = hi * hi - ddy * ddy;
  if (rest < 0) return;
  const double wo = std::sqrt(rest) + 1e-9;
  const int x0 = std::max(0, int(std::floor(d.x - wo))), x1 = std::min(geo.nx() - 1, int(std::ceil(d.x + wo)));
  // skipped: |x - d.x| < wi, strictly inside lo (the 1e-9 keeps rounding on the safe side)
  int s0 = x1 + 1, s1 = x1;
  const double lo2 = lo > 0 ? lo * lo : 0.0;
  if (lo2 - ddy * ddy > 0) {
    const double wi = std::sqrt(lo2 - ddy * ddy) - 1e-9;
    s0 = int(std::floor(d.x - wi)) + 1;
    s1 = int(std::ceil(d.x + wi)) - 1;
  }
  const std::int64_t row = geo.index(0, y);
  for (int x = x0; x <= x1; ++x) {
    if (x == s0 && s1 >= s0) {
      x = s1;
      continue;
    }
    const double ddx = x - d.x;
    fn(row + x, ddx * ddx + ddy * ddy);
  }
}
// the whole ring
template <class Fn>
void for_ring(const Geometry& geo, const Disc& d, double lo, double hi, Fn&& fn) {
  const auto [y0, y1] = ring_rows(geo, d, hi);
  for (int y = y0; y <= y1; ++y) ring_row(geo, d, lo, hi, y, fn);
}

}  // namespace runout::lbm::detail
