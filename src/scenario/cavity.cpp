// Lid-driven cavity against Ghia, Ghia & Shin, J. Comput. Phys. 48 (1982) 387 (Re = 100,
// Table I and II): u on the vertical centreline, v on the horizontal centreline.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "lbm/fluid.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/validation.hpp"

namespace runout::scenario {
namespace {

struct Point {
  double s, value;
};
// Ghia et al. 1982, Re = 100 (REFERENCES.md)
const std::vector<Point> ghia_u = {
    {1.0000, 1.00000},   {0.9766, 0.84123},   {0.9688, 0.78871},   {0.9609, 0.73722},   {0.9531, 0.68717},
    {0.8516, 0.23151},   {0.7344, 0.00332},   {0.6172, -0.13641},  {0.5000, -0.20581},  {0.4531, -0.21090},
    {0.2813, -0.15662},  {0.1719, -0.10150},  {0.1016, -0.06434},  {0.0703, -0.04775},  {0.0625, -0.04192},
    {0.0547, -0.03717},  {0.0000, 0.00000}};
const std::vector<Point> ghia_v = {
    {1.0000, 0.00000},   {0.9688, -0.05906},  {0.9609, -0.07391},  {0.9531, -0.08864},  {0.9453, -0.10313},
    {0.9063, -0.16914},  {0.8594, -0.22445},  {0.8047, -0.24533},  {0.5000, 0.05454},   {0.2344, 0.17527},
    {0.2266, 0.17507},   {0.1563, 0.16077},   {0.0938, 0.12317},   {0.0781, 0.10890},   {0.0703, 0.10091},
    {0.0625, 0.09233},   {0.0000, 0.00000}};

// linear interpolation in a profile sorted by s
double interpolate(const std::vector<Point>& p, double s) {
  auto it = std::lower_bound(p.begin(), p.end(), s, [](const Point& a, double v) { return a.s < v; });
  if (it == p.begin()) return it->value;
  if (it == p.end()) return p.back().value;
  const Point& b = *it;
  const Point& a = *(it - 1);
  return a.value + (b.value - a.value) * (s - a.s) / (b.s - a.s);
}

}  // namespace

CaseResult run_cavity(const Config& c, const ProgressFn& progress) {
  const int n = c.cavity.n;
  const double U = c.cavity.lid_velocity;
  const double nu = U * n / c.cavity.re;
  const double tau = 3.0 * nu + 0.5;
  if (tau < 0.5 + 1e-4)
    throw config_error("cavity.re = " + fmt(c.cavity.re) + " with cavity.n = " + std::to_string(n) +
                       " and cavity.lid_velocity = " + fmt(U) + " gives tau = " + fmt(tau) +
                       "; allowed: tau >= 0.5001 (raise cavity.n or lower cavity.re)");

  // walls at rest on three sides; the lid (the whole top ghost row, corners included, so that
  // every top node sees the lid on both diagonals and the lid adds no mass) moves along +x
  lbm::Geometry geo(n, n);
  geo.set_side('N', lbm::Node::velocity, {U, 0.0});
  auto fluid = make_fluid(c, geo, fluid_params(c, tau, true));
  fluid->init_equilibrium([](int, int, double&, double&, double&) {});
  const double mass0 = fluid->total_mass();

  // run until the relative change of the velocity field per step falls below the threshold
  const int check_every = 200;
  lbm::Moments prev, cur;
  fluid->moments(prev);
  double residual = 1;
  bool steady = false;
  while (fluid->steps() < c.cavity.max_steps) {
    fluid->step(check_every);
    fluid->moments(cur);
    double num = 0, den = 0;
    for (std::size_t i = 0; i < cur.ux.size(); ++i) {
      const double dx = cur.ux[i] - prev.ux[i], dy = cur.uy[i] - prev.uy[i];
      num += dx * dx + dy * dy;
      den += cur.ux[i] * cur.ux[i] + cur.uy[i] * cur.uy[i];
    }
    residual = std::sqrt(num / std::max(den, 1e-300)) / check_every;
    std::swap(prev, cur);
    if (!std::isfinite(residual) || !fluid->finite())
      throw unstable_error("cavity: non-finite velocity at step " + std::to_string(fluid->steps()) +
                           " (tau = " + fmt(tau) + ")");
    if (fluid->steps() % 10000 == 0 && progress)
      progress("cavity: step " + std::to_string(fluid->steps()) + ", residual " + fmt(residual));
    if (residual < c.cavity.residual) {
      steady = true;
      break;
    }
  }
  const lbm::Moments& m = prev;
  const auto at = [&](const std::vector<double>& f, int x, int y) { return f[std::size_t(x) + std::size_t(n) * y] / U; };

  // centreline profiles, normalized, coordinates in [0, 1] (walls half a link beyond the nodes)
  std::vector<Point> pu, pv;
  pu.push_back({0.0, 0.0});
  pv.push_back({0.0, 0.0});
  const bool even = n % 2 == 0;
  const int mid = n / 2;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) / n;
    const double u = even ? 0.5 * (at(m.ux, mid - 1, k) + at(m.ux, mid, k)) : at(m.ux, mid, k);
    const double v = even ? 0.5 * (at(m.uy, k, mid - 1) + at(m.uy, k, mid)) : at(m.uy, k, mid);
    pu.push_back({s, u});
    pv.push_back({s, v});
  }
  pu.push_back({1.0, 1.0});
  pv.push_back({1.0, 0.0});

  CaseResult r;
  r.name = "cavity";
  Table tu{"profile_u.csv", {"y", "u"}, {}}, tv{"profile_v.csv", {"x", "v"}, {}};
  for (const auto& p : pu) tu.rows.push_back({p.s, p.value});
  for (const auto& p : pv) tv.rows.push_back({p.s, p.value});
  r.tables = {tu, tv};

  r.metrics.push_back({"steady", steady ? 1.0 : 0.0, 1.0, 0.0, steady});
  r.metrics.push_back(bound("residual", residual, c.cavity.residual));
  const bool reference = std::abs(c.cavity.re - 100.0) < 1e-9;
  double err_u = 0, err_v = 0;
  for (const auto& g : ghia_u) err_u = std::max(err_u, std::abs(interpolate(pu, g.s) - g.value));
  for (const auto& g : ghia_v) err_v = std::max(err_v, std::abs(interpolate(pv, g.s) - g.value));
  if (reference) {
    // every tabulated point within the tolerance
    for (const auto& g : ghia_u)
      r.metrics.push_back(compare("u(y=" + fmt(g.s) + ")", interpolate(pu, g.s), g.value, c.cavity.tolerance));
    for (const auto& g : ghia_v)
      r.metrics.push_back(compare("v(x=" + fmt(g.s) + ")", interpolate(pv, g.s), g.value, c.cavity.tolerance));
    r.metrics.push_back(bound("max_error_u", err_u, c.cavity.tolerance));
    r.metrics.push_back(bound("max_error_v", err_v, c.cavity.tolerance));
  }

  // primary vortex: minimum of the stream function psi(x, y) = int_0^y u dy'
  double psi_min = 0;
  int vx = 0, vy = 0;
  for (int x = 0; x < n; ++x) {
    double psi = 0;
    for (int y = 0; y < n; ++y) {
      psi += at(m.ux, x, y) * (y == 0 ? 0.5 : 1.0);  // from the wall to node centre y
      if (psi < psi_min) {
        psi_min = psi;
        vx = x;
        vy = y;
      }
      psi += at(m.ux, x, y) * 0.5;
    }
  }
  const double cxv = (vx + 0.5) / n, cyv = (vy + 0.5) / n;
  // primary vortex centre, Ghia et al. 1982 Table V: Re 100 (0.6172, 0.7344), Re 400
  // (0.5547, 0.6055), Re 1000 (0.5313, 0.5625); the node grid resolves 1/n
  struct Vortex {
    double re, x, y;
  };
  for (const Vortex& v : {Vortex{100, 0.6172, 0.7344}, Vortex{400, 0.5547, 0.6055}, Vortex{1000, 0.5313, 0.5625}})
    if (std::abs(c.cavity.re - v.re) < 1e-9) {
      const double tol = std::max(0.01, 1.0 / n);
      r.metrics.push_back(compare("vortex_x", cxv, v.x, tol));
      r.metrics.push_back(compare("vortex_y", cyv, v.y, tol));
    }
  const double drift = (fluid->total_mass() - mass0) / mass0;
  r.metrics.push_back(bound("mass_drift", drift, mass_tolerance(c)));
  r.notes.push_back("lattice " + std::to_string(n) + "x" + std::to_string(n) + ", Re " + fmt(c.cavity.re) +
                    ", tau " + fmt(tau) + ", " + name(c.fluid.collision) + ", " + name(c.fluid.precision) + ", " +
                    std::to_string(fluid->steps()) + " steps, residual " + fmt(residual));
  r.notes.push_back((reference ? "max |u - Ghia| " + fmt(err_u) + ", max |v - Ghia| " + fmt(err_v) + ", " : "") +
                    "vortex centre (" + fmt(cxv) + ", " + fmt(cyv) + "), relative mass drift " + fmt(drift));
  return r;
}

}  // namespace runout::scenario
