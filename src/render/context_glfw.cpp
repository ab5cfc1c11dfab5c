#include "render/context_glfw.hpp"

#include <GLFW/glfw3.h>

#include <mutex>

#include "core/error.hpp"

namespace runout::render {
namespace {

void* glfw_proc(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

std::string last_glfw_error() {
  const char* d = nullptr;
  glfwGetError(&d);
  return d ? d : "unknown error";
}

}  // namespace

GlfwContext::GlfwContext(int width, int height, const std::string& title, bool visible) {
  // glfwInit is reference-free: initialise once per process, terminate at exit
  static std::once_flag once;
  static bool ok = false;
  std::call_once(once, [] {
    ok = glfwInit() == GLFW_TRUE;
    if (ok) std::atexit(glfwTerminate);
  });
  if (!ok) throw io_error("GLFW: cannot initialise (no display? use the offscreen path, or xvfb-run): " + last_glfw_error());
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) throw io_error("GLFW: cannot open a window with an OpenGL 3.3 core context: " + last_glfw_error());
  make_current();
}

GlfwContext::~GlfwContext() {
  if (window_) glfwDestroyWindow(window_);
}

void GlfwContext::make_current() { glfwMakeContextCurrent(window_); }
GlProcLoader GlfwContext::loader() const { return &glfw_proc; }
void GlfwContext::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(window_, &w, &h); }
void GlfwContext::swap_buffers() { glfwSwapBuffers(window_); }
bool GlfwContext::should_close() const { return glfwWindowShouldClose(window_) != 0; }

}  // namespace runout::render
