// The OpenCL fluid against the CPU solver, on PoCL (scripts/deps installs it): the same
// populations bit for bit, on odd-sized lattices that are no multiple of the work group,
// periodic, and with walls, an obstacle and a body force.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/config.hpp"
#include "lbm/fluid.hpp"
#include "lbm/lattice.hpp"
#include "opencl/assets.hpp"
#include "opencl/device.hpp"
#include "opencl/fluid_backend.hpp"
#include "opencl/lattice_fluid.hpp"
#include "opencl/runtime.hpp"

using namespace runout;

namespace {

// the first device with doubles (PoCL's CPU device here); skips where there is none
bool have_device() {
  const auto inv = opencl::inventory();
  return inv.loaded && !inv.devices.empty();
}

// a shear wave plus a density bump: every population moves
void init(int nx, int ny, int, int x, int y, double& rho, double& ux, double& uy) {
  const double k = 2.0 * std::numbers::pi / ny, q = 2.0 * std::numbers::pi / nx;
  ux = 0.05 * std::sin(k * y);
  uy = 0.02 * std::cos(q * x);
  rho = 1.0 + 0.01 * std::cos(q * x) * std::sin(k * y);
}

// the unshifted populations f_i = g_i + w_i of the CPU solver, laid out as LatticeFluid's
// (f[k * nx * ny + x + nx * y]); its shifted state is not exposed, and f - w would round
std::vector<double> cpu_populations(const lbm::Fluid& f, int nx, int ny) {
  std::vector<double> out(std::size_t(9) * nx * ny);
  double d[9];
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      f.distributions(x, y, d);
      for (int k = 0; k < 9; ++k) out[std::size_t(k) * nx * ny + x + std::size_t(nx) * y] = d[k];
    }
  return out;
}

// the CPU solver and the device from the same start on the same lattice, `steps` steps on;
// `walls` marks nodes inside the domain as walls, and the sides that are not periodic are walls
struct Case {
  lbm::Collision collision = lbm::Collision::trt;
  double smagorinsky = 0;
  double tau = 0.6;
};
void compare(int nx, int ny, bool single, long steps, bool periodic_y = true, double fx = 0, double fy = 0,
             const std::vector<std::pair<int, int>>& walls = {}, bool lid = false, bool free_slip = false,
             const Case& op = {}, bool open = false) {
  lbm::FluidParams p;
  p.tau = op.tau;
  p.collision = op.collision;
  p.smagorinsky = op.smagorinsky;
  p.single_precision = single;
  p.threads = 1;
  p.force_x = fx;
  p.force_y = fy;
  lbm::Geometry geo(nx, ny, !lid && !free_slip && !open, periodic_y);
  if (open) {  // a channel: a velocity inlet on the west side, an open outlet on the east
    geo.set_side('W', lbm::Node::velocity, {0.03, 0.0});
    lbm::BoundaryValue out;
    out.rho = 1.001;
    geo.set_side('E', lbm::Node::pressure, out);
  }
  for (auto [x, y] : walls) geo.set(x, y, lbm::Node::wall);
  if (lid) geo.set_side('N', lbm::Node::velocity, {0.08, 0.01});
  if (free_slip) {
    lbm::BoundaryValue top;
    top.normal_axis = 1;
    geo.set_side('N', lbm::Node::free_slip, top);
    lbm::BoundaryValue side;
    side.normal_axis = 0;
    geo.set_side('E', lbm::Node::free_slip, side);
  }
  auto cpu = lbm::make_fluid(geo, p);
  auto dev = opencl::make_device_fluid(geo, p, "0");
  const auto start = [&](int x, int y, double& rho, double& ux, double& uy) { init(nx, ny, 0, x, y, rho, ux, uy); };
  cpu->init_equilibrium(start);
  dev->init_equilibrium(start);
  // the fluid nodes only (a wall node's populations mean nothing)
  const auto fluid_only = [&](std::vector<double> v) {
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        if (geo.type(x, y) != lbm::Node::fluid)
          for (int k = 0; k < 9; ++k) v[std::size_t(k) * nx * ny + x + std::size_t(nx) * y] = 0;
    return v;
  };
  ASSERT_EQ(fluid_only(cpu_populations(*cpu, nx, ny)), fluid_only(cpu_populations(*dev, nx, ny))) << "the two start apart";
  cpu->step(steps);
  dev->step(steps);
  const auto a = fluid_only(cpu_populations(*cpu, nx, ny)), b = fluid_only(cpu_populations(*dev, nx, ny));
  ASSERT_EQ(a.size(), b.size());
  std::size_t differ = 0, first = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i] && differ++ == 0) first = i;
  EXPECT_EQ(differ, 0u) << nx << " x " << ny << (single ? " float" : " double") << ", " << name(op.collision)
                        << (op.smagorinsky > 0 ? " LES" : "") << ": first at population "
                        << first / (std::size_t(nx) * ny) << ", node " << first % (std::size_t(nx) * ny) << ": cpu "
                        << a[first] << ", device " << b[first];
  EXPECT_EQ(cpu->hash(), dev->hash());
}

}  // namespace

TEST(OpenClFluid, PeriodicTrtMatchesTheCpuBitForBitInDouble) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  compare(61, 47, false, 50);
  compare(16, 4, false, 7);
}

TEST(OpenClFluid, PeriodicTrtMatchesTheCpuBitForBitInFloat) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  compare(61, 47, true, 50);
}

