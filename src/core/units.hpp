// The one place where SI quantities become lattice quantities (and back).
//
// Lattice units: dx = dt = 1, reference density 1, c_s^2 = 1/3. Choosing dx (m) and tau fixes
// dt through the viscosity: nu = c_s^2 (tau - 1/2) dx^2 / dt.
#pragma once
#include "core/config.hpp"
#include "core/constants.hpp"

namespace runout {

struct FluidUnits {
  double dx = 0;        // lattice spacing, m
  double dt = 0;        // time step, s
  double tau = 0;       // relaxation time (lattice)
  double nu = 0;        // kinematic viscosity (lattice)
  double rho_si = 0;    // fluid density for lattice density 1, kg/m^3
  double u_expected_si = 0;  // largest velocity the run is expected to see, m/s
  double u_expected = 0;     // same in lattice units
  double mach = 0;           // u_expected / c_s

  // m/s for one lattice velocity unit
  double velocity_scale() const { return dx / dt; }
  // Pa for one lattice pressure unit (p = c_s^2 (rho - 1))
  double pressure_scale() const { return rho_si * velocity_scale() * velocity_scale(); }
  // N/m (force per unit depth) for one lattice force unit
  double force_scale() const { return rho_si * dx * dx * dx / (dt * dt); }
  // m/s^2 for one lattice acceleration unit
  double acceleration_scale() const { return dx / (dt * dt); }

  double velocity_to_lattice(double v_si) const { return v_si / velocity_scale(); }
  double velocity_to_si(double u) const { return u * velocity_scale(); }
  double pressure_to_si(double p) const { return p * pressure_scale(); }
  double force_to_si(double f) const { return f * force_scale(); }
  double force_to_lattice(double f_si) const { return f_si / force_scale(); }
};

// Lattice viscosity for a relaxation time: nu = c_s^2 (tau - 1/2).
inline double lattice_viscosity(double tau) { return cs2 * (tau - 0.5); }

// Derive the lattice scales from the [fluid] section and the largest velocity expected in
// the run (m/s). Refuses (config error) tau <= 1/2 and an expected Mach number above
// fluid.max_mach, printing the numbers and what to change.
FluidUnits derive_fluid_units(const FluidConfig& fluid, double u_expected_si);

}  // namespace runout
