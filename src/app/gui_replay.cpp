#include "app/gui_replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_dir.hpp"
#include "io/h5.hpp"
#include "io/run_file.hpp"

namespace runout::app {
namespace fs = std::filesystem;

ReplayLane::ReplayLane(const std::string& path) {
  const fs::path p = fs::is_directory(path) ? fs::path(path) / run_dir::run_h5 : fs::path(path);
  h5_ = p.string();
  dir_ = p.parent_path().empty() ? std::string(".") : p.parent_path().string();
  if (!fs::exists(p))
    throw io_error("runout gui: no run file '" + h5_ + "' (a run directory holds run.h5 unless output.h5 = false)");
  load();
  if (times_.empty()) throw io_error("runout gui: run file '" + h5_ + "' holds no frames yet");
  name_ = kind();
  set_time(times_.front());
}

void ReplayLane::load() {
  // (a run being written holds the file open: read it without the library's lock)
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  io::H5File f = io::H5File::open(h5_, false);
  const std::string schema = f.has_attr("/", "schema") ? f.attr_text("/", "schema") : "";
  if (schema.rfind("runout run file 1", 0) != 0)
    throw io_error("runout gui: '" + h5_ + "' is not a run file this version reads (schema '" + schema +
                   "'; allowed: runout run file 1)");
  config_ = parse_config(f.read_text("/config"), h5_ + ":/config");
  const bool finished = fs::exists(fs::path(dir_) / run_dir::summary);
  std::vector<std::string> names = io::frame_names(f);
  std::sort(names.begin(), names.end());
  // every frame whole (from its metadata), so that a damaged file is refused before a
  // window opens; a run still being written may show frames half-written (or metadata its
  // writer has not flushed yet): the frames from the first such one on are left for the
  // next look
  for (std::size_t k = checked_; k < names.size(); ++k) {
    try {
      io::check_frame(f, names[k]);
    } catch (const Error&) {
      if (finished) throw;
      names.resize(k);
      break;
    }
  }
  std::vector<double> times;
  for (const auto& n : names) times.push_back(f.attr_double("/frames/" + n, "t_over_tau_c"));
  checked_ = names.size();
  names_ = std::move(names);
  times_ = std::move(times);
  series_t_.clear();
  series_runout_.clear();
  if (f.exists("/series/t_over_tau_c") && f.exists("/series/runout_normalized")) {
    const auto t = f.read_doubles("/series/t_over_tau_c"), r = f.read_doubles("/series/runout_normalized");
    for (std::size_t k = 0; k < std::min(t.size(), r.size()); ++k) {
      series_t_.push_back(float(t[k]));
      series_runout_.push_back(float(r[k]));
    }
  }
  // a running run writes its series at checkpoints, its frames as they come: the frames
  // carry the runout on from where the series ends
  for (std::size_t k = 0; k < names_.size(); ++k) {
    const std::string g = "/frames/" + names_[k];
    const double t = times_[k];
    if (series_t_.empty() || t > series_t_.back()) {
      const double li = f.attr_double(g, "initial_length");
      if (!(li > 0)) continue;
      series_t_.push_back(float(t));
      series_runout_.push_back(float((f.attr_double(g, "runout") - li) / li));
    }
  }
  finished_ = finished;
  looked_ = std::chrono::steady_clock::now();
}

bool ReplayLane::follow() {
  if (finished_ || std::chrono::steady_clock::now() - looked_ < std::chrono::seconds(3)) return false;
  const std::size_t before = times_.size();
  try {
    load();
  } catch (const Error&) {
    looked_ = std::chrono::steady_clock::now();  // mid-write: try again later
    return false;
  }
  return times_.size() != before;
}

void ReplayLane::set_time(double t_tau) {
  if (times_.empty()) return;
  // the nearest frame (two runs' frames at "the same" time differ by a step)
  const auto it = std::lower_bound(times_.begin(), times_.end(), t_tau);
  long k = long(it - times_.begin());
  if (it == times_.end() || (it != times_.begin() && std::abs(*(it - 1) - t_tau) <= std::abs(*it - t_tau))) --k;
  if (k == shown_) return;
  // (a frame that could not be read is tried again after a few seconds, not every pass)
  const auto now = std::chrono::steady_clock::now();
  if (k == failed_ && now - failed_at_ < std::chrono::seconds(3)) return;
  try {
    io::H5File f = io::H5File::open(h5_, false);
    slot_.publish(std::make_shared<const snapshot::Snapshot>(io::read_frame(f, names_[std::size_t(k)])));
    problem_.clear();
  } catch (const Error& e) {
    // the data of a frame whose metadata was whole (a read error, or the file changed
    // under a running run): the window keeps the frame it shows and says why
    if (problem_.empty()) log::warn(std::string("runout gui: ") + e.what());
    problem_ = e.what();
    if (shown_ < 0) throw;  // (the first frame, before the window opens)
    failed_ = k;
    failed_at_ = now;
    return;
  }
  shown_ = k;
}

void ReplayLane::series(std::vector<float>& t_tau, std::vector<float>& runout) const {
  t_tau = series_t_;
  runout = series_runout_;
}

std::string ReplayLane::status() const {
  return dir_ + ": " + std::to_string(times_.size()) + " frames to t = " +
         (times_.empty() ? std::string("-") : fmt3(times_.back())) + " tau_c" + (finished_ ? "" : ", still running") +
         (problem_.empty() ? "" : "; cannot read a frame: " + problem_);
}

std::vector<std::unique_ptr<ReplayLane>> open_replays(const std::vector<std::string>& paths) {
  std::vector<std::unique_ptr<ReplayLane>> out;
  for (const auto& p : paths) {
    try {
      out.push_back(std::make_unique<ReplayLane>(p));
    } catch (const Error& e) {
      if (e.code() == Exit::io) throw;
      throw io_error(std::string("runout gui: ") + p + ": " + e.what());
    }
  }
  // two of a kind get their directories' names
  for (auto& a : out)
    for (auto& b : out)
      if (a != b && a->kind() == b->kind()) a->rename(a->kind() + " (" + fs::path(a->dir()).filename().string() + ")");
  return out;
}

int advance_replay(GuiState& g, const std::vector<ReplayLane*>& lanes, double wall_dt) {
  int busy = 0;
  double end = 0.0;
  for (ReplayLane* r : lanes) {
    if (r->follow()) busy = 3;
    end = std::max(end, r->times().back());
  }
  g.replay_end = float(end);
  double t = g.replay_t;
  if (g.step_requested) {
    g.step_requested = false;
    double next = end;
    for (ReplayLane* r : lanes) {
      const auto it = std::upper_bound(r->times().begin(), r->times().end(), t + 1e-9);
      if (it != r->times().end()) next = std::min(next, *it);
    }
    t = next;
  } else if (!g.paused) {
    t += wall_dt * double(g.speed);
    busy = std::max(busy, 1);
  }
  if (t >= end) {
    t = end;
    if (!g.paused && wall_dt > 0) g.paused = true;
  }
  g.replay_t = float(t);
  for (ReplayLane* r : lanes) r->set_time(t);
  return busy;
}

}  // namespace runout::app
