// Immutable frame data handed from the solver thread to its consumers (window, frame
// recorder, HDF5 writer). A Snapshot is a plain copy: it holds nothing of the solver and is
// never changed once published (consumers hold it as std::shared_ptr<const Snapshot>).
//
// Coordinates are SI (metres, seconds) in the lattice frame: x along the bed (positive
// downstream, away from the back wall), y up, normal to the bed. The bed stays horizontal
// in this frame; a slope rotates gravity only (DESIGN.md section 3).
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace runout::snapshot {

// Grain state, structure of arrays; every array has size n (grain i is entry i of each).
struct Grains {
  std::vector<double> x;      // centre x, m                    (n)
  std::vector<double> y;      // centre y, m                    (n)
  std::vector<double> r;      // contact radius R, m            (n)
  std::vector<double> vx;     // velocity x, m/s                (n)
  std::vector<double> vy;     // velocity y, m/s                (n)
  std::vector<double> angle;  // orientation, rad, counter-clockwise from +x (n)
  std::vector<double> omega;  // angular velocity, rad/s, counter-clockwise   (n)
  std::vector<std::uint16_t> layer;  // initial horizontal layer index (0 = bottom) (n)
  std::vector<double> fx_hydro;  // hydrodynamic force x on the grain, N/m; empty or 0 when dry (n or 0)
  std::vector<double> fy_hydro;  // hydrodynamic force y on the grain, N/m; empty or 0 when dry (n or 0)
  std::vector<double> fy_bed;    // normal contact force of the bed (floor wall) on the grain, N/m,
                                 // positive up; 0 off the bed; empty when not provided     (n or 0)

  std::size_t size() const { return x.size(); }
  // resize every array to n (the optional force arrays too, new entries 0)
  void resize(std::size_t n);
};

// Fluid fields on a regular grid (possibly downsampled from the lattice). Node (i, j) sits
// at (x0 + i dx, y0 + j dy); arrays are row-major from the bottom row: index i + nx j.
// A field the solver does not provide (dry run) is an empty vector; NaN marks a node
// without a value (inside a grain, outside the fluid).
struct FieldGrid {
  int nx = 0;           // nodes along x
  int ny = 0;           // nodes along y
  double x0 = 0.0;      // x of node (0, 0), m
  double y0 = 0.0;      // y of node (0, 0), m
  double dx = 0.0;      // node spacing along x, m
  double dy = 0.0;      // node spacing along y, m
  std::vector<float> vorticity;  // du_y/dx - du_x/dy, 1/s                       (nx ny)
  std::vector<float> pressure;   // excess pore pressure / (gamma_w H_i), dimensionless (nx ny)
  std::vector<float> pore_pressure;  // the same averaged in time (output.pore_pressure_window) (nx ny)
  std::vector<float> speed;      // fluid speed |u|, m/s                         (nx ny)
  std::vector<float> solid;      // solid fraction in [0, 1]                     (nx ny)
  std::vector<float> ux;         // fluid velocity x, m/s (optional, for arrows)  (nx ny)
  std::vector<float> uy;         // fluid velocity y, m/s (optional, for arrows)  (nx ny)

  std::size_t nodes() const { return std::size_t(nx) * std::size_t(ny); }
};

// The rectangle the simulation occupies, m.
struct Extent {
  double x0 = 0.0, y0 = 0.0, x1 = 1.0, y1 = 1.0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

struct Snapshot {
  Grains grains;
  FieldGrid field;
  Extent domain;            // simulated domain, m
  double t = 0.0;           // time since the gate was removed, s
  double t_tau = 0.0;       // t / tau_c
  double tau_c = 0.0;       // sqrt(H_i / g), s
  double runout = 0.0;      // runout L_f, m (from the back wall at x = domain.x0): the furthest
                            // the front has reached so far
  double front = 0.0;       // the front now, m (0: unknown; then runout stands for it)
  double runout_max = 0.0;  // the furthest front of any row so far, m (0: unknown)
  double length_initial = 0.0;  // initial column length L_i, m
  double height_initial = 0.0;  // initial column height H_i, m
  long step = 0;            // LBM step
  double slope_deg = 0.0;   // bed inclination, degrees
  bool submerged = false;   // fluid present
  double pore_pressure_range = 0.3;  // the averaged pore pressure's colour range +-, gamma_w H_i (0: automatic)
  // The front's hydroplaning (submerged runs; analysis/metrics.hpp): its densimetric Froude
  // number and the threshold above which it hydroplanes (NaN: none), the head's mean basal
  // gap (m) over its stretch of bed [head_x0, head_x1] (NaN: no head), whether the head is
  // off the bed (lift-off), and when Fr_d first passed the threshold (t / tau_c; NaN: not yet).
  double froude = std::numeric_limits<double>::quiet_NaN();
  double froude_threshold = 0.4;
  double head_gap = std::numeric_limits<double>::quiet_NaN();
  double head_x0 = 0.0, head_x1 = 0.0;
  bool lift_off = false;
  double hydroplaning_since = std::numeric_limits<double>::quiet_NaN();
  std::string title;        // one line naming the run

  // (L_f - L_i) / L_i, or 0 when L_i is unknown
  double runout_normalized() const;
};

using SnapshotPtr = std::shared_ptr<const Snapshot>;

// Throws runout::Error (check_failed) when array sizes disagree or the grid is malformed.
void check(const Snapshot& s);

// A deterministic collapse-looking scene for tests and benchmarks: a domain of
// `width` x `height` metres, n grains in a slumped column with layers, a field grid of
// nx x ny nodes with a pair of counter-rotating eddies (vorticity), a pressure bump and the
// matching speed and solid fraction. Same arguments, same snapshot, on every machine.
struct SyntheticSpec {
  std::size_t grains = 2000;
  int nx = 480;
  int ny = 120;
  double width = 1.0;   // m
  double height = 0.25; // m
  std::uint32_t seed = 1;
};
Snapshot synthetic(const SyntheticSpec& spec);

}  // namespace runout::snapshot