TEST(OpenClFluid, AChannelWithWallsAnObstacleAndABodyForceMatchesTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  // periodic along x, walls on the bed and the lid, a block of wall nodes inside, driven by
  // a body force along x: the Poiseuille set-up with an obstacle in it
  std::vector<std::pair<int, int>> block;
  for (int x = 20; x < 26; ++x)
    for (int y = 10; y < 17; ++y) block.push_back({x, y});
  compare(61, 33, false, 200, false, 2e-6, 0.0, block);
  compare(61, 33, true, 200, false, 2e-6, 1e-6, block);
}

TEST(OpenClFluid, ABoxWithAMovingLidMatchesTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  // walls on three sides, the lid moving (with a normal component, so every term counts)
  compare(37, 29, false, 300, false, 0.0, 0.0, {}, true);
  compare(37, 29, true, 300, false, 0.0, 0.0, {}, true);
}

TEST(OpenClFluid, FreeSlipWallsMatchTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  // a free-slip lid (the collapse's) and a free-slip end wall, walls elsewhere, an obstacle
  // and a diagonal force, so populations reach the free-slip corners too
  std::vector<std::pair<int, int>> block;
  for (int x = 10; x < 14; ++x)
    for (int y = 3; y < 9; ++y) block.push_back({x, y});
  compare(41, 23, false, 300, false, 2e-6, 1e-6, block, false, true);
  compare(41, 23, true, 300, false, 2e-6, 1e-6, block, false, true);
}

TEST(OpenClFluid, EveryCollisionOperatorAndTheSmagorinskyModelMatchTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  std::vector<std::pair<int, int>> block;
  for (int x = 10; x < 14; ++x)
    for (int y = 3; y < 9; ++y) block.push_back({x, y});
  for (const auto op : {lbm::Collision::bgk, lbm::Collision::trt, lbm::Collision::mrt})
    for (const double les : {0.0, 0.2})
      for (const bool single : {false, true}) {
        // near tau = 1/2 (the collapse's) where the sub-grid viscosity matters
        compare(41, 23, single, 200, false, 2e-6, 1e-6, block, false, true, {op, les, 0.52});
        compare(29, 31, single, 100, true, 0.0, 0.0, {}, false, false, {op, les, 0.6});
      }
}

TEST(OpenClFluid, AnInletAndAnOpenOutletMatchTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  std::vector<std::pair<int, int>> block;
  for (int x = 12; x < 17; ++x)
    for (int y = 8; y < 14; ++y) block.push_back({x, y});
  for (const bool single : {false, true}) compare(43, 25, single, 300, false, 0.0, 0.0, block, false, false, {}, true);
}

TEST(OpenClFluid, NodeTypesTheDeviceCannotDoAreRefused) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  opencl::LatticeSpec spec{8, 8, false, false, std::vector<std::uint8_t>(100, 0), {}};
  spec.types[0] = 6;  // a partially covered node
  lbm::FluidParams p;
  p.single_precision = true;
  EXPECT_THROW(opencl::LatticeFluid(ctx, spec, p), Error);
  spec.types.resize(99);
  EXPECT_THROW(opencl::LatticeFluid(ctx, spec, p), Error);
  // partially saturated cells through lbm::Fluid: a usage error naming the key
  lbm::Geometry geo(8, 8);
  p.psm = true;
  try {
    opencl::make_device_fluid(geo, p, "0");
    FAIL() << "partially saturated cells on the device";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::usage);
    EXPECT_NE(std::string(e.what()).find("fluid.backend"), std::string::npos) << e.what();
  }
}

TEST(OpenClFluid, AKernelThatDoesNotBuildIsAUsageErrorWithItsLog) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  try {
    opencl::Program bad(ctx, "__kernel void k(__global float* a) { a[0] = undeclared_name; }", "", "broken.cl");
    FAIL() << "a broken kernel built";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::usage);
    const std::string m = e.what();
    EXPECT_NE(m.find("broken.cl does not build"), std::string::npos) << m;
    EXPECT_NE(m.find("undeclared_name"), std::string::npos) << m;  // the compiler's log
  }
}

TEST(OpenClFluid, AnUnknownDeviceNamesWhatThereIs) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  try {
    opencl::DeviceContext ctx("no-such-device");
    FAIL() << "found a device that does not exist";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::usage);
    EXPECT_NE(std::string(e.what()).find("runout devices"), std::string::npos) << e.what();
  }
}

// The fluid and the grains of a run on one device share its context and queue: the device
// asked for by index or by name is one context while either holds it, a new one after both let go
TEST(OpenClFluid, OneDeviceIsOneContextWhileItIsHeld) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  const auto inv = opencl::inventory();
  const std::string name = inv.devices.front().name;
  auto a = opencl::shared_context("0");
  auto b = opencl::shared_context(name.substr(0, 8));
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(a->device().name, name);
  std::weak_ptr<const opencl::DeviceContext> seen = a;
  a.reset();
  EXPECT_FALSE(seen.expired()) << "still held by the other";
  b.reset();
  EXPECT_TRUE(seen.expired()) << "let go by both";
  EXPECT_NE(opencl::shared_context("0"), nullptr);
  EXPECT_THROW(opencl::shared_context("no-such-device"), Error);
}

TEST(OpenClFluid, TheKernelsAreEmbedded) {
  EXPECT_NE(opencl::asset("kernels/d2q9_step.cl").find("d2q9_step"), std::string::npos);
  EXPECT_NE(opencl::asset("kernels/discs.cl").find("disc_links"), std::string::npos);
  EXPECT_THROW(opencl::asset("kernels/none.cl"), Error);
}
