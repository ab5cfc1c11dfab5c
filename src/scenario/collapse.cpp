#include "scenario/collapse.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/runout.hpp"
#include "core/error.hpp"
#include "dem/dem.hpp"
#include "scenario/drive.hpp"
#include "scenario/observe.hpp"
#include "scenario/plan.hpp"
#include "scenario/solver_params.hpp"
#include "scenario/spec.hpp"
#include "scenario/submerged.hpp"
#include "scenario/tank.hpp"
#include "setup/column.hpp"

namespace runout::scenario {

void check_collapse_config(const Config& c) { (void)compile(c); }

namespace {

// The dry collapse: grains only, in the same tank as the submerged twin (bed, walls, end
// wall); the gate vanishes at t = 0.
class DryCollapse final : public CollapseSystem {
 public:
  DryCollapse(const CollapseSpec& spec, const setup::Deposit& dep, const CollapseResult& res)
      : model_(make_model(spec, dep)), s_(dem::make_state(model_, dep.x, dep.y, dep.r)),
        t_end_(spec.config.run.t_end * res.tau_c),
        per_row_(std::max(1L, long(std::llround(spec.config.run.series_every * res.tau_c / model_.dt_si)))),
        tank_(spec.tank), stepper_(make_grain_stepper(spec.config)) {
    dem::set_wall_active(model_, s_, "gate", false);
  }
  const dem::Model& model() const override { return model_; }
  dem::State& grains() override { return s_; }
  double t() const override { return s_.t_si; }
  long row_steps() const override { return per_row_; }
  long steps_left() const override {
    if (s_.t_si >= t_end_ - 0.5 * model_.dt_si) return 0;
    return std::max(1L, long(std::llround((t_end_ - s_.t_si) / model_.dt_si)));
  }
  void advance(long n, CollapseResult& res) override {
    {
      Timed t(dem_seconds_);
      stepper_->step(model_, s_, n);
    }
    res.steps += n;
    steps_ = res.steps;
  }
  Timing timing() const override { return {{"dem", dem_seconds_, "grains: the DEM steps (contacts, walls, integration)"}}; }
  long step() const override { return steps_; }
  bool submerged() const override { return false; }
  snapshot::Extent window() const override { return {0.0, 0.0, tank_.length_si, tank_.height_si}; }
  void start() override {}
  void check(double t_tau) const override { check_grains(s_, steps_, t_tau); }
  void save(Archive& a) const override { dem::save(s_, a, "grains/"); }
  void load(const Archive& a) override {
    if (a.has("fluid/f")) throw io_error("checkpoint: it holds another run (a submerged one)");
    dem::load(s_, a, "grains/");
    steps_ = long(a.get_int("run/steps"));
  }
  void finish(CollapseResult& res) override { res.state_hash = dem::state_hash(s_); }

 private:
  static dem::Model make_model(const CollapseSpec& spec, const setup::Deposit& dep) {
    const Config& c = spec.config;
    const auto [gx, gy] = dem::gravity(g_si, c.bed.slope_deg);
    return dem::make_model(spec.material, tank_walls(spec.tank, dep, c.grains.r_max), gx, gy, spec.dem_dt_si, setup::dem_skin(c), c.run.threads);
  }
  dem::Model model_;
  dem::State s_;
  double t_end_;
  long per_row_;
  Tank tank_;
  std::unique_ptr<dem::Stepper> stepper_;  // where the grains step (grains.backend)
  long steps_ = 0;
  double dem_seconds_ = 0;
};

}  // namespace

CollapseResult run_collapse(const Config& c, const ProgressFn& progress, const FrameSink& frames) {
  RunHooks hooks;
  hooks.frames = frames;
  return run_collapse(c, progress, hooks);
}

CollapseResult run_collapse(const Config& c, const ProgressFn& progress, const RunHooks& hooks) {
  const CollapseSpec spec = compile(c);
  if (progress) progress("plan: " + plan_text(spec.plan, c));
  CollapseResult res;
  double deposit_s = 0;
  const setup::Deposit dep = [&] {
    Timed t(deposit_s);
    return setup::deposit_column(c, progress);
  }();
  res.timing.push_back({"deposit", deposit_s, "the deposit: made, or read from the cache"});
  res.length_si = dep.length_si;
  res.height_si = dep.height_si;
  res.packing = dep.packing;
  res.deposit_top_si = dep.top_si;
  res.deposit_steps = dep.steps;
  res.deposit_from_cache = dep.from_cache;
  res.cache_file = dep.cache_file;
  res.grains = long(dep.x.size());
  res.tau_c = std::sqrt(dep.height_si / g_si);
  const double L = dep.length_si;

  if (c.fluid.enabled) {
    res.notes.push_back(std::to_string(res.grains) + " grains, L_i = " + fmt3(L) + " m, H_i = " + fmt3(dep.height_si) +
                        " m, packing " + fmt(std::round(dep.packing * 1e4) / 1e4) + ", tau_c = " + fmt3(res.tau_c) + " s" +
                        (dep.from_cache ? ", deposit from " + dep.cache_file : ""));
    if (progress) progress(res.notes.back());
    run_submerged(spec, dep, res, progress, hooks);
    return res;
  }

  DryCollapse sys(spec, dep, res);
  res.dt_si = sys.model().dt_si;
  res.notes.push_back(std::to_string(res.grains) + " grains, L_i = " + fmt3(L) + " m, H_i = " + fmt3(dep.height_si) +
                      " m, packing " + fmt(std::round(dep.packing * 1e4) / 1e4) + ", tau_c = " + fmt3(res.tau_c) +
                      " s, DEM dt = " + fmt3(res.dt_si) + " s (t_c / " + std::to_string(c.grains.steps_per_contact) +
                      ")" + (dep.from_cache ? ", deposit from " + dep.cache_file : ""));
  if (progress) progress(res.notes.back());
  drive_collapse(c, dep, sys, res, progress, hooks, "collapse");
  return res;
}

}  // namespace runout::scenario
