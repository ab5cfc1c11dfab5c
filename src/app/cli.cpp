#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <exception>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/log.hpp"

namespace runout::app {

namespace {

// A number flag: finite (CLI11's ranges let NaN through, and print an open end as
// DBL_MAX's 309 digits), within [lo, hi]; the message says what is allowed in plain figures.
CLI::Validator finite_number(double lo, double hi = std::numeric_limits<double>::infinity()) {
  const auto figure = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const std::string allowed = std::isinf(hi) ? "a number >= " + figure(lo) : "a number in [" + figure(lo) + ", " + figure(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number; allowed: " + allowed;
        }
        if (used != text.size()) return "'" + text + "' is not a number; allowed: " + allowed;
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number; allowed: " + allowed;
        if (v < lo || v > hi) return text + " is out of range; allowed: " + allowed;
        return {};
      },
      allowed);
}

}  // namespace

int main_cli(int argc, char** argv) {
  CLI::App app{"runout: 2D lattice-Boltzmann / discrete-element simulator of granular column collapse"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "runout 0.1.0");
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "print only errors");
  app.add_flag("-v,--verbose", verbose, "print more");

  RunArgs run;
  auto* r = app.add_subcommand("run", "run the simulation a config describes (headless)");
  r->add_option("config", run.config, "config file (TOML)")->required();
  r->add_option("--out", run.out, "run directory (default: runs/<config name>)");
  r->add_option("--set", run.sets, "override a config key: --set fluid.tau=0.51 (repeatable)");
  r->add_option("--threads", run.threads, "OpenMP threads (default: run.threads)")->check(CLI::Range(1, 1024));
  r->add_flag("--force", run.force, "overwrite an existing run directory");
  r->add_flag("--resume", run.resume, "continue the run in --out from its checkpoint.h5 (a finished run: nothing to do)");
  r->add_flag("--from-diagnostic", run.from_diagnostic,
              "with --resume: continue a run that stopped at an instability from its diagnostic.h5 (its last good "
              "state), with a config that may differ from the run's (the differences are listed)")
      ->needs("--resume");
  r->add_flag("--frames", run.frames, "write frames/<field>_NNNNNN.png every output.frame_every tau_c");
  r->add_flag("--video", run.video, "write <field>.mp4 (needs the ffmpeg program)");
  r->add_flag("--check", run.check, "check the config, print what the run would do and its expected time, run nothing");
  r->add_flag("--json", run.json, "with --check: the plan as one JSON object")->needs("--check");

  GuiArgs gui;
  auto* g = app.add_subcommand("gui", "the desktop window: dry and submerged runs side by side, live (needs a display)");
  g->add_option("inputs", gui.inputs,
                "a collapse config (TOML) to run live, or run directories (or their run.h5) to replay, side by side")
      ->required();
  g->add_option("--seek", gui.seek, "a replay: start paused at this t/tau_c")->check(finite_number(0.0));
  g->add_option("--set", gui.sets, "override a config key: --set bed.slope_deg=5 (repeatable)");
  g->add_option("--view", gui.view, "runs shown (default: both when fluid.enabled, else dry)")
      ->check(CLI::IsMember({"both", "dry", "submerged"}));
  g->add_option("--field", gui.field, "the field shown first (default: the run's first output.fields)")
      ->check(CLI::IsMember({"vorticity", "pore_pressure", "pressure", "speed", "solid", "none"}));
  auto* exit_after = g->add_option("--exit-after-frames", gui.exit_after_frames, "close the window after N window frames (automation)")
      ->check(CLI::Range(1L, 100000000L));
  g->add_option("--screenshot", gui.screenshot, "write a PNG of the whole window at the last of --exit-after-frames")
      ->needs(exit_after);

  ValidateArgs val;
  auto* v = app.add_subcommand("validate", "run a validation case against its published or analytic reference");
  v->add_option("case", val.name, "cavity, poiseuille, taylor-green, dem-collision, dem-energy, dem-incline, deposition, dem-determinism")->required();
  v->add_option("--out", val.out, "output directory (default: validation/<case>)");
  v->add_option("--config", val.config, "base config file (default: built-in defaults)");
  v->add_option("--set", val.sets, "override a config key: --set cavity.re=400 (repeatable)");
  v->add_flag("--full", val.full, "double the CI-sized resolution of the case");
  v->add_option("--threads", val.threads, "OpenMP threads (default: run.threads)")->check(CLI::Range(1, 1024));

  AnalyzeArgs an;
  RenderArgs rend;
  auto* rd = app.add_subcommand("render", "draw frames and videos again from the snapshots a run saved in run.h5");
  rd->add_option("run", rend.run, "run directory or its run.h5")->required();
  rd->add_option("--out", rend.out, "output folder (default: <run dir>/render)");
  rd->add_flag("--force", rend.force, "overwrite the frames and videos already in the output folder");
  rd->add_option("--field", rend.fields,
                 "field to draw: vorticity, pore_pressure, pressure, speed, solid (repeatable; default: the run's output.fields)")
      ->check(CLI::IsMember({"vorticity", "pore_pressure", "pressure", "speed", "solid"}));
  rd->add_option("--range", rend.range, "colour range LO:HI of the field (default: automatic)");
  rd->add_option("--compare", rend.compare,
                 "a second run directory (or run.h5) drawn below the first at the same t/tau_c and scale: the dry "
                 "and the submerged run of a column as one panel (frames/compare_<field>_NNNNNN.png, compare_<field>.mp4)");
  rd->add_option("--view", rend.view, "world (gravity down, the bed tilted) or bed (the bed level); default: the run's output.view")
      ->check(CLI::IsMember({"world", "bed"}));
  rd->add_option("--grain-opacity", rend.grain_opacity,
                 "the grains' opacity, 0-1 (below 1 the field shows through them); default: the run's output.grain_opacity")
      ->check(finite_number(0.0, 1.0));
  rd->add_option("--text-scale", rend.text_scale,
                 "text size over its default (1/36 of the frame height), 0.5-4; default: the run's output.text_scale")
      ->check(finite_number(0.5, 4.0));
  rd->add_option("--width", rend.width, "frame width, px")->check(CLI::Range(16, 16384))->capture_default_str();
  rd->add_option("--height", rend.height, "frame height, px")->check(CLI::Range(16, 16384))->capture_default_str();
  rd->add_flag("--video", rend.video, "write <field>.mp4 (needs the ffmpeg program); PNG frames only with --frames too");
  rd->add_flag("--frames", rend.frames, "with --video: PNG frames as well");

  auto* an_cmd = app.add_subcommand("analyze", "print the study's measurements of a finished run (docs/metrics.md)");
  an_cmd->add_option("run", an.run_dir, "run directory (holds summary.json and series.csv), or its run.h5")->required();
  an_cmd->add_flag("--json", an.json, "print one JSON object (with runout_series and froude_series)");

  SweepArgs sweep;
  auto* sw = app.add_subcommand("sweep", "run the cases of a sweep file (also under mpirun, or one per SLURM array task)");
  sw->add_option("sweep", sweep.sweep, "sweep file (TOML: base = CONFIG, [vary] keys to lists, optional [set])")->required();
  sw->add_option("--out", sweep.out, "sweep directory (default: sweeps/<name>)");
  sw->add_option("--jobs", sweep.jobs, "cases at a time (per rank under mpirun)")->check(CLI::Range(1, 1024))->capture_default_str();
  sw->add_option("--threads", sweep.threads, "OpenMP threads per case (default: cores / jobs, at least 1)")->check(CLI::Range(1, 1024));
  sw->add_option("--emit-slurm", sweep.emit_slurm, "write a SLURM job-array script (one case per task) to this file, run nothing");
  sw->add_option("--case", sweep.case_index, "run only case K (0-based; what a SLURM array task does)")->check(CLI::Range(0, 1000000));
  sw->add_flag("--collect", sweep.collect, "only write sweep.csv and sweep.json from the case folders");
  sw->add_flag("--check", sweep.check, "check every case, print the cases and the expected cost, run nothing");
  sw->add_option("--results", sweep.results,
                 "folder of finished cases' compact results: cases found there are skipped, each case that ends well is "
                 "copied there (default: the sweep file's `results`)");
  sw->add_option("--budget", sweep.budget, "seconds to run in: start no case whose plan does not fit in the time left")
      ->check(finite_number(1, 1e9));
  sw->add_option("--until", sweep.until,
                 "finish by this local time (HH:MM, or YYYY-MM-DDTHH:MM[:SS]): start no case whose plan ends later");
  sw->add_flag("--checkpoint-at-limit", sweep.checkpoint_at_limit,
               "with --budget or --until: start a case whose plan does not fit too (when the time left is at least a "
               "quarter of its plan or 20 min), and at the limit stop the running cases with a checkpoint, to go on at "
               "the next start");
  sw->add_flag("--retry-unstable", sweep.retry_unstable,
               "run again the cases whose last run stopped at an instability with the values they have now (they are "
               "left out otherwise: the same run would stop at the same step)");
  sw->add_option("--wait-timeout", sweep.wait_timeout, "under mpirun: rank 0 gives up on a rank silent this long, s")
      ->check(finite_number(1.0, 1e7))->capture_default_str();

  DevicesArgs dev;
  auto* dv = app.add_subcommand("devices", "list the OpenCL platforms and devices (loaded at run time; none is needed)");
  dv->add_flag("--json", dev.json, "print one JSON object");

  BenchArgs bench;
  auto* b = app.add_subcommand("bench", "measure speed (not a test)");
  b->add_option("what", bench.what, "what to measure")->check(CLI::IsMember({"lbm", "dem", "coupled", "render"}))->required();
  auto* size = b->add_option("--size", bench.size, "lbm: lattice NXxNY (2048x2048); coupled: lattice (2000x1000); render: field grid (1600x400)");
  b->add_option("--grains", bench.grains, "grains, about (dem: 10000, coupled: 5000, render: 30000)")
      ->check(CLI::Range(50L, 10000000L));
  b->add_option("--steps", bench.steps, "time steps per repetition")->check(CLI::Range(2L, 100000000L))->capture_default_str();
  b->add_option("--threads", bench.threads, "OpenMP threads")->check(CLI::Range(1, 1024))->capture_default_str();
  b->add_option("--repeat", bench.repeat, "repetitions (the median is reported)")->check(CLI::Range(1, 1000))->capture_default_str();
  b->add_flag("--float", bench.single, "store distributions in single precision");
  b->add_option("--collision", bench.collision, "collision operator")
      ->check(CLI::IsMember({"bgk", "trt", "mrt"}))
      ->capture_default_str();
  b->add_option("--width", bench.width, "render: frame width, px")->check(CLI::Range(16, 16384))->capture_default_str();
  b->add_option("--height", bench.height, "render: frame height, px")->check(CLI::Range(16, 16384))->capture_default_str();
  b->add_option("--save", bench.save, "render: write the last frame to this PNG file");
  b->add_option("--field", bench.field, "render: background field")
      ->check(CLI::IsMember({"vorticity", "pore_pressure", "pressure", "speed", "solid", "none"}))
      ->capture_default_str();
  b->add_option("--backend", bench.backend, "lbm, coupled: the fluid on the CPU or on the OpenCL device")
      ->check(CLI::IsMember({"cpu", "opencl"}))
      ->capture_default_str();
  b->add_option("--device", bench.device, "with --backend opencl: device index or part of its name (runout devices)")
      ->capture_default_str();
  b->add_flag("--json", bench.json, "print one JSON object");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : int(Exit::usage);
  }
  log::set_level(quiet ? log::Level::quiet : verbose ? log::Level::debug : log::Level::info);
  try {
    if (*r) return cmd_run(run);
    if (*v) return cmd_validate(val);
    if (*an_cmd) return cmd_analyze(an);
    if (*rd) return cmd_render(rend);
    if (*g) return cmd_gui(gui);

    if (*sw) return cmd_sweep(sweep);
    if (*dv) return cmd_devices(dev);
    if (*b) {
      if (bench.what == "render" && size->count() > 0) bench.field_size = bench.size;
      return cmd_bench(bench);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "runout: error: %s\n", e.what());
    return int(e.code());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "runout: error: out of memory\n");
    return int(Exit::io);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "runout: internal error: %s\n", e.what());
    return int(Exit::check_failed);
  }
  return int(Exit::usage);
}

}  // namespace runout::app
