// The D2Q9 TRT fluid on a fully periodic lattice, on an OpenCL device (kernels/d2q9_trt.cl):
// the first kernel of the OpenCL backend, checked against the CPU solver population by
// population. Walls, forces, LES, MRT and the moving discs are not on the device yet.
#pragma once
#include <memory>
#include <vector>

#include "opencl/device.hpp"

namespace runout::opencl {

class PeriodicFluid {
 public:
  // an nx x ny lattice at relaxation time tau and TRT magic parameter `magic`, populations
  // stored in float (`single`) or double (the device must support doubles)
  PeriodicFluid(const DeviceContext& ctx, int nx, int ny, double tau, double magic, bool single);
  ~PeriodicFluid();
  // shifted populations g_i = f_i - w_i, g[k * nx * ny + x + nx * y]
  void set(const std::vector<double>& g);
  std::vector<double> get() const;
  void step(long n = 1);
  long steps() const { return steps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long steps_ = 0;
};

}  // namespace runout::opencl
