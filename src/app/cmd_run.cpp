#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "io/files.hpp"
#include "dem/dem.hpp"
#include "render/frames.hpp"
#include "render/recorder.hpp"
#include "render/style.hpp"
#include "scenario/collapse.hpp"
#include "scenario/submerged.hpp"
#include "snapshot/channels.hpp"
#include "scenario/validation.hpp"

namespace runout::app {

nlohmann::json case_json(const scenario::CaseResult& r);
void write_case_tables(const std::string& dir, const scenario::CaseResult& r);
// the study's metrics of a collapse, under their summary.json keys (cmd_analyze.cpp)
nlohmann::json metrics_json(const scenario::CollapseResult& r);

namespace {

// the collapse, dry or submerged: series.csv and summary.json, and frames or video rendered
// on the recorder's thread from the snapshots the solver hands over (a bounded queue: the
// solver waits rather than drop a frame)
int run_collapse(const Config& c, const std::string& out, const RunArgs& a) {
  snapshot::BoundedQueue<snapshot::SnapshotPtr> queue(4);
  std::unique_ptr<render::FrameRecorder> recorder;
  scenario::FrameSink sink;
  if (a.frames || a.video) {
    render::RecorderOptions ro;
    ro.out_dir = out;
    ro.fields.clear();
    for (const auto& f : c.output.fields) ro.fields.push_back(render::parse_field(f));
    ro.width = c.output.width;
    ro.height = c.output.height;
    ro.png = a.frames;
    ro.video = a.video;
    recorder = std::make_unique<render::FrameRecorder>(ro, queue);  // checks ffmpeg now
    sink = [&queue](snapshot::SnapshotPtr s) { return queue.push(std::move(s)); };
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = scenario::run_collapse(c, [](const std::string& s) { log::info(s); }, sink);
  if (recorder) {
    queue.close();
    recorder->join();
    log::info("recorder: " + std::to_string(recorder->frames()) + " snapshots rendered");
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::write_csv(out + "/" + r.series.file, r.series.columns, r.series.rows);
  nlohmann::json j = {{"scenario", "collapse"},
                      {"fluid", c.fluid.enabled},
                      {"final_runout_normalized", r.final_runout_normalized},
                      {"final_runout", r.final_runout_si},
                      {"initial_length", r.length_si},
                      {"initial_height", r.height_si},
                      {"aspect_ratio", r.height_si / r.length_si},
                      {"final_height", r.final_height_si},
                      {"slope_deg", c.bed.slope_deg},
                      {"tau_c", r.tau_c},
                      {"t_end_tau_c", r.t_end_tau_c},
                      {"at_rest", r.at_rest},
                      {"grains", r.grains},
                      {"packing_fraction", r.packing},
                      {"deposit_top", r.deposit_top_si},
                      {"deposit_from_cache", r.deposit_from_cache},
                      {"deposit_cache", r.cache_file},
                      {"deposit_steps", r.deposit_steps},
                      {"dt", r.dt_si},
                      {"steps", r.steps},
                      {"fluid_steps", r.fluid_steps},
                      {"fluid_mass_corrected", r.mass_corrected},
                      {"wall_seconds", wall},
                      {"state_hash", dem::hash_hex(r.state_hash)},
                      {"notes", r.notes}};
  j.update(metrics_json(r));
  io::write_text(out + "/summary.json", j.dump(2) + "\n");
  std::printf("collapse: %ld grains, (L_f - L_i)/L_i = %.4f (a = %.3f: %.2f a) at t = %.2f tau_c%s in %.1f s; run directory %s "
              "(config.toml, series.csv, summary.json)\n",
              r.grains, r.final_runout_normalized, r.height_si / r.length_si,
              r.final_runout_normalized / (r.height_si / r.length_si), r.t_end_tau_c, r.at_rest ? " (at rest)" : "",
              wall, out.c_str());
  return 0;
}

}  // namespace

int cmd_run(const RunArgs& a) {
  namespace fs = std::filesystem;
  Config c = load_config(a.config, a.sets);
  if (a.threads > 0) c.run.threads = a.threads;
  if (c.run.scenario == "collapse") scenario::check_collapse_config(c);  // before anything is written
  if (a.check) {
    if (c.run.scenario == "collapse") std::printf("%s: %s\n", a.config.c_str(), scenario::collapse_plan(c).c_str());
    else std::printf("%s: config ok (scenario %s)\n", a.config.c_str(), c.run.scenario.c_str());
    return 0;
  }
  if ((a.frames || a.video) && c.run.scenario != "collapse")
    throw config_error("--frames and --video need run.scenario = \"collapse\" (this config runs \"" + c.run.scenario + "\")");
  if (a.video) render::require_ffmpeg();  // a missing ffmpeg is an error now, not at the end
  for (const auto& f : c.output.fields) render::parse_field(f);
  const std::string out = a.out.empty() ? "runs/" + fs::path(a.config).stem().string() : a.out;
  if (fs::exists(out) && !fs::is_empty(out) && !a.force)
    throw io_error("run directory '" + out + "' already exists and is not empty; use --force to overwrite or --out for another");
  io::make_dir(out);
  io::write_text(out + "/config.toml", to_toml(c));
  if (c.run.scenario == "collapse") return run_collapse(c, out, a);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = scenario::run_validation(c.run.scenario, c, false, [](const std::string& s) { log::info(s); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_case_tables(out, r);
  auto j = case_json(r);
  j["scenario"] = c.run.scenario;
  j["wall_seconds"] = wall;
  io::write_text(out + "/summary.json", j.dump(2) + "\n");
  for (const auto& n : r.notes) log::info(n);
  std::printf("%s: %s in %.1f s; run directory %s (config.toml, summary.json", c.run.scenario.c_str(),
              r.pass ? "done" : "done, checks FAILED", wall, out.c_str());
  for (const auto& t : r.tables) std::printf(", %s", t.file.c_str());
  std::printf(")\n");
  return r.pass ? 0 : int(Exit::check_failed);
}

}  // namespace runout::app
