// Decaying Taylor-Green vortex in a periodic box: the kinetic energy decays as
// exp(-4 nu k^2 t) (Taylor & Green 1937). The rate is fitted by least squares to ln E(t).
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "core/units.hpp"
#include "lbm/fluid.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/validation.hpp"

namespace runout::scenario {

CaseResult run_taylor_green(const Config& c, const ProgressFn& progress) {
  const auto& tc = c.taylor_green;
  const int n = tc.n;
  const double k = 2.0 * std::numbers::pi / n, U = tc.u0;
  const double nu = lattice_viscosity(tc.tau);
  lbm::Geometry geo(n, n, true, true);
  auto fluid = make_fluid(c, geo, fluid_params(c, tc.tau, true));
  fluid->init_equilibrium([&](int x, int y, double& rho, double& ux, double& uy) {
    ux = -U * std::cos(k * x) * std::sin(k * y);
    uy = U * std::sin(k * x) * std::cos(k * y);
    const double p = -(U * U / 4.0) * (std::cos(2 * k * x) + std::cos(2 * k * y));
    rho = 1.0 + 3.0 * p;
  });
  const double mass0 = fluid->total_mass();
  const long total = std::lround(tc.decay_times / (2.0 * nu * k * k));
  const int samples = 50;
  const long every = std::max<long>(1, total / samples);
  // skip the first tenth: the initial state has no non-equilibrium part
  double st = 0, sl = 0, stt = 0, stl = 0;
  int count = 0;
  lbm::Moments m;
  while (fluid->steps() < total) {
    fluid->step(every);
    fluid->moments(m);
    double e = 0;
    for (std::size_t i = 0; i < m.ux.size(); ++i) e += 0.5 * m.rho[i] * (m.ux[i] * m.ux[i] + m.uy[i] * m.uy[i]);
    if (!std::isfinite(e)) throw unstable_error("taylor-green: non-finite energy at step " + std::to_string(fluid->steps()));
    const double t = double(fluid->steps());
    if (t < 0.1 * total) continue;
    const double l = std::log(e);
    st += t;
    sl += l;
    stt += t * t;
    stl += t * l;
    ++count;
  }
  if (progress) progress("taylor-green: " + std::to_string(fluid->steps()) + " steps");
  const double slope = (count * stl - st * sl) / (count * stt - st * st);
  const double rate = -slope, expected = 4.0 * nu * k * k;
  CaseResult r;
  r.name = "taylor-green";
  r.metrics.push_back({"decay_rate", rate, expected, tc.tolerance * expected,
                       std::abs(rate - expected) <= tc.tolerance * expected});
  r.metrics.push_back(bound("relative_error", (rate - expected) / expected, tc.tolerance));
  const double drift = (fluid->total_mass() - mass0) / mass0;
  r.metrics.push_back(bound("mass_drift", drift, mass_tolerance(c)));
  r.notes.push_back("box " + std::to_string(n) + "x" + std::to_string(n) + ", tau " + fmt(tc.tau) + ", " +
                    name(c.fluid.collision) + ", " + name(c.fluid.precision) + ", " + std::to_string(fluid->steps()) +
                    " steps; decay rate " + fmt(rate) + " vs 4 nu k^2 = " + fmt(expected));
  return r;
}

}  // namespace runout::scenario
