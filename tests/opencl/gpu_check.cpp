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
#include "opencl/fluid_backend.hpp"
#include "opencl/runtime.hpp"

using namespace runout;
using json = nlohmann::json;

namespace {

// the CPU solver (device empty) or the device's fluid, periodic, from the same shear wave
std::unique_ptr<lbm::Fluid> shear_wave(int nx, int ny, bool single, const std::string& device, int threads = 1) {
  lbm::FluidParams p;
  p.tau = 0.6;
  p.single_precision = single;
  p.threads = threads;
  lbm::Geometry geo(nx, ny, true, true);
  auto f = device.empty() ? lbm::make_fluid(std::move(geo), p) : opencl::make_device_fluid(std::move(geo), p, device);
  const double k = 2.0 * std::numbers::pi / ny, q = 2.0 * std::numbers::pi / nx;
  f->init_equilibrium([&](int x, int y, double& rho, double& ux, double& uy) {
    rho = 1.0 + 0.01 * std::cos(q * x) * std::sin(k * y);
    ux = 0.05 * std::sin(k * y);
    uy = 0.02 * std::cos(q * x);
  });
  return f;
}

// the device's fluid against the CPU solver's after 50 steps on 61 x 47, population by population
json equivalence(const std::string& device, bool single) {
  const int nx = 61, ny = 47;
  const long steps = 50;
  auto cpu = shear_wave(nx, ny, single, ""), dev = shear_wave(nx, ny, single, device);
  cpu->step(steps);
  dev->step(steps);
  long differ = 0;
  double worst = 0, a[9], b[9];
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      cpu->distributions(x, y, a);
      dev->distributions(x, y, b);
      for (int i = 0; i < 9; ++i)
        if (a[i] != b[i]) {
          ++differ;
          worst = std::max(worst, std::fabs(a[i] - b[i]));
        }
    }
  return {{"lattice", "61x47"}, {"steps", steps}, {"precision", single ? "float" : "double"},
          {"populations_differing", differ}, {"largest_difference", worst}, {"pass", differ == 0}};
}

template <class Step>
double mlups(double cells, long steps, Step&& step) {
  const auto t0 = std::chrono::steady_clock::now();
  step(steps);
  return cells * double(steps) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 1e6;
}

// median of three timings of `steps` steps after four to warm up
json speed(lbm::Fluid& f, long steps, const char* precision) {
  const double cells = double(f.geometry().nx()) * f.geometry().ny();
  f.step(4);
  std::vector<double> runs;
  for (int r = 0; r < 3; ++r) runs.push_back(mlups(cells, steps, [&](long n) { f.step(n); }));
  std::sort(runs.begin(), runs.end());
  const double bytes = 2.0 * 9 * (std::string(precision) == "float" ? 4 : 8);
  return {{"lattice", std::to_string(f.geometry().nx()) + "x" + std::to_string(f.geometry().ny())},
          {"precision", precision}, {"steps", steps}, {"mlups", runs[1]}, {"mlups_runs", runs},
          {"bandwidth_gbs", runs[1] * 1e6 * bytes / 1e9}};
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
    opencl::Device dev;
    opencl::make_device_fluid(lbm::Geometry(8, 8, true, true), lbm::FluidParams{}, which, &dev);
    out["device"] = dev.name;
    out["equivalence"] = json::array();
    for (bool single : {false, true}) {
      if (!single && !dev.doubles) continue;
      out["equivalence"].push_back(equivalence(which, single));
      if (!out["equivalence"].back()["pass"].get<bool>()) rc = 1;
    }
    out["speed"] = json::array();
    for (bool single : {true, false}) {
      if (!single && !dev.doubles) continue;
      auto f = shear_wave(nx, ny, single, which);
      out["speed"].push_back(speed(*f, steps, single ? "float" : "double"));
    }
    // the CPU solver beside it, float, on this machine's threads
    auto cpu = shear_wave(nx, ny, true, "", omp_get_max_threads());
    out["cpu_float"] = speed(*cpu, std::max(1L, steps / 10), "float");
  } catch (const Error& e) {
    out["error"] = e.what();
    rc = 2;
  }
  std::printf("%s\n", out.dump(2).c_str());
  return rc;
}
