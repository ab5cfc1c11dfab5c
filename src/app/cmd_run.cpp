#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/hash.hpp"
#include "app/results_json.hpp"
#include "core/config.hpp"
#include "core/archive.hpp"
#include "core/run_dir.hpp"
#include "core/timing.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "core/log.hpp"
#include "io/files.hpp"
#include "io/frame_writer.hpp"
#include "io/h5.hpp"
#include "io/run_file.hpp"
#include "io/run_summary.hpp"
#include "dem/dem.hpp"
#include "render/frames.hpp"
#include "render/recorder.hpp"
#include "render/style.hpp"
#include "scenario/collapse.hpp"
#include "scenario/plan.hpp"
#include "scenario/submerged.hpp"
#include "snapshot/channels.hpp"
#include "scenario/validation.hpp"
#include "setup/column.hpp"

namespace runout::app {

namespace {

// SIGINT/SIGTERM: the run saves a checkpoint at its next series row and stops; a second
// signal ends the process at once
std::atomic<int> g_signal{0};
extern "C" void run_on_signal(int sig) {
  g_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

// the time of a saved state (its last series row), tau_c
double saved_t_tau(const Archive& a) {
  const auto rows = a.get<double>("observer/series");
  const auto cols = std::size_t(a.get_int("observer/columns"));
  return cols > 1 && rows.size() >= cols ? rows[rows.size() - cols + 1] : 0.0;
}

// The breakdown as a short table (LAMMPS's "MPI task timing breakdown"): each phase's
// seconds and share of the wall time, the largest first; phases under 0.05 % are left out.
std::string timing_table(const Timing& t, double wall, double stepping, double mlups) {
  Timing rows = t;
  rows.push_back({"unaccounted", wall - total_seconds(t), "the rest: progress lines, signals, the runout filter"});
  std::stable_sort(rows.begin(), rows.end(), [](const PhaseTime& a, const PhaseTime& b) { return a.seconds > b.seconds; });
  char line[256];
  std::snprintf(line, sizeof line, "where the time went: %.1f s in all, %.1f s stepping the collapse%s", wall, stepping,
                mlups > 0 ? (", " + fmt(std::round(mlups * 10) / 10) + " MLUPS").c_str() : "");
  std::string out = line;
  for (const auto& p : rows) {
    if (wall > 0 && std::abs(p.seconds) < 5e-4 * wall) continue;
    std::snprintf(line, sizeof line, "\n  %-14s %9.2f s %6.1f %%  %s", p.name.c_str(), p.seconds,
                  wall > 0 ? 100 * p.seconds / wall : 0.0, p.what.c_str());
    out += line;
  }
  return out;
}

// summary.json of a finished collapse (wall: this process's seconds)
io::RunSummary collapse_summary(const Config& c, const scenario::CollapseResult& r, double wall) {
  io::RunSummary s;
  s.scenario = "collapse";
  s.fluid = c.fluid.enabled;
  s.slope_deg = c.bed.slope_deg;
  s.initial_length = r.length_si;
  s.initial_height = r.height_si;
  s.aspect_ratio = r.height_si / r.length_si;
  s.tau_c = r.tau_c;
  s.grains = r.grains;
  s.packing_fraction = r.packing;
  s.deposit_top = r.deposit_top_si;
  s.deposit_from_cache = r.deposit_from_cache;
  s.deposit_cache = r.cache_file;
  s.deposit_steps = r.deposit_steps;
  s.rest_window_tau_c = c.run.rest_window;
  s.final_runout_normalized = r.final_runout_normalized;
  s.final_runout = r.final_runout_si;
  s.runout_max_normalized = r.runout_max_normalized;
  s.final_height = r.final_height_si;
  s.t_end_tau_c = r.t_end_tau_c;
  s.at_rest = r.at_rest;
  if (r.at_rest) s.at_rest_t_tc = r.at_rest_t_tc;
  s.front_speed_end = r.front_speed_end;
  s.front_moved_end = r.front_moved_end;
  s.reached_end_wall = r.reached_end_wall;
  if (r.reached_end_wall) s.reached_end_wall_t_tc = r.reached_end_wall_t_tc;
  s.metrics = r.metrics;
  s.froude_series = froude_series(r.series.columns, r.series.rows);
  s.front_lift_series = front_lift_series(r.series.columns, r.series.rows);
  s.state_hash = hash_hex(r.state_hash);
  s.notes = r.notes;
  s.dt = r.dt_si;
  s.steps = r.steps;
  s.fluid_steps = r.fluid_steps;
  if (c.fluid.enabled) {
    s.fluid_backend = name(c.fluid.backend);
    s.fluid_device = r.fluid_backend;
  }
  s.fluid_mass_corrected = r.mass_corrected;
  s.resumed = r.resumed;
  s.series_rows = r.series.rows.size();
  s.threads = c.run.threads;
  s.version = version();
  s.git_hash = git_hash();
  // where the time went, and what the plan said it would take (the plan counts the wall
  // time less the deposit's)
  for (const auto& p : r.timing) s.timing[p.name] = p.seconds;
  s.timing["unaccounted"] = wall - total_seconds(r.timing);
  s.wall_seconds = wall;
  s.stepping_seconds = r.stepping_seconds;
  s.mlups = r.mlups;
  const scenario::Plan plan = scenario::plan_collapse(c);
  s.expected_wall_s_min = plan.expected_wall_s_min;
  s.expected_wall_s_max = plan.expected_wall_s_max;
  // what the plan's range is for: a whole run's wall time less the deposit's (none for a
  // resumed run, whose wall time is that of its last part)
  const double deposit = r.timing.empty() ? 0.0 : r.timing.front().seconds;
  if (!r.resumed) s.planned_wall_seconds = wall - deposit;
  return s;
}

// The collapse, dry or submerged: series.csv, summary.json, run.h5 + run.xdmf and
// checkpoint.h5, and frames or video rendered on the recorder's thread. The solver calls
// back into it through scenario::RunHooks, one member function per hook; what the hooks
// keep between calls are its members, declared in the order they are made (so that they
// go in reverse: the writers before the queue and the file they write to). One object,
// one run().
class CollapseRun {
  const Config& c_;
  const std::string& out_;
  const RunArgs& a_;
  const Archive* resume_;
  // called once the run has taken its first series row
  const std::function<void()>& started_;
  const std::string config_text_;
  // where the previous part of a resumed run stopped
  std::uint64_t rows0_ = 0;
  long frames0_ = 0;
  // snapshots on their way to the recorder (frames, video)
  snapshot::BoundedQueue<snapshot::SnapshotPtr> queue_{4};
  std::unique_ptr<render::FrameRecorder> recorder_;
  // run.h5: frames from the first snapshot on (a writer thread), series rows at checkpoints
  // and at the end; rows_in_h5_ the rows it holds
  std::unique_ptr<io::RunFile> h5_;
  std::unique_ptr<io::FrameWriter> h5_writer_;
  std::uint64_t rows_in_h5_ = 0;
  // the last checkpoint: its wall clock time (the run's start before the first) and its
  // series time in tau_c (this process's first row before the first)
  std::chrono::steady_clock::time_point last_;
  double last_tau_ = 0.0;
  bool first_due_ = true;
  // series.csv as the rows come (a run that stops keeps what it measured), and a copy of
  // them for run.h5 should the run stop on an error
  scenario::Table kept_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv_{nullptr, &std::fclose};

 public:
  // the recorder (which checks for ffmpeg now) and run.h5 (made, or continued on a resume)
  CollapseRun(const Config& c, const std::string& out, const RunArgs& a, const Archive* resume,
              const std::function<void()>& started);
  // the run to its end: its exit code (128 + the signal when interrupted)
  int run();

 private:
  // the hooks
  static void progress(const std::string& s);
  bool frames(snapshot::SnapshotPtr s);
  bool checkpoint_due(double t_tau);
  void checkpoint(const Archive& ar, const scenario::Table& series);
  static bool stop_requested();
  void series_row(const scenario::Table& series);
  void unstable(const Archive* good, const scenario::Table& report, const std::string& what);

  // the hooks above, bound to this object
  scenario::RunHooks hooks();
  // run.h5's series up to `series`' last row
  void sync_h5(const scenario::Table& series);
  // the recorder done, run.h5 closed, series.csv whole; their time into r.timing
  void close_outputs(scenario::CollapseResult& r);
  // the line that ends a finished run
  void report(const scenario::CollapseResult& r, double wall) const;
};

CollapseRun::CollapseRun(const Config& c, const std::string& out, const RunArgs& a, const Archive* resume,
                         const std::function<void()>& started)
    : c_(c), out_(out), a_(a), resume_(resume), started_(started), config_text_(to_toml(c)) {
  if (resume) {
    rows0_ = std::uint64_t(resume->get<double>("observer/series").size() / std::size_t(resume->get_int("observer/columns")));
    frames0_ = long(resume->get_int("observer/frames"));
  }
  if (a.frames || a.video) {
    render::RecorderOptions ro;
    ro.out_dir = out;
    ro.fields.clear();
    for (const auto& f : c.output.fields) ro.fields.push_back(render::parse_field(f));
    // a dry run has no fluid: one set of frames of the grains, not a copy per fluid field
    if (!c.fluid.enabled && ro.fields.size() > 1) {
      ro.fields.resize(1);
      log::info("dry run: frames of the grains alone, under the first of output.fields (" + c.output.fields.front() +
                "); no fluid fields to draw");
    }
    ro.width = c.output.width;
    ro.height = c.output.height;
    ro.style.view = c.output.view == View::bed ? render::View::bed : render::View::world;
    ro.style.grain_opacity = float(c.output.grain_opacity);
    ro.style.text_scale = float(c.output.text_scale);
    ro.style.front_inset = c.output.front_inset;
    ro.png = a.frames;
    ro.video = a.video;
    ro.first_index = frames0_;
    recorder_ = std::make_unique<render::FrameRecorder>(ro, queue_);  // checks ffmpeg now
    if (resume && a.video)
      log::info("note: the videos of a resumed run hold the frames from the resume on; `runout render " + out +
                " --video` remakes them from run.h5");
  }
  if (c.output.h5) {
    const std::string path = out + "/" + run_dir::run_h5;
    std::vector<std::string> notes;
    h5_ = std::make_unique<io::RunFile>(
        resume && std::filesystem::exists(path)
            ? io::RunFile::resume(path, config_text_, version(), git_hash(), rows0_, int(frames0_), notes)
            : io::RunFile::create(path, config_text_, version(), git_hash()));
    for (const auto& n : notes) log::info(n);
    h5_writer_ = std::make_unique<io::FrameWriter>(*h5_);
  }
  rows_in_h5_ = h5_ ? h5_->rows() : 0;
}

void CollapseRun::progress(const std::string& s) { log::info(s); }

bool CollapseRun::frames(snapshot::SnapshotPtr s) {
  if (recorder_ && !queue_.push(s)) return false;
  return !h5_writer_ || h5_writer_->push(std::move(s));
}

bool CollapseRun::checkpoint_due(double t_tau) {
  if (first_due_) {  // measure from the first row of this process
    first_due_ = false;
    last_tau_ = t_tau;
  }
  if (c_.run.checkpoint_every <= 0) return false;
  if (c_.run.checkpoint_clock == CheckpointClock::sim) return t_tau - last_tau_ >= c_.run.checkpoint_every - 1e-9;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >= c_.run.checkpoint_every;
}

void CollapseRun::checkpoint(const Archive& ar, const scenario::Table& series) {
  // run.h5 first, so it always holds at least what the checkpoint holds
  sync_h5(series);
  io::write_archive(out_ + "/" + run_dir::checkpoint, ar,
                    {{"config", config_text_}, {"version", version()}, {"git_hash", git_hash()}});
  last_ = std::chrono::steady_clock::now();
  if (!series.rows.empty()) last_tau_ = series.rows.back()[1];
}

bool CollapseRun::stop_requested() { return g_signal.load() != 0; }

void CollapseRun::series_row(const scenario::Table& series) {
  if (kept_.columns != series.columns) {  // the first row of this process: all rows so far
    if (started_) started_();
    kept_ = scenario::Table{series.file, series.columns, {}};
    csv_.reset(std::fopen((out_ + "/" + series.file).c_str(), "w"));
    if (!csv_) throw io_error("cannot write '" + out_ + "/" + series.file + "'");
    std::string head;
    for (std::size_t i = 0; i < series.columns.size(); ++i) {
      if (i) head += ',';
      head += series.columns[i];
    }
    std::fprintf(csv_.get(), "%s\n", head.c_str());
  }
  for (std::size_t k = kept_.rows.size(); k < series.rows.size(); ++k) {
    std::string line;
    for (std::size_t i = 0; i < series.rows[k].size(); ++i) {
      if (i) line += ',';
      line += fmt(series.rows[k][i]);
    }
    std::fprintf(csv_.get(), "%s\n", line.c_str());
    kept_.rows.push_back(series.rows[k]);
  }
  std::fflush(csv_.get());
}

// an instability: the series into run.h5, the failing grain's report, the last good state
void CollapseRun::unstable(const Archive* good, const scenario::Table& report, const std::string& what) {
  if (h5_) {
    try {
      sync_h5(kept_);
    } catch (const std::exception& e) {
      log::info(std::string("run.h5: the series could not be written: ") + e.what());
    }
  }
  std::string files;
  if (!report.rows.empty()) {
    io::write_csv(out_ + "/" + report.file, report.columns, report.rows);
    files += "; " + report.file + " has the failing grain and its neighbours, step by step";
  }
  std::filesystem::remove(out_ + "/" + run_dir::diagnostic);
  if (good) {
    Archive diag = *good;
    diag.put_text("run/stopped_by", what);
    io::write_archive(out_ + "/" + run_dir::diagnostic, diag,
                      {{"config", config_text_}, {"version", version()}, {"git_hash", git_hash()}});
    files += "; diagnostic.h5 has the last good state, t = ";
    files += fmt(std::round(saved_t_tau(*good) * 1000) / 1000);
    files += " tau_c (change what caused the stop, then continue from it with --resume --from-diagnostic)";
  }
  std::string msg = "the run stopped at an instability";
  if (!kept_.rows.empty()) {
    msg += "; series.csv";
    msg += h5_ ? " and run.h5 hold" : " holds";
    msg += " the series up to t = ";
    msg += fmt(std::round(kept_.rows.back()[1] * 1000) / 1000);
    msg += " tau_c";
  }
  log::info(msg + files);
}

scenario::RunHooks CollapseRun::hooks() {
  scenario::RunHooks h;
  if (recorder_ || h5_) h.frames = std::bind_front(&CollapseRun::frames, this);
  h.checkpoint_due = std::bind_front(&CollapseRun::checkpoint_due, this);
  h.checkpoint = std::bind_front(&CollapseRun::checkpoint, this);
  h.stop_requested = &CollapseRun::stop_requested;
  h.series_row = std::bind_front(&CollapseRun::series_row, this);
  h.unstable = std::bind_front(&CollapseRun::unstable, this);
  h.resume = resume_;
  return h;
}

void CollapseRun::sync_h5(const scenario::Table& series) {
  if (!h5_) return;
  h5_writer_->drain();
  h5_->append_rows(series.columns, series.rows, std::size_t(rows_in_h5_));
  rows_in_h5_ = series.rows.size();
  h5_->flush();
}

void CollapseRun::close_outputs(scenario::CollapseResult& r) {
  double finish_s = 0;
  {
    Timed tm(finish_s);
    if (recorder_) {
      queue_.close();
      recorder_->join();
      log::info("recorder: " + std::to_string(recorder_->frames()) + " snapshots rendered");
    }
    if (h5_) {
      sync_h5(r.series);
      h5_writer_->finish();
      h5_->close();
    }
    io::write_csv(out_ + "/" + r.series.file, r.series.columns, r.series.rows);
  }
  r.timing.push_back({"outputs_end", finish_s, "the frames and video still being rendered, run.h5 and series.csv closed"});
}

void CollapseRun::report(const scenario::CollapseResult& r, double wall) const {
  const std::string moving = " (still moving at run.t_end: its front moved " +
                             fmt(std::round(r.front_moved_end * 1e5) / 100) + " mm over the last " +
                             fmt(std::round(std::min(c_.run.rest_window, r.t_end_tau_c) * 100) / 100) + " tau_c, " + fmt(std::round(r.front_speed_end * 1e5) / 100) +
                             " mm/s; not a final runout: a longer run.t_end lets it come to rest)";
  std::printf("collapse: %ld grains, (L_f - L_i)/L_i = %.4f (a = %.3f: %.2f a) at t = %.2f tau_c%s in %.1f s; run directory %s "
              "(config.toml, series.csv, summary.json%s)\n",
              r.grains, r.final_runout_normalized, r.height_si / r.length_si,
              r.final_runout_normalized / (r.height_si / r.length_si), r.t_end_tau_c,
              r.at_rest ? " (at rest)" : moving.c_str(), wall, out_.c_str(), h5_ ? ", run.h5, run.xdmf" : "");
}

int CollapseRun::run() {
  const scenario::RunHooks h = hooks();
  last_ = std::chrono::steady_clock::now();
  std::signal(SIGINT, run_on_signal);
  std::signal(SIGTERM, run_on_signal);

  const auto t0 = std::chrono::steady_clock::now();
  scenario::CollapseResult r;
  try {
    r = scenario::run_collapse(c_, &CollapseRun::progress, h);
  } catch (...) {
    // whatever stopped it: run.h5 holds the series so far too (series.csv has it already)
    if (h5_) try {
        sync_h5(kept_);
      } catch (...) {
      }
    throw;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  close_outputs(r);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.interrupted) {
    const int sig = g_signal.load();
    std::printf("collapse: interrupted (%s) at t = %.2f tau_c; checkpoint.h5 saved; continue with: runout run %s --out %s --resume\n",
                sig == SIGINT ? "SIGINT" : "SIGTERM", r.t_end_tau_c, a_.config.c_str(), out_.c_str());
    return 128 + sig;
  }
  io::write_summary(out_ + "/" + run_dir::summary, collapse_summary(c_, r, wall));
  log::info(timing_table(r.timing, wall, r.stepping_seconds, r.mlups));
  report(r, wall);
  return 0;
}

// one collapse run (CollapseRun); started: called once the run has taken its first series row (a continuation from a
// diagnostic state writes its new config.toml then, not before it is known to fit)
int run_collapse(const Config& c, const std::string& out, const RunArgs& a, const Archive* resume,
                 const std::function<void()>& started = nullptr) {
  return CollapseRun(c, out, a, resume, started).run();
}

// an empty directory, or one that holds only its lock file
bool dir_empty_but_lock(const std::string& dir) {
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename() != ".runout.lock") return false;
  return true;
}

// the first line where two texts differ, for messages
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  while (true) {
    const bool ga = bool(std::getline(sa, la)), gb = bool(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga || !gb || la != lb) {
      std::string d = "'";
      d += ga ? la : "(end)";
      d += "' vs '";
      d += gb ? lb : "(end)";
      return d + "'";
    }
  }
}

}  // namespace

