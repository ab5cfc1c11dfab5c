#include "app/gui_backend.hpp"

#include <imgui.h>

#include <cstdint>
#include <memory>

#include "render/draw_lists.hpp"
#include "render/gl.hpp"

namespace runout::app {

struct UiBackend::Impl {
  render::Gl gl;
  std::unique_ptr<render::DrawLists> lists;
  GLuint font_tex = 0;

  explicit Impl(render::GlProcLoader loader) : gl(render::load_gl(loader)) {
    lists = std::make_unique<render::DrawLists>(gl);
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
    lists.reset();
  }
};

UiBackend::UiBackend(render::GlProcLoader loader) : impl_(std::make_unique<Impl>(loader)) {}
UiBackend::~UiBackend() = default;
void UiBackend::render(const ImDrawData* d, int fb_w, int fb_h) { impl_->lists->draw(d, fb_w, fb_h); }

}  // namespace runout::app
