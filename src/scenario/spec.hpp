// A collapse compiled once from its config: what the run, its plan, the window, the bench and
// the sweep need of it (the column, the tank and its lattice, the grains' material and step,
// the deposit's cache key, the plan), derived in one place. The config says what the user
// wrote; the spec is what runs.
#pragma once
#include <cstdint>
#include <optional>

#include "core/config.hpp"
#include "dem/dem.hpp"
#include "scenario/plan.hpp"
#include "scenario/tank.hpp"
#include "setup/column.hpp"

namespace runout::scenario {

struct CollapseSpec {
  Config config;                     // as written, resolved
  setup::ColumnSize column;          // L_i, H_i, m
  double area_m2 = 0;                // L_i H_i
  double tau_c_si = 0;               // sqrt(H_i / g), s
  Tank tank;                         // dry and submerged alike
  std::optional<FluidDomain> fluid;  // its lattice, when submerged
  dem::Material material;            // the grains' contact law
  double dem_dt_si = 0;              // the grains' step (submerged: the fluid step over its substeps)
  std::uint64_t deposit_key = 0;     // the deposit's cache key (setup.cache)
  Plan plan;                         // what the run will cost (runout run --check)
};

// Check and compile a collapse config; Error(Exit::usage) naming the key (column too small,
// grains too small for the lattice, Mach number too high, a device that is not there, ...).
CollapseSpec compile(const Config& c);

// The config with its column resized to an area of `area_m2` (L_i H_i), its aspect ratio
// kept: column.length and column.height set, column.area and aspect_ratio cleared.
Config with_column_area(const Config& c, double area_m2);

}  // namespace runout::scenario
