#include "app/gui_panels.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

#include "analysis/metrics.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "render/style.hpp"

namespace runout::app {

const char* view_name(View v) {
  switch (v) {
    case View::both: return "dry and submerged";
    case View::dry: return "dry only";
    case View::submerged: return "submerged only";
  }
  return "?";
}

namespace {

const ImVec4 kLaneColour[2] = {ImVec4(0.95f, 0.75f, 0.30f, 1.0f), ImVec4(0.35f, 0.70f, 1.00f, 1.0f)};

ImVec4 lane_colour(const std::string& name) { return name.rfind("dry", 0) == 0 ? kLaneColour[0] : kLaneColour[1]; }

// play/pause, step, speed
void run_section(GuiState& g, const std::vector<LaneInfo>& lanes) {
  if (g.replay) {
    // the timeline: every panel shows its run's frame at this t/tau_c
    ImGui::SliderFloat("t/tau_c", &g.replay_t, 0.0f, std::max(g.replay_end, 1e-3f), "%.2f");
  }
  if (ImGui::Button(g.paused ? "Play" : "Pause", ImVec2(80, 0))) g.paused = !g.paused;
  ImGui::SameLine();
  if (!g.paused) ImGui::BeginDisabled();
  if (ImGui::Button("Step", ImVec2(80, 0))) g.step_requested = true;
  if (!g.paused) ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextUnformatted(g.paused ? "paused" : g.replay ? "playing" : "running");
  if (!g.replay) ImGui::Checkbox("limit speed", &g.limit_speed);
  const bool limited = g.limit_speed || g.replay;
  if (!limited) ImGui::BeginDisabled();
  ImGui::SliderFloat("t/tau_c per s", &g.speed, 0.02f, 2.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
  if (!limited) ImGui::EndDisabled();
  for (const auto& l : lanes) {
    ImGui::TextColored(lane_colour(l.name), "%-9s", l.name.c_str());
    ImGui::SameLine();
    if (l.latest)
      ImGui::Text("%s, t = %.2f tau_c, %.2f tau_c/s", l.phase.c_str(), l.latest->t_tau, l.rate);
    else
      ImGui::Text("%s", l.phase.c_str());
    // (a replay's: its directory, its frames, whether it is still being written, and a frame
    // it could not read)
    if (!l.latest || l.phase == "failed" || l.phase == "replay") ImGui::TextWrapped("  %s", l.status.c_str());
    if (l.latest) {
      // the live densimetric Froude number (submerged) and basal gap of the front (both lanes;
      // docs/metrics.md), once per snapshot
      struct Live {
        const snapshot::Snapshot* seen = nullptr;
        std::optional<analysis::Froude> fr;
        std::optional<analysis::FrontLift> lift;
      };
      static std::map<std::string, Live> cache;
      Live& live = cache[l.name];
      const analysis::MetricsParams& mp = l.metrics;
      if (live.seen != l.latest.get()) {
        snapshot::Snapshot s = *l.latest;
        if (s.front > 0) s.runout = s.front;  // the front region follows the front now
        live.fr = analysis::froude(s, mp);
        live.lift = analysis::front_lift(s, mp);
        live.seen = l.latest.get();
      }
      if (l.latest->submerged) {
        if (live.fr)
          ImGui::Text("  front: Fr_d = %s%s (U = %s m/s, H = %s mm)", fmt3(live.fr->densimetric).c_str(),
                      live.fr->densimetric > mp.froude_threshold ? ", hydroplaning" : "", fmt3(live.fr->velocity).c_str(),
                      fmt3(live.fr->thickness * 1e3).c_str());
        else
          ImGui::TextUnformatted("  front: Fr_d -");
      }
      if (live.lift)
        ImGui::Text("  head: basal gap %s d, %.0f%% off the bed%s", fmt3(live.lift->gap).c_str(), 100.0 * live.lift->off_bed,
                    live.lift->off_bed > mp.lift_off_fraction ? ", lifted off" : "");
      else
        ImGui::TextUnformatted("  head: basal gap -");
    }
  }
}

// field, colour range, layers
void display_section(GuiState& g, const std::vector<LaneInfo>& lanes) {
  static const char* fields[] = {"vorticity", "pore_pressure", "pressure", "speed", "solid", "none"};
  static const render::Field values[] = {render::Field::vorticity, render::Field::pore_pressure, render::Field::pressure,
                                         render::Field::speed, render::Field::solid, render::Field::none};
  int cur = int(std::find(std::begin(values), std::end(values), g.opt.field) - std::begin(values));
  if (ImGui::Combo("field", &cur, fields, IM_ARRAYSIZE(fields))) g.opt.field = values[cur];
  // a snapshot that carries fluid fields, for the automatic range
  snapshot::SnapshotPtr fluid;
  for (const auto& l : lanes)
    if (l.latest && !l.latest->field.vorticity.empty()) fluid = l.latest;
  // what the box means for this field: the averaged pore pressure keeps the run's own range
  // (output.pore_pressure_range) and the solid fraction 0-1; the others follow the data's
  // 99th percentile. While it is on, the range below shows what is drawn.
  const bool own = fluid ? render::fixed_range(*fluid, g.opt.field)
                         : g.opt.field == render::Field::solid || g.opt.field == render::Field::none;
  const char* what = own ? "the field's own colour range###auto" : "auto colour range (99th percentile)###auto";
  const render::ValueRange now = fluid ? render::auto_range(*fluid, g.opt.field) : render::ValueRange{-1.0f, 1.0f};
  if (ImGui::Checkbox(what, &g.auto_range) && !g.auto_range) {
    // start the fixed range from what the automatic one shows now
    g.range_lo = now.lo;
    g.range_hi = now.hi;
  }
  if (g.auto_range) {
    g.range_lo = now.lo;
    g.range_hi = now.hi;
  }
  if (g.auto_range) ImGui::BeginDisabled();
  const float step = std::max(1e-4f, 0.005f * (g.range_hi - g.range_lo));
  ImGui::DragFloatRange2("range", &g.range_lo, &g.range_hi, step, 0.0f, 0.0f, "%.3g", "%.3g");
  if (g.auto_range) ImGui::EndDisabled();
  if (!g.auto_range && g.range_hi > g.range_lo) g.opt.range = render::ValueRange{g.range_lo, g.range_hi};
  else g.opt.range.reset();
  ImGui::Checkbox("grains", &g.opt.grains);
  ImGui::SameLine();
  ImGui::Checkbox("arrows", &g.opt.arrows);
  ImGui::SameLine();
  ImGui::Checkbox("overlays", &g.opt.overlays);
  ImGui::SliderFloat("grain opacity", &g.opt.grain_opacity, 0.0f, 1.0f, "%.2f");
  ImGui::SliderFloat("text size", &g.opt.text_scale, 0.5f, 4.0f, "%.2f");
  ImGui::Checkbox("the front magnified while it lifts off", &g.opt.front_inset);
  bool world = g.opt.view == render::View::world;
  if (ImGui::Checkbox("world view (bed tilted)", &world)) g.opt.view = world ? render::View::world : render::View::bed;
  bool by_speed = g.opt.grain_colour == render::GrainColour::speed;
  if (ImGui::Checkbox("grains coloured by speed (else by layer)", &by_speed))
    g.opt.grain_colour = by_speed ? render::GrainColour::speed : render::GrainColour::layer;
}

// slope, volume, dry/submerged; restart
void setup_section(GuiState& g) {
  ImGui::SliderFloat("slope, deg", &g.edit.slope_deg, 0.0f, 15.0f, "%.1f");
  ImGui::SliderFloat("area, cm^2", &g.edit.area_cm2, g.area_min_cm2, g.area_max_cm2, "%.1f");
  int v = int(g.edit.view);
  const char* views[] = {view_name(View::both), view_name(View::dry), view_name(View::submerged)};
  if (ImGui::Combo("runs", &v, views, 3)) g.edit.view = View(v);
  const bool changed = g.edit.slope_deg != g.active.slope_deg || g.edit.area_cm2 != g.active.area_cm2 ||
                       g.edit.view != g.active.view;
  if (ImGui::Button(changed ? "Restart with these" : "Restart", ImVec2(160, 0))) g.restart_requested = true;
  ImGui::SameLine();
  ImGui::TextDisabled("(deposit from the cache)");
  ImGui::Text("running: %.1f deg, %.1f cm^2, %s", g.active.slope_deg, g.active.area_cm2, view_name(g.active.view));
}

// the runout at t/tau_c `t` of a series (its last row at or before t; NaN before the first)
float runout_at(const std::vector<float>& t_tau, const std::vector<float>& runout, float t) {
  const std::size_t n = std::min(t_tau.size(), runout.size());
  float v = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < n && t_tau[k] <= t; ++k) v = runout[k];
  return v;
}

// normalized runout against t/tau_c, every run on one pair of axes; a replay's curves end at
// the timeline's time, which a vertical line marks, and the legend reads them there; a dot
// on the submerged curve where its front's Fr_d passed the threshold
void plot_section(const GuiState& g, const std::vector<LaneInfo>& lanes, float width) {
  float lo = 0.0f, hi = 0.5f, t_max = 0.0f;
  for (const auto& l : lanes) {
    for (float r : l.runout) {
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    if (!l.t_tau.empty()) t_max = std::max(t_max, l.t_tau.back());
  }
  if (g.replay) t_max = std::max(t_max, g.replay_end);
  if (!(t_max > 0.0f)) t_max = 1.0f;
  hi *= 1.1f;
  const float now = g.replay ? std::min(g.replay_t, t_max) : t_max;
  const ImVec2 size(width, 150.0f), p0 = ImGui::GetCursorScreenPos();
  ImGui::Dummy(size);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + size.x, p0.y + size.y), ImGui::GetColorU32(ImGuiCol_FrameBg));
  const float pad = 4.0f;
  const auto X = [&](float t) { return p0.x + pad + (size.x - 2 * pad) * t / t_max; };
  const auto Y = [&](float r) { return p0.y + size.y - pad - (size.y - 2 * pad) * (r - lo) / (hi - lo); };
  const ImU32 grey = ImGui::GetColorU32(ImVec4(0.6f, 0.6f, 0.6f, 0.6f));
  dl->AddLine(ImVec2(X(0), Y(0)), ImVec2(X(t_max), Y(0)), grey);
  for (const auto& l : lanes) {
    const ImU32 c = ImGui::GetColorU32(lane_colour(l.name));
    std::vector<ImVec2> pts;
    for (std::size_t k = 0; k < std::min(l.t_tau.size(), l.runout.size()) && l.t_tau[k] <= now; ++k)
      pts.emplace_back(X(l.t_tau[k]), Y(l.runout[k]));
    if (pts.size() >= 2) dl->AddPolyline(pts.data(), int(pts.size()), c, ImDrawFlags_None, 1.5f);
    if (l.latest && l.latest->submerged && std::isfinite(l.latest->hydroplaning_since) &&
        l.latest->hydroplaning_since <= now) {
      const float ts = float(l.latest->hydroplaning_since), r = runout_at(l.t_tau, l.runout, ts);
      if (std::isfinite(r)) {
        dl->AddCircleFilled(ImVec2(X(ts), Y(r)), 4.0f, ImGui::GetColorU32(ImVec4(1.0f, 0.55f, 0.1f, 1.0f)));
        dl->AddText(ImVec2(X(ts) + 6.0f, Y(r) - 16.0f), c, ("Fr_d > " + fmt3(l.latest->froude_threshold)).c_str());
      }
    }
  }
  if (g.replay) dl->AddLine(ImVec2(X(now), p0.y), ImVec2(X(now), p0.y + size.y), grey, 1.0f);
  ImGui::Text("(L_f - L_i)/L_i, %s to %s; t/tau_c 0 to %s", fmt3(lo).c_str(), fmt3(hi).c_str(), fmt3(t_max).c_str());
  for (const auto& l : lanes) {
    const float r = runout_at(l.t_tau, l.runout, now);
    if (!std::isfinite(r)) continue;
    ImGui::TextColored(lane_colour(l.name), "%s: %s", l.name.c_str(), fmt3(r).c_str());
    ImGui::SameLine();
  }
  ImGui::NewLine();
  // when the submerged front started to hydroplane (Fr_d past 0.4)
  for (const auto& l : lanes)
    if (l.latest && l.latest->submerged) {
      if (std::isfinite(l.latest->hydroplaning_since))
        ImGui::TextColored(lane_colour(l.name), "%s: Fr_d > %s from %s tau_c", l.name.c_str(),
                           fmt3(l.latest->froude_threshold).c_str(), fmt3(l.latest->hydroplaning_since).c_str());
      else
        ImGui::TextColored(lane_colour(l.name), "%s: Fr_d not past %s yet", l.name.c_str(),
                           fmt3(l.latest->froude_threshold).c_str());
    }
}

}  // namespace

