// `runout gui CONFIG`: the desktop window. One GLFW window (OpenGL 3.3 core; GL entry
// points from glfwGetProcAddress, libGL is loaded by GLFW itself and never linked), Dear
// ImGui for the controls (ImGui's GLFW input backend, our own GL backend), one frame
// renderer per panel, and one solver thread per run (gui_lane.hpp). The window thread only
// reads published snapshots.
// GLFW without its GL header: the GL types come from glcorearb.h (render/gl.hpp)
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/gui_backend.hpp"
#include "app/gui_lane.hpp"
#include "app/gui_panels.hpp"
#include "app/gui_replay.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "scenario/observe.hpp"
#include "core/log.hpp"
#include "render/context_glfw.hpp"
#include "render/frames.hpp"
#include "render/gl.hpp"
#include "render/renderer.hpp"
#include "scenario/collapse.hpp"
#include "scenario/submerged.hpp"
#include "scenario/spec.hpp"
#include "scenario/tank.hpp"
#include "setup/column.hpp"

namespace runout::app {
namespace {

namespace fs = std::filesystem;

constexpr int kWindowW = 1600, kWindowH = 900;
constexpr float kSidebarW = 400.0f;

// the runs of a setup: the config with the edited slope and area (aspect ratio kept), as a
// dry and/or a submerged run; two lanes share the 2 cores, one thread each
std::vector<std::pair<std::string, Config>> lane_configs(const Config& base, const RunSetup& s) {
  // values the sidebar left alone stay exactly the config's (same deposit cache key)
  const double area_m2 = scenario::compile(base).area_m2;
  Config c = s.area_cm2 != float(area_m2 * 1e4) ? scenario::with_column_area(base, double(s.area_cm2) * 1e-4) : base;
  if (s.slope_deg != float(base.bed.slope_deg)) c.bed.slope_deg = s.slope_deg;
  std::vector<std::pair<std::string, Config>> out;
  if (s.view != View::submerged) {
    Config d = c;
    d.fluid.enabled = false;
    out.emplace_back("dry", d);
  }
  if (s.view != View::dry) {
    Config w = c;
    w.fluid.enabled = true;
    out.emplace_back("submerged", w);
  }
  for (auto& [name, cfg] : out) {
    // side by side, one OpenMP thread per run: with the window and llvmpipe on the same 2
    // cores, a 2-thread team that sleeps at its barriers ran ~6x slower here (0.22 against
    // 1.26 tau_c in 30 s); the dry run mostly waits for the submerged one (lockstep)
    if (out.size() > 1) cfg.run.threads = 1;
    check_config(cfg);
    scenario::check_collapse_config(cfg);
  }
  return out;
}

// the first free "<stem>-NNN<ext>" in the working directory
fs::path free_name(const std::string& stem, const std::string& ext) {
  for (int k = 1;; ++k) {
    char b[32];
    std::snprintf(b, sizeof b, "-%03d", k);
    fs::path p = stem + b + ext;
    if (!fs::exists(p)) return p;
  }
}

// one panel: a run's latest snapshot drawn by its own renderer into the window
struct Panel {
  std::unique_ptr<render::Renderer> renderer;
  snapshot::SnapshotPtr shown;
  std::uint64_t seen = 0;
  bool dirty = true;
  // before the run's first frame: its deposit as it falls
  std::uint64_t preview_seen = 0;
  bool previewing = false;
  std::string preview_title;
};

// The panels right of the sidebar, one a run, stacked: each shows its run's latest snapshot
// (in lockstep, the frame asked for) drawn by its own renderer, redrawn only when the
// snapshot, the panel's size or the options changed; before a run's first frame, its
// deposit falling and what the run is doing. Side by side, the dry panel is drawn on the
// submerged run's domain (common()), so both share a scale and L_i.
class PanelStack {
 public:
  void add() { panels_.emplace_back(); }
  void clear() {
    panels_.clear();
    common_.reset();
  }
  std::size_t size() const { return panels_.size(); }
  const std::optional<snapshot::Extent>& common() const { return common_; }
  void set_common(const snapshot::Extent& e) { common_ = e; }
  void mark_dirty() {
    for (auto& p : panels_) p.dirty = true;
  }
  // what panel k shows (null before its run's first frame)
  const snapshot::SnapshotPtr& shown(std::size_t k) const { return panels_[k].shown; }

