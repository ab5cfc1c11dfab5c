// `runout render RUN_DIR_OR_H5`: frames and videos made again from the snapshots a run saved
// in run.h5, with other fields, another colour range or another size.
#include <cstdio>
#include <filesystem>
#include <regex>

#include "app/commands.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "io/h5.hpp"
#include "io/run_file.hpp"
#include "render/recorder.hpp"
#include "render/style.hpp"
#include "snapshot/channels.hpp"

namespace runout::app {

int cmd_render(const RenderArgs& a) {
  namespace fs = std::filesystem;
  const fs::path in = fs::is_directory(a.run) ? fs::path(a.run) / "run.h5" : fs::path(a.run);
  if (!fs::exists(in)) throw io_error("no run file '" + in.string() + "' (runs write run.h5 unless output.h5 = false)");
  io::H5File file = io::H5File::open(in.string(), false);
  const auto frames = io::frame_names(file);
  if (frames.empty()) throw io_error("run file '" + in.string() + "' holds no frames");

  // what to draw: --field, else the run's own output.fields
  render::RecorderOptions ro;
  ro.fields.clear();
  std::vector<std::string> names = a.fields;
  const Config run_config = parse_config(file.read_text("/config"), in.string() + ":/config");
  if (names.empty()) names = run_config.output.fields;
  const bool bed = a.view.empty() ? run_config.output.view == View::bed : a.view == "bed";
  ro.style.view = bed ? render::View::bed : render::View::world;
  for (const auto& f : names) ro.fields.push_back(render::parse_field(f));
  if (!a.range.empty()) {
    static const std::regex re(R"(\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*)");
    std::smatch m;
    float lo = 0, hi = 0;
    bool ok = std::regex_match(a.range, m, re);
    if (ok) {
      try {
        lo = std::stof(m[1]);
        hi = std::stof(m[2]);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || !(lo < hi))
      throw config_error("--range '" + a.range + "': expected LO:HI with LO < HI, e.g. --range -0.5:0.5");
    ro.style.range = render::ValueRange{lo, hi};
  }
  ro.width = a.width;
  ro.height = a.height;
  ro.png = !a.video || a.frames;
  ro.video = a.video;
  const fs::path out = a.out.empty() ? in.parent_path() / "render" : fs::path(a.out);
  ro.out_dir = out;
  snapshot::BoundedQueue<snapshot::SnapshotPtr> queue(4);
  render::FrameRecorder recorder(ro, queue);  // checks ffmpeg and the output folder now
  for (const auto& name : frames) {
    auto s = std::make_shared<const snapshot::Snapshot>(io::read_frame(file, name));
    if (!queue.push(std::move(s))) break;  // the recorder failed: join() says why
  }
  queue.close();
  recorder.join();
  std::printf("render: %ld snapshots from %s drawn into %s (%s%s)\n", recorder.frames(), in.string().c_str(),
              out.string().c_str(), ro.png ? "frames/<field>_NNNNNN.png" : "", ro.video ? (ro.png ? ", <field>.mp4" : "<field>.mp4") : "");
  return 0;
}

}  // namespace runout::app
