// The device check of the OpenCL backend, run by scripts/gpu-check on a machine with a GPU
// (and here on PoCL): the devices, the equivalence of the device's fluid with the CPU solver
// (bit for bit, double and float) and their speed side by side, as one JSON object.
// usage: gpu_check [DEVICE] [NX NY STEPS]   (DEVICE: index or part of a name; default: the
// first GPU, else device 0)
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "lbm/fluid.hpp"
#include "lbm/lattice.hpp"
#include "opencl/device.hpp"
#include "opencl/lattice_fluid.hpp"
#include "opencl/runtime.hpp"

using namespace runout;
using json = nlohmann::json;

namespace {

std::vector<double> shear_wave(int nx, int ny, bool single) {
  std::vector<double> g(std::size_t(9) * nx * ny);
  const double k = 2.0 * std::numbers::pi / ny, q = 2.0 * std::numbers::pi / nx;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      for (int i = 0; i < 9; ++i) {
        const double v = lbm::equilibrium(i, 1.0 + 0.01 * std::cos(q * x) * std::sin(k * y), 0.05 * std::sin(k * y),
                                          0.02 * std::cos(q * x)) - lbm::w[i];
        g[std::size_t(i) * nx * ny + x + std::size_t(nx) * y] = single ? double(float(v)) : v;
      }
  return g;
}

// the CPU solver from the same shifted populations (through its equilibrium initialiser,
// which rounds them the same way)
std::unique_ptr<lbm::Fluid> cpu_fluid(int nx, int ny, bool single, int threads) {
  lbm::FluidParams p;
  p.tau = 0.6;
  p.single_precision = single;
  p.threads = threads;
  auto f = lbm::make_fluid(lbm::Geometry(nx, ny, true, true), p);
  const double k = 2.0 * std::numbers::pi / ny, q = 2.0 * std::numbers::pi / nx;
  f->init_equilibrium([&](int x, int y, double& rho, double& ux, double& uy) {
    rho = 1.0 + 0.01 * std::cos(q * x) * std::sin(k * y);
    ux = 0.05 * std::sin(k * y);
    uy = 0.02 * std::cos(q * x);
  });
  return f;
}

json equivalence(const opencl::DeviceContext& ctx, bool single) {
  const int nx = 61, ny = 47;
  const long steps = 50;
  auto cpu = cpu_fluid(nx, ny, single, 1);
  opencl::LatticeFluid dev(ctx, {nx, ny, true, true, {}, {}}, 0.6, 3.0 / 16.0, single);
  dev.set(shear_wave(nx, ny, single));
  cpu->step(steps);
  dev.step(steps);
  const auto g = dev.get();
  long differ = 0;
  double worst = 0;
  double f[9];
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      cpu->distributions(x, y, f);
      for (int i = 0; i < 9; ++i) {
        const double d = g[std::size_t(i) * nx * ny + x + std::size_t(nx) * y] + lbm::w[i];
        if (d != f[i]) {
          ++differ;
          worst = std::max(worst, std::fabs(d - f[i]));
        }
      }
    }
  return {{"lattice", std::to_string(nx) + "x" + std::to_string(ny)}, {"steps", steps},
          {"precision", single ? "float" : "double"}, {"populations_differing", differ}, {"largest_difference", worst},
          {"pass", differ == 0}};
}

template <class Step>
double mlups(double cells, long steps, Step&& step) {
  const auto t0 = std::chrono::steady_clock::now();
  step(steps);
  return cells * double(steps) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 1e6;
}

json speed(const opencl::DeviceContext& ctx, int nx, int ny, long steps, bool single) {
  opencl::LatticeFluid dev(ctx, {nx, ny, true, true, {}, {}}, 0.6, 3.0 / 16.0, single);
  dev.set(shear_wave(nx, ny, single));
  dev.step(4);
  std::vector<double> runs;
  for (int r = 0; r < 3; ++r) runs.push_back(mlups(double(nx) * ny, steps, [&](long n) { dev.step(n); }));
  std::sort(runs.begin(), runs.end());
  return {{"lattice", std::to_string(nx) + "x" + std::to_string(ny)}, {"precision", single ? "float" : "double"},
          {"steps", steps}, {"mlups", runs[1]}, {"mlups_runs", runs},
          {"bandwidth_gbs", runs[1] * 1e6 * 2.0 * 9 * (single ? 4 : 8) / 1e9}};
}

}  // namespace

int main(int argc, char** argv) {
  json out;
  const opencl::Inventory inv = opencl::inventory();
  out["library"] = inv.library;
  out["loaded"] = inv.loaded;
  out["why"] = inv.why;
  json devs = json::array();
  for (const auto& d : inv.devices)
    devs.push_back({{"index", d.index}, {"name", d.name}, {"vendor", d.vendor}, {"type", d.type},
                    {"platform", d.platform_name}, {"version", d.version}, {"driver", d.driver},
                    {"global_memory_bytes", d.global_memory_bytes}, {"doubles", d.doubles}});
  out["devices"] = devs;
  std::string which = argc > 1 ? argv[1] : "";
  if (which.empty()) {
    which = "0";
    for (const auto& d : inv.devices)
      if (d.type == "gpu") {
        which = std::to_string(d.index);
        break;
      }
  }
  const int nx = argc > 3 ? std::atoi(argv[2]) : 2048, ny = argc > 3 ? std::atoi(argv[3]) : 2048;
  const long steps = argc > 4 ? std::atol(argv[4]) : 200;
  int rc = 0;
  try {
    opencl::DeviceContext ctx(which);
    out["device"] = ctx.device().name;
    out["equivalence"] = json::array();
    for (bool single : {false, true}) {
      if (!single && !ctx.device().doubles) continue;
      out["equivalence"].push_back(equivalence(ctx, single));
      if (!out["equivalence"].back()["pass"].get<bool>()) rc = 1;
    }
    out["speed"] = json::array();
    for (bool single : {true, false}) {
      if (!single && !ctx.device().doubles) continue;
      out["speed"].push_back(speed(ctx, nx, ny, steps, single));
    }
    // the CPU solver beside it, float, on this machine's threads
    auto cpu = cpu_fluid(nx, ny, true, omp_get_max_threads());
    cpu->step(4);
    out["cpu_float_mlups"] = mlups(double(nx) * ny, std::max(1L, steps / 10), [&](long n) { cpu->step(n); });
  } catch (const Error& e) {
    out["error"] = e.what();
    rc = 2;
  }
  std::printf("%s\n", out.dump(2).c_str());
  return rc;
}
