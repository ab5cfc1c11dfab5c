#include "render/renderer.hpp"

#include <imgui.h>
#include <imgui_internal.h>  // ImDrawListSharedData: draw lists without an ImGui context

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "render/assets.hpp"
#include "render/draw_lists.hpp"
#include "render/gl.hpp"
#include "render/overlays.hpp"

namespace runout::render {

Layout make_layout(const snapshot::Extent& d, int width, int height, bool overlays, double turn_deg, double text_scale,
                   double px_per_m) {
  // bands kept free for the overlays: title and time on top, scale bar and colorbar below,
  // growing with the text (the domain keeps at least 40 % of the height)
  const double grow = std::min(std::max(text_scale, 0.5), 2.0);
  const double top = overlays ? 0.13 * grow * height : 0.0;
  const double bottom = overlays ? 0.17 * grow * height : 0.0;
  const double side = overlays ? 0.03 * width : 0.0;
  const double aw = std::max(1.0, width - 2.0 * side), ah = std::max(1.0, height - top - bottom);
  Layout l;
  // the world frame is the bed's turned clockwise by the slope
  geom::Mat2 to_world = geom::Mat2::Identity();
  if (turn_deg != 0.0) {
    to_world = geom::turn(-turn_deg).toRotationMatrix();
    l.c = to_world(0, 0);
    l.sn = to_world(0, 1);
  }
  // the turned domain's bounding box, in metres of the world frame
  Eigen::Matrix<double, 2, 4> corners;
  corners << d.x0, d.x1, d.x0, d.x1, d.y0, d.y0, d.y1, d.y1;
  const Eigen::Matrix<double, 2, 4> world = to_world * corners;
  const double X0 = world.row(0).minCoeff(), X1 = world.row(0).maxCoeff();
  const double Y0 = world.row(1).minCoeff(), Y1 = world.row(1).maxCoeff();
  const double bw = std::max(1e-300, X1 - X0), bh = std::max(1e-300, Y1 - Y0);
  l.s = std::min(aw / bw, ah / bh);
  if (px_per_m > 0.0) l.s = std::min(l.s, px_per_m);
  const double pw = l.s * bw, ph = l.s * bh;
  const double px0 = side + 0.5 * (aw - pw), py0 = top + 0.5 * (ah - ph);
  l.ox = px0 - l.s * X0;
  l.oy = py0 + ph + l.s * Y0;
  l.plot_x0 = float(px0);
  l.plot_y0 = float(py0);
  l.plot_x1 = float(px0 + pw);
  l.plot_y1 = float(py0 + ph);
  return l;
}

GaugeSpan gauge_span(float left, float right, float row_x0, int width, float font_px, float title_px) {
  const float least = std::max(6.0f * font_px, title_px);
  const float cap = std::max(0.26f * float(width), least), gap = right - left - 2.0f * font_px;
  GaugeSpan g;
  if (gap >= least) {
    const float len = std::min(cap, gap), mid = 0.5f * (left + right);
    g.x0 = mid - 0.5f * len;
    g.x1 = mid + 0.5f * len;
    return g;
  }
  g.below = true;
  g.x0 = row_x0;
  g.x1 = row_x0 + std::max(least, std::min(cap, float(width) - 2.0f * font_px - row_x0));
  return g;
}

double view_turn_deg(const snapshot::Snapshot& s, View view) { return view == View::world ? s.slope_deg : 0.0; }

FrontInset front_inset(const snapshot::Snapshot& s, const Layout& l) {
  FrontInset in;
  const bool planing = std::isfinite(s.froude) && s.froude > s.froude_threshold;
  if (!s.submerged || !(s.lift_off || planing) || !(s.head_x1 > s.head_x0)) return in;
  // the head's stretch of bed, half as much again each side, twice as long as high
  const double len = s.head_x1 - s.head_x0, x0 = s.head_x0 - 0.5 * len, x1 = s.head_x1 + 0.5 * len;
  in.region = {s.domain.x0 + std::max(0.0, x0), s.domain.y0, s.domain.x0 + std::min(s.domain.width(), x1),
               s.domain.y0 + std::min(s.domain.height(), 0.5 * (x1 - x0))};
  // the rectangle: at the domain's top right, 0.34 of its width, at most 0.6 of its height
  const float pw = l.plot_x1 - l.plot_x0, ph = l.plot_y1 - l.plot_y0;
  const float ih = std::min(0.6f * ph, 0.17f * pw), iw = 2.0f * ih, m = 0.02f * pw;
  if (iw < 120.0f || ih < 60.0f) return in;  // (too small to show anything)
  in.x1 = l.plot_x1 - m;
  in.x0 = in.x1 - iw;
  in.y0 = l.plot_y0 + m;
  in.y1 = in.y0 + ih;
  const double turn = std::atan2(l.sn, l.c) * 180.0 / std::numbers::pi;
  Layout li = make_layout(in.region, int(iw), int(ih), false, turn);
  li.ox += in.x0;
  li.oy += in.y0;
  li.plot_x0 = in.x0;
  li.plot_y0 = in.y0;
  li.plot_x1 = in.x1;
  li.plot_y1 = in.y1;
  in.layout = li;
  in.zoom = li.s / l.s;
  if (in.zoom < 1.5) in.zoom = 0.0;  // (no magnification: the domain shows it as it is)
  return in;
}

double fit_px_per_m(const snapshot::Snapshot& s, const RenderOptions& opt, int width, int height) {
  return make_layout(s.domain, width, height, opt.overlays, view_turn_deg(s, opt.view),
                     std::clamp(opt.text_scale, 0.5f, 4.0f))
      .s;
}

namespace {

struct GrainInstance {
  float x, y, r, angle;
  std::uint8_t colour[4];
};

}  // namespace

struct Renderer::Impl {
  Gl gl;
  int w, h;
  GLuint fbo = 0, colour_tex = 0;
  GLuint field_prog = 0, disc_prog = 0;
  GLuint empty_vao = 0, disc_vao = 0, disc_vbo = 0;
  std::unique_ptr<DrawLists> lists;  // the overlays
  GLuint field_tex = 0, atlas_tex = 0;
  GLuint cmap_tex[2] = {0, 0};  // viridis, rdbu
  int field_tex_nx = 0, field_tex_ny = 0;
  std::vector<GrainInstance> instances;
  std::vector<float> field_upload;
  ImFontAtlas atlas;
  ImFont* font = nullptr;
  float font_px = 13.0f;
  float max_point_px = 0.0f;  // largest point sprite size the GL allows
  ImDrawListSharedData shared;
  std::string renderer_name;

