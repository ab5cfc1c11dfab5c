// Discrete-element solver for discs of unit depth (2D), SI units throughout.
//
// A constant Model (material, walls, gravity, time step) and a mutable State (grain arrays,
// contact table, time); the stepping function is `step(const Model&, State&, n)`.
//
// Contact law (grain-grain and grain-wall alike):
//  - normal: linear spring k_n with a viscous dashpot c_n = 2 zeta sqrt(m* k_n),
//    m* = m_i m_j / (m_i + m_j) (m* = m_i for a wall), and the force never pulls:
//    F_n = max(0, k_n delta + c_n delta') (Cundall & Strack 1979, Geotechnique 29; Luding 2008,
//    Granular Matter 10). Without the clip the dashpot pulls a separating pair together (an
//    artificial cohesion, ~0.3 N/m at 1 cm/s for the smallest pair, more than the contact
//    forces in a column's top layers). With it the contact ends where the force reaches zero,
//    before the overlap does, and the restitution of the same dashpot is higher; zeta is
//    solved from e for the clipped law (Schwager & Poschel 2007, Granular Matter 9, 465), so
//    every pair still rebounds head-on with the restitution e whatever its sizes;
//  - tangential: history (elastic) spring k_t = kt_ratio k_n on the accumulated tangential
//    displacement, truncated at the Coulomb limit mu |F_n| with mu = tan(friction angle)
//    (Cundall & Strack 1979; Luding 2008, sec. 2.2.3);
//  - rolling resistance: elastic-plastic rolling spring k_r = 2.25 k_n mu_r^2 R^2 capped at
//    mu_r R |F_n|, R = r_i r_j / (r_i + r_j), with a viscous damper C_r = 2 eta_r
//    sqrt(I_r k_r) while the spring is below its cap, I_r = 1 / (1 / I_ri + 1 / I_rj) and
//    I_r,i = I_i + m_i r_i^2 (Ai, Chen, Rotter & Ooi 2011, Powder Technology 206, model "C";
//    without the damper the spring of a disc at rest in a pile rings undamped).
//
// Integration: velocity Verlet (kick-drift-force-kick); the velocity-dependent parts (dashpot,
// tangential and rolling spring increments) see the velocity predicted at the end of the step,
// v(t) + dt a(t), which makes the restitution and contact time second-order accurate in dt
// (with the half-step velocity the dashpot over-damps by ~zeta w0 dt: 6 % low e at t_c/40). Neighbours: Verlet list with a skin, built from a uniform cell grid with the grains
// counting-sorted by cell (O(N)), rebuilt once any grain has moved half the skin; contact
// history survives rebuilds. Forces are accumulated per OpenMP thread and reduced in thread
// order, so a given thread count gives bit-identical results.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/constants.hpp"

namespace runout {
class Archive;
}

