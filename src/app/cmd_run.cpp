#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "io/files.hpp"
#include "scenario/validation.hpp"

namespace runout::app {

nlohmann::json case_json(const scenario::CaseResult& r);
void write_case_tables(const std::string& dir, const scenario::CaseResult& r);

int cmd_run(const RunArgs& a) {
  namespace fs = std::filesystem;
  Config c = load_config(a.config, a.sets);
  if (a.threads > 0) c.run.threads = a.threads;
  const std::string out = a.out.empty() ? "runs/" + fs::path(a.config).stem().string() : a.out;
  if (fs::exists(out) && !fs::is_empty(out) && !a.force)
    throw io_error("run directory '" + out + "' already exists and is not empty; use --force to overwrite or --out for another");
  io::make_dir(out);
  io::write_text(out + "/config.toml", to_toml(c));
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
