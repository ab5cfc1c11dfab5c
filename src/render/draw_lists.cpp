#include "render/draw_lists.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace runout::render {

DrawLists::DrawLists(const Gl& gl) : gl_(gl) {
  // pixel positions, atlas uv, colour
  prog_ = shader_program(gl_, "shaders/overlay.vert", "shaders/overlay.frag");
  loc_screen_ = gl_.GetUniformLocation(prog_, "u_screen");
  loc_atlas_ = gl_.GetUniformLocation(prog_, "u_atlas");
  // the vertex layout of ImDrawVert
  gl_.GenVertexArrays(1, &vao_);
  gl_.GenBuffers(1, &vbo_);
  gl_.GenBuffers(1, &ibo_);
  gl_.BindVertexArray(vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  const GLsizei st = sizeof(ImDrawVert);
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, pos)));
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, uv)));
  gl_.EnableVertexAttribArray(2);
  gl_.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st, reinterpret_cast<void*>(offsetof(ImDrawVert, col)));
  for (GLuint a = 0; a < 3; ++a) gl_.VertexAttribDivisor(a, 0);
  gl_.BindVertexArray(0);
}

DrawLists::~DrawLists() {
  GLuint bufs[] = {vbo_, ibo_};
  gl_.DeleteBuffers(2, bufs);
  gl_.DeleteVertexArrays(1, &vao_);
  gl_.DeleteProgram(prog_);
}

void DrawLists::begin(float screen_w, float screen_h) {
  gl_.UseProgram(prog_);
  gl_.Uniform1i(loc_atlas_, 0);
  gl_.Uniform2f(loc_screen_, screen_w, screen_h);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindVertexArray(vao_);
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.Enable(GL_SCISSOR_TEST);
}

void DrawLists::end() {
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.Disable(GL_BLEND);
  gl_.BindVertexArray(0);
  gl_.UseProgram(0);
}

void DrawLists::list(const ImDrawList& dl, int fb_w, int fb_h, float off_x, float off_y, float sx, float sy) {
  if (dl.VtxBuffer.Size == 0) return;
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(dl.VtxBuffer.Size) * GLsizeiptr(sizeof(ImDrawVert)), dl.VtxBuffer.Data,
                 GL_STREAM_DRAW);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(dl.IdxBuffer.Size) * GLsizeiptr(sizeof(ImDrawIdx)),
                 dl.IdxBuffer.Data, GL_STREAM_DRAW);
  const GLenum idx = sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
  for (const ImDrawCmd& c : dl.CmdBuffer) {
    if (c.UserCallback) {
      if (c.UserCallback != ImDrawCallback_ResetRenderState) c.UserCallback(&dl, &c);
      continue;
    }
    if (c.ElemCount == 0) continue;
    // the clip rectangle in framebuffer pixels (GL counts rows from the bottom)
    const int x0 = std::max(0, int((c.ClipRect.x - off_x) * sx)), y0 = std::max(0, int((c.ClipRect.y - off_y) * sy));
    const int x1 = std::min(fb_w, int(std::ceil((c.ClipRect.z - off_x) * sx)));
    const int y1 = std::min(fb_h, int(std::ceil((c.ClipRect.w - off_y) * sy)));
    if (x1 <= x0 || y1 <= y0) continue;
    gl_.Scissor(x0, fb_h - y1, x1 - x0, y1 - y0);
    gl_.BindTexture(GL_TEXTURE_2D, GLuint(reinterpret_cast<std::intptr_t>(c.GetTexID())));
    gl_.DrawElementsBaseVertex(GL_TRIANGLES, GLsizei(c.ElemCount), idx,
                               reinterpret_cast<void*>(std::size_t(c.IdxOffset) * sizeof(ImDrawIdx)),
                               GLint(c.VtxOffset));
  }
}

void DrawLists::draw(const ImDrawList& dl, int fb_w, int fb_h, float screen_w, float screen_h, float off_x,
                     float off_y, float scale_x, float scale_y) {
  begin(screen_w, screen_h);
  list(dl, fb_w, fb_h, off_x, off_y, scale_x, scale_y);
  end();
}

void DrawLists::draw(const ImDrawData* d, int fb_w, int fb_h) {
  if (!d || fb_w <= 0 || fb_h <= 0 || d->DisplaySize.x <= 0 || d->DisplaySize.y <= 0) return;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_.Viewport(0, 0, fb_w, fb_h);
  begin(d->DisplaySize.x, d->DisplaySize.y);
  for (int n = 0; n < d->CmdListsCount; ++n)
    list(*d->CmdLists[n], fb_w, fb_h, d->DisplayPos.x, d->DisplayPos.y, d->FramebufferScale.x, d->FramebufferScale.y);
  end();
}

}  // namespace runout::render
