// OpenGL entry points loaded at run time (DESIGN.md section 4): nothing here links libGL.
// The context (OSMesa or GLFW) supplies the loader; the types and enums come from Khronos'
// glcorearb.h, which declares no functions unless asked to.
#pragma once
#include <string_view>
#include <GL/glcorearb.h>

#include "render/context.hpp"  // GlProcLoader

namespace runout::render {

// X-list of every GL function the renderer calls: X(PFN type, name without "gl")
#define RUNOUT_GL_FUNCTIONS(X)                                              \
  X(PFNGLGETSTRINGPROC, GetString)                                          \
  X(PFNGLGETERRORPROC, GetError)                                            \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                      \
  X(PFNGLGETFLOATVPROC, GetFloatv)                                          \
  X(PFNGLVIEWPORTPROC, Viewport)                                            \
  X(PFNGLSCISSORPROC, Scissor)                                              \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                        \
  X(PFNGLCLEARPROC, Clear)                                                  \
  X(PFNGLENABLEPROC, Enable)                                                \
  X(PFNGLDISABLEPROC, Disable)                                              \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                          \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                          \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                  \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                      \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                        \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                        \
  X(PFNGLFINISHPROC, Finish)                                                \
  X(PFNGLFLUSHPROC, Flush)                                                  \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                      \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                      \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                  \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                        \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                  \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                  \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                        \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                  \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                        \
  X(PFNGLBUFFERDATAPROC, BufferData)                                        \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                  \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                              \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                        \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                              \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)              \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                      \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                      \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                        \
  X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                      \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                    \
  X(PFNGLDRAWELEMENTSBASEVERTEXPROC, DrawElementsBaseVertex)                \
  X(PFNGLCREATESHADERPROC, CreateShader)                                    \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                    \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                    \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                  \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                      \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                            \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                  \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                  \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                    \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                      \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                    \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                          \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                        \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                        \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                          \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                          \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                          \
  X(PFNGLUNIFORM2FVPROC, Uniform2fv)                                        \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                          \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                            \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                              \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                        \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                              \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                    \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)

// The table of loaded entry points; call as gl.Clear(...).
struct Gl {
#define RUNOUT_GL_MEMBER(type, name) type name = nullptr;
  RUNOUT_GL_FUNCTIONS(RUNOUT_GL_MEMBER)
#undef RUNOUT_GL_MEMBER
};

// Fill every entry through `loader`; throws Error(io) naming the first missing function.
Gl load_gl(GlProcLoader loader);

// A linked program from two embedded shaders (render/assets.hpp paths, e.g.
// "shaders/field.vert"); Error(io) with the compiler's or linker's log on failure.
GLuint shader_program(const Gl& gl, std::string_view vert, std::string_view frag);

}  // namespace runout::render
