// The subcommands of the runout executable.
#pragma once
#include <string>
#include <vector>

namespace runout::app {

struct RunArgs {
  std::string config;
  std::string out;  // empty: runs/<config name>
  std::vector<std::string> sets;
  int threads = 0;  // 0: from the config
  bool force = false;
  bool resume = false;  // continue from <out>/checkpoint.h5
  bool from_diagnostic = false;  // with resume: from <out>/diagnostic.h5, the config may differ
  bool frames = false;  // frames/<field>_NNNNNN.png
  bool video = false;   // <field>.mp4
  bool check = false;   // check the config and print the plan, run nothing
  bool json = false;    // with check: the plan as one JSON object
};
struct GuiArgs {
  std::vector<std::string> inputs;  // a config to run live, or run directories (or run.h5 files) to replay
  std::string config;               // the config, when live
  double seek = -1.0;               // a replay: start paused at this t/tau_c (negative: play from the start)
  std::vector<std::string> sets;
  std::string view;             // "both", "dry", "submerged"; empty: both when fluid.enabled, else dry
  std::string field;            // the field the panels show first (empty: the run's first output.fields)
  long exit_after_frames = 0;   // 0: run until the window is closed
  std::string screenshot;       // PNG of the whole window at the last frame (empty: none)
};
struct ValidateArgs {
  std::string name;
  std::string out;  // empty: validation/<case>
  std::string config;  // optional base config
  std::vector<std::string> sets;
  bool full = false;
  int threads = 0;
};
struct SweepArgs {
  std::string sweep;       // the sweep file
  std::string out;         // empty: sweeps/<name>
  int jobs = 1;            // cases at a time (per rank under mpirun)
  int threads = 0;         // per case; 0: cores / (jobs x ranks on this node), at least 1
  std::string emit_slurm;  // write a SLURM job-array script here and run nothing
  int case_index = -1;     // run only this case (a SLURM array task); no tables
  bool collect = false;    // only (re)write sweep.csv and sweep.json from the case folders
  bool check = false;      // check every case, print them and their expected cost, run nothing
  double wait_timeout = 600;  // rank 0: give up on a rank silent for this long, s
  std::string results;     // the results folder (empty: the sweep file's `results`, if any)
  double budget = 0;       // seconds to start cases in (0: no limit)
  std::string until;       // a time to finish by (HH:MM or YYYY-MM-DDTHH:MM[:SS], local)
  bool checkpoint_at_limit = false;  // start cases that do not fit too; stop them at the limit with a checkpoint
  bool retry_unstable = false;       // run again the cases that stopped at an instability with the same values
};
struct BenchArgs {
  std::string what = "lbm";
  std::string size;  // empty: the bench's own default (lbm 2048x2048, coupled 2000x1000)
  long steps = 100;
  long grains = 0;   // 0: the bench's own default (dem 10000, coupled 5000, render 30000)
  int threads = 2;
  int repeat = 5;
  bool single = false;
  std::string collision = "trt";
  bool json = false;
  std::string backend = "cpu";  // bench lbm: "cpu" or "opencl"
  std::string device = "0";     // with opencl: a device index or part of its name (runout devices)
  // bench render
  int width = 1920;
  int height = 1080;
  std::string field_size;  // field grid NXxNY (empty: 1600x400)
  std::string save;        // write the last frame to this PNG (empty: none)
  std::string field = "vorticity";  // field drawn under the grains
};

struct AnalyzeArgs {
  std::string run_dir;
  bool json = false;  // one JSON object instead of text
};

struct RenderArgs {
  std::string run;                  // run directory or its run.h5
  std::string out;                  // empty: <run dir>/render
  std::vector<std::string> fields;  // empty: the run's output.fields
  std::string range;                // "LO:HI" colour range of the field (empty: automatic)
  std::string view;                 // "world" or "bed" (empty: the run's output.view)
  std::string compare;              // a second run drawn below the first, in step in t/tau_c (empty: none)
  double grain_opacity = -1;        // 0-1 (negative: the run's output.grain_opacity)
  double text_scale = 0;            // 0.5-4 (0: the run's output.text_scale)
  int width = 1920;
  int height = 1080;
  bool video = false;               // <field>.mp4
  bool frames = false;              // also PNG frames when --video is given
  bool force = false;               // overwrite frames and videos already in the output folder
};

struct DevicesArgs {
  bool json = false;  // one JSON object
};

int cmd_run(const RunArgs& a);
int cmd_devices(const DevicesArgs& a);
int cmd_render(const RenderArgs& a);
int cmd_analyze(const AnalyzeArgs& a);
int cmd_validate(const ValidateArgs& a);
// The desktop window (needs a display; GLFW + ImGui); see cmd_gui.cpp.
int cmd_gui(const GuiArgs& a);
int cmd_bench(const BenchArgs& a);
int cmd_sweep(const SweepArgs& a);
int bench_render(const BenchArgs& a);

// Run the command line; returns the process exit code (DESIGN.md section 1).
int main_cli(int argc, char** argv);

// STREAM-style triad a = b + s c over arrays far larger than the caches, with `threads`
// threads; best of several repetitions, in GB/s counting 24 bytes per element.
double measure_triad_gbs(int threads);
// In-place update a = s a (read and write the same lines, as the AA pattern does), GB/s
// counting 16 bytes per element: the roofline of in-place streaming.
double measure_update_gbs(int threads);

}  // namespace runout::app
