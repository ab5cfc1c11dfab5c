#include "scenario/drive.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis/runout.hpp"
#include "core/error.hpp"
#include "scenario/observe.hpp"

namespace runout::scenario {

void drive_collapse(const Config& c, const setup::Deposit& dep, CollapseSystem& sys, CollapseResult& res,
                    const ProgressFn& progress, const RunHooks& hooks, const std::string& name) {
  const double tau_c = res.tau_c;
  dem::State& s = sys.grains();
  Observer obs(c, dep, sys.model(), res, hooks.frames, sys.submerged(), sys.extra_columns());
  obs.set_row_sink(hooks.series_row);
  obs.set_warn(progress);
  LastGood good(c);
  const auto save_state = [&](Archive& a) {
    sys.save(a);
    obs.save(a);
  };
  const snapshot::Extent window = sys.window();
  try {
    if (hooks.resume) {
      // continue where the checkpoint left off (the gate gone)
      const Archive& a = *hooks.resume;
      if (a.get_int("run/grains") != res.grains) throw io_error("checkpoint: it holds another run (other grains)");
      sys.load(a);
      obs.load(a);
      res.steps = long(a.get_int("run/steps"));
      res.resumed = true;
      good.seed(a, sys.t() / tau_c);
      if (progress) progress("resumed at t = " + fmt(std::round(sys.t() / tau_c * 100) / 100) + " tau_c");
    } else {
      sys.start();
    }
    const auto fields = sys.fields();
    obs.set_fields(fields);
    if (!hooks.resume) {
      obs.sample(s, sys.t(), sys.extras());
      obs.frame(s, sys.t(), sys.step(), window, fields);
    }
    const auto wall0 = std::chrono::steady_clock::now();
    const long step0 = sys.step();
    double next_report = std::floor(sys.t() / tau_c * 2 + 1) / 2;
    for (long left = sys.steps_left(); left > 0; left = sys.steps_left()) {
      sys.advance(std::min(sys.row_steps(), left), res);
      const double t = sys.t();
      obs.sample(s, t, sys.extras());
      obs.frame(s, t, sys.step(), window, fields);
      sys.check(t / tau_c);
      if (progress && t / tau_c >= next_report) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        progress(name + ": t = " + fmt(std::round(t / tau_c * 100) / 100) + " tau_c, runout " +
                 fmt(std::round(res.final_runout_normalized * 1e4) / 1e4) + " L_i" +
                 sys.progress_note(wall, sys.step() - step0));
        next_report += 0.5;
      }
      if (obs.at_rest(t)) {
        res.at_rest = true;
        res.at_rest_t_tc = t / tau_c;
        break;
      }
      good.offer(t / tau_c, res, save_state);
      if (checkpoint_point(hooks, res, save_state)) break;
    }
  } catch (const Error& e) {
    if (e.code() != Exit::unstable) throw;
    std::string what = e.what();
    const Table report = sys.instability(what);
    stop_unstable(hooks, good, report, what);
  }
  res.t_end_tau_c = sys.t() / tau_c;
  res.final_height_si = analysis::top(s.y, s.radius);
  sys.finish(res);
}

}  // namespace runout::scenario