  // take the lanes' new snapshots (in_step: every panel the slowest running lane's frame)
  // and draw what changed with `opt`; infos[k].latest follows. True when any panel drew.
  bool draw(render::GlfwContext& ctx, const std::vector<std::unique_ptr<Lane>>& lanes, bool in_step,
            const render::RenderOptions& opt, std::vector<LaneInfo>& infos, int fw, int fh) {
    bool drew = false;
    std::uint64_t slowest = std::numeric_limits<std::uint64_t>::max();
    if (in_step)
      for (const auto& l : lanes)
        if (!l->ended()) slowest = std::min(slowest, l->frames());
    for (std::size_t k = 0; k < panels_.size(); ++k) {
      Panel& p = panels_[k];
      std::optional<snapshot::SnapshotPtr> s;
      if (in_step) {
        const std::uint64_t want = std::min(slowest, lanes[k]->frames());
        if (want > 0 && want != p.seen && (s = lanes[k]->frame(want))) p.seen = want;
      } else {
        s = lanes[k]->take_newer(p.seen);
      }
      if (s) {
        p.shown = *s;
        // side by side, the dry panel shows the submerged run's domain (same scale, same L_i)
        if (common_ && !p.shown->submerged) {
          auto c = std::make_shared<snapshot::Snapshot>(*p.shown);  // grains only: a small copy
          c->domain = *common_;
          p.shown = std::move(c);
        }
        p.dirty = true;
        infos[k].latest = p.shown;
      }
      const Rect r = rect(k, fw, fh);
      if (!p.renderer || p.renderer->width() != r.w || p.renderer->height() != r.h) {
        p.renderer = std::make_unique<render::Renderer>(ctx, r.w, r.h);
        p.dirty = true;
      }
      if (p.dirty && p.shown) {
        p.renderer->draw(*p.shown, opt);
        p.dirty = false;
        p.previewing = false;
        drew = true;
      }
      // before its first frame a run shows its deposit falling (when it is made, not read
      // from the cache) and says what it is doing
      if (!p.shown) {
        if (auto v = lanes[k]->preview(p.preview_seen)) {
          render::RenderOptions o = opt;
          o.overlays = false;
          o.field = render::Field::none;
          p.renderer->draw(**v, o);
          p.previewing = true;
          p.preview_title = (*v)->title;
          drew = true;
        }
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        std::string line = infos[k].name + ": " + infos[k].phase + " - " + infos[k].status;
        if (p.previewing) line = infos[k].name + ": making the deposit (" + p.preview_title + ")";
        const ImVec2 at(float(r.x) + 20.0f, float(r.y) + 20.0f);
        const ImVec2 size = ImGui::CalcTextSize(line.c_str());
        dl->AddRectFilled(ImVec2(at.x - 6, at.y - 4), ImVec2(at.x + size.x + 6, at.y + size.y + 4), IM_COL32(20, 20, 24, 220));
        dl->AddText(at, IM_COL32(230, 230, 230, 255), line.c_str());
      }
    }
    return drew;
  }

  // the panels' frames into the window's back buffer (fw x fh)
  void present(int fw, int fh) const {
    for (std::size_t k = 0; k < panels_.size(); ++k) {
      const Rect r = rect(k, fw, fh);
      if (panels_[k].renderer && (panels_[k].shown || panels_[k].previewing))
        panels_[k].renderer->present_rect(r.x, fh - r.y - r.h, r.w, r.h);
    }
  }

 private:
  struct Rect {
    int x, y, w, h;  // window pixels, y down
  };
  Rect rect(std::size_t k, int fw, int fh) const {
    const int x0 = int(kSidebarW), n = int(std::max<std::size_t>(1, panels_.size()));
    const int h = fh / n;
    return {x0, int(k) * h, std::max(16, fw - x0), std::max(16, h)};
  }

