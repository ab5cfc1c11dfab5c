// Running a sweep's cases and gathering their results: each case a child process `runout
// run`, --jobs at a time; the ranks of mpirun share the cases (no MPI library: the launcher's
// environment names rank and size); a SLURM job array runs one case a task; sweep.csv and
// sweep.json hold what the case folders hold (cases, metrics, threshold volumes).
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sweep/plan.hpp"

namespace runout::sweep {

// rank and size under mpirun (OpenMPI, or PMI launchers such as MPICH's and SLURM's)
struct Ranks {
  int rank = 0, size = 1, local_size = 1;
  std::string token;  // identifies this launch (done markers of older launches are ignored)
};
Ranks ranks_from_env();

// cores this process may use
int usable_cores();
// threads per case: the cores of this process over the cases it runs at once; a rank that
// the launcher did not bind to its own cores shares the node's cores with the other ranks
int default_threads(int jobs, const Ranks& r);

// what a case needs: nothing (finished), a continuation, a fresh run
enum class Action { skip, resume, fresh };
Action decide(const std::filesystem::path& dir);
// the case's last run stopped at an instability (exit 3) with the values it has now: run
// again as it is, it would stop at the same step
bool stopped_unstable(const std::filesystem::path& dir, const SweepCase& c);

// What bounds a run of cases: the time it may start cases in (--budget, --until) and what
// each case's plan says it takes at the threads it gets; the folder of committed results.
struct Limits {
  double seconds = 1e300;              // from the start of run_cases; a case starts only if its plan fits
  std::vector<double> planned;         // per case index: the plan's upper end, s (empty: none known)
  std::filesystem::path results;       // empty: none
  // --checkpoint-at-limit: a case whose plan does not fit starts too, when what is left of
  // the time is at least min(its plan / 4, kMinStretch), and at the limit every running
  // case is stopped with a checkpoint (SIGTERM), to go on at the next start
  bool checkpoint_at_limit = false;
  bool retry_unstable = false;  // run the cases stopped_unstable() finds too (after a change to the code)
};
inline constexpr double kMinStretch = 1200;  // s

// Each case's plan at `threads`, and the run length it is planned to. A stopped case that
// will resume is planned to what is left: the plan times the part of the run length its
// series has not reached, plus one checkpoint interval (the steps after its checkpoint run
// again). The rest test ends a
// collapse long before run.t_end (the study's at 5-12 tau_c of 20), so a case whose like
// cases (the same values of every varied key but column.area and setup.seed) include at
// least two finished ones, every one of them at rest, is planned to the latest rest time
// among them times kRestMargin (when that is shorter than its run.t_end); any other case to
// its run.t_end. Finished cases are those with a summary in `out` or in `results` (either
// may be empty).
inline constexpr double kRestMargin = 1.15;
struct CasePlan {
  double seconds = 0;      // the plan's upper end (0: not a collapse); of what is left when it resumes
  double t_end_tau_c = 0;  // the run length planned to
  int like_finished = 0;   // finished like cases behind a plan shorter than run.t_end (0: none)
  double resumes_at_tau_c = 0;  // a stopped case (checkpoint.h5, no summary): where its series ends
};
std::vector<CasePlan> plan_cases(const Sweep& sw, int threads, const std::filesystem::path& out,
                                 const std::filesystem::path& results);

// run the given cases in the given order, `jobs` at a time, `threads` each; a case with a
// deposit that is not cached yet does not start next to another case of the same deposit
// (it would deposit the same grains twice); a case whose plan does not fit in the time left
// is not started (the next one that fits is); `heartbeat` is called while waiting.
// SIGINT/SIGTERM stop the running cases (stop_signal() then says which signal). A case that
// ends well is copied to the results folder (export_result) and its tables rewritten there.
// Returns the number of failed cases; `not_started` the cases left for want of time.
int run_cases(const Sweep& sw, const std::vector<int>& order, const std::filesystem::path& out, int jobs, int threads,
              const Ranks& ranks, const std::function<void()>& heartbeat, const Limits& limits = {},
              int* not_started = nullptr);

// The further deposits (`further_seeds`) to run now: those of each column (the cases that
// differ only in setup.seed and fluid.enabled) whose first deposits are all finished in
// `out` and leave the submerged minus dry final runout (means over the deposits) within
// twice their spread (the larger range of dry and of submerged). `notes` says, per column
// decided, why.
std::vector<int> further_deposits(const Sweep& sw, const std::filesystem::path& out, std::vector<std::string>* notes);

// the compact result of a finished case (summary.json, series.csv, config.toml,
// sweep_case.json) copied from its run folder to RESULTS/CASE, whole or not at all
void export_result(const std::filesystem::path& run_dir, const std::filesystem::path& result_dir);
// a finished case's folder (summary.json in it) made smaller: its checkpoint.h5, which no
// --resume of a finished run reads, removed, and with keep_fields false its run.h5 and
// run.xdmf too (the frames: 1-2 GB a case at the paper's scale); says what it freed
void tidy_finished(const std::filesystem::path& dir, bool keep_fields);
// cases found finished in the results folder and not in the sweep folder: copied into it
// (so that they are skipped and the tables hold them); returns how many
int import_results(const Sweep& sw, const std::vector<int>& cases, const std::filesystem::path& out,
                   const std::filesystem::path& results);
// the signal that stopped run_cases (0: none)
int stop_signal();

// sweep.csv and sweep.json from what the case folders hold now; returns the failed count
int write_tables(const Sweep& sw, const std::filesystem::path& out);
// --emit-slurm: a job-array script, one case per task
void emit_slurm(const Sweep& sw, const std::filesystem::path& out, const std::string& file, int threads);

// a duration for people: minutes below an hour, else hours
std::string hours(double s);
// write a marker file (a warning, not an error, when it cannot be written)
void touch(const std::filesystem::path& p, const std::string& text);

}  // namespace runout::sweep
