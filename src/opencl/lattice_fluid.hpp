// The D2Q9 TRT fluid on an OpenCL device (kernels/d2q9_trt.cl): periodic sides, walls at
// rest or moving (halfway bounce-back, Ladd's term) and free-slip walls anywhere on the
// lattice and its ghost layer, a uniform body force; checked against the CPU solver
// population by population. Open boundaries, LES, MRT and the moving discs are not on the
// device yet.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "opencl/device.hpp"

namespace runout::opencl {

// The lattice's node types: (nx + 2) x (ny + 2) padded nodes, row-major from (-1, -1) as
// lbm::Geometry lays them out; 0 fluid, 1 wall at rest, 2 wall moving at wall_u, 3 free slip
// with its normal along y, 4 free slip with its normal along x. Along a periodic direction
// the ghost layer is not read.
struct LatticeSpec {
  int nx = 0, ny = 0;
  bool periodic_x = true, periodic_y = true;
  std::vector<std::uint8_t> types;  // empty: every node fluid, the ghost layer walls
  std::vector<double> wall_u;       // ux, uy of each padded node (moving walls; empty: none)
};

class LatticeFluid {
 public:
  // a lattice at relaxation time tau and TRT magic parameter `magic`, populations stored in
  // float (`single`) or double (the device must support doubles)
  LatticeFluid(const DeviceContext& ctx, const LatticeSpec& lattice, double tau, double magic, bool single);
  ~LatticeFluid();
  // a uniform body force density, lattice units (0, 0: none)
  void set_force(double fx, double fy);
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