  std::vector<Panel> panels_;
  std::optional<snapshot::Extent> common_;
};

// Recording the window: one PNG of the whole window per new frame of the runs, into a folder
// made with its first PNG; the first is the window as it is (paused or not), so a recording is
// never an empty folder. start() and stop() return the line the sidebar shows.
class WindowRecording {
 public:
  bool active() const { return pool_ != nullptr; }

  std::string start() {
    dir_ = free_name("runout-recording", "");
    pool_ = std::make_unique<render::PngPool>(1, 4);
    frames_ = 0;
    now_ = true;
    return "recording into " + dir_.string() + "/ (a frame per new frame of the runs)";
  }

  std::string stop() {
    std::string said;
    try {
      pool_->finish();
      said = frames_ == 0 ? std::string("nothing recorded")
                          : "recorded " + std::to_string(frames_) + " frames into " + dir_.string() + "/";
    } catch (const Error& e) {
      said = std::string("recording failed: ") + e.what();
    }
    pool_.reset();
    return said;
  }

  // after a window frame: `drew` says whether the runs drew anything new; grab() reads the window
  void frame(bool drew, const std::function<render::Image()>& grab) {
    if (!pool_ || (!drew && !now_)) return;
    now_ = false;
    if (frames_ == 0) fs::create_directories(dir_);
    char b[32];
    std::snprintf(b, sizeof b, "window_%06ld.png", frames_++);
    pool_->submit(dir_ / b, grab());
  }

 private:
  std::unique_ptr<render::PngPool> pool_;
  fs::path dir_;
  long frames_ = 0;
  bool now_ = false;  // record the next window frame even if the runs drew nothing new
};

class Window {
 public:
  Window(const GuiArgs& a, Config base, View view)
      : args_(a), base_(std::move(base)), ctx_(kWindowW, kWindowH, "runout gui: " + fs::path(a.config).stem().string()) {
    init_ui();
    // the setup the sidebar edits starts from the config
    g_.edit.slope_deg = float(base_.bed.slope_deg);
    g_.edit.area_cm2 = float(scenario::compile(base_).area_m2 * 1e4);
    g_.edit.view = view;
    g_.area_min_cm2 = std::max(0.5f, 0.25f * g_.edit.area_cm2);
    g_.area_max_cm2 = 4.0f * g_.edit.area_cm2;
    start(g_.edit);
  }

  // a replay of the runs `replays` holds, synchronized in t/tau_c
  Window(const GuiArgs& a, std::vector<std::unique_ptr<ReplayLane>> replays)
      : args_(a), base_(replays.front()->config()), ctx_(kWindowW, kWindowH, "runout gui: " + replays.front()->dir()) {
    init_ui();
    g_.replay = true;
    g_.speed = 0.5f;
    for (auto& r : replays) {
      replays_.push_back(r.get());
      lanes_.push_back(std::move(r));
      panels_.add();
    }
    g_.replay_t = float(std::max(0.0, a.seek));
    g_.paused = a.seek >= 0;  // a time asked for: shown, not played past
    update_replay(0.0);
  }

  void init_ui() {
    gl_ = render::load_gl(ctx_.loader());
    glfwSwapInterval(0);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // nothing written next to the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOther(ctx_.window(), true);
    ui_ = std::make_unique<UiBackend>(ctx_.loader());
    g_.opt.field = !args_.field.empty()          ? render::parse_field(args_.field)
                   : base_.output.fields.empty() ? render::Field::vorticity
                                                 : render::parse_field(base_.output.fields.front());
    g_.opt.view = base_.output.view == runout::View::bed ? render::View::bed : render::View::world;
    g_.opt.grain_opacity = float(base_.output.grain_opacity);
    g_.opt.text_scale = float(base_.output.text_scale);
    g_.opt.front_inset = base_.output.front_inset;
  }

  ~Window() {
    for (auto& l : lanes_) l->cancel();
    for (auto& l : retiring_) l->cancel();
    lanes_.clear();  // join the solver threads before the GL objects go
    retiring_.clear();
    panels_.clear();
    ui_.reset();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }

