// ImGui draw lists drawn through our GL loader, with the overlay shaders: the frame
// renderer's overlays (titles, scale bar, colorbar, arrows) and the window's ImGui panels
// (DESIGN.md section 4: the opengl3 backend shipped in Debian's libimgui looks for libGL
// with its own loader, which we never rely on).
#pragma once
#include "render/gl.hpp"

struct ImDrawList;
struct ImDrawData;

namespace runout::render {

class DrawLists {
 public:
  // Needs a current GL 3.3 core context; throws Error(io) when a shader does not build.
  explicit DrawLists(const Gl& gl);
  ~DrawLists();
  DrawLists(const DrawLists&) = delete;
  DrawLists& operator=(const DrawLists&) = delete;

  // Draw `dl` over the bound framebuffer of fb_w x fb_h pixels (no clear), alpha-blended and
  // clipped to its clip rectangles. Its vertices are in a screen of screen_w x screen_h units
  // starting at (off_x, off_y), `scale` framebuffer pixels a unit.
  void draw(const ImDrawList& dl, int fb_w, int fb_h, float screen_w, float screen_h, float off_x = 0.0f,
            float off_y = 0.0f, float scale_x = 1.0f, float scale_y = 1.0f);
  // All the lists of an ImGui frame over framebuffer 0.
  void draw(const ImDrawData* d, int fb_w, int fb_h);

 private:
  const Gl& gl_;
  GLuint prog_ = 0, vao_ = 0, vbo_ = 0, ibo_ = 0;
  GLint loc_screen_ = -1, loc_atlas_ = -1;
  void begin(float screen_w, float screen_h);
  void end();
  void list(const ImDrawList& dl, int fb_w, int fb_h, float off_x, float off_y, float scale_x, float scale_y);
};

}  // namespace runout::render
