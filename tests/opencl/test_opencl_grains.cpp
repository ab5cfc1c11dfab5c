// The grains on the OpenCL device (opencl::DeviceGrains) against dem::step on one thread, on
// PoCL: grains dropped into a box collapse once its gate goes, with and without rolling
// resistance, on a slope, under an external force. The device runs the host's arithmetic in
// the host's order and builds the neighbour list as the host does, so the states agree to the
// bit: positions, velocities, angles, the contact history, and the list, rebuilt at the same
// steps with the same entries.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dem/dem.hpp"
#include "opencl/device.hpp"
#include "opencl/device_grains.hpp"
#include "opencl/runtime.hpp"

namespace runout {
namespace {

bool have_device() {
  const auto inv = opencl::inventory();
  return inv.loaded && !inv.devices.empty();
}

// about `n` grains of 0.8-0.9 mm on a grid, the largest touching, thrown about at up to
// 0.05 m/s in a box 24 mm wide whose right wall (the gate) goes at t_gate
struct Grains {
  dem::Model model;
  dem::State state;
};
Grains dropped(int n, double mu_r, double slope_deg, double t_gate, unsigned seed) {
  dem::Material mat;
  mat.mu_roll = mu_r;
  const double r_min = 0.8e-3, r_max = 0.9e-3, L = 24e-3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x, y, r;
  const int cols = int(L / (2.0 * r_max));
  for (int k = 0; k < n; ++k) {
    const int i = k % cols, j = k / cols;
    r.push_back(r_min + (r_max - r_min) * u(rng));
    x.push_back((i + 0.5) * 2.0 * r_max);
    y.push_back((j + 0.5) * 2.0 * r_max);
  }
  std::vector<dem::Wall> walls = {{-L, 0.0, 6 * L, 0.0, "floor"}, {0.0, 0.0, 0.0, 4 * L, "left"}, {L, 0.0, L, 4 * L, "gate"}};
  walls[2].remove_at_si = t_gate;
  const auto [gx, gy] = dem::gravity(g_si, slope_deg);
  Grains g{dem::make_model(mat, walls, gx, gy, dem::time_step(mat, r_min, 28), 0.2 * r_max, 1), {}};
  g.state = dem::make_state(g.model, x, y, r);
  for (std::size_t k = 0; k < x.size(); ++k) {
    g.state.vx[k] = 0.1 * (u(rng) - 0.5);
    g.state.vy[k] = 0.1 * (u(rng) - 0.5);
    g.state.omega[k] = 100.0 * (u(rng) - 0.5);
  }
  return g;
}

// the two states the same to the bit, the history and the list too
void expect_same(const dem::State& a, const dem::State& b, const std::string& what) {
  EXPECT_EQ(dem::state_hash(a), dem::state_hash(b)) << what;
  EXPECT_EQ(a.fx, b.fx) << what;
  EXPECT_EQ(a.torque, b.torque) << what;
  EXPECT_EQ(a.contacts.pi, b.contacts.pi) << what;
  EXPECT_EQ(a.contacts.pj, b.contacts.pj) << what;
  EXPECT_EQ(a.contacts.cn, b.contacts.cn) << what;
  EXPECT_EQ(a.contacts.xi, b.contacts.xi) << what;
  EXPECT_EQ(a.contacts.roll, b.contacts.roll) << what;
  EXPECT_EQ(a.contacts.wi, b.contacts.wi) << what;
  EXPECT_EQ(a.contacts.ww, b.contacts.ww) << what;
  EXPECT_EQ(a.contacts.wcn, b.contacts.wcn) << what;
  EXPECT_EQ(a.contacts.wxi, b.contacts.wxi) << what;
  EXPECT_EQ(a.contacts.wroll, b.contacts.wroll) << what;
  EXPECT_EQ(a.contacts.x0, b.contacts.x0) << what;
  EXPECT_EQ(a.contacts.y0, b.contacts.y0) << what;
  EXPECT_EQ(a.contacts.rebuilds, b.contacts.rebuilds) << what;
  EXPECT_EQ(a.step, b.step) << what;
  EXPECT_EQ(a.t_si, b.t_si) << what;
}

TEST(OpenClGrains, AStepIsTheHostsOnOneThreadToTheBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  for (const double mu_r : {0.0, 0.3}) {
    const std::string what = "mu_r " + std::to_string(mu_r);
    Grains host = dropped(200, mu_r, 7.5, 15e-3, 1);
    const Grains start = host;
    opencl::DeviceGrains dev(ctx, start.model, start.state);
    const long steps = 12000;  // (34 ms) the gate goes part-way
    std::size_t touching = 0;  // pairs in contact, summed over the run's tenths
    for (int k = 0; k < 10; ++k) {
      dem::step(host.model, host.state, steps / 10);
      dev.step(steps / 10);
      touching += dem::contact_pairs(host.model, host.state).size();
    }
    const dem::State& d = dev.state();
    expect_same(host.state, d, what);
    EXPECT_GT(host.state.contacts.rebuilds, 50) << what << ": the list was rebuilt on the way";
    EXPECT_GT(touching, 2 * dem::size(host.state)) << what << ": grains in contact";
    EXPECT_EQ(host.state.wall_active, d.wall_active) << what;
    EXPECT_FALSE(d.wall_active[2]) << what << ": the gate went";
    // one wait a run of 32 steps for the rebuild flag, two more a rebuild (its size, and the
    // rest of the run it cut short)
    EXPECT_LE(dev.host_syncs(), steps / 32 + 10 + 2 * d.contacts.rebuilds + 8) << what;
  }
}

// A coupled run steps the grains a fluid step's substeps at a time: the device takes them
// ahead of its rebuild flag, reads it once, and when a rebuild was due on the way goes again
// up to that step, rebuilds, and goes on
TEST(OpenClGrains, ASubstepsCallWaitsOnceAndIsTheHostsToTheBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  Grains host = dropped(200, 0.3, 7.5, 4e-3, 4);
  const Grains start = host;
  opencl::DeviceGrains dev(ctx, start.model, start.state);
  const long calls = 600, substeps = 7;
  for (long k = 0; k < calls; ++k) {
    dem::step(host.model, host.state, substeps);
    dev.step(substeps);
  }
  const long syncs = dev.host_syncs();
  const dem::State& d = dev.state();
  expect_same(host.state, d, "600 calls of 7 steps");
  EXPECT_GT(d.contacts.rebuilds, 10) << "some calls had to go again";
  // one wait a call; a call that needed a rebuild twice more: for the list's size and for the
  // rest of its steps
  EXPECT_LE(syncs, calls + 2 * d.contacts.rebuilds + 8);
}

// Read light, each call brings back the motion only (what a coupled step reads), the same as
// the host's; state() then brings the rest, the same too
TEST(OpenClGrains, ALightReadIsTheHostsMotionAndTheRestComesWhenAsked) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  Grains host = dropped(150, 0.3, 5.0, 2e-3, 6);
  const Grains start = host;
  opencl::DeviceGrains dev(ctx, start.model, start.state);
  dev.reads(opencl::DeviceGrains::Read::motion);
  dem::State motion = start.state;
  for (int k = 0; k < 300; ++k) {
    dem::step(host.model, host.state, 7);
    dev.step(7);
    dev.motion_into(motion);
    ASSERT_EQ(motion.x, host.state.x) << "call " << k;
    ASSERT_EQ(motion.vy, host.state.vy) << "call " << k;
    ASSERT_EQ(motion.omega, host.state.omega) << "call " << k;
    ASSERT_EQ(motion.fx, host.state.fx) << "call " << k;
    ASSERT_EQ(motion.step, host.state.step) << "call " << k;
  }
  EXPECT_EQ(motion.wall_active, host.state.wall_active);
  EXPECT_NE(motion.contacts.xi, host.state.contacts.xi) << "the history stayed behind";
  expect_same(host.state, dev.state(), "300 light calls of 7 steps, then the whole state");
}

TEST(OpenClGrains, InPiecesAndBackOnTheHostItGoesOnAsOneRun) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  Grains host = dropped(150, 0.3, 0.0, 0.0, 2);
  const Grains start = host;
  dem::step(host.model, host.state, 2000);
  opencl::DeviceGrains dev(ctx, start.model, start.state);
  for (int k = 0; k < 20; ++k) dev.step(1);
  dev.step(980);
  dem::State back = dev.state();
  dem::step(start.model, back, 1000);  // the host goes on from the device's state
  expect_same(host.state, back, "device 1,000 steps in pieces, then the host 1,000");
}