  int loop() {
    const auto t0 = std::chrono::steady_clock::now();
    auto last = t0;
    long frames = 0;
    bool exit_now = false;
    while (!ctx_.should_close() && !exit_now) {
      // 30 frames per second at most, and none while nothing happens (input and new
      // snapshots wake the window): the solvers need the cores more than the window;
      // automation (--exit-after-frames) keeps the steady 30
      const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count();
      if (since < 1.0 / 30.0) std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / 30.0 - since));
      if (args_.exit_after_frames > 0 || busy_frames_ > 0) glfwPollEvents();
      else glfwWaitEventsTimeout(0.5);
      busy_frames_ = std::max(0, busy_frames_ - 1);
      const double wall_dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - last).count();
      last = std::chrono::steady_clock::now();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();

      // what the runs published, then the sidebar
      std::vector<LaneInfo> infos = lane_infos();
      const render::RenderOptions before = g_.opt;
      g_.frames = frames;
      g_.fps = ImGui::GetIO().Framerate;
      int fw = 0, fh = 0;
      ctx_.framebuffer_size(fw, fh);
      draw_sidebar(g_, infos, kSidebarW, float(fh));
      if (const char* script = std::getenv("RUNOUT_GUI_SCRIPT")) apply_gui_script(g_, frames, script);
      apply_controls();
      if (!replays_.empty()) update_replay(wall_dt);
      infos = lane_infos();  // a restart may have replaced the runs
      if (before != g_.opt)
        panels_.mark_dirty();

      // panels: stacked in the area right of the sidebar, redrawn only when needed
      const bool drew = draw_panels(infos, fw, fh);
      // keep drawing a few frames after any input or new frame (ImGui settles its widgets)
      if (drew || ImGui::IsAnyItemActive() || ImGui::GetIO().MouseDelta.x != 0.0f || ImGui::GetIO().MouseDelta.y != 0.0f)
        busy_frames_ = 3;
      ImGui::Render();
      gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
      gl_.Viewport(0, 0, fw, fh);
      gl_.Disable(GL_SCISSOR_TEST);
      gl_.ClearColor(0.08f, 0.08f, 0.09f, 1.0f);
      gl_.Clear(GL_COLOR_BUFFER_BIT);
      panels_.present(fw, fh);
      ui_->render(ImGui::GetDrawData(), fw, fh);

