// Flow past a cylinder in a channel: Schaefer & Turek, "Benchmark computations of laminar
// flow around a cylinder", Notes Numer. Fluid Mech. 52 (1996) 547. Case 2D-1 (Re = 20,
// steady) and 2D-2 (Re = 100, periodic). The cylinder is a fixed disc through the same
// interpolated moving-boundary links the grains use.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "lbm/fluid.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/validation.hpp"

namespace runout::scenario {
namespace {

// density at physical point (px, py) in lattice coordinates, extrapolated linearly along x
// from the two fluid nodes on the side `side` (-1: smaller x) and interpolated across rows
double rho_outside(const lbm::Moments& m, const lbm::Geometry& g, double px, double py, int side) {
  const int y0 = int(std::floor(py));
  const double ty = py - y0;
  double out = 0;
  for (int row = 0; row < 2; ++row) {
    const int y = y0 + row;
    int x = side < 0 ? int(std::floor(px)) : int(std::ceil(px));
    while (x >= 0 && x < g.nx() && g.type(x, y) != lbm::Node::fluid) x += side;
    const int x2 = x + side;
    const double r1 = m.rho[std::size_t(x) + std::size_t(m.nx) * y], r2 = m.rho[std::size_t(x2) + std::size_t(m.nx) * y];
    const double v = r1 + (r1 - r2) * (px - x) / (x - x2);
    out += (row == 0 ? 1 - ty : ty) * v;
  }
  return out;
}

}  // namespace

CaseResult run_cylinder(const Config& c, const ProgressFn& progress) {
  const auto& cc = c.cylinder;
  const int d = cc.d;
  const double dx = 0.1 / d;  // m per lattice spacing (D = 0.1 m)
  const int nx = int(std::lround(2.2 / dx)), ny = int(std::lround(0.41 / dx));
  const double umean = 2.0 / 3.0 * cc.u_max;
  const double nu = umean * d / cc.re, tau = 3 * nu + 0.5;
  if (tau < 0.5 + 1e-4)
    throw config_error("cylinder.re = " + fmt(cc.re) + " with cylinder.d = " + std::to_string(d) +
                       " gives tau = " + fmt(tau) + "; allowed: tau >= 0.5001 (raise cylinder.d)");
  // walls half a link beyond the outer rows; inflow plane half a link before column 0
  lbm::Geometry geo(nx, ny);
  for (int y = 0; y < ny; ++y) {
    const double s = (y + 0.5) / ny;  // y / H
    geo.set(-1, y, lbm::Node::velocity, {4.0 * cc.u_max * s * (1 - s), 0.0});
    geo.set(nx, y, lbm::Node::pressure, {0.0, 0.0, 1.0});
  }
  auto fluid = make_fluid(c, geo, fluid_params(c, tau, true));
  fluid->init_equilibrium([&](int, int y, double&, double& ux, double&) {
    const double s = (y + 0.5) / ny;
    ux = 4.0 * cc.u_max * s * (1 - s);
  });
  // centre (0.2, 0.2) m: node x sits at (x + 0.5) dx
  const double xc = 0.2 / dx - 0.5, yc = 0.2 / dx - 0.5;
  fluid->set_discs({lbm::Disc{xc, yc, 0.5 * d}});
  const double scale = 2.0 / (umean * umean * d);  // F -> C (rho = 1)
  const auto coeffs = [&] {
    const auto& f = fluid->disc_forces()[0];
    return std::pair{f.fx * scale, f.fy * scale};
  };

  CaseResult r;
  r.name = "cylinder";
  const double t_unit = d / umean;  // steps per D / U_mean
  const bool steady = cc.re <= 40.0;
  double cd = 0, cl = 0, change = 1;
  lbm::Moments m;
  Table series{"forces.csv", {"t", "cd", "cl"}, {}};
  if (steady) {
    const long check = std::max<long>(100, long(t_unit));
    double prev = 0;
    while (fluid->steps() < long(400 * t_unit)) {
      fluid->step(check);
      std::tie(cd, cl) = coeffs();
      series.rows.push_back({fluid->steps() / t_unit, cd, cl});
      if (!std::isfinite(cd)) throw unstable_error("cylinder: non-finite force at step " + std::to_string(fluid->steps()));
      change = std::abs(cd - prev) / std::abs(cd) / double(check);
      prev = cd;
      if (change < 1e-9) break;
    }
  } else {
    // periodic shedding: run until it is established, then record
    const long settle = long(150 * t_unit), record = long(60 * t_unit);
    fluid->step(settle);
    double cd_max = -1e300, cl_max = -1e300, last_cl = 0;
    std::vector<double> crossings;
    for (long s = 0; s < record; ++s) {
      fluid->step(1);
      std::tie(cd, cl) = coeffs();
      if (!std::isfinite(cd)) throw unstable_error("cylinder: non-finite force at step " + std::to_string(fluid->steps()));
      cd_max = std::max(cd_max, cd);
      cl_max = std::max(cl_max, cl);
      if (s > 0 && last_cl < 0 && cl >= 0) crossings.push_back(s - cl / (cl - last_cl));
      last_cl = cl;
      if (s % 10 == 0) series.rows.push_back({fluid->steps() / t_unit, cd, cl});
    }
    const double period = crossings.size() >= 3 ? (crossings.back() - crossings.front()) / (crossings.size() - 1) : 0;
    const double st = period > 0 ? t_unit / period : 0;  // f D / U_mean
    const bool ref = std::abs(cc.re - 100.0) < 1e-9;
    const auto add = [&](const std::string& name, double v, double reference, double tol) {
      if (ref) r.metrics.push_back({name, v, reference, tol * reference, std::abs(v - reference) <= tol * reference});
      else r.metrics.push_back({name, v, std::nullopt, 0.0, std::isfinite(v) && v != 0});
    };
    // Schaefer & Turek 2D-2: C_D,max 3.22-3.24, C_L,max 0.99-1.01, St 0.295-0.305
    add("cd_max", cd_max, 3.23, cc.cd_tolerance);
    add("cl_max", cl_max, 1.00, cc.cl_tolerance);
    add("strouhal", st, 0.300, cc.dp_tolerance);
    r.notes.push_back("shedding: C_D,max " + fmt(cd_max) + ", C_L,max " + fmt(cl_max) + ", St " + fmt(st) + " over " +
                      std::to_string(crossings.size()) + " lift periods");
  }
  fluid->moments(m);
  const double pscale = std::pow(0.2 / umean * cc.re / 20.0, 2);  // lattice -> SI pressure (rho = 1)
  const double pf = rho_outside(m, fluid->geometry(), 0.15 / dx - 0.5, 0.2 / dx - 0.5, -1);
  const double pb = rho_outside(m, fluid->geometry(), 0.25 / dx - 0.5, 0.2 / dx - 0.5, +1);
  const double dp = (pf - pb) * cs2 * pscale;
  if (progress) progress("cylinder: " + std::to_string(fluid->steps()) + " steps");
  if (steady) {
    const bool ref = std::abs(cc.re - 20.0) < 1e-9;
    if (ref) {
      // Schaefer & Turek 2D-1: C_D 5.5795, C_L 0.01062, dp 0.11752
      r.metrics.push_back({"cd", cd, 5.5795, cc.cd_tolerance * 5.5795, std::abs(cd - 5.5795) <= cc.cd_tolerance * 5.5795});
      r.metrics.push_back({"cl", cl, 0.01062, cc.cl_tolerance * 0.01062, std::abs(cl - 0.01062) <= cc.cl_tolerance * 0.01062});
      r.metrics.push_back({"dp", dp, 0.11752, cc.dp_tolerance * 0.11752, std::abs(dp - 0.11752) <= cc.dp_tolerance * 0.11752});
    } else {
      r.metrics.push_back({"cd", cd, std::nullopt, 0.0, std::isfinite(cd) && cd > 0});
      r.metrics.push_back({"cl", cl, std::nullopt, 0.0, std::isfinite(cl)});
      r.metrics.push_back({"dp", dp, std::nullopt, 0.0, std::isfinite(dp) && dp > 0});
    }
    r.metrics.push_back(bound("steady_change", change, 1e-9));
  }
  r.tables.push_back(series);
  r.notes.push_back("channel " + std::to_string(nx) + "x" + std::to_string(ny) + ", D = " + std::to_string(d) +
                    " nodes, Re " + fmt(cc.re) + ", tau " + fmt(tau) + ", " + name(c.fluid.collision) + ", " +
                    std::to_string(fluid->steps()) + " steps; C_D " + fmt(cd) + ", C_L " + fmt(cl) + ", dp " + fmt(dp));
  return r;
}

}  // namespace runout::scenario
