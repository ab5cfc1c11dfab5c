#include "scenario/bench_cases.hpp"

#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace runout::scenario {
namespace {

// the column area of about n grains of the config's sizes at the deposit's packing
double area_of(const Config& c, long n) { return double(n) * setup::mean_grain_area(c) / 0.84; }

}  // namespace

DemBench dem_bench(Config c, long grains, int threads, const setup::ProgressFn& progress) {
  c.fluid.enabled = false;
  c.run.threads = threads;
  c.column.area = area_of(c, grains);
  c.column.aspect_ratio = 0.2;
  setup::Deposit d = setup::deposit_column(c, progress);
  const auto [gx, gy] = dem::gravity(g_si, 0.0);
  dem::Model model = dem::make_model(setup::material(c), setup::column_walls(d.length_si, 2 * d.top_si, 12 * d.length_si),
                                     gx, gy, setup::dem_time_step(c), setup::dem_skin(c), threads);
  return {std::move(d), std::move(model)};
}

CollapseSpec coupled_bench(Config c, long grains, int nx, int ny) {
  c.fluid.enabled = true;
  c.column.area = area_of(c, grains);
  c.column.aspect_ratio = 0.5;  // fits the lattice with room to collapse
  const setup::ColumnSize cs = setup::column_size(c);
  c.fluid.domain_length = nx * c.fluid.dx / cs.length_si;
  c.fluid.domain_height = ny * c.fluid.dx / cs.height_si;
  if (c.fluid.domain_length < 1.2 || c.fluid.domain_height < 1.2)
    throw config_error("bench coupled: --size " + std::to_string(nx) + "x" + std::to_string(ny) + " is too small for " +
                       std::to_string(grains) + " grains (the domain must be 1.2 x the column)");
  return compile(c);  // (checks it)
}

}  // namespace runout::scenario
