#include "render/gl.hpp"

#include <string>

#include "core/error.hpp"
#include "render/assets.hpp"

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

static GLuint compile(const Gl& gl, GLenum type, std::string_view path) {
  const std::string_view src = asset(path);
  const GLuint sh = gl.CreateShader(type);
  const GLchar* p = src.data();
  const GLint n = GLint(src.size());
  gl.ShaderSource(sh, 1, &p, &n);
  gl.CompileShader(sh);
  GLint ok = 0;
  gl.GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.GetShaderInfoLog(sh, sizeof log, nullptr, log);
    gl.DeleteShader(sh);
    throw io_error(std::string(path) + ": shader does not compile: " + log);
  }
  return sh;
}

GLuint shader_program(const Gl& gl, std::string_view vert, std::string_view frag) {
  const GLuint vs = compile(gl, GL_VERTEX_SHADER, vert), fs = compile(gl, GL_FRAGMENT_SHADER, frag);
  const GLuint p = gl.CreateProgram();
  gl.AttachShader(p, vs);
  gl.AttachShader(p, fs);
  gl.LinkProgram(p);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    throw io_error(std::string(vert) + " + " + std::string(frag) + ": program does not link: " + log);
  }
  return p;
}

}  // namespace runout::render
