// A GLFW window with an OpenGL 3.3 core context, for the interactive path. Lives in its own
// library (runout_render_glfw) so that headless binaries do not link GLFW or X11. GLFW
// loads the system's libGL at run time; nothing links it.
#pragma once
#include <memory>
#include <string>

#include "render/context.hpp"

struct GLFWwindow;

namespace runout::render {

class GlfwContext final : public GlContext {
 public:
  // opens a window of width x height (hidden if !visible); throws Error(io) when there is
  // no display or no 3.3 core context
  GlfwContext(int width, int height, const std::string& title, bool visible = true);
  ~GlfwContext() override;
  GlfwContext(const GlfwContext&) = delete;
  GlfwContext& operator=(const GlfwContext&) = delete;

  void make_current() override;
  GlProcLoader loader() const override;

  GLFWwindow* window() const { return window_; }
  // size of the window's framebuffer, px
  void framebuffer_size(int& w, int& h) const;
  void swap_buffers();
  bool should_close() const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace runout::render
