#include "core/units.hpp"

#include <cmath>

#include "core/error.hpp"

namespace runout {

FluidUnits derive_fluid_units(const FluidConfig& f, double u_expected_si) {
  if (!(f.tau > 0.5))
    throw config_error("config key 'fluid.tau' = " + fmt(f.tau) +
                       " gives zero or negative viscosity; allowed: tau > 0.5 (about 0.504 for "
                       "water at dx = 0.1 mm)");
  if (!(f.dx > 0) || !(f.viscosity > 0) || !(f.density > 0))
    throw config_error("fluid.dx, fluid.viscosity and fluid.density must be > 0");
  FluidUnits u;
  u.dx = f.dx;
  u.tau = f.tau;
  u.nu = lattice_viscosity(f.tau);
  u.dt = u.nu * f.dx * f.dx / f.viscosity;
  u.rho_si = f.density;
  u.u_expected_si = u_expected_si;
  u.u_expected = u.velocity_to_lattice(u_expected_si);
  u.mach = u.u_expected / std::sqrt(cs2);
  if (u.mach > f.max_mach) {
    // dt scales with dx^2 at fixed tau, so u_lattice scales with dx
    const double dx_ok = f.dx * f.max_mach / u.mach;
    const double tau_ok = 0.5 + (f.tau - 0.5) * f.max_mach / u.mach;
    throw config_error("expected lattice Mach number " + fmt(u.mach) + " (u = " + fmt(u_expected_si) +
                       " m/s, dx/dt = " + fmt(u.velocity_scale()) + " m/s, dx = " + fmt(f.dx) +
                       " m, dt = " + fmt(u.dt) + " s) exceeds fluid.max_mach = " + fmt(f.max_mach) +
                       "; use fluid.dx <= " + fmt(dx_ok) + " or fluid.tau <= " + fmt(tau_ok));
  }
  return u;
}

}  // namespace runout
