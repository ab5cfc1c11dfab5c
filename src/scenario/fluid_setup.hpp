// Fluid parameters of the validation cases from the [fluid] section of the config.
#pragma once
#include "core/config.hpp"
#include "lbm/fluid.hpp"

namespace runout::scenario {

inline lbm::FluidParams fluid_params(const Config& c, double tau) {
  lbm::FluidParams p;
  p.tau = tau;
  p.collision = lbm::parse_collision(c.fluid.collision);
  p.magic = c.fluid.magic;
  p.smagorinsky = c.fluid.smagorinsky;
  p.single_precision = c.fluid.precision == "float";
  p.threads = c.run.threads;
  p.psm = c.fluid.coupling == "psm";
  return p;
}

// Bound on the relative drift of the total fluid mass in a closed or periodic domain:
// round-off of the storage precision over the run.
inline double mass_tolerance(const Config& c) { return c.fluid.precision == "float" ? 1e-6 : 1e-12; }

}  // namespace runout::scenario
