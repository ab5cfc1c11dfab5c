#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <numeric>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>

#include "sweep/run.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_dir.hpp"
#include "io/files.hpp"
#include "io/run_summary.hpp"
#include "scenario/plan.hpp"
#include "setup/column.hpp"

namespace runout::sweep {
namespace fs = std::filesystem;
using json = nlohmann::json;

// `runout run --resume` continues an interrupted case from CASE_DIR/checkpoint.h5 (false:
// rerun such cases from the start)
static constexpr bool kRunHasResume = true;

using Clock = std::chrono::steady_clock;

static int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return end && *end == '\0' ? int(x) : fallback;
}

Ranks ranks_from_env() {
  Ranks r;
  r.rank = env_int("OMPI_COMM_WORLD_RANK", env_int("PMI_RANK", env_int("PMIX_RANK", 0)));
  r.size = env_int("OMPI_COMM_WORLD_SIZE", env_int("PMI_SIZE", 1));
  r.local_size = env_int("OMPI_COMM_WORLD_LOCAL_SIZE", env_int("MPI_LOCALNRANKS", 1));
  for (const char* t : {"PMIX_NAMESPACE", "OMPI_MCA_ess_base_jobid", "SLURM_STEP_ID"})
    if (const char* v = std::getenv(t); v && *v) {
      r.token = v;
      break;
    }
  if (r.size < 1 || r.rank < 0 || r.rank >= r.size) r = Ranks{};
  return r;
}

// cores this process may use
int usable_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

// threads per case: the cores of this process over the cases it runs at once; a rank that
// the launcher did not bind to its own cores shares the node's cores with the other ranks
int default_threads(int jobs, const Ranks& r) {
  const int cores = usable_cores();
  const bool bound = cores < int(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(1, jobs * (bound ? 1 : r.local_size)));
}

// SIGINT/SIGTERM: stop the running cases, record them, end
static volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

// the running executable (children and SLURM scripts call it)
static std::string self_exe() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("runout") : p.string();
}

static json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return json();
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return json();
  }
}

void touch(const fs::path& p, const std::string& text) {
  try {
    io::write_text(p.string(), text);
  } catch (const Error& e) {
    log::warn(e.what());
  }
}

std::string hours(double s) {
  char b[32];
  if (s < 3600.0) std::snprintf(b, sizeof b, "%.1f min", s / 60.0);
  else std::snprintf(b, sizeof b, "%.2f h", s / 3600.0);
  return b;
}

Action decide(const fs::path& dir) {
  if (fs::exists(dir / run_dir::summary)) return Action::skip;
  // (a run that stopped at an instability left diagnostic.h5: run --resume refuses it)
  if (kRunHasResume && fs::exists(dir / run_dir::checkpoint) && !fs::exists(dir / run_dir::diagnostic))
    return Action::resume;
  return Action::fresh;
}

bool stopped_unstable(const fs::path& dir, const SweepCase& c) {
  if (fs::exists(dir / run_dir::summary)) return false;
  const json rec = read_json(dir / run_dir::sweep_case);
  if (!rec.is_object()) return false;
  const json code = rec.value("exit_code", json());
  return code.is_number_integer() && code.get<int>() == int(Exit::unstable) &&
         rec.value("overrides", json()) == json(c.overrides);
}

static const char* action_name(Action a) { return a == Action::skip ? "skipped" : a == Action::resume ? "resumed" : "ran"; }

// the record of a case the sweep keeps next to its run: CASE_DIR/sweep_case.json
// (`wall_seconds` over every stretch the sweep ran it in, `stretches` of them)
static void write_record(const fs::path& dir, const SweepCase& c, const std::string& action, int exit_code, double wall,
                  const Ranks& r, int stretches = 1) {
  json j = {{"index", c.index}, {"case", c.name}, {"action", action}, {"rank", r.rank},
            {"wall_seconds", wall}, {"overrides", c.overrides}};
  if (stretches > 1) j["stretches"] = stretches;
  j["exit_code"] = exit_code < 0 ? json() : json(exit_code);
  touch(dir / run_dir::sweep_case, j.dump(2) + "\n");
}

