#include "scenario/collapse.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/runout.hpp"
#include "core/error.hpp"
#include "dem/dem.hpp"
#include "setup/column.hpp"

namespace runout::scenario {

void check_collapse_config(const Config& c) {
  if (c.fluid.enabled)
    throw config_error(
        "config key 'fluid.enabled' = true with run.scenario = \"collapse\": the submerged collapse needs the "
        "LBM-DEM coupling, which is not built yet; allowed: fluid.enabled = false (the dry collapse)");
  const setup::ColumnSize cs = setup::column_size(c);
  if (cs.length_si < 4 * c.grains.r_max || cs.height_si < 4 * c.grains.r_max)
    throw config_error("config keys column.length/height (or column.area/aspect_ratio) give L_i = " +
                       fmt(cs.length_si) + " m, H_i = " + fmt(cs.height_si) +
                       " m; allowed: both >= 4 grains.r_max = " + fmt(4 * c.grains.r_max) + " m");
}

CollapseResult run_collapse(const Config& c, const ProgressFn& progress) {
  check_collapse_config(c);
  CollapseResult res;
  const setup::Deposit dep = setup::deposit_column(c, progress);
  res.length_si = dep.length_si;
  res.height_si = dep.height_si;
  res.packing = dep.packing;
  res.deposit_top_si = dep.top_si;
  res.deposit_steps = dep.steps;
  res.deposit_from_cache = dep.from_cache;
  res.cache_file = dep.cache_file;
  res.grains = long(dep.x.size());
  res.tau_c = std::sqrt(dep.height_si / setup::g_si);
  const double L = dep.length_si;

  // the floor runs far beyond any expected runout; the gate vanishes at t = 0
  const auto [gx, gy] = dem::gravity(setup::g_si, c.bed.slope_deg);
  const dem::Model model =
      dem::make_model(setup::material(c), setup::column_walls(L, dep.top_si + 4 * c.grains.r_max, 12.0 * L), gx,
                      gy, setup::dem_time_step(c), setup::dem_skin(c), c.run.threads);
  res.dt_si = model.dt_si;
  dem::State s = dem::make_state(model, dep.x, dep.y, dep.r);
  dem::set_wall_active(model, s, "gate", false);
  res.notes.push_back(std::to_string(res.grains) + " grains, L_i = " + fmt(L) + " m, H_i = " + fmt(dep.height_si) +
                      " m, packing " + fmt(std::round(dep.packing * 1e4) / 1e4) + ", tau_c = " + fmt(res.tau_c) +
                      " s, DEM dt = " + fmt(model.dt_si) + " s (t_c / " + std::to_string(c.grains.steps_per_contact) +
                      ")" + (dep.from_cache ? ", deposit from " + dep.cache_file : ""));
  if (progress) progress(res.notes.back());

  double m_mean = 0, d_mean = 0;
  for (std::size_t i = 0; i < dem::size(s); ++i) {
    m_mean += s.mass[i] / double(res.grains);
    d_mean += 2 * s.radius[i] / double(res.grains);
  }
  const double ke_rest = c.run.rest_ke * m_mean * setup::g_si * d_mean;
  const double t_end = c.run.t_end * res.tau_c;
  const long per_row = std::max(1L, long(std::llround(c.run.series_every * res.tau_c / model.dt_si)));
  res.series.file = "series.csv";
  res.series.columns = {"t", "t_over_tau_c", "runout", "runout_normalized", "kinetic_energy"};
  // contacts for the runout: overlaps, and surfaces closer than run.contact_gap r_min (a
  // flowing front touches intermittently); the main mass's kinetic energy for the rest check
  const double gap = std::min(c.run.contact_gap * c.grains.r_min, model.skin_si);
  double ke_main = 0;
  std::vector<int> sizes;
  auto sample = [&]() {
    const auto contacts = dem::contact_pairs(model, s, gap);
    const analysis::Front f = analysis::runout_front(s.x, s.radius, contacts, 3);
    const std::vector<int> label = analysis::clusters(dem::size(s), contacts, sizes);
    const int main = int(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    ke_main = 0;
    for (std::size_t i = 0; i < dem::size(s); ++i)
      if (label[i] == main)
        ke_main += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
    ke_main /= double(sizes[main]);
    const double lf = f.grain >= 0 ? f.position : 0.0;
    res.final_runout_si = lf;
    res.final_runout_normalized = (lf - L) / L;
    res.series.rows.push_back({s.t_si, s.t_si / res.tau_c, lf, (lf - L) / L, dem::kinetic_energy(s)});
  };
  sample();
  double next_report = 0.5;
  while (s.t_si < t_end - 0.5 * model.dt_si) {
    const long n = std::min(per_row, std::max(1L, long(std::llround((t_end - s.t_si) / model.dt_si))));
    dem::step(model, s, n);
    res.steps += n;
    sample();
    if (progress && s.t_si / res.tau_c >= next_report) {
      progress("collapse: t = " + fmt(std::round(s.t_si / res.tau_c * 100) / 100) + " tau_c, runout " +
               fmt(std::round(res.final_runout_normalized * 1e4) / 1e4) + " L_i");
      next_report += 0.5;
    }
    if (s.t_si > res.tau_c && c.run.rest_ke > 0 && ke_main < ke_rest) {
      res.at_rest = true;
      break;
    }
  }
  res.t_end_tau_c = s.t_si / res.tau_c;
  res.final_height_si = analysis::top(s.y, s.radius);
  res.state_hash = dem::state_hash(s);
  return res;
}

}  // namespace runout::scenario
