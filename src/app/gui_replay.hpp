// A replay lane of the window (`runout gui RUN_DIR ...`): the frames a run saved in its
// run.h5, shown at the time the window's timeline asks for instead of a solver's. A run
// still being written (no summary.json yet) is looked at again every few seconds, so new
// frames appear as they are saved.
#pragma once
#include <chrono>
#include <string>
#include <vector>

#include "app/gui_lane.hpp"
#include "app/gui_panels.hpp"

namespace runout::app {

class ReplayLane final : public Lane {
 public:
  // `path`: a run directory or its run.h5. Error(io) naming the file when it is missing,
  // damaged, from an incompatible version, or holds no frames.
  explicit ReplayLane(const std::string& path);

  // Show the frame nearest t/tau_c `t_tau`.
  void set_time(double t_tau);
  // the frames' t/tau_c, ascending
  const std::vector<double>& times() const { return times_; }
  // Look at the file again when the run is still being written and the last look is a few
  // seconds old; true when it has new frames.
  bool follow();
  const std::string& dir() const { return dir_; }

  std::optional<snapshot::SnapshotPtr> take_newer(std::uint64_t& seen) const override { return slot_.take_newer(seen); }
  std::uint64_t frames() const override { return times_.size(); }
  void series(std::vector<float>& t_tau, std::vector<float>& runout) const override;
  Phase phase() const override { return Phase::replay; }
  std::string status() const override;
  const std::string& name() const override { return name_; }
  const Config& config() const override { return config_; }
  double rate() const override { return 0.0; }
  void cancel() override {}
  bool ended() const override { return true; }
  void step() override {}
  // the kind of run: "dry" or "submerged" (the window's colours)
  std::string kind() const { return config_.fluid.enabled ? "submerged" : "dry"; }
  void rename(std::string n) { name_ = std::move(n); }

 private:
  void load();  // the frame list and the series from the file

  std::string h5_, dir_, name_;
  Config config_;
  std::vector<std::string> names_;  // the frames' group names
  std::vector<double> times_;       // and their t/tau_c
  std::vector<float> series_t_, series_runout_;
  std::size_t checked_ = 0;         // frames whose metadata was checked whole
  std::string problem_;             // why the frame asked for last could not be read (empty: none)
  long shown_ = -1;
  long failed_ = -1;                // the frame last found unreadable, and when
  std::chrono::steady_clock::time_point failed_at_{};
  bool finished_ = false;
  std::chrono::steady_clock::time_point looked_{};
  snapshot::LatestSlot<snapshot::SnapshotPtr> slot_;
};

// every run a replay is asked for, checked before any window opens (Error(io), exit 4)
std::vector<std::unique_ptr<ReplayLane>> open_replays(const std::vector<std::string>& paths);

// The replay's clock, once a window frame: on by g.speed (t/tau_c a wall second) while
// playing, to the next frame of any lane on a step, paused at the end; every lane set to
// that time (g.replay_t; g.replay_end the last frame of any). Returns how many window frames
// to keep drawing: 3 when a run still being written has new frames, 1 while playing, else 0.
int advance_replay(GuiState& g, const std::vector<ReplayLane*>& lanes, double wall_dt);

}  // namespace runout::app