// what the record of a case stopped earlier says it ran: wall seconds and stretches (a record
// left "running" by a lost machine says nothing of its stretch)
static std::pair<double, int> ran_before(const fs::path& dir) {
  const json rec = read_json(dir / run_dir::sweep_case);
  if (!rec.is_object() || rec.value("action", std::string()) == "running") return {0.0, 0};
  const json w = rec.value("wall_seconds", json());
  return {w.is_number() ? w.get<double>() : 0.0, rec.value("stretches", 1)};
}

// the child: runout run BASE --out DIR --set ... --threads T (--force | --resume), output to
// DIR/log.txt
static pid_t spawn_case(const std::string& exe, const Sweep& sw, const SweepCase& c, const fs::path& dir, int threads,
                 Action action) {
  std::vector<std::string> args = {exe, "run", sw.base, "--out", dir.string()};
  for (const auto& o : c.overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  args.push_back("--threads");
  args.push_back(std::to_string(threads));
  args.push_back(action == Action::resume ? "--resume" : "--force");
  const std::string log = (dir / run_dir::log).string();
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | (action == Action::resume ? O_APPEND : O_TRUNC), 0644);
  if (fd < 0) throw io_error("cannot write '" + log + "'");
  // the command line heads the log
  std::string head = "#";
  for (const auto& s : args) head += " " + s;
  head += "\n";
  if (::write(fd, head.data(), head.size()) < 0) { /* the log is best effort */ }
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw io_error("cannot start a case: fork failed");
  }
  if (pid == 0) {
    // child: stdin from /dev/null, stdout and stderr to the log
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "runout sweep: cannot execute %s\n", exe.c_str());
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

// the values of case c's varied keys but those in `but`, joined: the cases with equal
// strings differ only in those keys
static std::string values_but(const Sweep& sw, const SweepCase& c, std::initializer_list<std::string_view> but) {
  std::string k;
  for (std::size_t v = 0; v < sw.vary.size(); ++v)
    if (std::find(but.begin(), but.end(), sw.vary[v].key) == but.end()) k += sw.vary[v].values[c.choice[v]].toml + "|";
  return k;
}

std::vector<int> further_deposits(const Sweep& sw, const fs::path& out, std::vector<std::string>* notes) {
  std::vector<int> run;
  if (sw.further_seeds.empty()) return run;
  // a column: the values of every varied key but setup.seed and fluid.enabled
  const auto column_of = [&](const SweepCase& c) { return values_but(sw, c, {"setup.seed", "fluid.enabled"}); };
  const auto final_runout = [&](const SweepCase& c) -> std::optional<double> {
    const auto s = io::read_summary((out / c.name / run_dir::summary).string());
    return s ? s->final_runout_normalized : std::nullopt;
  };
  std::map<std::string, std::vector<int>> columns;
  for (const auto& c : sw.cases) columns[column_of(c)].push_back(c.index);
  for (const auto& [key, members] : columns) {
    std::vector<double> dry, wet;
    std::vector<int> further;
    bool complete = true;
    std::string name;
    for (int i : members) {
      const SweepCase& c = sw.cases[std::size_t(i)];
      if (c.further) {
        further.push_back(i);
        continue;
      }
      if (name.empty()) name = c.name;
      const auto r = final_runout(c);
      if (!r) {
        complete = false;
        break;
      }
      (c.config.fluid.enabled ? wet : dry).push_back(*r);
    }
    if (further.empty() || !complete || dry.empty() || wet.empty()) continue;
    const auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); };
    const auto range = [](const std::vector<double>& v) {
      return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
    };
    const double diff = mean(wet) - mean(dry), spread = std::max(range(wet), range(dry));
    const bool close = std::abs(diff) < 2.0 * spread;
    if (close) run.insert(run.end(), further.begin(), further.end());
    if (notes)
      notes->push_back("the column of " + name + ": submerged minus dry " + fmt(diff) + " L_i, spread " + fmt(spread) +
                       (close ? ": within twice the spread, its further deposits run"
                              : ": beyond twice the spread, no further deposit needed"));
  }
  return run;
}

