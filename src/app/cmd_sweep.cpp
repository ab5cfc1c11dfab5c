// runout sweep: --check, --emit-slurm, --collect, --case K, or the whole sweep on this
// rank (sweep/run.hpp), rank 0 waiting for the others before it writes the tables.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_dir.hpp"
#include "io/files.hpp"
#include "sweep/plan.hpp"
#include "sweep/run.hpp"

namespace runout::app {
namespace fs = std::filesystem;

// --until: seconds from now to a local time, HH:MM (the next one) or YYYY-MM-DDTHH:MM[:SS]
static double seconds_until(const std::string& text) {
  const std::time_t now = std::time(nullptr);
  std::tm t{};
  localtime_r(&now, &t);
  int h = 0, m = 0, sec = 0, y = 0, mo = 0, d = 0;
  char tail = 0;
  const auto bad = [&](const std::string& why) {
    return config_error("--until '" + text + "': " + why +
                        "; allowed: a local time later than now, HH:MM or YYYY-MM-DDTHH:MM[:SS] (e.g. 17:30, "
                        "2026-12-24T17:30)");
  };
  const int full = std::sscanf(text.c_str(), "%d-%d-%dT%d:%d:%d%c", &y, &mo, &d, &h, &m, &sec, &tail);
  if ((full == 5 || full == 6) && text.find('T') != std::string::npos) {
    t.tm_year = y - 1900;
    t.tm_mon = mo - 1;
    t.tm_mday = d;
  } else if (y = 0, h = m = sec = 0, tail = 0; std::sscanf(text.c_str(), "%d:%d%c", &h, &m, &tail) == 2) {
    sec = 0;
  } else {
    throw bad("not a time");
  }
  if (h < 0 || h > 23 || m < 0 || m > 59 || sec < 0 || sec > 60 || (y && (mo < 1 || mo > 12 || d < 1 || d > 31)))
    throw bad("out of range");
  t.tm_hour = h;
  t.tm_min = m;
  t.tm_sec = sec;
  t.tm_isdst = -1;
  std::time_t end = std::mktime(&t);
  if (!y && end <= now) end += 24 * 3600;  // HH:MM already past today: tomorrow's
  const double left = std::difftime(end, now);
  if (left <= 0) throw bad("it is past");
  return left;
}

int cmd_sweep(const SweepArgs& a) {
  using namespace sweep;
  using Clock = std::chrono::steady_clock;
  const Sweep sw = load_sweep(a.sweep);
  const int n = int(sw.cases.size());
  const fs::path out = fs::absolute(a.out.empty() ? fs::path("sweeps") / sanitize_component(sw.name) : fs::path(a.out))
                           .lexically_normal();
  if (a.case_index >= n)
    throw config_error("--case " + std::to_string(a.case_index) + ": the sweep " + a.sweep + " has " +
                       std::to_string(n) + " cases; allowed: 0.." + std::to_string(n - 1));
  const Ranks ranks = a.case_index >= 0 ? Ranks{} : ranks_from_env();
  const int threads = a.threads > 0 ? a.threads : default_threads(a.jobs, ranks);
  Limits limits;
  const std::string results = !a.results.empty() ? a.results : sw.results;
  if (!results.empty()) limits.results = fs::absolute(results).lexically_normal();
  if (a.budget > 0) limits.seconds = a.budget;
  if (!a.until.empty()) limits.seconds = std::min(limits.seconds, seconds_until(a.until));
  if (a.checkpoint_at_limit && a.budget <= 0 && a.until.empty())
    throw config_error("--checkpoint-at-limit: no limit to stop at; allowed: with --budget SECONDS or --until TIME");
  limits.checkpoint_at_limit = a.checkpoint_at_limit;
  limits.retry_unstable = a.retry_unstable;
  // each case's plan at the threads it will get (the sweep file's estimates are at the
  // config's own thread count), to the rest time of the finished cases like it
  const std::vector<CasePlan> plans = plan_cases(sw, threads, out, limits.results);
  limits.planned.resize(std::size_t(n), 0.0);
  for (const auto& c : sw.cases) limits.planned[std::size_t(c.index)] = plans[std::size_t(c.index)].seconds;
  const auto in_results = [&](const SweepCase& c) {
    return !limits.results.empty() && fs::exists(limits.results / c.name / run_dir::summary);
  };
  // the order, with the stopped cases first: what was started is finished before more starts
  const auto order_of = [&](const std::vector<int>& cases) {
    std::vector<int> o = run_order(sw, cases, limits.planned);
    std::stable_partition(o.begin(), o.end(), [&](int i) { return plans[std::size_t(i)].resumes_at_tau_c > 0; });
    return o;
  };

  // --check: the cases and their expected cost, nothing run
  if (a.check) {
    double total = 0, longest = 0;
    std::printf("%s: %d cases of %s", a.sweep.c_str(), n, sw.base.c_str());
    for (const auto& vk : sw.vary) std::printf(", %s x %zu", vk.key.c_str(), vk.values.size());
    std::printf("; output %s\n", out.string().c_str());
    double left = 0;
    int finished = 0;
    std::vector<int> all;
    for (const auto& c : sw.cases) {
      const double p = limits.planned[std::size_t(c.index)];
      const bool here = decide(out / c.name) == Action::skip, there = in_results(c);
      std::string state = here ? " (finished)" : there ? " (finished, in " + limits.results.string() + ")" : "";
      if (c.further && !here && !there) state = " (a further deposit: runs where its column's first ones are close)";
      const bool unstable = !here && !there && stopped_unstable(out / c.name, c);
      if (unstable)
        state = a.retry_unstable ? " (stopped at an instability; runs again: --retry-unstable)"
                                 : " (stopped at an instability; not run again as it is: docs/instability.md)";
      const CasePlan& cp = plans[std::size_t(c.index)];
      std::string to;
      if (!here && !there && cp.like_finished > 0) {
        char b[160];
        std::snprintf(b, sizeof b, " to %.1f tau_c (the latest rest of %d finished like it, x %.2f)", cp.t_end_tau_c,
                      cp.like_finished, kRestMargin);
        to = b;
      }
      if (!here && !there && cp.resumes_at_tau_c > 0) {
        char b[96];
        std::snprintf(b, sizeof b, ", what is left from its checkpoint near %.2f tau_c", cp.resumes_at_tau_c);
        to += b;
      }
      std::printf("  %3d %s: expected at most %s%s%s\n", c.index, c.name.c_str(), hours(p).c_str(), to.c_str(),
                  state.c_str());
      total += p;
      longest = std::max(longest, p);
      if (here || there) ++finished;
      else if (!c.further && (!unstable || a.retry_unstable)) {
        left += p;
        all.push_back(c.index);
      }
    }
    const int cores = usable_cores();
    const int at_once = std::max(1, std::min(a.jobs, cores / std::max(1, threads)));
    std::printf("expected at most %s of %d-thread run time in all (the plans' upper ends), longest case %s; "
                "%d finished, %s left; %d at a time: about %s\n",
                hours(total).c_str(), threads, hours(longest).c_str(), finished, hours(left).c_str(), at_once,
                hours(std::max(all.empty() ? 0.0 : longest, left / at_once)).c_str());
    const std::vector<int> order = order_of(all);
    if (!order.empty()) {
      std::printf("runs next:");
      for (std::size_t k = 0; k < order.size() && k < 6; ++k) std::printf(" %d", order[k]);
      std::printf("%s (the stopped cases first, then the smallest and largest slope, the longest plan first within "
                  "them)\n",
                  order.size() > 6 ? " ..." : "");
    }
    return 0;
  }
  if (!a.emit_slurm.empty()) {
    io::make_dir(out.string());  // SLURM opens the tasks' --output files there before they start
    emit_slurm(sw, out, a.emit_slurm, a.threads > 0 ? a.threads : 2);
    std::printf("wrote %s: SLURM job array of %d tasks (one case each); submit with sbatch, then gather with "
                "runout sweep %s --out %s --collect\n",
                a.emit_slurm.c_str(), n, a.sweep.c_str(), out.string().c_str());
    return 0;
  }
  io::make_dir(out.string());
  if (a.collect) {
    const int failed = write_tables(sw, out);
    std::printf("sweep %s: tables written (%s/sweep.csv, sweep.json), %d failed\n", sw.name.c_str(),
                out.string().c_str(), failed);
    return failed ? int(Exit::check_failed) : 0;
  }

  // --case K: one case (a SLURM array task); no tables
  if (a.case_index >= 0) {
    if (!limits.results.empty()) import_results(sw, {a.case_index}, out, limits.results);
    if (sw.cases[std::size_t(a.case_index)].further && decide(out / sw.cases[std::size_t(a.case_index)].name) != Action::skip) {
      // a further deposit runs only where its column's first ones are close
      if (!limits.results.empty()) {
        std::vector<int> all(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) all[std::size_t(i)] = i;
        import_results(sw, all, out, limits.results);
      }
      const auto need = further_deposits(sw, out, nullptr);
      if (std::find(need.begin(), need.end(), a.case_index) == need.end()) {
        log::info("sweep: case " + std::to_string(a.case_index) + " " + sw.cases[std::size_t(a.case_index)].name +
                  ": a further deposit, not run (its column's first deposits are not all finished, or not close)");
        return 0;
      }
    }
    const int failed = run_cases(sw, {a.case_index}, out, 1, threads, ranks, [] {}, limits);
    if (stop_signal()) return 128 + stop_signal();
    return failed ? int(Exit::check_failed) : 0;
  }

  // this rank's cases: the cases that share a deposit stay together, groups round-robin
  std::vector<int> mine;
  {
    std::map<std::uint64_t, int> group_of;
    int groups = 0;
    for (const auto& c : sw.cases) {
      int g;
      if (c.deposit_key == 0) g = groups++;
      else if (auto it = group_of.find(c.deposit_key); it != group_of.end()) g = it->second;
      else g = group_of[c.deposit_key] = groups++;
      if (g % ranks.size == ranks.rank) mine.push_back(c.index);
    }
  }
  const fs::path markers = out / ".ranks";
  const auto marker = [&](int r, const char* what) {
    return markers / ("rank-" + std::to_string(r) + "." + what);
  };
  if (ranks.size > 1) {
    io::make_dir(markers.string());
    fs::remove(marker(ranks.rank, "done"));
    touch(marker(ranks.rank, "alive"), ranks.token + "\n");
    log::info("sweep: rank " + std::to_string(ranks.rank) + " of " + std::to_string(ranks.size) + ": " +
              std::to_string(mine.size()) + " of " + std::to_string(n) + " cases");
  }
  const auto beat = [&] {
    if (ranks.size > 1) touch(marker(ranks.rank, "alive"), ranks.token + "\n");
  };
  log::info("sweep " + sw.name + ": " + std::to_string(mine.size()) + " cases, " + std::to_string(a.jobs) +
            " at a time, " + std::to_string(threads) + " threads each; output " + out.string());
  if (!limits.results.empty()) import_results(sw, mine, out, limits.results);
  // further deposits: only those whose column's first deposits are finished and close
  {
    std::vector<std::string> notes;
    const auto need = further_deposits(sw, out, &notes);
    for (const auto& s : notes) log::info("sweep: " + s);
    std::erase_if(mine, [&](int i) {
      return sw.cases[std::size_t(i)].further && decide(out / sw.cases[std::size_t(i)].name) != Action::skip &&
             std::find(need.begin(), need.end(), i) == need.end();
    });
  }
  mine = order_of(mine);
  int not_started = 0;
  const int my_failed = run_cases(sw, mine, out, std::max(1, a.jobs), threads, ranks, beat, limits, &not_started);
  if (not_started > 0)
    std::printf("sweep %s: %d case(s) left for a later start (not started in the time given%s); run the same command "
                "again to go on\n", sw.name.c_str(), not_started,
                a.checkpoint_at_limit ? ", or stopped at the limit" : "");
  if (stop_signal()) {
    if (ranks.rank == 0) write_tables(sw, out);
    return 128 + stop_signal();
  }

  if (ranks.size > 1) {
    touch(marker(ranks.rank, "done"), ranks.token + "\n");
    if (ranks.rank != 0) return my_failed ? int(Exit::check_failed) : 0;
    // rank 0 waits for the others: a rank that neither finished nor showed life for
    // --wait-timeout seconds is given up on
    const auto t0 = Clock::now();
    for (;;) {
      int missing = 0, lost = 0;
      for (int r = 1; r < ranks.size; ++r) {
        const fs::path d = marker(r, "done");
        if (fs::exists(d)) {
          std::ifstream in(d);
          std::string tok;
          std::getline(in, tok);
          if (ranks.token.empty() || tok == ranks.token) continue;
        }
        ++missing;
        const fs::path al = marker(r, "alive");
        std::error_code ec;
        const auto mt = fs::last_write_time(al, ec);
        const double age = ec ? 1e30 : std::chrono::duration<double>(fs::file_time_type::clock::now() - mt).count();
        const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
        if (waited > a.wait_timeout && age > a.wait_timeout) ++lost;
      }
      if (missing == 0) break;
      if (lost > 0) {
        log::warn("sweep: " + std::to_string(lost) + " rank(s) silent for more than " + fmt(a.wait_timeout) +
                  " s; tables written with what is there");
        write_tables(sw, out);
        return int(Exit::check_failed);
      }
      beat();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  const int failed = write_tables(sw, out);
  if (!limits.results.empty() && fs::exists(limits.results)) write_tables(sw, limits.results);
  std::printf("sweep %s: %d cases, %d failed; %s/sweep.csv, sweep.json\n", sw.name.c_str(), n, failed,
              out.string().c_str());
  return (failed || my_failed) ? int(Exit::check_failed) : 0;
}

}  // namespace runout::app
