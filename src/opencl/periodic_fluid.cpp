#include "opencl/periodic_fluid.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "opencl/assets.hpp"
#include "opencl/internal.hpp"

namespace runout::opencl {

struct PeriodicFluid::Impl {
  const DeviceContext::Impl* c = nullptr;
  std::unique_ptr<Program> program;
  cl_kernel kernel = nullptr;
  cl_mem buf[2] = {nullptr, nullptr};
  int nx = 0, ny = 0;
  bool single = false;
  double omega_p = 0, omega_m = 0;
  std::size_t bytes() const { return std::size_t(9) * std::size_t(nx) * std::size_t(ny) * (single ? 4 : 8); }
};

PeriodicFluid::PeriodicFluid(const DeviceContext& ctx, int nx, int ny, double tau, double magic, bool single)
    : impl_(std::make_unique<Impl>()) {
  if (nx < 1 || ny < 1) throw config_error("OpenCL fluid: the lattice must have at least one node");
  if (!(tau > 0.5)) throw config_error("OpenCL fluid: tau must be > 1/2");
  if (!single && !ctx.device().doubles)
    throw config_error("OpenCL device " + ctx.device().name + " has no doubles; allowed: fluid.precision = \"float\"");
  Impl& m = *impl_;
  m.c = &ctx.impl();
  m.nx = nx;
  m.ny = ny;
  m.single = single;
  // as the CPU collider takes them (lbm/fluid.cpp): in double, then to the storage type
  m.omega_p = 1.0 / tau;
  m.omega_m = 1.0 / (0.5 + magic / (tau - 0.5));
  // float division and sqrt correctly rounded, as on the CPU
  const std::string options = single ? "-DREAL=float -cl-fp32-correctly-rounded-divide-sqrt"
                                     : "-DREAL=double -DREAL_IS_DOUBLE";
  m.program = std::make_unique<Program>(ctx, std::string(asset("kernels/d2q9_trt.cl")), options, "kernels/d2q9_trt.cl");
  cl_int e = CL_SUCCESS;
  m.kernel = m.c->api->CreateKernel(m.program->impl().program, "trt_periodic", &e);
  check(e, "clCreateKernel(trt_periodic)");
  for (auto& b : m.buf) {
    b = m.c->api->CreateBuffer(m.c->context, CL_MEM_READ_WRITE, m.bytes(), nullptr, &e);
    check(e, "clCreateBuffer");
  }
  set(std::vector<double>(std::size_t(9) * std::size_t(nx) * std::size_t(ny), 0.0));
}

PeriodicFluid::~PeriodicFluid() {
  if (!impl_ || !impl_->c) return;
  for (auto& b : impl_->buf)
    if (b) impl_->c->api->ReleaseMemObject(b);
  if (impl_->kernel) impl_->c->api->ReleaseKernel(impl_->kernel);
}

void PeriodicFluid::set(const std::vector<double>& g) {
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

std::vector<double> PeriodicFluid::get() const {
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

void PeriodicFluid::step(long n) {
  Impl& m = *impl_;
  const auto* a = m.c->api;
  const float opf = float(m.omega_p), omf = float(m.omega_m);
  // the launch rounded up to whole work groups of 16 x 4 (the kernel skips the excess)
  const size_t local[2] = {16, 4};
  const size_t global[2] = {(size_t(m.nx) + 15) / 16 * 16, (size_t(m.ny) + 3) / 4 * 4};
  for (long s = 0; s < n; ++s) {
    cl_mem src = m.buf[steps_ & 1], dst = m.buf[(steps_ + 1) & 1];
    check(a->SetKernelArg(m.kernel, 0, sizeof(cl_mem), &src), "clSetKernelArg");
    check(a->SetKernelArg(m.kernel, 1, sizeof(cl_mem), &dst), "clSetKernelArg");
    check(a->SetKernelArg(m.kernel, 2, sizeof(int), &m.nx), "clSetKernelArg");
    check(a->SetKernelArg(m.kernel, 3, sizeof(int), &m.ny), "clSetKernelArg");
    if (m.single) {
      check(a->SetKernelArg(m.kernel, 4, sizeof(float), &opf), "clSetKernelArg");
      check(a->SetKernelArg(m.kernel, 5, sizeof(float), &omf), "clSetKernelArg");
    } else {
      check(a->SetKernelArg(m.kernel, 4, sizeof(double), &m.omega_p), "clSetKernelArg");
      check(a->SetKernelArg(m.kernel, 5, sizeof(double), &m.omega_m), "clSetKernelArg");
    }
    check(a->EnqueueNDRangeKernel(m.c->queue, m.kernel, 2, nullptr, global, local, 0, nullptr, nullptr),
          "clEnqueueNDRangeKernel(trt_periodic)");
    ++steps_;
  }
  check(a->Finish(m.c->queue), "clFinish");
}

}  // namespace runout::opencl