void export_result(const fs::path& run_dir, const fs::path& result_dir) {
  // into a fresh folder beside it, then renamed over the old one: never half a result
  const fs::path tmp = result_dir.string() + ".part";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  io::make_dir(tmp.string());
  for (const char* f : run_dir::compact) {
    if (!fs::exists(run_dir / f)) continue;
    fs::copy_file(run_dir / f, tmp / f, fs::copy_options::overwrite_existing, ec);
    if (ec) throw io_error("cannot copy '" + (run_dir / f).string() + "' to '" + (tmp / f).string() + "': " + ec.message());
  }
  fs::remove_all(result_dir, ec);
  fs::rename(tmp, result_dir, ec);
  if (ec) throw io_error("cannot write '" + result_dir.string() + "': " + ec.message());
}

void tidy_finished(const fs::path& dir, bool keep_fields) {
  std::vector<const char*> drop = {run_dir::checkpoint};
  if (!keep_fields) drop.insert(drop.end(), {run_dir::run_h5, run_dir::run_xdmf});
  std::uintmax_t freed = 0;
  std::string removed;
  for (const char* f : drop) {
    std::error_code ec;
    const auto size = fs::file_size(dir / f, ec);
    if (ec) continue;  // not there
    if (fs::remove(dir / f, ec)) {
      freed += size;
      removed += (removed.empty() ? "" : ", ") + std::string(f);
    } else {
      log::warn("sweep: cannot remove '" + (dir / f).string() + "': " + ec.message());
    }
  }
  if (removed.empty()) return;
  char b[32];
  std::snprintf(b, sizeof b, "%.2f GB", double(freed) / 1e9);
  log::info("sweep: " + dir.filename().string() + ": finished; removed " + removed + " (" + b + ")");
}

int import_results(const Sweep& sw, const std::vector<int>& cases, const fs::path& out, const fs::path& results) {
  int n = 0;
  for (int i : cases) {
    const SweepCase& c = sw.cases[std::size_t(i)];
    const fs::path from = results / c.name, to = out / c.name;
    if (!fs::exists(from / run_dir::summary) || fs::exists(to / run_dir::summary)) continue;
    io::make_dir(to.string());
    for (const char* f : run_dir::compact) {
      std::error_code ec;
      if (fs::exists(from / f)) fs::copy_file(from / f, to / f, fs::copy_options::overwrite_existing, ec);
      if (ec) throw io_error("cannot copy '" + (from / f).string() + "' to '" + (to / f).string() + "': " + ec.message());
    }
    log::info("sweep: case " + std::to_string(i) + " " + c.name + ": finished in " + results.string());
    ++n;
  }
  return n;
}