      // captures read the finished back buffer
      ++frames;
      exit_now = args_.exit_after_frames > 0 && frames >= args_.exit_after_frames;
      if (g_.screenshot_requested) {
        g_.screenshot_requested = false;
        const fs::path p = free_name("runout-screenshot", ".png");
        render::write_png(p, grab(fw, fh));
        g_.message = "screenshot: " + p.string();
      }
      if (exit_now && !args_.screenshot.empty()) screenshot(fw, fh);
      record(drew, fw, fh);
      ctx_.swap_buffers();
    }
    if (!exit_now && !args_.screenshot.empty()) log::warn("--screenshot: the window was closed before its last frame");
    if (recording_.active()) stop_recording();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("gui: %ld window frames in %.1f s (%.1f fps)", frames, wall, double(frames) / wall);
    for (const auto& l : lanes_) {
      std::vector<float> t, r;
      l->series(t, r);
      std::printf("; %s: %llu snapshots", l->name().c_str(), static_cast<unsigned long long>(l->frames()));
      if (!r.empty()) std::printf(", t = %.2f tau_c, (L_f - L_i)/L_i = %.3f", t.back(), r.back());
    }
    // what the panels showed last (in lockstep, the same t/tau_c)
    for (std::size_t k = 0; k < panels_.size() && k < lanes_.size(); ++k)
      if (const snapshot::SnapshotPtr& shown = panels_.shown(k))
        std::printf("; %s shown at t = %.3f tau_c", lanes_[k]->name().c_str(), shown->t_tau);
    std::printf("\n");
    return 0;
  }

 private:
  // the replay's clock moved on (gui_replay.hpp); side by side, the dry panel shows the
  // submerged run's domain (same scale, same L_i)
  void update_replay(double wall_dt) {
    busy_frames_ = std::max(busy_frames_, advance_replay(g_, replays_, wall_dt));
    if (!panels_.common() && replays_.size() > 1)
      for (ReplayLane* r : replays_)
        if (r->config().fluid.enabled) {
          std::uint64_t seen = 0;  // (a look at the newest, which the panel still takes)
          if (const auto s = r->take_newer(seen)) panels_.set_common((*s)->domain);
          break;
        }
  }

  void start(const RunSetup& s) {
    std::vector<std::pair<std::string, Config>> cfgs;
    try {
      cfgs = lane_configs(base_, s);
    } catch (const Error& e) {
      g_.message = std::string("cannot restart: ") + e.what();
      return;
    }
    // the old runs stop at their next snapshot or progress report; they are joined once
    // ended (reap()), so the window never waits for them
    for (auto& l : lanes_) {
      l->cancel();
      retiring_.push_back(std::move(l));
    }
    lanes_.clear();
    panels_.clear();
    // the new runs pace each other (lockstep) and nobody else
    controls_ = std::make_shared<LaneControls>();
    controls_->wake = [] { glfwPostEmptyEvent(); };  // a new frame wakes the window
    controls_->paused = g_.paused;
    controls_->speed = g_.limit_speed ? double(g_.speed) : 0.0;
    if (cfgs.size() > 1) {
      const Config& w = cfgs.back().second;
      const scenario::Tank t = scenario::compile(w).tank;  // (the submerged run's lattice spans it)
      panels_.set_common(snapshot::Extent{0.0, 0.0, t.length_si, t.height_si});
    }
    for (auto& [name, cfg] : cfgs) {
      lanes_.push_back(std::make_unique<SolverLane>(cfg, name, controls_));
      panels_.add();
    }
    g_.active = s;
  }

  std::vector<LaneInfo> lane_infos() const {
    std::vector<LaneInfo> out;
    for (std::size_t k = 0; k < lanes_.size(); ++k) {
      const Lane& l = *lanes_[k];
      LaneInfo i;
      i.name = l.name();
      i.phase = phase_name(l.phase());
      i.status = l.status();
      l.series(i.t_tau, i.runout);
      i.rate = l.rate();
      i.latest = panels_.shown(k);
      i.metrics = scenario::metrics_params(l.config());
      out.push_back(std::move(i));
    }
    return out;
  }

  void apply_controls() {
    {
      std::lock_guard lock(controls_->m);
      controls_->paused = g_.paused;
      controls_->speed = g_.limit_speed ? double(g_.speed) : 0.0;
    }
    controls_->cv.notify_all();
    // join the cancelled runs that have ended
    std::erase_if(retiring_, [](const std::unique_ptr<Lane>& l) { return l->ended(); });
    if (g_.step_requested && replays_.empty()) {
      g_.step_requested = false;
      for (auto& l : lanes_) l->step();
    }
    if (g_.restart_requested && replays_.empty()) {
      g_.restart_requested = false;
      start(g_.edit);
    }
    if (g_.recording_toggled) {
      g_.recording_toggled = false;
      if (recording_.active()) stop_recording();
      else start_recording();
    }
  }

  // take new snapshots; redraw a panel's frame when its snapshot, size or options changed.
  // Live lanes in lockstep are shown at the same frame: the slowest running lane's (a lane
  // that has ended shows its last), so both panels give the same t/tau_c
  bool draw_panels(std::vector<LaneInfo>& infos, int fw, int fh) {
    bool in_step = false;
    if (replays_.empty() && lanes_.size() > 1) {
      std::lock_guard lock(controls_->m);
      in_step = controls_->lockstep;
    }
    return panels_.draw(ctx_, lanes_, in_step, g_.opt, infos, fw, fh);
  }

  // the back buffer, top row first
  render::Image grab(int fw, int fh) {
    render::Image im(fw, fh);
    std::vector<std::uint8_t> rows(im.rgb.size());
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    gl_.ReadBuffer(GL_BACK);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.ReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    const std::size_t row = std::size_t(fw) * 3;
    for (int y = 0; y < fh; ++y) std::copy_n(rows.data() + std::size_t(fh - 1 - y) * row, row, im.rgb.data() + std::size_t(y) * row);
    return im;
  }

  void screenshot(int fw, int fh) {
    render::write_png(args_.screenshot, grab(fw, fh));
    log::info("gui: screenshot " + args_.screenshot + " (" + std::to_string(fw) + "x" + std::to_string(fh) + ")");
  }

  void start_recording() {
    g_.message = recording_.start();
    g_.recording = true;
  }

  void stop_recording() {
    g_.message = recording_.stop();
    g_.recording = false;
  }

  void record(bool drew, int fw, int fh) {
    recording_.frame(drew, [&] { return grab(fw, fh); });
  }

  const GuiArgs& args_;
  Config base_;
  render::GlfwContext ctx_;
  render::Gl gl_;
  std::unique_ptr<UiBackend> ui_;
  GuiState g_;
  std::shared_ptr<LaneControls> controls_ = std::make_shared<LaneControls>();
  std::vector<std::unique_ptr<Lane>> lanes_;
  std::vector<std::unique_ptr<Lane>> retiring_;  // cancelled, not yet ended
  std::vector<ReplayLane*> replays_;             // the lanes, in a replay
  PanelStack panels_;
  WindowRecording recording_;
  int busy_frames_ = 3;  // frames to draw before waiting for events again
};

