// Plane Poiseuille flow driven by a uniform body force between halfway bounce-back walls.
// Exact solution u(y) = g y (H - y) / (2 nu) with the walls half a link beyond the outer
// nodes; TRT with Lambda = 3/16 reproduces it to round-off (Ginzburg & d'Humieres 2003).
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/units.hpp"
#include "lbm/fluid.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/validation.hpp"

namespace runout::scenario {

CaseResult run_poiseuille(const Config& c, const ProgressFn& progress) {
  const auto& pc = c.poiseuille;
  const int h = pc.width, len = pc.length;
  const double nu = lattice_viscosity(pc.tau);
  const double g = 8.0 * nu * pc.u_max / (double(h) * h);
  lbm::Geometry geo(len, h, /*periodic_x=*/true, false);
  auto p = fluid_params(c, pc.tau, true);
  p.force_x = g;  // density 1: force density = acceleration
  auto fluid = make_fluid(c, geo, p);
  fluid->init_equilibrium([](int, int, double&, double&, double&) {});
  const double mass0 = fluid->total_mass();

  const auto exact = [&](int y) {
    const double s = y + 0.5;
    return g * s * (h - s) / (2.0 * nu);
  };
  // run until the profile stops changing (to round-off)
  lbm::Moments m;
  std::vector<double> prev(h, 0.0);
  const long chunk = std::max<long>(100, long(0.05 * h * h / nu));
  const long max_steps = 200 * chunk;
  double change = 1;
  while (fluid->steps() < max_steps) {
    fluid->step(chunk);
    fluid->moments(m);
    change = 0;
    for (int y = 0; y < h; ++y) {
      const double u = m.ux[std::size_t(y) * len];
      change = std::max(change, std::abs(u - prev[y]));
      prev[y] = u;
    }
    change /= pc.u_max;
    if (!fluid->finite()) throw unstable_error("poiseuille: non-finite velocity at step " + std::to_string(fluid->steps()));
    if (change < 1e-15) break;
  }
  if (progress) progress("poiseuille: " + std::to_string(fluid->steps()) + " steps");

  double err = 0, err_uy = 0;
  CaseResult r;
  r.name = "poiseuille";
  Table t{"profile_u.csv", {"y", "u", "u_exact"}, {}};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < len; ++x) {
      const std::size_t i = std::size_t(x) + std::size_t(len) * y;
      err = std::max(err, std::abs(m.ux[i] - exact(y)) / pc.u_max);
      err_uy = std::max(err_uy, std::abs(m.uy[i]) / pc.u_max);
      if (x == 0) t.rows.push_back({(y + 0.5) / h, m.ux[i] / pc.u_max, exact(y) / pc.u_max});
    }
  r.tables.push_back(t);
  r.metrics.push_back(bound("max_error_u", err, pc.tolerance));
  r.metrics.push_back(bound("max_error_uy", err_uy, pc.tolerance));
  r.metrics.push_back(bound("steady_change", change, 1e-12));
  const double drift = (fluid->total_mass() - mass0) / mass0;
  r.metrics.push_back(bound("mass_drift", drift, mass_tolerance(c)));
  r.notes.push_back("channel " + std::to_string(h) + " nodes, tau " + fmt(pc.tau) + ", " + name(c.fluid.collision) +
                    " (magic " + fmt(c.fluid.magic) + "), " + name(c.fluid.precision) + ", " +
                    std::to_string(fluid->steps()) + " steps; max |u - u_exact| / u_max = " + fmt(err));
  return r;
}

}  // namespace runout::scenario