static std::string fixed2(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

// the t_over_tau_c of the last row of DIR/series.csv (nullopt: none)
static std::optional<double> series_end_tau_c(const fs::path& dir) {
  std::ifstream in(dir / run_dir::series);
  std::string header, line, last;
  if (!in || !std::getline(in, header)) return std::nullopt;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const auto field = [](const std::string& row, std::size_t k) {
    std::stringstream ss(row);
    std::string f;
    for (std::size_t i = 0; i <= k && std::getline(ss, f, ','); ++i) {}
    return f;
  };
  std::stringstream hs(header);
  std::string name;
  for (std::size_t k = 0; std::getline(hs, name, ','); ++k)
    if (name == "t_over_tau_c" && !last.empty()) {
      char* end = nullptr;
      const std::string f = field(last, k);
      const double t = std::strtod(f.c_str(), &end);
      if (end != f.c_str() && std::isfinite(t)) return t;
    }
  return std::nullopt;
}

std::vector<CasePlan> plan_cases(const Sweep& sw, int threads, const fs::path& out, const fs::path& results) {
  // like cases: the values of every varied key but the volume and the deposit
  const auto like_of = [&](const SweepCase& c) { return values_but(sw, c, {"column.area", "setup.seed"}); };
  struct Rest {
    int finished = 0;
    bool all_at_rest = true;
    double latest = 0;  // tau_c
  };
  std::map<std::string, Rest> rest;
  for (const auto& c : sw.cases) {
    std::optional<io::RunSummary> s;
    for (const fs::path& f : {out, results})
      if (!s && !f.empty() && fs::exists(f / c.name / run_dir::summary))
        s = io::read_summary((f / c.name / run_dir::summary).string());
    if (!s) continue;
    Rest& r = rest[like_of(c)];
    ++r.finished;
    if (s->at_rest.value_or(false) && s->at_rest_t_tc) r.latest = std::max(r.latest, *s->at_rest_t_tc);
    else r.all_at_rest = false;
  }
  std::vector<CasePlan> plans(sw.cases.size());
  for (const auto& c : sw.cases) {
    if (c.config.run.scenario != Scenario::collapse) continue;
    Config cc = c.config;
    cc.run.threads = threads;
    CasePlan& p = plans[std::size_t(c.index)];
    const auto it = rest.find(like_of(c));
    if (it != rest.end() && it->second.finished >= 2 && it->second.all_at_rest &&
        it->second.latest * kRestMargin < cc.run.t_end) {
      cc.run.t_end = it->second.latest * kRestMargin;
      p.like_finished = it->second.finished;
    }
    p.t_end_tau_c = cc.run.t_end;
    p.seconds = scenario::plan_collapse(cc).expected_wall_s_max;
    const fs::path dir = out / c.name;
    if (!out.empty() && decide(dir) == Action::resume)
      if (const auto t = series_end_tau_c(dir); t && *t > 0) {
        p.resumes_at_tau_c = *t;
        const double lag = cc.run.checkpoint_clock == CheckpointClock::wall
                               ? cc.run.checkpoint_every
                               : p.seconds * cc.run.checkpoint_every / std::max(cc.run.t_end, 1e-9);
        p.seconds = std::min(p.seconds, p.seconds * std::max(0.0, 1.0 - *t / std::max(cc.run.t_end, 1e-9)) + lag);
      }
  }
  return plans;
}

int run_cases(const Sweep& sw, const std::vector<int>& mine, const fs::path& out, int jobs, int threads,
              const Ranks& ranks, const std::function<void()>& heartbeat, const Limits& limits, int* not_started) {
  const std::string exe = self_exe();
  const auto t_start = Clock::now();
  const auto plan = [&](int i) { return std::size_t(i) < limits.planned.size() ? limits.planned[std::size_t(i)] : 0.0; };
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t_start).count(); };
  const auto fits = [&](int i) {
    const double left = limits.seconds - elapsed();
    if (plan(i) <= left) return true;
    // --checkpoint-at-limit: a piece of it, if the piece is worth a start
    return limits.checkpoint_at_limit && left >= std::min(plan(i) / 4.0, kMinStretch);
  };
  if (not_started) *not_started = 0;
  int failed = 0;
  std::deque<int> queue;
  for (int i : mine) {
    const SweepCase& c = sw.cases[i];
    const fs::path dir = out / c.name;
    if (decide(dir) == Action::skip) {
      const auto s = io::read_summary((dir / run_dir::summary).string());
      // the sweep's own record of its stretches, else the run's (its last process's) wall time
      auto [wall, stretches] = ran_before(dir);
      if (wall <= 0) wall = s ? s->wall_seconds.value_or(0.0) : 0.0, stretches = 1;
      write_record(dir, c, "skipped", 0, wall, ranks, stretches);
      tidy_finished(dir, true);
      log::info("sweep: case " + std::to_string(i) + " " + c.name + ": finished, skipped");
      continue;
    }
    if (!limits.retry_unstable && stopped_unstable(dir, c)) {
      log::warn("sweep: case " + std::to_string(i) + " " + c.name +
                ": stopped at an instability with these values (its log.txt says where); not run again as it is, "
                "it would stop at the same step: change its values, or the code, and give --retry-unstable "
                "(docs/instability.md)");
      continue;
    }
    queue.push_back(i);
  }
  struct Running {
    int index;
    Clock::time_point t0;
    Action action;
    double wall_before;  // s, the earlier stretches of a resumed case
    int stretches;       // with this one
  };
  std::map<pid_t, Running> running;
  auto last_beat = Clock::now();
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  bool stopping = false, at_limit = false;
  int stopped = 0;
  while (!queue.empty() || !running.empty()) {
    // --checkpoint-at-limit: the time is up; the running cases checkpoint and stop
    if (limits.checkpoint_at_limit && !stopping && elapsed() >= limits.seconds) {
      stopping = at_limit = true;
      if (!running.empty())
        log::info("sweep: the time limit is reached: stopping " + std::to_string(running.size()) +
                  " running case(s) with a checkpoint; they go on at the next start");
      for (const auto& [pid, r] : running) ::kill(pid, SIGTERM);
      if (not_started) *not_started += int(queue.size());
      queue.clear();
    }
    // interrupted: pass the signal on to the cases, start nothing more
    if (g_signal && !stopping) {
      stopping = true;
      log::warn("sweep: interrupted (signal " + std::to_string(int(g_signal)) + "); stopping " +
                std::to_string(running.size()) + " running case(s)");
      for (const auto& [pid, r] : running) ::kill(pid, SIGTERM);
      queue.clear();
    }
    // start what may start
    while (!stopping && int(running.size()) < jobs && !queue.empty()) {
      auto it = std::find_if(queue.begin(), queue.end(), [&](int i) {
        const SweepCase& c = sw.cases[i];
        if (!fits(i)) return false;
        if (c.deposit_key == 0 || fs::exists(setup::cache_path(c.config))) return true;
        for (const auto& [pid, r] : running)
          if (sw.cases[r.index].deposit_key == c.deposit_key) return false;
        return true;
      });
      if (it == queue.end()) {
        // nothing running and nothing that fits: the time left is too short for every case
        // still queued (it only shrinks), so the sweep stops here
        if (running.empty()) {
          log::warn("sweep: " + std::to_string(queue.size()) + " case(s) not started: none fits in the time left (" +
                    hours(std::max(0.0, limits.seconds - std::chrono::duration<double>(Clock::now() - t_start).count())) +
                    "; the shortest plans " + hours(plan(*std::min_element(queue.begin(), queue.end(), [&](int a, int b) {
                      return plan(a) < plan(b);
                    }))) + ")");
          if (not_started) *not_started = int(queue.size());
          queue.clear();
        }
        break;
      }
      const int i = *it;
      queue.erase(it);
      const SweepCase& c = sw.cases[i];
      const fs::path dir = out / c.name;
      // another sweep (a second process, an array task) may have finished it since this one
      // started: its result is taken, the case not run again
      if (!limits.results.empty()) import_results(sw, {i}, out, limits.results);
      if (decide(dir) == Action::skip) {
        log::info("sweep: case " + std::to_string(i) + " " + c.name + ": finished meanwhile, skipped");
        continue;
      }
      io::make_dir(dir.string());
      const Action a = decide(dir);
      const auto [before, stretches] = a == Action::resume ? ran_before(dir) : std::pair<double, int>{0.0, 0};
      write_record(dir, c, "running", -1, before, ranks, stretches + 1);
      const pid_t pid = spawn_case(exe, sw, c, dir, threads, a);
      running[pid] = {i, Clock::now(), a, before, stretches + 1};
      log::info("sweep: case " + std::to_string(i) + " " + c.name + ": " +
                (a == Action::resume ? "resuming" : "running") + " (" + std::to_string(threads) +
                " threads, log " + (dir / run_dir::log).string() + ")");
    }
    // wait for one to end (a heartbeat every few seconds meanwhile)
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      if (Clock::now() - last_beat > std::chrono::seconds(5)) {
        heartbeat();
        last_beat = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (pid < 0 && errno == ECHILD) break;
    if (pid < 0) throw io_error("sweep: waiting for the cases failed");
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
    const double wall = r.wall_before + std::chrono::duration<double>(Clock::now() - r.t0).count();
    const SweepCase& c = sw.cases[r.index];
    // stopped by the limit with its checkpoint written: not a failure, it goes on later
    const bool paused = at_limit && code == 128 + SIGTERM;
    write_record(out / c.name, c, paused ? "stopped at the time limit" : action_name(r.action), code, wall, ranks,
                 r.stretches);
    if (paused) {
      ++stopped;
      const auto t = series_end_tau_c(out / c.name);
      log::info("sweep: case " + std::to_string(r.index) + " " + c.name + ": stopped at the time limit" +
                (fs::exists(out / c.name / run_dir::checkpoint)
                     ? (t ? " at t = " + fixed2(*t) + " tau_c" : std::string()) + ", checkpoint saved; it goes on at the next start"
                     : std::string(" before its first checkpoint; it starts again at the next start")));
      continue;
    }
    if (code != 0) ++failed;
    if (code == 0 && fs::exists(out / c.name / run_dir::summary)) {
      bool exported = true;
      if (!limits.results.empty()) {
        try {
          io::make_dir(limits.results.string());
          export_result(out / c.name, limits.results / c.name);
          write_tables(sw, limits.results);
          log::info("sweep: case " + std::to_string(r.index) + " " + c.name + ": result in " +
                    (limits.results / c.name).string());
        } catch (const Error& e) {
          exported = false;
          log::warn("sweep: case " + std::to_string(r.index) + " " + c.name + ": its result was not copied: " + e.what());
        }
      }
      // a result not copied keeps its fields: they may be all that is left of it elsewhere
      tidy_finished(out / c.name, sw.keep_fields || !exported);
    }
    char b[64];
    std::snprintf(b, sizeof b, "%.1f s", wall);
    // an interrupted case counts as failed; it is run (or resumed) at the next start
    (code == 0 ? log::info : log::warn)("sweep: case " + std::to_string(r.index) + " " + c.name + ": " +
                                       (code == 0 ? "done" : "FAILED with exit code " + std::to_string(code)) +
                                       " in " + b);
  }
  if (not_started) *not_started += stopped;
  return failed;
}

