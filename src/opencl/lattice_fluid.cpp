#include "opencl/lattice_fluid.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "opencl/assets.hpp"
#include "opencl/internal.hpp"

namespace runout::opencl {

struct LatticeFluid::Impl {
  const DeviceContext::Impl* c = nullptr;
  std::unique_ptr<Program> program;
  cl_kernel kernel = nullptr;
  cl_mem buf[2] = {nullptr, nullptr};
  cl_mem types = nullptr, wall_u = nullptr;
  int nx = 0, ny = 0, periodic = 0;
  double fx = 0, fy = 0;
  bool single = false;
  double omega_p = 0, omega_m = 0;
  std::size_t bytes() const { return std::size_t(9) * std::size_t(nx) * std::size_t(ny) * (single ? 4 : 8); }
};

LatticeFluid::LatticeFluid(const DeviceContext& ctx, const LatticeSpec& lattice, double tau, double magic, bool single)
    : impl_(std::make_unique<Impl>()) {
  const int nx = lattice.nx, ny = lattice.ny;
  if (nx < 1 || ny < 1) throw config_error("OpenCL fluid: the lattice must have at least one node");
  const std::size_t padded = std::size_t(nx + 2) * std::size_t(ny + 2);
  std::vector<std::uint8_t> types = lattice.types;
  if (types.empty()) {
    types.assign(padded, 0);
    for (int x = -1; x <= nx; ++x) types[std::size_t(x + 1)] = types[std::size_t(ny + 1) * (nx + 2) + (x + 1)] = 1;
    for (int y = -1; y <= ny; ++y) types[std::size_t(y + 1) * (nx + 2)] = types[std::size_t(y + 1) * (nx + 2) + nx + 1] = 1;
  }
  if (types.size() != padded) throw config_error("OpenCL fluid: the node types must cover (nx + 2) x (ny + 2) nodes");
  for (auto t : types)
    if (t > 4)
      throw config_error("OpenCL fluid: node type " + std::to_string(int(t)) +
                         "; allowed on the device: 0 fluid, 1 wall at rest, 2 moving wall, 3 and 4 free slip");
  std::vector<double> wall_u = lattice.wall_u;
  if (wall_u.empty()) wall_u.assign(2 * padded, 0.0);
  if (wall_u.size() != 2 * padded) throw config_error("OpenCL fluid: the wall velocities must cover 2 (nx + 2) (ny + 2) values");
  if (!(tau > 0.5)) throw config_error("OpenCL fluid: tau must be > 1/2");
  const bool moving = std::find(types.begin(), types.end(), std::uint8_t(2)) != types.end();
  if (moving && !ctx.device().doubles)
    throw config_error("OpenCL device " + ctx.device().name + " has no doubles, which the moving walls' momentum term needs");
  if (!single && !ctx.device().doubles)
    throw config_error("OpenCL device " + ctx.device().name + " has no doubles; allowed: fluid.precision = \"float\"");
  Impl& m = *impl_;
  m.c = &ctx.impl();
  m.nx = nx;
  m.ny = ny;
  m.single = single;
  m.periodic = (lattice.periodic_x ? 1 : 0) | (lattice.periodic_y ? 2 : 0);
  // as the CPU collider takes them (lbm/fluid.cpp): in double, then to the storage type
  m.omega_p = 1.0 / tau;
  m.omega_m = 1.0 / (0.5 + magic / (tau - 0.5));
  // float division and sqrt correctly rounded, as on the CPU
  std::string options = single ? "-DREAL=float -cl-fp32-correctly-rounded-divide-sqrt" : "-DREAL=double -DREAL_IS_DOUBLE";
  if (moving) options += " -DMOVING_WALLS";
  m.program = std::make_unique<Program>(ctx, std::string(asset("kernels/d2q9_trt.cl")), options, "kernels/d2q9_trt.cl");
  cl_int e = CL_SUCCESS;
  m.kernel = m.c->api->CreateKernel(m.program->impl().program, "trt_step", &e);
  check(e, "clCreateKernel(trt_step)");
  m.types = m.c->api->CreateBuffer(m.c->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, types.size(), types.data(), &e);
  check(e, "clCreateBuffer(types)");
  m.wall_u = m.c->api->CreateBuffer(m.c->context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, wall_u.size() * sizeof(double),
                                    wall_u.data(), &e);
  check(e, "clCreateBuffer(wall_u)");
  for (auto& b : m.buf) {
    b = m.c->api->CreateBuffer(m.c->context, CL_MEM_READ_WRITE, m.bytes(), nullptr, &e);
    check(e, "clCreateBuffer");
  }
  set(std::vector<double>(std::size_t(9) * std::size_t(nx) * std::size_t(ny), 0.0));
}

LatticeFluid::~LatticeFluid() {
  if (!impl_ || !impl_->c) return;
  for (auto& b : impl_->buf)
    if (b) impl_->c->api->ReleaseMemObject(b);
  if (impl_->types) impl_->c->api->ReleaseMemObject(impl_->types);
  if (impl_->wall_u) impl_->c->api->ReleaseMemObject(impl_->wall_u);
  if (impl_->kernel) impl_->c->api->ReleaseKernel(impl_->kernel);
}

void LatticeFluid::set_force(double fx, double fy) {
  impl_->fx = fx;
  impl_->fy = fy;
}

void LatticeFluid::set(const std::vector<double>& g) {
  const Impl& m = *impl_;
  const std::size_t n = std::size_t(9) * std::size_t(m.nx) * std::size_t(m.ny);
  if (g.size() != n) throw config_error("OpenCL fluid: set() needs 9 nx ny populations");
  if (m.single) {
    std::vector<float> f(g.begin(), g.end());
    check(m.c->api->EnqueueWriteBuffer(m.c->queue, m.buf[steps_ & 1], CL_TRUE, 0, m.bytes(), f.data(), 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
  } else {
    check(m.c->api->EnqueueWriteBuffer(m.c->queue, m.buf[steps_ & 1], CL_TRUE, 0, m.bytes(), g.data(), 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
  }
}

std::vector<double> LatticeFluid::get() const {
  const Impl& m = *impl_;
  const std::size_t n = std::size_t(9) * std::size_t(m.nx) * std::size_t(m.ny);
  std::vector<double> g(n);
  if (m.single) {
    std::vector<float> f(n);
    check(m.c->api->EnqueueReadBuffer(m.c->queue, m.buf[steps_ & 1], CL_TRUE, 0, m.bytes(), f.data(), 0, nullptr, nullptr),
          "clEnqueueReadBuffer");
    std::copy(f.begin(), f.end(), g.begin());
  } else {
    check(m.c->api->EnqueueReadBuffer(m.c->queue, m.buf[steps_ & 1], CL_TRUE, 0, m.bytes(), g.data(), 0, nullptr, nullptr),
          "clEnqueueReadBuffer");
  }
  return g;
}

void LatticeFluid::step(long n) {
  Impl& m = *impl_;
  const auto* a = m.c->api;
  const float f32[4] = {float(m.omega_p), float(m.omega_m), float(m.fx), float(m.fy)};
  const double f64[4] = {m.omega_p, m.omega_m, m.fx, m.fy};
  const int has_force = m.fx != 0 || m.fy != 0;
  // the launch rounded up to whole work groups of 16 x 4 (the kernel skips the excess)
  const size_t local[2] = {16, 4};
  const size_t global[2] = {(size_t(m.nx) + 15) / 16 * 16, (size_t(m.ny) + 3) / 4 * 4};
  const auto real_arg = [&](cl_uint i, int k) {
    if (m.single) check(a->SetKernelArg(m.kernel, i, sizeof(float), &f32[k]), "clSetKernelArg");
    else check(a->SetKernelArg(m.kernel, i, sizeof(double), &f64[k]), "clSetKernelArg");
  };
  check(a->SetKernelArg(m.kernel, 2, sizeof(cl_mem), &m.types), "clSetKernelArg");
  check(a->SetKernelArg(m.kernel, 3, sizeof(cl_mem), &m.wall_u), "clSetKernelArg");
  check(a->SetKernelArg(m.kernel, 4, sizeof(int), &m.nx), "clSetKernelArg");
  check(a->SetKernelArg(m.kernel, 5, sizeof(int), &m.ny), "clSetKernelArg");
  check(a->SetKernelArg(m.kernel, 6, sizeof(int), &m.periodic), "clSetKernelArg");
  real_arg(7, 0);
  real_arg(8, 1);
  check(a->SetKernelArg(m.kernel, 9, sizeof(int), &has_force), "clSetKernelArg");
  real_arg(10, 2);
  real_arg(11, 3);
  for (long s = 0; s < n; ++s) {
    cl_mem src = m.buf[steps_ & 1], dst = m.buf[(steps_ + 1) & 1];
    check(a->SetKernelArg(m.kernel, 0, sizeof(cl_mem), &src), "clSetKernelArg");
    check(a->SetKernelArg(m.kernel, 1, sizeof(cl_mem), &dst), "clSetKernelArg");
    check(a->EnqueueNDRangeKernel(m.c->queue, m.kernel, 2, nullptr, global, local, 0, nullptr, nullptr),
          "clEnqueueNDRangeKernel(trt_step)");
    ++steps_;
  }
  check(a->Finish(m.c->queue), "clFinish");
}

}  // namespace runout::opencl
