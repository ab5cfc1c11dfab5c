// Internals of the DEM solver shared by its source files (not part of the public API).
#pragma once
#include <algorithm>

#include "dem/dem.hpp"

namespace runout::dem::detail {

// relative normal speed up to which the dashpot onset correction is complete, m/s
constexpr double kBandSpeed = 20.0;

// closest point of segment w to (px, py)
inline void closest_on_wall(const Wall& w, double px, double py, double& cx, double& cy) {
  const double ex = w.bx_si - w.ax_si, ey = w.by_si - w.ay_si;
  const double l2 = ex * ex + ey * ey;
  double t = l2 > 0 ? ((px - w.ax_si) * ex + (py - w.ay_si) * ey) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  cx = w.ax_si + t * ex;
  cy = w.ay_si + t * ey;
}

// build the Verlet list from a cell grid with the grains counting-sorted by cell (neighbours.cpp)
void rebuild(const Model& model, State& s);
// does any grain sit further than half the skin from where the list was built (neighbours.cpp)
bool needs_rebuild(const Model& model, const State& s);
// size the per-thread accumulators and rebuild the list if stale (neighbours.cpp)
void ensure_list(const Model& model, State& s);

// contact forces of the current positions (s.vpred) into this thread's accumulator acc
// (3 n doubles); called inside a parallel region; dt: the time the springs advance by
// (0 re-evaluates the forces of the current state) (contacts.cpp)
void accumulate_contacts(const Model& model, State& s, double* acc, int n, double dt);

}  // namespace runout::dem::detail