TEST(OpenClGrains, AnExternalForceAndAWallSwitchedOffAreTheHosts) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  Grains host = dropped(120, 0.3, 2.5, 1.0, 3);
  const std::size_t n = dem::size(host.state);
  std::vector<double> fx(n), fy(n), tq(n);
  for (std::size_t k = 0; k < n; ++k) {
    fx[k] = 0.02 * std::sin(double(k));
    fy[k] = 0.01 * std::cos(double(k));
    tq[k] = 1e-6 * std::sin(3.0 * double(k));
  }
  const Grains start = host;
  opencl::DeviceGrains dev(ctx, start.model, start.state);
  host.state.fx_ext = fx;
  host.state.fy_ext = fy;
  host.state.torque_ext = tq;
  host.state.external = true;
  dev.set_external(fx, fy, tq);
  dem::step(host.model, host.state, 800);
  dev.step(800);
  dem::set_wall_active(host.model, host.state, "gate", false);
  dev.set_wall_active("gate", false);
  dem::step(host.model, host.state, 800);
  dev.step(800);
  expect_same(host.state, dev.state(), "an external force, then the gate switched off");
}

// The list is built on a grid fixed over the grains and walls at the start: grains thrown out
// of it (a row of them together, far above the box) count in its edge cells and still find
// each other, as the host's grid over wherever they are finds them
TEST(OpenClGrains, TheListOfGrainsThatLeaveTheGridIsTheHosts) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  opencl::DeviceContext ctx("0");
  Grains host = dropped(160, 0.0, 0.0, 1.0, 5);
  // the top two rows thrown up at 4 m/s: out of the walls' box in ~20 ms
  const std::size_t n = dem::size(host.state);
  for (std::size_t k = n - 26; k < n; ++k) {
    host.state.vx[k] = 0.0;
    host.state.vy[k] = 4.0;
    host.state.omega[k] = 0.0;
  }
  const Grains start = host;
  opencl::DeviceGrains dev(ctx, start.model, start.state);
  const long steps = 9000;
  for (int k = 0; k < 9; ++k) {
    dem::step(host.model, host.state, steps / 9);
    dev.step(steps / 9);
  }
  const dem::State& d = dev.state();
  expect_same(host.state, d, "grains out of the grid");
  const double top = 4 * 24e-3;
  int out = 0;
  for (std::size_t k = 0; k < n; ++k) out += d.y[k] > top;
  EXPECT_GE(out, 10) << "grains left the grid";
  int pairs_out = 0;
  for (std::size_t p = 0; p < d.contacts.pi.size(); ++p) pairs_out += d.y[std::size_t(d.contacts.pi[p])] > top;
  EXPECT_GE(pairs_out, 5) << "the thrown grains are still each other's neighbours";
}

}  // namespace
}  // namespace runout
