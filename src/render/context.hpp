// GL contexts the renderer draws through. The renderer only needs a current context and a
// function loader; it always draws into its own framebuffer object of the output size, so
// an offscreen context and a window behave the same.
#pragma once
#include <memory>

namespace runout::render {

// Returns the address of a GL function by its full name ("glClear"), or null. (No GL
// header here: OSMesa's header pulls in GL/gl.h, which must not meet glcorearb.h.)
using GlProcLoader = void* (*)(const char* name);

class GlContext {
 public:
  virtual ~GlContext() = default;
  // make the context current on the calling thread
  virtual void make_current() = 0;
  virtual GlProcLoader loader() const = 0;
};

// Offscreen OpenGL 3.3 core context from OSMesa (llvmpipe: no GPU, no display). The
// context belongs to the thread that makes it current; create and use it on one thread.
// Throws Error(io) when OSMesa cannot give a 3.3 core context.
std::unique_ptr<GlContext> make_offscreen_context();

}  // namespace runout::render