int cmd_run(const RunArgs& a) {
  namespace fs = std::filesystem;
  Config c = load_config(a.config, a.sets);
  if (a.threads > 0) c.run.threads = a.threads;
  if (c.run.scenario == Scenario::collapse) scenario::check_collapse_config(c);  // before anything is written
  if (a.check) {
    if (a.json) {
      nlohmann::json j = {{"config", a.config}, {"scenario", name(c.run.scenario)}};
      if (c.run.scenario == Scenario::collapse) {
        const scenario::Plan p = scenario::plan_collapse(c);
        j.update({{"fluid", c.fluid.enabled}, {"initial_length", p.length_si}, {"initial_height", p.height_si},
                  {"tau_c", p.tau_c_si}, {"grains", p.grains}, {"t_end_tau_c", p.t_end_tau_c},
                  {"domain_length_m", p.domain_length_si}, {"domain_height_m", p.domain_height_si},
                  {"precision", p.precision}, {"nx", p.nx}, {"ny", p.ny}, {"fluid_steps", p.fluid_steps},
                  {"substeps", p.substeps}, {"mach", p.mach}, {"memory_bytes", p.memory_bytes},
                  {"expected_wall_s", p.expected_wall_s_max},
                  {"expected_wall_s_min", p.expected_wall_s_min}, {"expected_wall_s_max", p.expected_wall_s_max},
                  {"threads", c.run.threads},
                  {"backend", c.fluid.enabled ? nlohmann::json(name(c.fluid.backend)) : nlohmann::json(nullptr)}});
      }
      std::printf("%s\n", j.dump().c_str());
    } else if (c.run.scenario == Scenario::collapse) {
      std::printf("%s: %s\n", a.config.c_str(), scenario::collapse_plan(c).c_str());
    } else {
      std::printf("%s: config ok (scenario %s)\n", a.config.c_str(), name(c.run.scenario));
    }
    return 0;
  }
  if ((a.frames || a.video) && c.run.scenario != Scenario::collapse)
    throw config_error("--frames and --video need run.scenario = \"collapse\" (this config runs \"" + std::string(name(c.run.scenario)) + "\")");
  if (a.video) render::require_ffmpeg();  // a missing ffmpeg is an error now, not at the end
  for (const auto& f : c.output.fields) render::parse_field(f);
  const std::string out = a.out.empty() ? "runs/" + fs::path(a.config).stem().string() : a.out;
  if (fs::exists(out) && !fs::is_directory(out))
    throw io_error("--out '" + out + "' is a file, not a directory; allowed: a directory (new, empty, or a run's)");
  // the directory is this process's from here until it ends: a second run (with --force or
  // --resume too) into it is refused before anything there is read or removed
  if (a.resume && a.force) throw config_error("--resume and --force contradict each other: --force starts the run anew");
  const bool existed = fs::exists(out);
  // a directory made here for the lock goes again when the command fails before it writes
  struct Unmade {
    std::string dir;
    bool made;
    int exceptions = std::uncaught_exceptions();
    ~Unmade() {
      std::error_code ec;
      if (made && std::uncaught_exceptions() > exceptions && dir_empty_but_lock(dir)) fs::remove_all(dir, ec);
    }
  } unmade{out, !existed};
  const io::DirLock lock(out);
  if (a.resume) {
    if (c.run.scenario != Scenario::collapse)
      throw config_error("--resume needs run.scenario = \"collapse\" (this config runs \"" + std::string(name(c.run.scenario)) + "\")");
    if (fs::exists(out + "/" + run_dir::summary)) {
      std::printf("%s: the run is finished (summary.json is there); nothing to resume\n", out.c_str());
      return 0;
    }
    const std::string diag = out + "/" + run_dir::diagnostic;
    if (fs::exists(diag)) {
      // a run that stopped at an instability: continuing it as it was replays the same steps
      // into the same stop, so only on request, and then with the config changed as given
      const Archive ar = io::read_archive(diag);
      const std::string why = ar.has("run/stopped_by") ? ar.get_text("run/stopped_by") : "an instability";
      const std::string at = fmt(std::round(saved_t_tau(ar) * 1000) / 1000);
      if (!a.from_diagnostic)
        throw config_error("--resume: the run in '" + out + "' stopped at an instability (" + why + "); resuming it " +
                           "as it was would replay the same steps into the same stop. Its last good state (t = " + at +
                           " tau_c) is in diagnostic.h5: change what caused the stop (a --set or the config) and " +
                           "continue from it with --resume --from-diagnostic, or start anew with --force");
      const std::string saved = io::read_text(out + "/" + run_dir::config);
      const std::string now = to_toml(c);
      std::function<void()> started;
      if (saved != now) {
        // the saved state belongs to the run's deposit (its grains, walls, initial layers)
        if (setup::deposit_key(load_config(out + "/" + run_dir::config)) != setup::deposit_key(c))
          throw config_error("--from-diagnostic: the config differs from the run's (" + first_difference(now, saved) +
                             ") in a key that shapes the deposit (column.*, grains.* or setup.*), and the saved state "
                             "holds the run's own grains; change other keys, or start anew with --force");
        log::info("--from-diagnostic: the config differs from the run's (" + first_difference(now, saved) +
                  "); continuing with the new one (the old one is kept as config.before-diagnostic.toml)");
        started = [&, written = false]() mutable {
          if (written) return;
          io::write_text(out + "/config.before-diagnostic.toml", saved);
          io::write_text(out + "/" + run_dir::config, now);
          written = true;
        };
      } else {
        log::info("--from-diagnostic: the config is the run's own: expect the same stop");
      }
      log::info("resuming from " + diag + " (t = " + at + " tau_c; the checkpoint.h5 of the stopped steps is dropped)");
      fs::remove(out + "/" + run_dir::checkpoint);
      const int rc = run_collapse(c, out, a, &ar, started);
      if (started) started();  // (a run that took no row: it was past its new t_end)
      fs::remove(diag);
      return rc;
    }
    if (a.from_diagnostic)
      throw config_error("--from-diagnostic: '" + out + "' has no diagnostic.h5 (only a run that stopped at an "
                         "instability has one); continue it with --resume alone");
    const std::string ck = out + "/" + run_dir::checkpoint;
    if (fs::exists(ck)) {
      // the same config, or the continuation would not be the same run; the backends and the
      // device may change (either backend resumes the other's checkpoint: the same physics,
      // the same results to round-off)
      Config same_device = load_config(out + "/" + run_dir::config);
      same_device.fluid.backend = c.fluid.backend;
      same_device.fluid.device = c.fluid.device;
      same_device.grains.backend = c.grains.backend;
      const std::string saved = to_toml(same_device);
      const std::string now = to_toml(c);
      if (saved != io::read_text(out + "/" + run_dir::config))
        log::info("--resume: continuing on fluid.backend = \"" + std::string(name(c.fluid.backend)) +
                  "\", grains.backend = \"" + std::string(name(c.grains.backend)) +
                  "\" (the run's config.toml keeps the backends it started on)");
      if (saved != now)
        throw config_error("--resume: the config differs from the one the run in '" + out + "' started with (" +
                           first_difference(now, saved) + "); resume with the same config and --set values, or "
                           "start anew with --force");
      const Archive ar = io::read_archive(ck);
      log::info("resuming from " + ck);
      return run_collapse(c, out, a, &ar);
    }
    log::info("--resume: '" + out + "' has no checkpoint.h5 yet; starting from the beginning");
  } else if (existed && !dir_empty_but_lock(out) && !a.force) {
    throw io_error("run directory '" + out + "' already exists and is not empty; use --force to overwrite, --resume to continue it, or --out for another");
  }
  io::make_dir(out);
  if (a.force || a.resume)
    for (const char* f : run_dir::replaced)
      fs::remove(out + "/" + f);
  io::write_text(out + "/" + run_dir::config, to_toml(c));
  if (c.run.scenario == Scenario::collapse) return run_collapse(c, out, a, nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = scenario::run_validation(name(c.run.scenario), c, false, [](const std::string& s) { log::info(s); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_case_tables(out, r);
  auto j = case_json(r);
  j["scenario"] = name(c.run.scenario);
  j["wall_seconds"] = wall;
  io::write_text(out + "/" + run_dir::summary, j.dump(2) + "\n");
  for (const auto& n : r.notes) log::info(n);
  std::printf("%s: %s in %.1f s; run directory %s (config.toml, summary.json", name(c.run.scenario),
              r.pass ? "done" : "done, checks FAILED", wall, out.c_str());
  for (const auto& t : r.tables) std::printf(", %s", t.file.c_str());
  std::printf(")\n");
  return r.pass ? 0 : int(Exit::check_failed);
}

}  // namespace runout::app