  Impl(GlContext& ctx, int width, int height) : gl(load_gl(ctx.loader())), w(width), h(height) {
    if (w < 16 || h < 16) throw config_error("renderer: frame size must be at least 16x16");
    const char* name = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    renderer_name = name ? name : "?";

    // offscreen colour target of exactly the frame size
    gl.GenTextures(1, &colour_tex);
    gl.BindTexture(GL_TEXTURE_2D, colour_tex);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour_tex, 0);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw io_error("OpenGL: the offscreen framebuffer is incomplete");

    field_prog = shader_program(gl, "shaders/field.vert", "shaders/field.frag");
    disc_prog = shader_program(gl, "shaders/disc.vert", "shaders/disc.frag");
    lists = std::make_unique<DrawLists>(gl);

    gl.GenVertexArrays(1, &empty_vao);

    // grain instances: centre, radius, angle, colour (one per instance)
    gl.GenVertexArrays(1, &disc_vao);
    gl.GenBuffers(1, &disc_vbo);
    gl.BindVertexArray(disc_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, disc_vbo);
    const GLsizei stride = sizeof(GrainInstance);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GrainInstance, x)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GrainInstance, r)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GrainInstance, angle)));
    gl.EnableVertexAttribArray(3);
    gl.VertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(GrainInstance, colour)));
    for (GLuint a = 0; a < 4; ++a) gl.VertexAttribDivisor(a, 1);

    // colormaps as 256 x 1 textures
    const char* names[2] = {"viridis", "rdbu"};
    for (int k = 0; k < 2; ++k) {
      const Colormap& c = colormap(names[k]);
      gl.GenTextures(1, &cmap_tex[k]);
      gl.BindTexture(GL_TEXTURE_2D, cmap_tex[k]);
      gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, 256, 1, 0, GL_RGB, GL_UNSIGNED_BYTE, c.table.data());
      set_sampling(GL_LINEAR);
    }
    gl.GenTextures(1, &field_tex);
    GLfloat range[2] = {0.0f, 0.0f};
    gl.GetFloatv(GL_POINT_SIZE_RANGE, range);
    max_point_px = range[1];

    build_font(1.0f);
    shared.CurveTessellationTol = 1.25f;
    shared.SetCircleTessellationMaxError(0.30f);
    shared.ClipRectFullscreen = ImVec4(0.0f, 0.0f, float(w), float(h));
    shared.InitialFlags = ImDrawListFlags_AntiAliasedLines | ImDrawListFlags_AntiAliasedLinesUseTex |
                          ImDrawListFlags_AntiAliasedFill | ImDrawListFlags_AllowVtxOffset;
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) throw io_error("OpenGL error " + std::to_string(e) + " while setting up the renderer");
  }

  ~Impl() {
    GLuint tex[] = {colour_tex, field_tex, atlas_tex, cmap_tex[0], cmap_tex[1]};
    gl.DeleteTextures(5, tex);
    gl.DeleteBuffers(1, &disc_vbo);
    GLuint vaos[] = {empty_vao, disc_vao};
    gl.DeleteVertexArrays(2, vaos);
    gl.DeleteProgram(field_prog);
    gl.DeleteProgram(disc_prog);
    lists.reset();
    gl.DeleteFramebuffers(1, &fbo);
  }

  void set_sampling(GLint filter) {
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }

  GLuint cmap_for(const std::string& name) const { return name == "rdbu" ? cmap_tex[1] : cmap_tex[0]; }

  void scissor_plot(const Layout& l) {
    const int x0 = int(std::floor(l.plot_x0)), x1 = int(std::ceil(l.plot_x1));
    const int y0 = int(std::floor(l.plot_y0)), y1 = int(std::ceil(l.plot_y1));
    gl.Enable(GL_SCISSOR_TEST);
    gl.Scissor(x0, h - y1, x1 - x0, y1 - y0);  // GL counts rows from the bottom
  }

  void draw_field(const snapshot::Snapshot& s, const RenderOptions& opt, const Layout& l, ValueRange range) {
    const auto values = field_values(s, opt.field);
    const auto& f = s.field;
    if (values.empty() || f.nodes() == 0) return;
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, field_tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (f.nx != field_tex_nx || f.ny != field_tex_ny) {
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, f.nx, f.ny, 0, GL_RED, GL_FLOAT, values.data());
      set_sampling(GL_LINEAR);
      field_tex_nx = f.nx;
      field_tex_ny = f.ny;
    } else {
      gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, f.nx, f.ny, GL_RED, GL_FLOAT, values.data());
    }
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, cmap_for(field_style(opt.field).colormap));
    gl.UseProgram(field_prog);
    gl.Uniform1i(gl.GetUniformLocation(field_prog, "u_field"), 0);
    gl.Uniform1i(gl.GetUniformLocation(field_prog, "u_cmap"), 1);
    if (!(range.hi > range.lo)) range.hi = range.lo + 1.0f;
    gl.Uniform2f(gl.GetUniformLocation(field_prog, "u_range"), range.lo, range.hi);
    gl.Uniform4f(gl.GetUniformLocation(field_prog, "u_nan_colour"), 60 / 255.0f, 60 / 255.0f, 66 / 255.0f, 1.0f);
    gl.Uniform2f(gl.GetUniformLocation(field_prog, "u_screen"), float(w), float(h));
    // node (i, j) at the centre of texel (i, j): the quad reaches half a spacing beyond;
    // its corners bottom left, bottom right, top left, top right of the grid
    const double xa = f.x0 - 0.5 * f.dx, xb = f.x0 + (f.nx - 0.5) * f.dx;
    const double ya = f.y0 - 0.5 * f.dy, yb = f.y0 + (f.ny - 0.5) * f.dy;
    float corners[8];
    int k = 0;
    for (const auto& p : {l.to_px(xa, ya), l.to_px(xb, ya), l.to_px(xa, yb), l.to_px(xb, yb)}) {
      corners[k++] = float(p[0]);
      corners[k++] = float(p[1]);
    }
    gl.Uniform2fv(gl.GetUniformLocation(field_prog, "u_corner"), 4, corners);
    gl.BindVertexArray(empty_vao);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl.ActiveTexture(GL_TEXTURE0);
  }

  void draw_grains(const snapshot::Snapshot& s, const RenderOptions& opt, const Layout& l) {
    const auto& g = s.grains;
    const std::size_t n = g.size();
    if (n == 0) return;
    instances.resize(n);
    const Colormap& vir = colormap("viridis");
    float rmax_px = 0.0f;
    float vmax = 1.0f;
    if (opt.grain_colour == GrainColour::speed) {
      if (opt.grain_speed_range) {
        vmax = opt.grain_speed_range->hi;
      } else {
        std::vector<float> sp(n);
        for (std::size_t i = 0; i < n; ++i) sp[i] = float(std::hypot(g.vx[i], g.vy[i]));
        vmax = abs_quantile(sp, 0.99);
      }
      if (!(vmax > 0.0f)) vmax = 1.0f;
    }
    const float vmin = opt.grain_colour == GrainColour::speed && opt.grain_speed_range ? opt.grain_speed_range->lo : 0.0f;
    const auto opacity = std::uint8_t(std::lround(255.0f * std::clamp(opt.grain_opacity, 0.0f, 1.0f)));
    for (std::size_t i = 0; i < n; ++i) {
      GrainInstance& gi = instances[i];
      gi.x = float(g.x[i]);
      gi.y = float(g.y[i]);
      gi.r = float(g.r[i]);
      rmax_px = std::max(rmax_px, gi.r);
      gi.angle = float(g.angle[i]);
      const Rgb c = opt.grain_colour == GrainColour::layer
                        ? layer_colour(g.layer[i])
                        : vir.at((std::hypot(g.vx[i], g.vy[i]) - vmin) / double(vmax - vmin));
      gi.colour[0] = c[0];
      gi.colour[1] = c[1];
      gi.colour[2] = c[2];
      gi.colour[3] = opacity;
    }
    gl.BindVertexArray(disc_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, disc_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(n * sizeof(GrainInstance)), instances.data(), GL_STREAM_DRAW);
    gl.UseProgram(disc_prog);
    gl.Uniform4f(gl.GetUniformLocation(disc_prog, "u_map"), float(l.ox), float(l.oy), float(l.s), opt.min_grain_px);
    gl.Uniform2f(gl.GetUniformLocation(disc_prog, "u_turn"), float(l.c), float(l.sn));
    gl.Uniform2f(gl.GetUniformLocation(disc_prog, "u_screen"), float(w), float(h));
    gl.Enable(GL_BLEND);
    gl.BlendEquation(GL_FUNC_ADD);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    // one point sprite per disc while every disc fits the point size limit, else quads
    rmax_px = std::max(float(l.s) * rmax_px, opt.min_grain_px);
    const bool points = 2.0f * rmax_px + 1.0f <= max_point_px;
    gl.Uniform1i(gl.GetUniformLocation(disc_prog, "u_points"), points ? 1 : 0);
    if (points) {
      // one vertex per disc (divisor 0): llvmpipe's vertex pipeline then runs in batches
      // instead of once per instance
      for (GLuint a = 0; a < 4; ++a) gl.VertexAttribDivisor(a, 0);
      gl.Enable(GL_PROGRAM_POINT_SIZE);
      gl.DrawArrays(GL_POINTS, 0, GLsizei(n));
      gl.Disable(GL_PROGRAM_POINT_SIZE);
    } else {
      for (GLuint a = 0; a < 4; ++a) gl.VertexAttribDivisor(a, 1);
      gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(n));
    }
    gl.Disable(GL_BLEND);
  }

  // the font atlas: ImGui's built-in font at a size that follows the frame height (1/36 of
  // it, 30 px at 1080, at least 13), times `scale` (RenderOptions::text_scale); built again
  // when the scale changes, so text stays sharp at any size
  float font_scale = 0.0f;
  void build_font(float scale) {
    font_scale = scale;
    font_px = std::max(13.0f, std::round(scale * float(h) / 36.0f));
    atlas.Clear();
    ImFontConfig cfg;
    cfg.SizePixels = font_px;
    cfg.OversampleH = 2;
    cfg.OversampleV = 2;
    font = atlas.AddFontDefault(&cfg);
    unsigned char* pixels = nullptr;
    int aw = 0, ah = 0;
    atlas.GetTexDataAsRGBA32(&pixels, &aw, &ah);
    if (!pixels || !font) throw io_error("ImGui: cannot build the font atlas");
    if (!atlas_tex) gl.GenTextures(1, &atlas_tex);
    gl.BindTexture(GL_TEXTURE_2D, atlas_tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, aw, ah, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
    set_sampling(GL_LINEAR);
    atlas.SetTexID(reinterpret_cast<ImTextureID>(std::intptr_t(atlas_tex)));
    shared.Font = font;
    shared.FontSize = font_px;
    shared.TexUvWhitePixel = atlas.TexUvWhitePixel;
    shared.TexUvLines = atlas.TexUvLines;
  }

  void draw(const snapshot::Snapshot& s, const RenderOptions& opt) {
    const float ts = std::clamp(opt.text_scale, 0.5f, 4.0f);
    if (ts != font_scale) build_font(ts);
    const Layout l = make_layout(s.domain, w, h, opt.overlays, view_turn_deg(s, opt.view), ts, opt.px_per_m);
    const ValueRange range = opt.range ? *opt.range : auto_range(s, opt.field);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, w, h);
    gl.Disable(GL_SCISSOR_TEST);
    gl.ClearColor(30 / 255.0f, 30 / 255.0f, 34 / 255.0f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    // plot background (the turned domain's own shape in the world view), then field and
    // grains clipped to the domain's box
    if (l.turned()) {
      ImDrawList bg(&shared);
      bg._ResetForNewFrame();
      bg.PushClipRectFullScreen();
      bg.PushTextureID(atlas.TexID);
      const auto corners = domain_corners(s, l);
      bg.AddConvexPolyFilled(corners.data(), 4, rgba(60, 60, 66));
      lists->draw(bg, w, h, float(w), float(h));
      scissor_plot(l);
    } else {
      scissor_plot(l);
      gl.ClearColor(60 / 255.0f, 60 / 255.0f, 66 / 255.0f, 1.0f);
      gl.Clear(GL_COLOR_BUFFER_BIT);
    }
    if (opt.field != Field::none) draw_field(s, opt, l, range);
    if (opt.grains) draw_grains(s, opt, l);
    // the front magnified, over the domain's top right
    const FrontInset inset = opt.overlays && opt.front_inset ? front_inset(s, l) : FrontInset{};
    if (inset.zoom > 0.0) {
      scissor_plot(inset.layout);
      gl.ClearColor(60 / 255.0f, 60 / 255.0f, 66 / 255.0f, 1.0f);
      gl.Clear(GL_COLOR_BUFFER_BIT);
      if (opt.field != Field::none) draw_field(s, opt, inset.layout, range);
      if (opt.grains) draw_grains(s, opt, inset.layout);
    }
    gl.Disable(GL_SCISSOR_TEST);
    if (opt.arrows || opt.overlays) {
      ImDrawList dl(&shared);
      dl._ResetForNewFrame();
      dl.PushClipRectFullScreen();
      dl.PushTextureID(atlas.TexID);
      Overlays ov(dl, font, font_px, w, h);
      if (opt.arrows) {
        dl.PushClipRect(ImVec2(l.plot_x0, l.plot_y0), ImVec2(l.plot_x1, l.plot_y1), true);
        ov.add_arrows(s, l);
        dl.PopClipRect();
      }
      if (opt.overlays) ov.add_overlays(s, opt, l, range);
      if (inset.zoom > 0.0) ov.add_inset(s, l, inset);
      lists->draw(dl, w, h, float(w), float(h));
    }
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) throw io_error("OpenGL error " + std::to_string(e) + " while drawing a frame");
  }

  void read_back(Image& out) {
    if (out.width != w || out.height != h) out = Image(w, h);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, out.rgb.data());
    // GL rows run bottom-up: flip into top-first order
    const std::size_t row = std::size_t(w) * 3;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < h / 2; ++y) {
      std::uint8_t* a = out.rgb.data() + std::size_t(y) * row;
      std::uint8_t* b = out.rgb.data() + std::size_t(h - 1 - y) * row;
      std::memcpy(tmp.data(), a, row);
      std::memcpy(a, b, row);
      std::memcpy(b, tmp.data(), row);
    }
  }

  void present(int ww, int wh) {
    const double sc = std::min(double(ww) / w, double(wh) / h);
    const int dw = int(w * sc), dh = int(h * sc), dx = (ww - dw) / 2, dy = (wh - dh) / 2;
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gl.Viewport(0, 0, ww, wh);
    gl.ClearColor(0, 0, 0, 1);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.BlitFramebuffer(0, 0, w, h, dx, dy, dx + dw, dy + dh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  }

  void present_rect(int x, int y, int rw, int rh) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gl.Disable(GL_SCISSOR_TEST);
    gl.BlitFramebuffer(0, 0, w, h, x, y, x + rw, y + rh, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  }
};

Renderer::Renderer(GlContext& ctx, int width, int height) : impl_(std::make_unique<Impl>(ctx, width, height)) {}
Renderer::~Renderer() = default;
void Renderer::draw(const snapshot::Snapshot& s, const RenderOptions& opt) { impl_->draw(s, opt); }
void Renderer::finish() { impl_->gl.Finish(); }
void Renderer::read_back(Image& out) { impl_->read_back(out); }
Image Renderer::read_back() {
  Image im;
  impl_->read_back(im);
  return im;
}
void Renderer::present(int w, int h) { impl_->present(w, h); }
void Renderer::present_rect(int x, int y, int w, int h) { impl_->present_rect(x, y, w, h); }
int Renderer::width() const { return impl_->w; }
int Renderer::height() const { return impl_->h; }
const char* Renderer::gl_renderer() const { return impl_->renderer_name.c_str(); }

}  // namespace runout::render
