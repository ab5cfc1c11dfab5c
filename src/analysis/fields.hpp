// Coarse-graining of the fluid fields of a snapshot (docs/rendering.md, "Pore pressure"):
// the averaged pore pressure smoothed over a few grain diameters, and the solid fraction of
// the grains that tells the granular mass from the water around it. Pure functions of
// snapshots, like the measurements of metrics.hpp.
#pragma once
#include <span>
#include <vector>

#include "snapshot/snapshot.hpp"

namespace runout::analysis {

// The mean of the finite values of v (an nx by ny grid, index i + nx j) over the square of
// (2 h + 1) x (2 h + 1) nodes around each node, clipped at the grid's edges; NaN where the
// square holds no finite value. h = 0 returns v.
std::vector<float> box_mean(std::span<const float> v, int nx, int ny, int h);

// 1 at the nodes of grid f whose point lies inside a grain (its contact radius R), else 0.
std::vector<float> grain_cover(const snapshot::Grains& g, const snapshot::FieldGrid& f);

// The half-width in nodes of a square of side `diameters` mean grain diameters on grid f.
int box_half_width(const snapshot::Snapshot& s, double diameters);

// The averaged pore pressure as output.pore_pressure_smoothing and
// output.pore_pressure_min_solid_fraction ask:
// - smoothing > 0: each node holds the mean of the fluid's values within a square of side
//   `smoothing` mean grain diameters around it, so the nodes inside grains get the pore
//   pressure around them (nodes outside both the fluid and the grains, the tank's walls,
//   stay NaN);
// - min_solid_fraction > 0: NaN where the grains' solid fraction, averaged over the same
//   square (two diameters when smoothing is 0), is below it: only the granular mass is drawn.
// No change when both are 0 or the snapshot has no pore_pressure field.
void coarse_grain_pore_pressure(snapshot::Snapshot& s, double smoothing, double min_solid_fraction);

// The pore water's flow in the static core of a column: over the columns of nodes of the
// snapshot's fluid grid with x < x_max whose grains (the centres within one mean diameter d
// of it, at least kPackFlowGrains of them) move slower than `static_speed` on their mean and
// reach above y_max + 2 d, the largest mean fluid speed over the column's nodes with y <
// y_max (the nodes in grains count as 0: the water's superficial, Darcy, speed), and that
// column's x. Zero when no column qualifies (or the snapshot has no fields). There the water
// only seeps, at mm/s; a fast flow is not the collapse's.
inline constexpr int kPackFlowGrains = 10;
struct PackFlow {
  double speed = 0;  // m/s
  double x = 0;      // m
};
PackFlow pack_flow(const snapshot::Snapshot& s, double x_max, double y_max, double static_speed);

}  // namespace runout::analysis
