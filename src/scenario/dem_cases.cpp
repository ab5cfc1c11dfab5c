// DEM validation cases: binary and wall collisions against the analytic spring-dashpot,
// energy conservation of an elastic frictionless gas, a disc on a frictionless incline, the
// deposition of a column, determinism of a fixed scene. The collisions, the gas and the
// incline step their grains where grains.backend puts them (the host, or an OpenCL device).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include "analysis/runout.hpp"
#include "core/hash.hpp"
#include "core/error.hpp"
#include "core/geometry.hpp"
#include "dem/dem.hpp"
#include "scenario/collapse.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/validation.hpp"
#include "setup/column.hpp"

namespace runout::scenario {
namespace {

struct Collision {
  double restitution = 0;   // measured
  double contact_time = 0;  // measured, s
  double expected_time = 0; // analytic, s
};

// head-on collision of two discs (r2 > 0) or of a disc with a wall (r2 = 0), no gravity;
// the contact start and end are interpolated linearly between steps
Collision collide(const Config& c, double r1, double r2) {
  const dem::Material mat = setup::material(c);
  const double dt = setup::dem_time_step(c);
  const double v0 = 0.1, gap = 10 * v0 * dt;
  std::vector<dem::Wall> walls;
  std::vector<double> x, y = {0.0}, r = {r1};
  if (r2 > 0) {
    x = {0.0, r1 + r2 + 2 * gap};
    y = {0.0, 0.0};
    r = {r1, r2};
  } else {
    x = {r1 + gap};
    walls.push_back({0.0, -1.0, 0.0, 1.0, "wall"});
  }
  const dem::Model model = dem::make_model(mat, walls, 0.0, 0.0, dt, setup::dem_skin(c), 1);
  dem::State s = dem::make_state(model, x, y, r);
  const auto stepper = make_grain_stepper(c);
  if (r2 > 0) {
    s.vx = {v0, -v0};
  } else {
    s.vx = {-v0};
  }
  auto overlap = [&]() { return r2 > 0 ? r1 + r2 - (s.x[1] - s.x[0]) : r1 - s.x[0]; };
  auto rel_v = [&]() { return r2 > 0 ? s.vx[0] - s.vx[1] : -s.vx[0]; };
  const double v_in = rel_v();
  double prev = overlap(), t_start = -1, t_stop = -1;
  for (long k = 0; k < 100000 && t_stop < 0; ++k) {
    const double t_prev = s.t_si;
    stepper->step(model, s, 1);
    const double now = overlap();
    if (prev <= 0 && now > 0) t_start = t_prev + dt * (-prev) / (now - prev);
    if (prev > 0 && now <= 0 && t_start >= 0) t_stop = t_prev + dt * prev / (prev - now);
    prev = now;
  }
  stepper->step(model, s, 5);  // free flight: velocities no longer change
  Collision out;
  out.restitution = -rel_v() / v_in;
  out.contact_time = t_stop - t_start;
  const double m1 = dem::disc_mass(mat.density_si, r1);
  const double m_eff = r2 > 0 ? m1 * dem::disc_mass(mat.density_si, r2) / (m1 + dem::disc_mass(mat.density_si, r2)) : m1;
  out.expected_time = dem::overlap_time(mat, m_eff);  // the overlap outlasts the force by 2 zeta / w0
  return out;
}

// where the grains were stepped, for a case's notes (empty on the host)
void note_backend(const Config& c, CaseResult& r) {
  if (grains_on_device(c)) r.notes.push_back("the grains stepped on the OpenCL device '" + c.fluid.device + "' (grains.backend)");
}

Metric relative(const std::string& name, double value, double reference, double tol) {
  Metric m = compare(name, value, reference, tol * std::abs(reference));
  m.tolerance = tol * std::abs(reference);
  return m;
}

}  // namespace

CaseResult run_dem_collision(const Config& c, const ProgressFn&) {
  CaseResult r;
  r.name = "dem-collision";
  const double e = c.grains.restitution, rmin = c.grains.r_min, rmax = c.grains.r_max;
  const struct {
    const char* name;
    double r1, r2;
  } cases[] = {{"equal", rmin, rmin}, {"unequal", rmin, rmax}, {"wall_small", rmin, 0.0}, {"wall_large", rmax, 0.0}};
  Table t{"collisions.csv", {"r1", "r2", "restitution", "restitution_expected", "contact_time", "contact_time_expected"}, {}};
  for (const auto& k : cases) {
    const Collision col = collide(c, k.r1, k.r2);
    r.metrics.push_back(relative(std::string("restitution_") + k.name, col.restitution, e, 0.01));
    r.metrics.push_back(relative(std::string("contact_time_") + k.name, col.contact_time, col.expected_time, 0.01));
    t.rows.push_back({k.r1, k.r2, col.restitution, e, col.contact_time, col.expected_time});
  }
  r.tables.push_back(t);
  r.notes.push_back("e = " + fmt(e) + ", dt = t_c / " + std::to_string(c.grains.steps_per_contact) +
                    " of the lightest pair; the normal force never pulls (the dashpot's zeta = " +
                    fmt(std::round(dem::damping_ratio(e) * 1e4) / 1e4) + " solved for it, against " +
                    fmt(std::round(-std::log(e) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(e) * std::log(e)) * 1e4) / 1e4) +
                    " for the law that pulls); the contact time is the overlap's; tolerance 1 % on restitution and "
                    "contact time");
  note_backend(c, r);
  return r;
}

