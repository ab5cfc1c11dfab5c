#include "render/gl.hpp"

#include <string>

#include "core/error.hpp"

namespace runout::render {

Gl load_gl(GlProcLoader loader) {
  Gl gl;
#define RUNOUT_GL_LOAD(type, name)                                                         \
  gl.name = reinterpret_cast<type>(loader("gl" #name));                                    \
  if (!gl.name) throw io_error("OpenGL: the context does not provide gl" #name);
  RUNOUT_GL_FUNCTIONS(RUNOUT_GL_LOAD)
#undef RUNOUT_GL_LOAD
  return gl;
}

}  // namespace runout::render
