// The uniform grid the neighbour list is built on (dem::detail::rebuild, and the OpenCL
// device's build): cells of the largest pair's cutoff over a box of grains.
#pragma once

namespace runout::dem {

struct NeighbourGrid {
  double h = 0;         // cell size, m
  long nx = 1, ny = 1;  // cells along x and y
};
// Over xmin..xmax, ymin..ymax for n grains: cells of `cutoff` (2 r_max + skin), grown by half
// until there are at most 4 n + 1024 of them (a few far grains would make it huge).
NeighbourGrid neighbour_grid(double xmin, double xmax, double ymin, double ymax, double cutoff, long n);

}  // namespace runout::dem
