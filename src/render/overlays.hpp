// The overlays of a frame, drawn into an ImGui draw list in pixels (no GL here): the header
// (title, clock, slope, runout), the markers across the domain (L_f, L_i, the head's lift-off
// and hydroplaning), the frame, the scale bar, the colorbar, the Froude gauge, the fluid's
// velocity arrows and the front inset. The renderer makes one for each frame it draws and
// hands its draw list to GL.
#pragma once
#include <imgui.h>

#include <array>
#include <string>
#include <utility>

#include "render/renderer.hpp"
#include "render/style.hpp"

namespace runout::render {

inline ImU32 rgba(int r, int g, int b, int a = 255) { return IM_COL32(r, g, b, a); }
inline ImU32 rgba(const Rgb& c, int a = 255) { return IM_COL32(c[0], c[1], c[2], a); }

// the domain's corners in pixels, counter-clockwise from the bed's start
std::array<ImVec2, 4> domain_corners(const snapshot::Snapshot& s, const Layout& l);

class Overlays {
 public:
  // draws into `dl` with `font` at `font_px` on a frame of w x h pixels
  Overlays(ImDrawList& dl, ImFont* font, float font_px, int w, int h) : dl(dl), font(font), font_px(font_px), w(w), h(h) {}

  // the fluid's velocity as arrows on a grid of 48 columns over the domain
  void add_arrows(const snapshot::Snapshot& s, const Layout& l);
  // the header, the markers, the frame, the scale bar, the colorbar and the Froude gauge
  void add_overlays(const snapshot::Snapshot& s, const RenderOptions& opt, const Layout& l, ValueRange range);
  // the front inset's frame and what it shows
  void add_inset(const snapshot::Snapshot& s, const Layout& l, const FrontInset& in);

 private:
  ImDrawList& dl;
  ImFont* font;
  float font_px;
  int w, h;

  void add_arrows(const snapshot::Snapshot& s, const Layout& l, const snapshot::Extent& region, int cols);
  float text_width(float size, const std::string& t) const;
  void text(float size, ImVec2 pos, ImU32 col, const std::string& t, float align_x = 0.0f);
  ImVec2 gap_band(const snapshot::Snapshot& s, const Layout& l, int alpha);
  float margin() const;
  float line_width() const;
  void add_header(const snapshot::Snapshot& s, const Layout& l);
  void add_markers(const snapshot::Snapshot& s, const Layout& l);
  void add_frame(const snapshot::Snapshot& s, const Layout& l);
  std::pair<float, float> add_scale_bar(const snapshot::Snapshot& s, const Layout& l);
  float add_colorbar(const RenderOptions& opt, const Layout& l, ValueRange range);
  void add_froude_gauge(const snapshot::Snapshot& s, const Layout& l, float left, float right, float row_x0);
};

}  // namespace runout::render