// this GLFW talks to X11 only: say so before it fails with its own words
void require_display() {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw io_error("runout gui needs an X display (DISPLAY is not set); run it under `xvfb-run -a` for a virtual "
                   "one; `runout run` needs no display");
}

void check_screenshot_dir(const GuiArgs& a) {
  if (!a.screenshot.empty()) {
    const fs::path dir = fs::path(a.screenshot).parent_path();
    if (!dir.empty() && !fs::is_directory(dir)) throw io_error("--screenshot: folder '" + dir.string() + "' does not exist");
  }
}

// `runout gui RUN_DIR [RUN_DIR ...]`: the runs checked (exit 4 naming the file) before the window opens
int replay(const GuiArgs& a) {
  if (!a.sets.empty() || !a.view.empty())
    throw config_error("runout gui " + a.inputs.front() + ": --set and --view are for a live run from a config; a replay "
                       "shows what the run saved");
  auto runs = open_replays(a.inputs);
  check_screenshot_dir(a);
  require_display();
  Window w(a, std::move(runs));
  return w.loop();
}

}  // namespace

int cmd_gui(const GuiArgs& in) {
  // run directories (or run.h5 files) to replay, or one config to run live
  const fs::path first = in.inputs.front();
  const bool live = in.inputs.size() == 1 && (first.extension() == ".toml" ||
                                              (fs::is_regular_file(first) && first.extension() != ".h5"));
  if (!live) return replay(in);
  GuiArgs a = in;
  a.config = in.inputs.front();
  if (!fs::is_regular_file(a.config))
    throw io_error("runout gui: config file '" + a.config + "' does not exist (or give run directories to replay)");
  if (a.seek >= 0) throw config_error("--seek is for a replay (runout gui RUN_DIR); a live run starts at t = 0");
  // solver threads sleep at OpenMP barriers rather than spin: the window needs a core too
  // (read when OpenMP starts, which has not happened yet)
  setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
  // the config and the runs it gives are checked before any window opens (exit 2)
  Config base = load_config(a.config, a.sets);
  if (base.run.scenario != Scenario::collapse)
    throw config_error("runout gui shows a collapse: config key run.scenario is \"" + std::string(name(base.run.scenario)) +
                       "\"; allowed: \"collapse\"");
  View view = base.fluid.enabled ? View::both : View::dry;
  if (a.view == "dry") view = View::dry;
  else if (a.view == "submerged") view = View::submerged;
  else if (a.view == "both") view = View::both;
  for (const auto& f : base.output.fields) render::parse_field(f);
  {
    RunSetup s;
    s.slope_deg = float(base.bed.slope_deg);
    s.area_cm2 = float(scenario::compile(base).area_m2 * 1e4);
    s.view = view;
    lane_configs(base, s);
  }
  check_screenshot_dir(a);
  require_display();
  Window w(a, std::move(base), view);
  return w.loop();
}

}  // namespace runout::app
