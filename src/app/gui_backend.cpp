#include "app/gui_backend.hpp"

#include <imgui.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "render/assets.hpp"
#include "render/gl.hpp"

namespace runout::app {

struct UiBackend::Impl {
  render::Gl gl;
  GLuint prog = 0, vao = 0, vbo = 0, ibo = 0, font_tex = 0;
  GLint loc_screen = -1, loc_atlas = -1;

  explicit Impl(render::GlProcLoader loader) : gl(render::load_gl(loader)) {
    // the overlay program of the frame renderer: pixel positions, atlas uv, colour
    prog = render::shader_program(gl, "shaders/overlay.vert", "shaders/overlay.frag");
    loc_screen = gl.GetUniformLocation(prog, "u_screen");
    loc_atlas = gl.GetUniformLocation(prog, "u_atlas");

    // vertex layout of ImDrawVert
    gl.GenVertexArrays(1, &vao);
    gl.GenBuffers(1, &vbo);
    gl.GenBuffers(1, &ibo);
    gl.BindVertexArray(vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    const GLsizei st = sizeof(ImDrawVert);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, pos)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, uv)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, col)));
    for (GLuint a = 0; a < 3; ++a) gl.VertexAttribDivisor(a, 0);
    gl.BindVertexArray(0);

    // font atlas of the ImGui context
    ImGuiIO& io = ImGui::GetIO();
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
    gl.GenTextures(1, &font_tex);
    gl.BindTexture(GL_TEXTURE_2D, font_tex);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
    io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(std::intptr_t(font_tex)));
    io.BackendRendererName = "runout_gl";
    io.BackendFlags |= ImGuiBackendFlags_RendererHasVtxOffset;
  }

  ~Impl() {
    gl.DeleteTextures(1, &font_tex);
    GLuint bufs[] = {vbo, ibo};
    gl.DeleteBuffers(2, bufs);
    gl.DeleteVertexArrays(1, &vao);
    gl.DeleteProgram(prog);
  }

  void render(const ImDrawData* d, int fb_w, int fb_h) {
    if (!d || fb_w <= 0 || fb_h <= 0 || d->DisplaySize.x <= 0 || d->DisplaySize.y <= 0) return;
    // window coordinates to framebuffer pixels
    const ImVec2 off = d->DisplayPos, sc = d->FramebufferScale;
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.Viewport(0, 0, fb_w, fb_h);
    gl.UseProgram(prog);
    gl.Uniform1i(loc_atlas, 0);
    gl.Uniform2f(loc_screen, d->DisplaySize.x, d->DisplaySize.y);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindVertexArray(vao);
    gl.Enable(GL_BLEND);
    gl.BlendEquation(GL_FUNC_ADD);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_SCISSOR_TEST);
    const GLenum idx = sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
    for (int n = 0; n < d->CmdListsCount; ++n) {
      const ImDrawList* dl = d->CmdLists[n];
      gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
      gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(dl->VtxBuffer.Size) * GLsizeiptr(sizeof(ImDrawVert)), dl->VtxBuffer.Data,
                    GL_STREAM_DRAW);
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(dl->IdxBuffer.Size) * GLsizeiptr(sizeof(ImDrawIdx)),
                    dl->IdxBuffer.Data, GL_STREAM_DRAW);
      for (const ImDrawCmd& c : dl->CmdBuffer) {
        if (c.UserCallback) {
          if (c.UserCallback != ImDrawCallback_ResetRenderState) c.UserCallback(dl, &c);
          continue;
        }
        if (c.ElemCount == 0) continue;
        // the clip rectangle in framebuffer pixels (GL counts rows from the bottom)
        const float x0 = (c.ClipRect.x - off.x) * sc.x, y0 = (c.ClipRect.y - off.y) * sc.y;
        const float x1 = (c.ClipRect.z - off.x) * sc.x, y1 = (c.ClipRect.w - off.y) * sc.y;
        if (x1 <= x0 || y1 <= y0) continue;
        gl.Scissor(int(x0), int(float(fb_h) - y1), int(std::ceil(x1 - x0)), int(std::ceil(y1 - y0)));
        gl.BindTexture(GL_TEXTURE_2D, GLuint(reinterpret_cast<std::intptr_t>(c.GetTexID())));
        gl.DrawElementsBaseVertex(GL_TRIANGLES, GLsizei(c.ElemCount), idx,
                                  reinterpret_cast<void*>(std::size_t(c.IdxOffset) * sizeof(ImDrawIdx)),
                                  GLint(c.VtxOffset));
      }
    }
    gl.Disable(GL_SCISSOR_TEST);
    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
  }
};

UiBackend::UiBackend(render::GlProcLoader loader) : impl_(std::make_unique<Impl>(loader)) {}
UiBackend::~UiBackend() = default;
void UiBackend::render(const ImDrawData* d, int fb_w, int fb_h) { impl_->render(d, fb_w, fb_h); }

}  // namespace runout::app
