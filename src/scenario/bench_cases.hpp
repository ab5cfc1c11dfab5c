// The collapses `runout bench` times, sized from a config (the defaults: the paper's grains
// and lattice): what they hold is set here, with the rest of the collapse's geometry, so that
// the command only times them.
#pragma once
#include "core/config.hpp"
#include "dem/dem.hpp"
#include "scenario/spec.hpp"
#include "setup/column.hpp"

namespace runout::scenario {

// bench dem: a settled column of about `grains` grains (aspect ratio 0.2, the cached
// deposit), walls and gate around it, on a flat bed 12 L_i long; each repetition starts the
// grains from `deposit` in `model`
struct DemBench {
  setup::Deposit deposit;
  dem::Model model;
};
DemBench dem_bench(Config c, long grains, int threads, const setup::ProgressFn& progress = nullptr);

// bench coupled: a submerged column of about `grains` grains (aspect ratio 0.5) in a tank
// whose lattice is nx x ny nodes; Error(Exit::usage) when that lattice is less than 1.2
// times the column
CollapseSpec coupled_bench(Config c, long grains, int nx, int ny);

}  // namespace runout::scenario
