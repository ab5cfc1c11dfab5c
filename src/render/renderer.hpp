// The frame renderer: one snapshot in, one RGB image out, through OpenGL 3.3 core on any
// GlContext (OSMesa offscreen, or a window). It reads nothing but the snapshot.
//
// Layers, back to front: the field (a float texture through a colormap shader; style.hpp
// documents the colormaps and value ranges), the grains (instanced discs coloured by
// initial layer or by speed, with an orientation mark), optional fluid velocity arrows,
// and the overlays (title, time in s and t/tau_c, runout marker at L_f with L_i dashed,
// colorbar with units, scale bar). Overlays are ImGui draw lists (ImDrawList, no ImGui
// context, so renderers on several threads do not share state) drawn by our own small
// backend on the loaded GL functions, so they look the same offscreen and on screen.
//
// Everything is drawn into an offscreen framebuffer of exactly width x height pixels;
// read_back() returns it top row first. The domain keeps its aspect ratio (one scale
// for x and y), x to the right, y up.
#pragma once
#include <array>
#include <memory>
#include <optional>

#include "render/context.hpp"
#include "render/image.hpp"
#include "render/style.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::render {

enum class GrainColour { layer, speed };

// World: gravity straight down and the bed tilted by the snapshot's slope (the paper's
// Figure 1); bed: the snapshot's own frame, the bed level and gravity tilted.
enum class View { world, bed };

struct RenderOptions {
  Field field = Field::vorticity;           // background field (Field::none: plain)
  View view = View::world;
  std::optional<ValueRange> range;          // fixed colour range of the field (else auto_range)
  GrainColour grain_colour = GrainColour::layer;
  std::optional<ValueRange> grain_speed_range;  // m/s, for GrainColour::speed (else [0, 99th pct])
  bool grains = true;                       // draw the grains
  float grain_opacity = 1.0f;               // of the grains, 0-1 (below 1 the field shows through them)
  bool arrows = false;                      // fluid velocity arrows (needs field.ux, field.uy)
  bool overlays = true;                     // title, time, runout, colorbar, scale bar
  float min_grain_px = 0.75f;               // smallest drawn grain radius, px (tiny grains stay visible)
  float text_scale = 1.0f;                  // text and the overlays' bands over their size for the frame, 0.5-4
  double px_per_m = 0.0;                    // the domain's scale, at most the largest that fits (0: that one)
  bool front_inset = true;                  // with overlays: the front magnified while it lifts off or hydroplanes

  bool operator==(const RenderOptions&) const = default;  // (the window redraws when they change)
};

// Where the domain lands in a frame. A point (x, y) of the snapshot's frame (x along the
// bed) is turned clockwise by the angle whose cosine and sine are (c, sn) into the world
// frame, X = c x + sn y, Y = -sn x + c y, then pixel = (ox + s X, oy - s Y), pixels y down.
struct Layout {
  double s = 1.0;             // pixels per metre
  double ox = 0.0, oy = 0.0;  // pixel position of (0, 0)
  double c = 1.0, sn = 0.0;   // the turn (none: the bed level)
  float plot_x0 = 0, plot_y0 = 0, plot_x1 = 0, plot_y1 = 0;  // the pixel rectangle around the domain
  std::array<double, 2> to_px(double x, double y) const {
    return {ox + s * (c * x + sn * y), oy - s * (-sn * x + c * y)};
  }
  // a direction (u, v) of the snapshot's frame in pixel axes (y down), same length in metres
  std::array<double, 2> dir_px(double u, double v) const { return {c * u + sn * v, sn * u - c * v}; }
  bool turned() const { return sn != 0.0; }
};
// the largest domain of the right aspect ratio, turned by `turn_deg` (the slope, in the
// world view), that leaves room for the overlays (a band at the top for title and time, at
// the right for the colorbar, at the bottom for the scale bar; wider with text_scale, up to
// twice), centred in what remains
Layout make_layout(const snapshot::Extent& domain, int width, int height, bool overlays, double turn_deg = 0.0,
                   double text_scale = 1.0, double px_per_m = 0.0);
// The front magnified (RenderOptions::front_inset): the stretch of bed under the head and
// around it (`region`, m, the snapshot's frame), drawn in `rect` (px) at the top right of
// the domain, `zoom` times the domain's scale. None (zoom 0) unless the run is submerged and
// its head is off the bed or Fr_d is above the threshold.
struct FrontInset {
  snapshot::Extent region;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double zoom = 0.0;
  Layout layout;
};
FrontInset front_inset(const snapshot::Snapshot& s, const Layout& l);
// Where the Froude gauge goes in the band below the domain: between the scale bar (its right
// end with its label, `left`, px) and the colorbar (its left end with its label, `right`),
// centred in the gap with `font_px` of air each side, at most 0.26 of the frame's width but
// at least 6 font_px and its title's width (`title_px`, drawn over it from x0); on the row
// under them (below = true, from `row_x0`) when the gap is narrower than that.
struct GaugeSpan {
  float x0 = 0, x1 = 0;
  bool below = false;
};
GaugeSpan gauge_span(float left, float right, float row_x0, int width, float font_px, float title_px);
// the turn of a snapshot drawn in `view`: its slope in the world view, none in the bed's
double view_turn_deg(const snapshot::Snapshot& s, View view);
// the scale (pixels per metre) at which `s` fills a frame of this size with these options:
// two runs drawn side by side at the smaller of their two scales share one
double fit_px_per_m(const snapshot::Snapshot& s, const RenderOptions& opt, int width, int height);

class Renderer {
 public:
  // `ctx` must be current on the calling thread, and stay current for every call
  Renderer(GlContext& ctx, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // render one frame into the offscreen framebuffer (returns once the GL commands are
  // issued; call finish() to wait for them)
  void draw(const snapshot::Snapshot& s, const RenderOptions& opt);
  // wait until the GL has executed everything issued
  void finish();
  // the last frame, top row first, into `out` (resized as needed)
  void read_back(Image& out);
  Image read_back();
  // copy the frame into framebuffer 0 (a window's back buffer) of w x h pixels, letterboxed
  void present(int w, int h);
  // copy the frame, stretched, into the rectangle (x, y, w, h) of framebuffer 0, in GL
  // window pixels (origin at the bottom left), without clearing the rest (panels of a window)
  void present_rect(int x, int y, int w, int h);

  int width() const;
  int height() const;
  // the GL_RENDERER string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)")
  const char* gl_renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace runout::render
