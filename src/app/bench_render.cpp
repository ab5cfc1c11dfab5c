// `runout bench render`: time per frame of the offscreen renderer on a synthetic snapshot,
// split into draw (GL commands issued and executed: glFinish), read-back (glReadPixels and
// the vertical flip) and encode (one PNG with stb on one thread).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <sys/resource.h>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "render/context.hpp"
#include "render/frames.hpp"
#include "render/renderer.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::app {
namespace {

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the whole process (every thread, llvmpipe's rasterizer threads included), ms:
// unlike wall time it does not depend on what else the machine runs
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int bench_render(const BenchArgs& a) {
  snapshot::SyntheticSpec spec;
  spec.grains = std::size_t(a.grains > 0 ? a.grains : 30000);
  spec.nx = 1600;
  spec.ny = 400;
  if (!a.field_size.empty()) {
    std::smatch m;
    static const std::regex re(R"((\d{1,5})x(\d{1,5}))");
    if (!std::regex_match(a.field_size, m, re) || std::stoi(m[1]) < 2 || std::stoi(m[2]) < 2)
      throw config_error("--size '" + a.field_size + "': expected the field grid NXxNY, e.g. 1600x400");
    spec.nx = std::stoi(m[1]);
    spec.ny = std::stoi(m[2]);
  }
  const snapshot::Snapshot snap = snapshot::synthetic(spec);
  auto ctx = render::make_offscreen_context();
  render::Renderer r(*ctx, a.width, a.height);
  render::RenderOptions opt;
  opt.field = render::parse_field(a.field);
  opt.overlays = true;
  render::Image im;
  // warm up: first-use shader compilation and texture allocation
  r.draw(snap, opt);
  r.read_back(im);
  std::vector<double> draw, readback, encode, draw_cpu;
  std::size_t png_bytes = 0;
  for (int k = 0; k < a.repeat; ++k) {
    const double c0 = process_cpu_ms();
    auto t0 = std::chrono::steady_clock::now();
    r.draw(snap, opt);
    r.finish();
    draw.push_back(ms_since(t0));
    draw_cpu.push_back(process_cpu_ms() - c0);
    t0 = std::chrono::steady_clock::now();
    r.read_back(im);
    readback.push_back(ms_since(t0));
    t0 = std::chrono::steady_clock::now();
    png_bytes = render::encode_png(im).size();
    encode.push_back(ms_since(t0));
  }
  if (!a.save.empty()) render::write_png(a.save, im);
  const double d = median_of(draw), rb = median_of(readback), e = median_of(encode), dc = median_of(draw_cpu);
  if (a.json) {
    nlohmann::json j = {{"bench", "render"},       {"width", a.width},
                        {"height", a.height},      {"grains", snap.grains.size()},
                        {"field", a.field}, {"field_nx", spec.nx},     {"field_ny", spec.ny},
                        {"repeat", a.repeat},      {"gl_renderer", r.gl_renderer()},
                        {"draw_ms", d},            {"readback_ms", rb},
                        {"encode_ms", e},          {"draw_cpu_ms", dc},
                        {"draw_ms_runs", draw},
                        {"readback_ms_runs", readback}, {"encode_ms_runs", encode},
                        {"png_level", render::kPngLevel}, {"png_bytes", png_bytes}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("render %dx%d, %zu grains, %s field %dx%d, overlays, on %s; median of %d:\n"
                "  draw %.1f ms + read-back %.1f ms = %.1f ms; PNG encode %.1f ms on one thread (level %d, %zu bytes)\n"
                "  draw CPU time, all threads: %.1f ms\n",
                a.width, a.height, snap.grains.size(), a.field.c_str(), spec.nx, spec.ny, r.gl_renderer(), a.repeat, d, rb, d + rb, e,
                render::kPngLevel, png_bytes, dc);
  }
  return 0;
}

}  // namespace runout::app