namespace runout::dem {

// Contact and grain material, SI, per unit depth.
struct Material {
  double density_si = 2650.0;     // grain density, kg/m^3
  double kn_si = 1.6e6;           // normal spring k_n, N/m
  double kt_ratio = 2.0 / 7.0;    // k_t / k_n
  double mu = 0.5317;             // Coulomb friction coefficient tan(phi)
  double restitution = 0.26;      // normal coefficient of restitution e
  double mu_roll = 0.0;           // rolling resistance coefficient (0: none)
  double rolling_damping = 0.3;   // damping ratio eta_r of the rolling spring (Ai et al. 2011)
};

// A wall: a line segment grains cannot cross; contacts on either side.
struct Wall {
  double ax_si = 0, ay_si = 0;  // first end point, m
  double bx_si = 0, by_si = 0;  // second end point, m
  std::string name;             // "floor", "left", "gate", ...
  double remove_at_si = std::numeric_limits<double>::infinity();  // the wall vanishes at this time, s
};

// Everything fixed while stepping.
struct Model {
  Material material;
  std::vector<Wall> walls;
  double gx_si = 0.0, gy_si = -g_si;  // gravity, m/s^2 (bed frame; the slope rotates it)
  double fluid_density_si = 0.0;      // > 0: grains carry their submerged weight (rho_s - rho_f) V g
  double dt_si = 1e-6;                // time step, s
  double skin_si = 1e-4;              // Verlet skin, m
  int threads = 1;                    // OpenMP threads
  // derived by make_model
  double zeta = 0.0;                  // normal damping ratio from e
  double kt_si = 0.0;                 // tangential spring, N/m
};

// Damping ratio of the non-pulling linear spring-dashpot for a head-on restitution e
// (Schwager & Poschel 2007; zeta < 1 for e > e^-2 = 0.135).
double damping_ratio(double restitution);
// Duration t_c of the force of a head-on contact of a pair of effective mass m* (kg/m):
// w0 t_c = atan2(2 zeta s, 2 zeta^2 - 1) / s, s = sqrt(1 - zeta^2), w0 = sqrt(k_n / m*).
double contact_time(const Material& m, double m_eff_si);
// How long the two overlap: t_c, then the pair separates freely for 2 zeta / w0.
double overlap_time(const Material& m, double m_eff_si);
// Disc mass per unit depth, kg/m.
double disc_mass(double density_si, double r_si);
// Time step t_c / steps_per_contact, t_c of the lightest pair (two discs of radius r_min).
double time_step(const Material& m, double r_min_si, int steps_per_contact);
// Gravity in the bed frame for a slope angle: (g sin b, -g cos b), downslope towards +x.
std::pair<double, double> gravity(double g_si, double slope_deg);

// Fill the derived fields (zeta, kt).
Model make_model(Material material, std::vector<Wall> walls, double gx_si, double gy_si, double dt_si,
                 double skin_si, int threads);

// Verlet neighbour list and contact history (hot: i, j, damping, tangential spring).
struct ContactTable {
  std::vector<int> pi, pj;         // candidate pairs, i < j, sorted by (i, j)  (n_pairs)
  std::vector<double> cn;          // normal dashpot of the pair, N s/m  (n_pairs)
  std::vector<double> xi;          // tangential spring elongation, m  (n_pairs)
  std::vector<double> roll;        // rolling spring angle, rad  (n_pairs)
  std::vector<int> wi, ww;         // candidate grain-wall contacts, sorted by (grain, wall)  (n_wall)
  std::vector<double> wcn, wxi, wroll;  // same per grain-wall candidate  (n_wall)
  std::vector<double> x0, y0;      // positions at the last rebuild, m  (n)
  bool valid = false;              // false: rebuild before the next force evaluation
  long rebuilds = 0;               // how many times the list was built
};

// Everything that changes while stepping.
struct State {
  // per grain (n)
  std::vector<double> x, y;          // centre, m
  std::vector<double> vx, vy;        // velocity, m/s
  std::vector<double> angle;         // rotation, rad (counter-clockwise)
  std::vector<double> omega;         // angular velocity, rad/s
  std::vector<double> fx, fy;        // total force of the last evaluation, N/m
  std::vector<double> torque;        // total torque of the last evaluation, N m/m
  std::vector<double> radius;        // m
  std::vector<double> mass;          // kg/m (rho pi r^2)
  std::vector<double> inertia;       // kg m (m r^2 / 2)
  std::vector<double> inv_mass, inv_inertia;  // 1/mass, 1/inertia (set by make_state)
  std::vector<double> fx_ext, fy_ext;  // external force added every substep (e.g. fluid), N/m
  std::vector<double> torque_ext;      // external torque added every substep, N m/m
  bool external = false;             // set true once fx_ext/fy_ext/torque_ext hold anything
  // per wall
  std::vector<char> wall_active;     // 1: the wall takes part in contacts
  ContactTable contacts;
  std::vector<double> scratch;       // per-thread force accumulators (3 n threads)
  std::vector<double> vpred;         // hot copy for the contact kernel, per grain x, y, the velocity
                                     // predicted at the step end (vx, vy, omega), r, 2 pad  (8 n)
  double t_si = 0.0;                 // time, s
  long step = 0;                     // steps taken
  bool forces_current = false;       // fx/fy/torque belong to the current positions
};

// Grains at rest at the given centres with the given radii (masses from the density).
State make_state(const Model& model, const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& r);
inline std::size_t size(const State& s) { return s.x.size(); }
// Append a grain at rest at (x, y) with radius r (a pour feeds grains in one at a time). The
// others keep their indices and contact history; the neighbour list is rebuilt at the next step.
void add_grain(const Model& model, State& s, double x, double y, double r);

// Advance n time steps. External forces/torques in the state (used when state.external is
// true) are held constant throughout.
// Throws Error(Exit::unstable) when a grain position becomes non-finite.
// A wall whose remove_at_si falls inside the n steps is switched off at the first step that
// starts at or after that time.
void step(const Model& model, State& state, long n = 1);
// What steps the grains of a run: dem::step on the host's threads, or a device's
// (opencl::make_device_stepper); the runs call it where they would call dem::step.
class Stepper {
 public:
  virtual ~Stepper() = default;
  // as dem::step(model, state, n); `state` holds the result when it returns
  virtual void step(const Model& model, State& state, long n);
  // as step(), but `state` may be left behind in what only the stepper needs to go on (the
  // contact history and list, the predicted velocities: a device reads back the motion only)
  // until sync(state) brings it; the coupling steps so and syncs once a call
  virtual void step_light(const Model& model, State& state, long n) { step(model, state, n); }
  virtual void sync(State&) {}
  // the calls so far that waited for a device (0 on the host)
  virtual long host_syncs() const { return 0; }
};
// Switch a wall on or off (e.g. remove the gate at t = 0).
void set_wall_active(const Model& model, State& state, const std::string& name, bool active);

// Kinetic energy (translation + rotation), J/m.
double kinetic_energy(const State& s);
// Elastic energy stored in the normal and tangential springs, J/m.
double elastic_energy(const Model& model, State& s);
// Grain pairs in contact now (overlap > 0), i < j; with gap_si > 0 also pairs whose surfaces
// are closer than gap_si (at most the Verlet skin).
std::vector<std::pair<int, int>> contact_pairs(const Model& model, State& s, double gap_si = 0.0);
// Number of wall contacts of each grain now.
std::vector<int> wall_contact_counts(const Model& model, State& s);
// 64-bit FNV-1a hash of positions, velocities, angles, angular velocities and time.
std::uint64_t state_hash(const State& s);

// Every array of the state that changes while stepping (contact history included) into `a`
// under `prefix` (checkpoints, src/dem/state_io.cpp).
void save(const State& s, Archive& a, const std::string& prefix);
// Restore what `save` wrote into a state made by make_state from the same grains; it then
// steps on bit for bit. Error(Exit::io) naming the entry when the archive does not fit.
void load(State& s, const Archive& a, const std::string& prefix);
// The deepest overlap of two grains now (among the neighbour-list pairs): overlap over the
// smaller radius, and the pair (-1 when none overlap). Runs check it against a bound.
struct Overlap {
  double relative = 0.0;
  int i = -1, j = -1;
};
Overlap deepest_overlap(const State& s);
// Normal contact force of the walls named `wall` on each grain now, N/m (positive: the wall
// pushes the grain away; 0 for grains not touching it or an inactive wall): the spring
// k_n delta plus the dashpot c_n v_n on the current velocity (v_n > 0 approaching).
std::vector<double> wall_normal_forces(const Model& model, const State& s, const std::string& wall);

}  // namespace runout::dem