void draw_sidebar(GuiState& g, const std::vector<LaneInfo>& lanes, float width, float height) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(width, height));
  ImGui::Begin("runout", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings);
  ImGui::PushItemWidth(width * 0.5f);
  ImGui::TextUnformatted("runout: granular column collapse");
  ImGui::Separator();
  if (ImGui::CollapsingHeader("Run", ImGuiTreeNodeFlags_DefaultOpen)) run_section(g, lanes);
  if (ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) display_section(g, lanes);
  if (!g.replay && ImGui::CollapsingHeader("Column and bed", ImGuiTreeNodeFlags_DefaultOpen)) setup_section(g);
  if (ImGui::CollapsingHeader("Runout", ImGuiTreeNodeFlags_DefaultOpen)) plot_section(g, lanes, width - 20.0f);
  if (ImGui::CollapsingHeader("Capture", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Button("Screenshot", ImVec2(120, 0))) g.screenshot_requested = true;
    ImGui::SameLine();
    if (ImGui::Button(g.recording ? "Stop recording" : "Record", ImVec2(140, 0))) g.recording_toggled = true;
  }
  ImGui::Separator();
  ImGui::Text("window: %.0f fps, frame %ld", g.fps, g.frames);
  if (!g.message.empty()) ImGui::TextWrapped("%s", g.message.c_str());
  ImGui::PopItemWidth();
  ImGui::End();
}

