// The same renderer in a GLFW window (run under xvfb-run by ctest): the frame must match the
// offscreen golden image, and present() must put it unchanged into the window.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "render/context_glfw.hpp"
#include "render/gl.hpp"
#include "render/renderer.hpp"
#include "snapshot/snapshot.hpp"

using namespace runout;

namespace {

// mean absolute difference (0-255, all channels) and fraction of pixels off by more than 48
std::pair<double, double> compare(const std::uint8_t* a, const std::uint8_t* b, std::size_t pixels) {
  double sum = 0.0;
  std::size_t off = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    int m = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a[3 * p + c]) - int(b[3 * p + c]));
      sum += d;
      m = std::max(m, d);
    }
    off += m > 48;
  }
  return {sum / (3.0 * double(pixels)), double(off) / double(pixels)};
}

}  // namespace

TEST(Window, SameFrameAsOffscreenAndPresentedUnchanged) {
  constexpr int W = 960, H = 540;
  render::GlfwContext ctx(W, H, "runout test", true);
  render::Renderer r(ctx, W, H);
  snapshot::SyntheticSpec spec;  // the scene of Render.GoldenImage
  spec.grains = 3000;
  spec.nx = 240;
  spec.ny = 60;
  const auto s = snapshot::synthetic(spec);
  render::RenderOptions o;
  o.field = render::Field::vorticity;
  o.arrows = true;
  r.draw(s, o);
  const render::Image im = r.read_back();

  const std::filesystem::path golden = std::filesystem::path(RUNOUT_GOLDEN_DIR) / "render_synthetic_vorticity.png";
  int gw = 0, gh = 0, gc = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> g(stbi_load(golden.c_str(), &gw, &gh, &gc, 3), stbi_image_free);
  ASSERT_TRUE(g) << golden;
  ASSERT_EQ(gw, W);
  ASSERT_EQ(gh, H);
  const auto [mad, frac] = compare(im.rgb.data(), g.get(), std::size_t(W) * H);
  EXPECT_LE(mad, 0.5);  // the tolerance of Render.GoldenImage
  EXPECT_LE(frac, 0.001);

  // present into the window's back buffer, read it back (bottom-up) and compare 1:1
  int fw = 0, fh = 0;
  ctx.framebuffer_size(fw, fh);
  ASSERT_EQ(fw, W);
  ASSERT_EQ(fh, H);
  r.present(fw, fh);
  const render::Gl gl = render::load_gl(ctx.loader());
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.ReadBuffer(GL_BACK);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<std::uint8_t> win(std::size_t(W) * H * 3);
  gl.ReadPixels(0, 0, W, H, GL_RGB, GL_UNSIGNED_BYTE, win.data());
  std::vector<std::uint8_t> flipped(win.size());
  for (int y = 0; y < H; ++y)
    std::copy_n(win.data() + std::size_t(H - 1 - y) * W * 3, std::size_t(W) * 3, flipped.data() + std::size_t(y) * W * 3);
  const auto [mad2, frac2] = compare(flipped.data(), im.rgb.data(), std::size_t(W) * H);
  EXPECT_LE(mad2, 0.01);
  EXPECT_EQ(frac2, 0.0);
  ctx.swap_buffers();
}