// a summary.json value for the CSV ("" when missing or null)
static std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

namespace {

// one row a case: its values, status and metrics from what its folder holds now
json case_rows(const Sweep& sw, const fs::path& out, int& done, int& failed) {
  const auto& metrics = sweep_metric_keys();
  json cases = json::array();
  for (const auto& c : sw.cases) {
    const fs::path dir = out / c.name;
    const auto s = io::read_summary((dir / run_dir::summary).string());
    const json rec = read_json(dir / run_dir::sweep_case);
    json j = {{"index", c.index}, {"case", c.name}, {"dir", c.name}, {"volume_m2", c.volume_m2},
              {"expected_seconds", c.expected_seconds}, {"overrides", c.overrides}};
    json values = json::object();
    for (std::size_t k = 0; k < sw.vary.size(); ++k) values[sw.vary[k].key] = sw.vary[k].values[c.choice[k]].label;
    j["values"] = values;
    j["slope_deg"] = c.config.bed.slope_deg;
    j["fluid"] = c.config.fluid.enabled;
    std::string status = "pending";
    json code = json(), wall = json(), action = json();
    if (rec.is_object()) {
      action = rec.value("action", json());
      code = rec.value("exit_code", json());
      wall = rec.value("wall_seconds", json());
      if (action == "running") status = "running";
      else if (action == "stopped at the time limit") status = "stopped";
      else if (code.is_number() && code.get<int>() == int(Exit::unstable)) status = "unstable";
      else if (code.is_number() && code.get<int>() != 0) status = "failed";
    }
    if (s) {
      status = "done";
      if (code.is_null()) code = 0;
      if (wall.is_null() || (wall.is_number() && wall.get<double>() == 0.0)) wall = io::or_null(s->wall_seconds);
    }
    if (status == "done") ++done;
    if (status == "failed" || status == "unstable") ++failed;
    j["status"] = status;
    j["action"] = action;
    j["exit_code"] = code;
    j["wall_seconds"] = wall;
    json m = json::object();
    for (const auto& k : metrics) m[k.name] = s ? k.value(*s) : json();
    j["metrics"] = m;
    cases.push_back(j);
  }

  return cases;
}

// the threshold volume of each group of cases (the other varied keys, the slope usually), and
// each case's; only when fluid.enabled and a column size are varied
struct Thresholds {
  json groups = json::array();
  std::map<int, json> of_case;  // case index -> threshold volume of its group
};

Thresholds threshold_rows(const Sweep& sw, const json& cases) {
  bool fluid_varied = false, size_varied = false;
  for (const auto& vk : sw.vary) {
    fluid_varied = fluid_varied || vk.key == "fluid.enabled";
    size_varied = size_varied || vk.key.rfind("column.", 0) == 0;
  }
  Thresholds t;
  if (fluid_varied && size_varied) {
    struct Pair {
      std::vector<double> dry, wet;  // one final runout per deposit (setup.seed)
      std::vector<int> rows;
    };
    // group -> volume -> pair
    std::map<std::string, std::map<double, Pair>> groups;
    std::map<std::string, json> group_values;
    std::map<std::string, double> group_slope;
    for (const auto& c : sw.cases) {
      std::string g;
      json gv = json::object();
      for (std::size_t k = 0; k < sw.vary.size(); ++k) {
        const auto& key = sw.vary[k].key;
        if (key == "fluid.enabled" || key == "setup.seed" || key.rfind("column.", 0) == 0) continue;
        g += key + "=" + sw.vary[k].values[c.choice[k]].label + ";";
        gv[key] = sw.vary[k].values[c.choice[k]].label;
      }
      group_values[g] = gv;
      group_slope[g] = c.config.bed.slope_deg;
      const double v = std::round(c.volume_m2 * 1e12) / 1e12;
      Pair& p = groups[g][v];
      p.rows.push_back(c.index);
      const json& row = cases[c.index];
      if (row["status"] == "done" && row["metrics"]["final_runout_normalized"].is_number()) {
        const double r = row["metrics"]["final_runout_normalized"].get<double>();
        (c.config.fluid.enabled ? p.wet : p.dry).push_back(r);
      }
    }
    for (const auto& [g, vols] : groups) {
      std::vector<ThresholdPoint> pts;
      json pj = json::array();
      const auto mean = [](const std::vector<double>& x) {
        double s = 0;
        for (double v : x) s += v;
        return s / double(x.size());
      };
      const auto range = [](const std::vector<double>& x) {
        const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
        return *hi - *lo;
      };
      for (const auto& [v, p] : vols) {
        if (p.dry.empty() || p.wet.empty()) continue;
        const ThresholdPoint q{v, mean(p.wet) - mean(p.dry), std::max(range(p.wet), range(p.dry)),
                               int(std::min(p.wet.size(), p.dry.size()))};
        pts.push_back(q);
        pj.push_back({{"volume_m2", v}, {"dry", mean(p.dry)}, {"submerged", mean(p.wet)}, {"difference", q.diff},
                      {"spread", q.spread}, {"deposits", q.deposits}});
      }
      const Threshold th = threshold_volume(pts);
      const json tv = th.volume_m2 ? json(*th.volume_m2) : json();
      t.groups.push_back({{"group", group_values[g]}, {"slope_deg", group_slope[g]}, {"threshold_volume_m2", tv},
                          {"note", th.note}, {"points", pj}});
      for (const auto& [v, p] : vols)
        for (int i : p.rows) t.of_case[i] = tv;
    }
  }
  return t;
}

std::string sweep_csv(const Sweep& sw, const json& cases, const Thresholds& t) {
  const auto& metrics = sweep_metric_keys();
  std::string csv = "index,case";
  for (const auto& vk : sw.vary) csv += "," + csv_field(vk.key);
  csv += ",volume_m2,status,action,exit_code,wall_seconds";
  for (const auto& k : metrics) csv += "," + k.name;
  if (!t.groups.empty()) csv += ",threshold_volume_m2";
  csv += "\n";
  for (const auto& j : cases) {
    csv += std::to_string(j["index"].get<int>()) + "," + csv_field(j["case"].get<std::string>());
    for (const auto& vk : sw.vary) csv += "," + csv_field(j["values"][vk.key].get<std::string>());
    csv += "," + fmt(j["volume_m2"].get<double>()) + "," + j["status"].get<std::string>() + "," +
           csv_value(j["action"]) + "," + csv_value(j["exit_code"]) + "," + csv_value(j["wall_seconds"]);
    for (const auto& k : metrics) csv += "," + csv_field(csv_value(j["metrics"][k.name]));
    if (!t.groups.empty()) {
      auto it = t.of_case.find(j["index"].get<int>());
      csv += "," + (it == t.of_case.end() ? std::string() : csv_value(it->second));
    }
    csv += "\n";
  }
  return csv;
}

json sweep_json(const Sweep& sw, const fs::path& out, const json& cases, const Thresholds& t, int done, int failed) {
  json vary = json::object();
  json order = json::array();
  for (const auto& vk : sw.vary) {
    json vals = json::array();
    for (const auto& v : vk.values) vals.push_back(v.label);
    vary[vk.key] = vals;
    order.push_back(vk.key);
  }
  // the files as seen from the tables' folder: a committed results folder names no machine's paths
  const auto seen_from_out = [&](const fs::path& p) {
    std::error_code ec;
    const fs::path r = fs::proximate(fs::absolute(p).lexically_normal(), fs::absolute(out).lexically_normal(), ec);
    return (ec ? fs::absolute(p) : r).generic_string();
  };
  json top = {{"name", sw.name},        {"sweep_file", seen_from_out(sw.file)},
              {"base", seen_from_out(sw.base)}, {"set", sw.sets},
              {"vary", vary},           {"vary_order", order},
              {"cases", cases},         {"thresholds", t.groups},
              {"total", sw.cases.size()}, {"done", done},
              {"failed", failed}};
  return top;
}

}  // namespace

