#include "dem/dem.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <omp.h>

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/hash.hpp"
#include "dem/detail.hpp"

namespace runout::dem {

namespace {
// A head-on contact of the linear spring-dashpot whose normal force never pulls, for damping
// ratio z (Schwager & Poschel, Granular Matter 9 (2007) 465): the force k d + c d' reaches zero
// at t_f, before the overlap does, and the pair leaves with e v0. In units of 1/w0:
// z < 1: s = sqrt(1 - z^2), w0 t_f = atan2(2 z s, 2 z^2 - 1) / s, e = exp(-z w0 t_f);
// z > 1: q = sqrt(z^2 - 1), w0 t_f = ln((2 z^2 - 1 + 2 z q) / (2 z^2 - 1 - 2 z q)) / (2 q),
//        e = -(r+ e^(r+ t_f) - r- e^(r- t_f)) / (2 q), r+- = -z +- q;
// z = 1: w0 t_f = 2, e = e^-2.
struct Clipped {
  double tf;  // force duration, 1/w0
  double e;   // restitution
};
Clipped clipped(double z) {
  if (std::abs(z - 1.0) < 1e-9) return {2.0, std::exp(-2.0)};
  if (z < 1.0) {
    const double s = std::sqrt(1.0 - z * z), tf = std::atan2(2 * z * s, 2 * z * z - 1) / s;
    return {tf, std::exp(-z * tf)};
  }
  const double q = std::sqrt(z * z - 1.0), a = 2 * z * z - 1;
  const double tf = std::log((a + 2 * z * q) / (a - 2 * z * q)) / (2 * q);
  const double rp = -z + q, rm = -z - q;
  return {tf, -(rp * std::exp(rp * tf) - rm * std::exp(rm * tf)) / (2 * q)};
}
}  // namespace

double damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  // e falls monotonically from 1 (z = 0) towards 0 (z -> infinity): bisection
  double lo = 0.0, hi = 1.0;
  while (clipped(hi).e > e) hi *= 2;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (clipped(mid).e > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double contact_time(const Material& m, double m_eff_si) {
  const double w0 = std::sqrt(m.kn_si / m_eff_si);
  return clipped(damping_ratio(m.restitution)).tf / w0;
}

double overlap_time(const Material& m, double m_eff_si) {
  const double w0 = std::sqrt(m.kn_si / m_eff_si);
  const double z = damping_ratio(m.restitution);
  return (clipped(z).tf + 2 * z) / w0;
}

double disc_mass(double density_si, double r_si) { return density_si * std::numbers::pi * r_si * r_si; }

double time_step(const Material& m, double r_min_si, int steps_per_contact) {
  const double mass = disc_mass(m.density_si, r_min_si);
  return contact_time(m, 0.5 * mass) / steps_per_contact;
}

std::pair<double, double> gravity(double g_si, double slope_deg) {
  const geom::Vec2 g = geom::gravity_on_bed(g_si, slope_deg);
  return {g.x(), g.y()};
}

Model make_model(Material material, std::vector<Wall> walls, double gx_si, double gy_si, double dt_si,
                 double skin_si, int threads) {
  Model m;
  m.material = material;
  m.walls = std::move(walls);
  m.gx_si = gx_si;
  m.gy_si = gy_si;
  m.dt_si = dt_si;
  m.skin_si = skin_si;
  m.threads = std::max(1, threads);
  m.zeta = damping_ratio(material.restitution);
  m.kt_si = material.kt_ratio * material.kn_si;
  return m;
}

State make_state(const Model& model, const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& r) {
  State s;
  const std::size_t n = x.size();
  s.x = x;
  s.y = y;
  s.radius = r;
  s.vx.assign(n, 0.0);
  s.vy.assign(n, 0.0);
  s.angle.assign(n, 0.0);
  s.omega.assign(n, 0.0);
  s.fx.assign(n, 0.0);
  s.fy.assign(n, 0.0);
  s.torque.assign(n, 0.0);
  s.fx_ext.assign(n, 0.0);
  s.fy_ext.assign(n, 0.0);
  s.torque_ext.assign(n, 0.0);
  s.mass.resize(n);
  s.inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.mass[i] = disc_mass(model.material.density_si, r[i]);
    s.inertia[i] = 0.5 * s.mass[i] * r[i] * r[i];
  }
  s.inv_mass.resize(n);
  s.inv_inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.inv_mass[i] = 1.0 / s.mass[i];
    s.inv_inertia[i] = 1.0 / s.inertia[i];
  }
  s.wall_active.assign(model.walls.size(), 1);
  return s;
}

