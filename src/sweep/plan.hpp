// Parameter sweeps: the sweep file, its cases (Cartesian product of [vary]), case folder
// names, the table of results and the threshold volume. The running of cases (child
// processes, ranks, SLURM) and the tables are in sweep/run.hpp.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "io/run_summary.hpp"

namespace runout::sweep {

// one value of a varied key
struct VaryValue {
  std::string toml;   // as TOML text, for --set (strings quoted)
  std::string label;  // as written in names and tables (strings unquoted)
};

struct VaryKey {
  std::string key;  // dotted config key
  std::vector<VaryValue> values;
};

struct SweepCase {
  int index = 0;
  std::string name;                    // folder name under the sweep's output folder (sanitized)
  std::vector<std::size_t> choice;     // index into each VaryKey's values
  std::vector<std::string> overrides;  // --set assignments: the sweep's [set], then its values
  Config config;                       // resolved and checked
  double volume_m2 = 0;                // column area (2D volume), m^2
  bool further = false;                // a further deposit (`further_seeds`): run only when its column needs it
  double expected_seconds = 0;         // from the run --check plan (0: unknown)
  std::uint64_t deposit_key = 0;       // cases with equal keys share a cached deposit
};

struct Sweep {
  std::string file;        // the sweep file, as given
  std::string base;        // the base config, absolute
  std::string name;        // `name` in the file, else the file's stem
  std::string results;     // `results` in the file (absolute; empty: none): finished cases' compact results
  std::vector<std::string> further_seeds;  // `further_seeds` (setup.seed values run where the first ones are close)
  bool keep_fields = true;  // `keep_fields`: a finished case keeps its run.h5 and run.xdmf in the sweep folder
  std::vector<std::string> sets;  // [set] table as KEY=VALUE
  std::vector<VaryKey> vary;      // in file order; the last one varies fastest
  std::vector<SweepCase> cases;
};

// Read and check a sweep file and every case's config (the checks of `run --check`);
// throws Error(Exit::usage) naming the sweep file, the key, the value and what is allowed,
// Error(Exit::io) when a file cannot be read.
Sweep load_sweep(const std::string& path);

// A value turned into part of a folder name: only [A-Za-z0-9._+-] stay, everything else
// (slash, backslash, control characters, spaces...) becomes '_', no "..", no leading '.',
// at most 48 characters; when anything had to change, a short hash of the original is
// appended so distinct values keep distinct names.
std::string sanitize_component(const std::string& value);

// The folder name of a case from its labels: key1-value1_key2-value2 (last part of each key).
std::string case_name(const std::vector<std::string>& keys, const std::vector<std::string>& labels);

// a summary.json field copied into sweep.csv and sweep.json, under its key there
struct SummaryColumn {
  std::string name;
  nlohmann::json (*value)(const io::RunSummary&);  // null when the summary lacks it
};
// the fields copied into sweep.csv (missing or null: empty), in its column order
const std::vector<SummaryColumn>& sweep_metric_keys();

// Threshold volume for one group of cases (same slope and other keys): the smallest volume
// from which on submerged runs further than dry at that volume and at every larger one of
// the sweep, by more than the spread between deposits (diff > spread). Linearly
// interpolated in volume on diff - spread between that volume and the one below it; a
// difference that goes up and down again does not make a threshold where it first turns up.
struct ThresholdPoint {
  double volume_m2;
  double diff;          // submerged - dry final normalized runout (means over the deposits)
  double spread = 0.0;  // between the deposits of the case (setup.seed): the larger range of dry and submerged
  int deposits = 1;     // deposits behind each mean (the fewer of dry and submerged)
};
struct Threshold {
  std::optional<double> volume_m2;  // none when submerged never runs further in the range
  std::string note;                 // "interpolated", "below the smallest volume", "not reached"...
};
Threshold threshold_volume(std::vector<ThresholdPoint> points);

// The order a sweep runs its cases in: when it varies bed.slope_deg over three values or
// more, the cases of its smallest and largest slope first (the two ends of the threshold
// curve are known before its middle); within each of the two, the longest planned first
// (`planned` per case index, s; then by index), so that under a time budget the large cases
// go while there is time and the small ones fill what is left.
std::vector<int> run_order(const Sweep& sw, std::vector<int> cases, const std::vector<double>& planned);

// CSV field quoting (RFC 4180: quotes when needed)
std::string csv_field(const std::string& s);

}  // namespace runout::sweep