// sweep.csv and sweep.json from what the case folders hold now; returns the failed count
int write_tables(const Sweep& sw, const fs::path& out) {
  int done = 0, failed = 0;
  const json cases = case_rows(sw, out, done, failed);
  const Thresholds t = threshold_rows(sw, cases);
  io::write_text((out / "sweep.csv").string(), sweep_csv(sw, cases, t));
  io::write_text((out / "sweep.json").string(), sweep_json(sw, out, cases, t, done, failed).dump(2) + "\n");
  return failed;
}

// --emit-slurm: a job-array script, one case per task
void emit_slurm(const Sweep& sw, const fs::path& out, const std::string& file, int threads) {
  double longest = 0;
  for (const auto& c : sw.cases) longest = std::max(longest, c.expected_seconds);
  // the plan's estimate is for 2 threads here; 1.5x and at least 30 min as the time limit
  const long limit = std::max(1800L, long(std::ceil(longest * 1.5)));
  char tl[32];
  std::snprintf(tl, sizeof tl, "%ld:%02ld:%02ld", limit / 3600, (limit / 60) % 60, limit % 60);
  const std::string exe = self_exe();
  const std::string sweep_abs = fs::absolute(sw.file).lexically_normal().string();
  const auto q = [](const std::string& s) {
    std::string r = "'";
    for (char ch : s) r += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return r + "'";
  };
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# SLURM job array for the runout sweep '" << sw.name << "': " << sw.cases.size()
    << " cases, one per array task (written by runout sweep --emit-slurm).\n"
    << "# Submit: sbatch " << file << "\n"
    << "# Then, when all tasks ended, gather sweep.csv and sweep.json:\n"
    << "#   " << exe << " sweep " << sweep_abs << " --out " << out.string() << " --collect\n"
    << "# A task whose case finished is skipped, so resubmitting reruns only what is missing.\n"
    << "#SBATCH --job-name=runout-" << sanitize_component(sw.name) << "\n"
    << "#SBATCH --array=0-" << (sw.cases.size() - 1) << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << threads << "\n"
    << "#SBATCH --time=" << tl << "\n"
    << "#SBATCH --output=" << (out / "slurm-%A_%a.log").string() << "\n"
    << "set -euo pipefail\n"
    << "mkdir -p " << q(out.string()) << "\n"
    << "# relative paths (the deposit cache) as where the script was written\n"
    << "cd " << q(fs::current_path().string()) << "\n"
    << "exec " << q(exe) << " sweep " << q(sweep_abs) << " --out " << q(out.string())
    << " --case \"$SLURM_ARRAY_TASK_ID\" --threads \"${SLURM_CPUS_PER_TASK:-" << threads << "}\"\n";
  io::write_text(file, s.str());
  ::chmod(file.c_str(), 0755);
}

int stop_signal() { return int(g_signal); }

}  // namespace runout::sweep
