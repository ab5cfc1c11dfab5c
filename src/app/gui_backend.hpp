// The Dear ImGui renderer backend of the window: the ImGui context's font atlas as a texture,
// and its ImDrawData drawn by render::DrawLists, the frame renderer's draw-list painter.
// Platform input comes from ImGui's GLFW backend.
#pragma once
#include <memory>

#include "render/context.hpp"

struct ImDrawData;

namespace runout::app {

class UiBackend {
 public:
  // Needs a current GL 3.3 core context and a current ImGui context; builds the font
  // texture of ImGui::GetIO().Fonts. Throws Error(io) when a shader does not build.
  explicit UiBackend(render::GlProcLoader loader);
  ~UiBackend();
  UiBackend(const UiBackend&) = delete;
  UiBackend& operator=(const UiBackend&) = delete;

  // Draw `d` over framebuffer 0 of fb_w x fb_h pixels (no clear).
  void render(const ImDrawData* d, int fb_w, int fb_h);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace runout::app