void apply_gui_script(GuiState& g, long frame, const std::string& all) {
  std::size_t at = 0;
  while (at < all.size()) {
    std::size_t end = all.find(';', at);
    if (end == std::string::npos) end = all.size();
    const std::string item = all.substr(at, end - at);
    at = end + 1;
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos || std::atol(item.c_str()) != frame) continue;
    const std::string act = item.substr(colon + 1);
    const auto value = [&](const char* key) { return act.rfind(key, 0) == 0 ? act.substr(std::strlen(key)) : std::string(); };
    if (act == "pause") g.paused = true;
    else if (act == "play") g.paused = false;
    else if (act == "step") g.step_requested = true;
    else if (act == "screenshot") g.screenshot_requested = true;
    else if (act == "record") g.recording_toggled = true;
    else if (act == "restart") g.restart_requested = true;
    else if (auto v = value("slope="); !v.empty()) g.edit.slope_deg = std::stof(v);
    else if (auto v2 = value("area="); !v2.empty()) g.edit.area_cm2 = std::stof(v2);
    else if (act == "view=dry") g.edit.view = View::dry;
    else if (act == "view=submerged") g.edit.view = View::submerged;
    else if (act == "view=both") g.edit.view = View::both;
    else log::warn("RUNOUT_GUI_SCRIPT: unknown action '" + act + "'");
    log::info("gui: frame " + std::to_string(frame) + ": " + act);
  }
}

}  // namespace runout::app
