// What a collapse run records as it goes, dry or submerged alike: series rows (runout,
// kinetic energy, the study's front measurements), the rest check on the main mass, the
// study's metrics (analysis::Tracker, into CollapseResult::metrics) and snapshots for the
// frame recorder.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "analysis/metrics.hpp"
#include "analysis/runout.hpp"
#include "core/config.hpp"
#include "dem/dem.hpp"
#include "scenario/collapse.hpp"
#include "scenario/frames.hpp"
#include "setup/column.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::scenario {

// the study's measurements as a config sets them (grain and fluid densities, `[analysis]`)
analysis::MetricsParams metrics_params(const Config& c);

// The column's static core that run.pack_flow_max watches: x < 0.8 L_i (the failure surface
// of the study's columns, of aspect ratio 0.2, meets their top near 0.82 L_i) and y < 0.6 H_i,
// where the grains do not move (analysis::pack_flow)
inline constexpr double kPackFlowLength = 0.8, kPackFlowHeight = 0.6;

class Observer {
 public:
  // extra_columns: series columns after t, t_over_tau_c, runout, runout_normalized,
  // kinetic_energy (e.g. the fluid's); the tracker's columns follow them
  Observer(const Config& c, const setup::Deposit& dep, const dem::Model& model, CollapseResult& res,
           const FrameSink& frames, bool submerged, std::vector<std::string> extra_columns = {});

  // a series row at time t (since the gate vanished); updates the runout and the metrics of
  // the result
  void sample(dem::State& s, double t, const std::vector<double>& extra = {});
  // how to fill the fluid fields of the samples the tracker wants them for (submerged)
  void set_fields(std::function<void(snapshot::FieldGrid&)> fields) { fields_ = std::move(fields); }
  // told once when a grain first touches the tank's end wall
  void set_warn(std::function<void(const std::string&)> warn) { warn_ = std::move(warn); }
  // handed the series after each row (RunHooks::series_row)
  void set_row_sink(std::function<void(const Table&)> sink) { row_sink_ = std::move(sink); }
  // the measurements so far (its state is plain data, for checkpoints)
  analysis::Tracker& tracker() { return tracker_; }
  // after 1 tau_c, once the grains' kinetic energy is below run.rest_ke_fraction of its peak:
  // the front (the runout of the rows) moved less than run.rest_distance mean diameters over
  // the last run.rest_window tau_c, and, with run.rest_ke > 0, the main mass's mean kinetic
  // energy per grain is below run.rest_ke m g d
  bool at_rest(double t) const;
  // the rest test on the rows so far (speed in m per tau_c)
  analysis::FrontRest front_rest() const;
  // what it carries from row to row (next frame time, the series so far) into a checkpoint
  void save(Archive& a) const;
  void load(const Archive& a);
  // snapshots handed out so far
  long frames() const { return frames_done_; }
  // a snapshot when the next frame time is due; `fields` fills the fluid grid (or nothing)
  void frame(const dem::State& s, double t, long step, const snapshot::Extent& domain,
             const std::function<void(snapshot::FieldGrid&)>& fields = nullptr);

 private:
  const Config& c_;
  const dem::Model& model_;
  CollapseResult& res_;
  FrameSink frames_;
  bool submerged_;
  double length_, height_, gap_, ke_rest_, d_mean_ = 0;
  double ke_main_ = 0, next_frame_ = 0;
  double runout_max_ = 0;  // the furthest front so far, m
  double front_now_ = 0;   // the front at the last row, m
  long frames_done_ = 0;
  std::vector<std::uint16_t> layers_;
  std::vector<int> sizes_;
  analysis::FrontFilter runout_;  // the runout: the front filtered in time (t in tau_c)
  analysis::Tracker tracker_;
  std::function<void(snapshot::FieldGrid&)> fields_;
  std::function<void(const Table&)> row_sink_;
  std::function<void(const std::string&)> warn_;
  double end_x_ = -1;  // the end wall's position, m (< 0: no end wall)

  // a snapshot of the grains and the run's numbers at time t (no fields, no domain)
  std::shared_ptr<snapshot::Snapshot> snapshot_at(const dem::State& s, double t, long step) const;
  // a frame's hydroplaning numbers (Snapshot::froude and the rest), submerged runs
  void hydroplaning(snapshot::Snapshot& snap) const;
};

// Grains overlapping deeper than this fraction of the smaller radius stop the run (exit 3):
// the contact law no longer describes them (overlaps at rest are ~0.1 % here).
inline constexpr double kMaxOverlap = 0.2;
// Lattice velocities above this stop the run (exit 3): the weakly compressible LBM is far
// outside its range (Mach u / c_s > 0.7) and about to blow up.
inline constexpr double kMaxLatticeVelocity = 0.4;
// After a series row: exit 3 (runout::unstable_error) naming the step, the time, what blew
// up and where, when a grain is not finite or two overlap past kMaxOverlap.
void check_grains(const dem::State& s, long step, double t_tau);

// The last good state of a run, kept in memory for a diagnostic checkpoint should the run go
// unstable: after a series row whose checks passed, a copy (the distributions too) every
// run.keep_good_every tau_c (0: none; not timed: by the bytes moved, a copy of a float lattice
// of 4000 x 1000 is about half of one step's traffic, against ~500 steps between copies at
// 0.1 tau_c on the paper's lattice).
class LastGood {
 public:
  explicit LastGood(const Config& c) : every_(c.run.keep_good_every) {}
  // after a row at time t_tau (tau_c) whose checks passed: a copy of the state when due
  void offer(double t_tau, const CollapseResult& res, const std::function<void(Archive&)>& fill);
  // a state known to be good already (the one a run resumed from, at t_tau)
  void seed(const Archive& a, double t_tau);
  // before get(): let `fill` add what the copy left where it was kept (a device's fluid;
  // CollapseSystem::complete_good), once; nothing for a seeded state
  void complete(const std::function<void(Archive&)>& fill);
  const Archive* get() const { return has_ ? &a_ : nullptr; }
  double t_tau() const { return t_; }

 private:
  double every_, t_ = 0;
  bool has_ = false, offered_ = false;  // offered_: a_ came from offer() and may need complete()
  Archive a_;
};

// Stop the run at an instability: hand hooks.unstable the last good state and the report
// (when it wants them), then throw runout::unstable_error(what).
[[noreturn]] void stop_unstable(const RunHooks& hooks, const LastGood& good, const Table& report,
                                const std::string& what);

// After a series row: a checkpoint (filled by `fill`) when the hooks say one is due or the
// run is asked to stop. Returns true when the run should stop now (res.interrupted is set).
bool checkpoint_point(const RunHooks& hooks, CollapseResult& res, const std::function<void(Archive&)>& fill);

}  // namespace runout::scenario
