// Fluid parameters of the validation cases from the [fluid] section of the config.
#pragma once
#include "core/config.hpp"
#include "lbm/fluid.hpp"

namespace runout::scenario {

// The fluid's parameters from the config at relaxation time tau. `laminar`: a validation flow
// compared with a laminar reference (cavity, Poiseuille, Taylor-Green, cylinder), run without
// the Smagorinsky model whatever fluid.smagorinsky says: that key is the collapse's sub-grid
// model, as each case's own tau replaces fluid.tau.
inline lbm::Collision lbm_collision(Collision c) {
  switch (c) {
    case Collision::mrt: return lbm::Collision::mrt;
    case Collision::bgk: return lbm::Collision::bgk;
    case Collision::trt: break;
  }
  return lbm::Collision::trt;
}

inline lbm::FluidParams fluid_params(const Config& c, double tau, bool laminar = false) {
  lbm::FluidParams p;
  p.tau = tau;
  p.collision = lbm_collision(c.fluid.collision);
  p.magic = c.fluid.magic;
  p.smagorinsky = laminar ? 0.0 : c.fluid.smagorinsky;
  p.single_precision = c.fluid.precision == Precision::f32;
  p.threads = c.run.threads;
  p.psm = c.fluid.coupling == Coupling::psm;
  return p;
}

// Bound on the relative drift of the total fluid mass in a closed or periodic domain:
// round-off of the storage precision over the run.
inline double mass_tolerance(const Config& c) { return c.fluid.precision == Precision::f32 ? 1e-6 : 1e-12; }

}  // namespace runout::scenario