CaseResult run_dem_energy(const Config& c, const ProgressFn& progress) {
  CaseResult res;
  res.name = "dem-energy";
  // an elastic (e = 1), frictionless dense gas in a box, no gravity
  Config cc = c;
  cc.grains.restitution = 1.0;
  cc.grains.friction_deg = 0.0;
  cc.grains.rolling_friction = 0.0;
  const double rmin = c.grains.r_min, rmax = c.grains.r_max;
  const int side = 20;
  const double s = 2.2 * rmax, box = side * s;
  std::mt19937_64 rng(7);
  auto u = [&]() { return double(rng() >> 11) * 0x1.0p-53; };
  std::vector<double> x, y, r;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b) {
      x.push_back((a + 0.5) * s);
      y.push_back((b + 0.5) * s);
      r.push_back(rmin + (rmax - rmin) * u());
    }
  std::vector<dem::Wall> walls = {{0, 0, box, 0, "bottom"}, {box, 0, box, box, "right"},
                                  {box, box, 0, box, "top"}, {0, box, 0, 0, "left"}};
  const dem::Model model = dem::make_model(setup::material(cc), walls, 0.0, 0.0, setup::dem_time_step(cc),
                                           setup::dem_skin(cc), c.run.threads);
  dem::State st = dem::make_state(model, x, y, r);
  const auto stepper = make_grain_stepper(c);
  for (std::size_t i = 0; i < dem::size(st); ++i) {
    const double a = 2 * std::numbers::pi * u();
    st.vx[i] = 0.5 * std::cos(a);
    st.vy[i] = 0.5 * std::sin(a);
  }
  const long steps = 100000;
  const double e0 = dem::kinetic_energy(st) + dem::elastic_energy(model, st);
  double worst = 0;
  long contacts_seen = 0;
  for (long k = 0; k < steps; k += 1000) {
    stepper->step(model, st, 1000);
    const double e = dem::kinetic_energy(st) + dem::elastic_energy(model, st);
    worst = std::max(worst, std::abs(e - e0) / e0);
    contacts_seen += long(dem::contact_pairs(model, st).size());
    if (progress && k % 20000 == 0) progress("dem-energy: step " + std::to_string(k));
  }
  const double e1 = dem::kinetic_energy(st) + dem::elastic_energy(model, st);
  const double drift_bound = 1e-3;
  res.metrics.push_back(bound("energy_drift", (e1 - e0) / e0, drift_bound));
  res.metrics.push_back(bound("energy_max_deviation", worst, drift_bound));
  res.metrics.push_back({"contacts_sampled", double(contacts_seen), std::nullopt, 1.0, contacts_seen >= 1});
  res.notes.push_back(std::to_string(dem::size(st)) + " grains, area fraction " +
                      fmt(std::round(analysis::packing_fraction(x, y, r, 0, box, 0, box) * 1000) / 1000) + ", " +
                      std::to_string(steps) + " steps, e = 1, mu = 0; bound " + fmt(drift_bound) +
                      " on the relative change of kinetic + elastic energy");
  note_backend(c, res);
  return res;
}

