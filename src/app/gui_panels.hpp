// The ImGui panels of the window (`runout gui`): the control sidebar (run, display, setup,
// capture) and the live runout plot. They only edit a GuiState; the window loop in
// cmd_gui.cpp acts on it. UI thread only.
#pragma once
#include <string>
#include <vector>

#include "analysis/metrics.hpp"
#include "render/renderer.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::app {

// Which runs the window shows: the teaching view (dry and submerged of the same column,
// one panel each) or one of them.
enum class View { both, dry, submerged };
const char* view_name(View v);

// What a restart builds the runs from.
struct RunSetup {
  float slope_deg = 0.0f;  // bed inclination, degrees
  float area_cm2 = 0.0f;   // column area L_i H_i, cm^2 (the aspect ratio is kept)
  View view = View::both;
};

// What the sidebar shows of one run.
struct LaneInfo {
  std::string name;      // "dry", "submerged"
  std::string phase;     // preparing, running, finished, failed, cancelled
  std::string status;    // last progress line or error
  std::vector<float> t_tau, runout;  // live series
  double rate = 0.0;     // t/tau_c per wall second
  snapshot::SnapshotPtr latest;      // may be null
  analysis::MetricsParams metrics;   // the lane's config's (live Froude number, lift-off)
};

struct GuiState {
  // display
  render::RenderOptions opt;
  bool auto_range = true;
  float range_lo = -1.0f, range_hi = 1.0f;
  // a replay (`runout gui RUN_DIR ...`): the timeline's time and end, t/tau_c
  bool replay = false;
  float replay_t = 0.0f, replay_end = 0.0f;
  // run control
  bool paused = false;
  bool limit_speed = false;
  float speed = 0.5f;  // t/tau_c per wall second when limited
  bool step_requested = false;
  // setup: edited, and the one running
  RunSetup edit, active;
  float area_min_cm2 = 1.0f, area_max_cm2 = 100.0f;
  bool restart_requested = false;
  // capture
  bool screenshot_requested = false;
  bool recording = false;
  bool recording_toggled = false;
  // status line and window figures
  std::string message;
  double fps = 0.0;
  long frames = 0;
};

// The sidebar at the window's left, `width` px wide, full height.
void draw_sidebar(GuiState& g, const std::vector<LaneInfo>& lanes, float width, float height);

// The test hook RUNOUT_GUI_SCRIPT="FRAME:ACTION;...": presses the sidebar's buttons at given
// window frames (ACTION: pause, play, step, screenshot, record, restart, slope=DEG,
// area=CM2, view=both|dry|submerged), so ctest can drive the window without a mouse; the
// actions of window frame `frame` in `script` applied to `g` (an unknown one is a warning)
void apply_gui_script(GuiState& g, long frame, const std::string& script);

}  // namespace runout::app
