#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/log.hpp"

namespace runout::app {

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
  r->add_flag("--frames", run.frames, "write frames/<field>_NNNNNN.png every output.frame_every tau_c");
  r->add_flag("--video", run.video, "write <field>.mp4 (needs the ffmpeg program)");
  r->add_flag("--check", run.check, "check the config, print what the run would do and its expected time, run nothing");

  ValidateArgs val;
  auto* v = app.add_subcommand("validate", "run a validation case against its published or analytic reference");
  v->add_option("case", val.name, "cavity, poiseuille, taylor-green, dem-collision, dem-energy, dem-incline, deposition, dem-determinism")->required();
  v->add_option("--out", val.out, "output directory (default: validation/<case>)");
  v->add_option("--config", val.config, "base config file (default: built-in defaults)");
  v->add_option("--set", val.sets, "override a config key: --set cavity.re=400 (repeatable)");
  v->add_flag("--full", val.full, "double the CI-sized resolution of the case");
  v->add_option("--threads", val.threads, "OpenMP threads (default: run.threads)")->check(CLI::Range(1, 1024));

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
  sw->add_option("--wait-timeout", sweep.wait_timeout, "under mpirun: rank 0 gives up on a rank silent this long, s")
      ->check(CLI::Range(1.0, 1e7))->capture_default_str();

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
      ->check(CLI::IsMember({"vorticity", "pressure", "speed", "solid", "none"}))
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
    if (*sw) return cmd_sweep(sweep);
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
