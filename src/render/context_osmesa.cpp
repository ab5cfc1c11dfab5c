// OSMesa offscreen context. libOSMesa is the only GL library linked (never libGL: both
// export the same symbols and the first one linked wins, DESIGN.md section 4).
#include <GL/osmesa.h>

#include <vector>

#include "core/error.hpp"
#include "render/context.hpp"

namespace runout::render {
namespace {

void* osmesa_proc(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() {
    // the renderer draws into its own FBO; the OSMesa colour buffer only has to exist
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw io_error("OSMesa: cannot create an OpenGL 3.3 core context (is libosmesa6 installed?)");
    buffer_.assign(std::size_t(kSize) * kSize * 4, 0);
    make_current();
  }
  ~OsmesaContext() override { OSMesaDestroyContext(ctx_); }
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void make_current() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kSize, kSize))
      throw io_error("OSMesa: cannot make the context current");
  }
  GlProcLoader loader() const override { return &osmesa_proc; }

 private:
  static constexpr int kSize = 16;
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> make_offscreen_context() { return std::make_unique<OsmesaContext>(); }

}  // namespace runout::render