CaseResult run_dem_incline(const Config& c, const ProgressFn&) {
  CaseResult res;
  res.name = "dem-incline";
  Config cc = c;
  cc.grains.friction_deg = 0.0;
  cc.grains.rolling_friction = 0.0;
  const dem::Material mat = setup::material(cc);
  const double b_deg = 20.0, b = b_deg * std::numbers::pi / 180.0, r = c.grains.r_max, g = g_si;
  const double m = dem::disc_mass(mat.density_si, r);
  const double expected = g * std::sin(b);
  const double t1 = 0.02, t2 = 0.1;
  // a disc resting on a plane along (ux, uy) with normal (nx, ny) under gravity (gx, gy):
  // its acceleration along the plane between t1 and t2, and its final speed and spin
  struct Slide {
    double a, v, omega;
  };
  const auto slide = [&](const dem::Material& mt, const Config& cfg, double ux, double uy, double nx, double ny,
                         double gx, double gy) {
    const std::vector<dem::Wall> walls = {{-0.1 * ux, -0.1 * uy, 1.0 * ux, 1.0 * uy, "incline"}};
    const dem::Model model = dem::make_model(mt, walls, gx, gy, setup::dem_time_step(cfg), setup::dem_skin(cfg), 1);
    const double delta_eq = m * g * std::cos(b) / mt.kn_si;
    dem::State s = dem::make_state(model, {(r - delta_eq) * nx}, {(r - delta_eq) * ny}, {r});
    const auto stepper = make_grain_stepper(cfg);
    auto along = [&]() { return s.vx[0] * ux + s.vy[0] * uy; };
    stepper->step(model, s, long(std::llround(t1 / model.dt_si)));
    const double v1 = along(), ta = s.t_si;
    stepper->step(model, s, long(std::llround((t2 - t1) / model.dt_si)));
    return Slide{(along() - v1) / (s.t_si - ta), along(), s.omega[0]};
  };
  // (a) a tilted wall under vertical gravity; (b) a level floor under gravity rotated by the slope
  const geom::Vec2 u = geom::along_bed(b_deg), nrm = geom::bed_normal(b_deg);
  const double ux = u.x(), uy = u.y(), nx = nrm.x(), ny = nrm.y();
  const auto [gxr, gyr] = dem::gravity(g, b_deg);
  res.metrics.push_back(relative("acceleration_tilted_wall", slide(mat, cc, ux, uy, nx, ny, 0, -g).a, expected, 0.005));
  res.metrics.push_back(
      relative("acceleration_rotated_gravity", slide(mat, cc, 1, 0, 0, 1, gxr, gyr).a, expected, 0.005));
  // (c) with friction (tan 28 deg > tan(20 deg) / 3) the disc rolls without slipping:
  // a = g sin b / (1 + I / (m r^2)) = 2/3 g sin b; checks the tangential spring and torques
  Config cr = c;
  cr.grains.rolling_friction = 0.0;
  const Slide roll = slide(setup::material(cr), cr, ux, uy, nx, ny, 0, -g);
  res.metrics.push_back(relative("acceleration_rolling", roll.a, expected * 2.0 / 3.0, 0.005));
  // rolling without slip: v = -omega r
  res.metrics.push_back(relative("rolling_no_slip", -roll.omega * r, roll.v, 0.005));
  // (d) with the config's rolling resistance mu_r < tan b the rolling spring sits at its cap
  // mu_r r N against the roll: a = 2/3 g (sin b - mu_r cos b)
  const double mu_r = c.grains.rolling_friction;
  std::string rolling_note = "";
  if (mu_r > 0 && mu_r < std::tan(b) - 0.02) {
    const Slide rr = slide(setup::material(c), c, ux, uy, nx, ny, 0, -g);
    const double want = 2.0 / 3.0 * g * (std::sin(b) - mu_r * std::cos(b));
    res.metrics.push_back(relative("acceleration_rolling_resistance", rr.a, want, 0.005));
    rolling_note = ", with rolling resistance mu_r = " + fmt(mu_r) + " at 2/3 g (sin b - mu_r cos b)";
  }
  res.notes.push_back("disc r = " + fmt(r) + " m on an incline of " + fmt(b_deg) +
                      " deg: frictionless slides at g sin b, with friction rolls at 2/3 g sin b" + rolling_note +
                      "; acceleration from the velocity change between t = 0.02 s and 0.1 s; tolerance 0.5 %");
  note_backend(c, res);
  return res;
}