void add_grain(const Model& model, State& s, double x, double y, double r) {
  s.x.push_back(x);
  s.y.push_back(y);
  s.radius.push_back(r);
  for (auto* v : {&s.vx, &s.vy, &s.angle, &s.omega, &s.fx, &s.fy, &s.torque, &s.fx_ext, &s.fy_ext, &s.torque_ext})
    v->push_back(0.0);
  const double m = disc_mass(model.material.density_si, r), inertia = 0.5 * m * r * r;
  s.mass.push_back(m);
  s.inertia.push_back(inertia);
  s.inv_mass.push_back(1.0 / m);
  s.inv_inertia.push_back(1.0 / inertia);
  s.contacts.valid = false;
  s.forces_current = false;
}

void Stepper::step(const Model& model, State& state, long n) { dem::step(model, state, n); }

void set_wall_active(const Model& model, State& s, const std::string& name, bool active) {
  bool found = false;
  for (std::size_t w = 0; w < model.walls.size(); ++w)
    if (model.walls[w].name == name) {
      s.wall_active[w] = active ? 1 : 0;
      found = true;
      s.contacts.valid = false;  // the wall candidates hold active walls only
    }
  if (!found) throw Error(Exit::check_failed, "dem: no wall named '" + name + "'");
  s.forces_current = false;
}

using namespace detail;

double kinetic_energy(const State& s) {
  double e = 0;
  for (std::size_t i = 0; i < size(s); ++i)
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
  return e;
}

double elastic_energy(const Model& model, State& s) {
  ensure_list(model, s);
  const ContactTable& c = s.contacts;
  const double kn = model.material.kn_si, kt = model.kt_si;
  double e = 0;
  for (std::size_t p = 0; p < c.pi.size(); ++p) {
    const int i = c.pi[p], j = c.pj[p];
    const double d = std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
    const double delta = s.radius[i] + s.radius[j] - d;
    if (delta > 0) e += 0.5 * kn * delta * delta + 0.5 * kt * c.xi[p] * c.xi[p];
  }
  for (std::size_t p = 0; p < c.wi.size(); ++p) {
    const int i = c.wi[p];
    if (!s.wall_active[c.ww[p]]) continue;
    double cx, cy;
    closest_on_wall(model.walls[c.ww[p]], s.x[i], s.y[i], cx, cy);
    const double delta = s.radius[i] - std::hypot(cx - s.x[i], cy - s.y[i]);
    if (delta > 0) e += 0.5 * kn * delta * delta + 0.5 * kt * c.wxi[p] * c.wxi[p];
  }
  return e;
}

std::vector<std::pair<int, int>> contact_pairs(const Model& model, State& s, double gap_si) {
  ensure_list(model, s);
  const double gap = std::clamp(gap_si, 0.0, model.skin_si);
  const ContactTable& c = s.contacts;
  std::vector<std::pair<int, int>> out;
  for (std::size_t p = 0; p < c.pi.size(); ++p) {
    const int i = c.pi[p], j = c.pj[p];
    const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
    const double rs = s.radius[i] + s.radius[j] + gap;
    if (dx * dx + dy * dy < rs * rs) out.emplace_back(i, j);
  }
  return out;
}

std::vector<int> wall_contact_counts(const Model& model, State& s) {
  ensure_list(model, s);
  const ContactTable& c = s.contacts;
  std::vector<int> out(size(s), 0);
  for (std::size_t p = 0; p < c.wi.size(); ++p) {
    const int i = c.wi[p];
    if (!s.wall_active[c.ww[p]]) continue;
    double cx, cy;
    closest_on_wall(model.walls[c.ww[p]], s.x[i], s.y[i], cx, cy);
    if (std::hypot(cx - s.x[i], cy - s.y[i]) < s.radius[i]) ++out[i];
  }
  return out;
}

std::uint64_t state_hash(const State& s) {
  Fnv1a f;
  for (const auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.angle, &s.omega}) f.bytes(v->data(), v->size() * sizeof(double));
  f.value(s.t_si);
  return f.h;
}

std::vector<double> wall_normal_forces(const Model& model, const State& s, const std::string& wall) {
  std::vector<double> out(size(s), 0.0);
  const double kn = model.material.kn_si;
  for (std::size_t w = 0; w < model.walls.size(); ++w) {
    if (model.walls[w].name != wall) continue;
    if (w < s.wall_active.size() && !s.wall_active[w]) continue;
    // every grain against the segment: spring and dashpot of the contact law (the dashpot on
    // the current velocity, without the onset share)
    for (std::size_t i = 0; i < size(s); ++i) {
      double cx, cy;
      closest_on_wall(model.walls[w], s.x[i], s.y[i], cx, cy);
      const double dx = cx - s.x[i], dy = cy - s.y[i];
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d >= s.radius[i] || d == 0.0) continue;
      const double vn = (s.vx[i] * dx + s.vy[i] * dy) / d;
      const double cn = 2.0 * model.zeta * std::sqrt(s.mass[i] * kn);
      out[i] += std::max(0.0, kn * (s.radius[i] - d) + cn * vn);  // never pulls
    }
  }
  return out;
}

}  // namespace runout::dem