CaseResult run_deposition(const Config& c, const ProgressFn& progress) {
  CaseResult res;
  res.name = "deposition";
  const setup::Deposit d = setup::deposit_column(c, progress);
  const double diameter = 2 * c.grains.r_max;
  res.metrics.push_back(compare("packing_fraction", d.packing, 0.84, 0.01));
  res.metrics.push_back(bound("height_error", d.top_si - d.height_si, diameter));
  res.metrics.push_back({"grains", double(d.x.size()), std::nullopt, 1.0, d.x.size() >= 10});
  res.notes.push_back(std::to_string(d.x.size()) + " grains, L_i = " + fmt(d.length_si) + " m, H_i = " +
                      fmt(d.height_si) + " m, top " + fmt(d.top_si) + " m, bulk packing " + fmt(d.packing) +
                      " (paper ~0.84, tolerance 0.01); height within one diameter " + fmt(diameter) + " m" +
                      (d.from_cache ? "; loaded from " + d.cache_file : "; " + std::to_string(d.steps) + " steps"));
  return res;
}

CaseResult run_dem_determinism(const Config& c, const ProgressFn&) {
  CaseResult res;
  res.name = "dem-determinism";
  // a fixed scene: a staggered block of grains collapsing in a box with friction
  auto run = [&]() {
    std::mt19937_64 rng(11);
    auto u = [&]() { return double(rng() >> 11) * 0x1.0p-53; };
    const double rmin = c.grains.r_min, rmax = c.grains.r_max, s = 2.1 * rmax;
    std::vector<double> x, y, r;
    for (int a = 0; a < 30; ++a)
      for (int b = 0; b < 20; ++b) {
        x.push_back((a + 0.5 + 0.5 * (b % 2)) * s + 0.1 * rmax * u());
        y.push_back((b + 0.5) * s);
        r.push_back(rmin + (rmax - rmin) * u());
      }
    const auto walls = setup::column_walls(31 * s, 30 * s, 80 * s);
    const dem::Model model = dem::make_model(setup::material(c), walls, 0.0, -g_si, setup::dem_time_step(c),
                                             setup::dem_skin(c), c.run.threads);
    dem::State st = dem::make_state(model, x, y, r);
    dem::step(model, st, 10000);
    dem::set_wall_active(model, st, "gate", false);
    dem::step(model, st, 10000);
    return std::make_pair(dem::state_hash(st), st.contacts.rebuilds);
  };
  const auto [h1, n1] = run();
  const auto [h2, n2] = run();
  res.metrics.push_back({"hash_mismatch", h1 == h2 ? 0.0 : 1.0, 0.0, 0.0, h1 == h2});
  res.notes.push_back("600 grains, 20000 steps, " + std::to_string(c.run.threads) + " threads: hashes " +
                      hash_hex(h1) + " and " + hash_hex(h2) + ", " + std::to_string(n1) +
                      " neighbour-list rebuilds");
  return res;
}

}  // namespace runout::scenario
