// The moving discs on the OpenCL device against the CPU solver, on PoCL: the solid map, the
// interpolated bounce-back links, the refill of uncovered nodes, the mass correction, the
// absorbing layer and checkpoints across the two backends. The populations agree bit for bit
// where the arithmetic is the same; the forces are summed in another order (the CPU's vector
// lanes, the device's work-group tree) and agree to a tolerance a wrong link would break.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/archive.hpp"
#include "lbm/fluid.hpp"
#include "lbm/lattice.hpp"
#include "opencl/fluid_backend.hpp"
#include "opencl/runtime.hpp"

using namespace runout;

namespace {

bool have_device() {
  const auto inv = opencl::inventory();
  return inv.loaded && !inv.devices.empty();
}

// The collapse's box on a small odd lattice: walls on the bed and the sides, a free-slip lid.
lbm::Geometry box(int nx, int ny) {
  lbm::Geometry geo(nx, ny);
  lbm::BoundaryValue lid;
  lid.normal_axis = 1;
  geo.set_side('N', lbm::Node::free_slip, lid);
  return geo;
}

lbm::FluidParams params(bool single) {
  lbm::FluidParams p;
  p.tau = 0.52;
  p.smagorinsky = 0.2;  // the collapse's
  p.single_precision = single;
  p.threads = 2;
  p.force_x = 1e-6;
  return p;
}

// `count` discs of radius 2.5 to 5.3 on a grid, some pairs overlapping by a fraction of a
// cell as grains in contact do, each moving and turning, at step s. `fast`: all of them
// carried along a quarter of a cell a step besides (several nodes side by side uncovered at
// once; the overlaps stay as shallow as grains' contacts, which the CPU's solid map assumes)
std::vector<lbm::Disc> discs_at(int count, long s, bool fast = false) {
  std::vector<lbm::Disc> d;
  for (int n = 0; n < count; ++n) {
    const int i = n % 5, j = n / 5;
    lbm::Disc q;
    q.r = 2.5 + 0.4 * ((n * 7) % 8);
    q.ux = 0.01 * std::sin(1.3 * n);
    q.uy = 0.008 * std::cos(0.7 * n);
    q.omega = 0.002 * ((n % 3) - 1);
    q.x = 8.3 + 10.1 * i + (j % 2) * 1.7 + (q.ux + (fast ? 0.25 : 0.0)) * double(s);
    q.y = 7.6 + 9.4 * j + (q.uy + (fast ? 0.15 : 0.0)) * double(s);
    d.push_back(q);
  }
  return d;
}

struct Pair {
  std::unique_ptr<lbm::Fluid> cpu, dev;
  int nx, ny;
  Pair(int nx_, int ny_, bool single) : nx(nx_), ny(ny_) {
    cpu = lbm::make_fluid(box(nx, ny), params(single));
    dev = opencl::make_device_fluid(box(nx, ny), params(single), "0");
    const auto start = [&](int x, int y, double& rho, double& ux, double& uy) {
      ux = 0.02 * std::sin(2 * std::numbers::pi * y / ny);
      uy = 0.01 * std::cos(2 * std::numbers::pi * x / nx);
      rho = 1.0 + 0.002 * std::sin(2 * std::numbers::pi * x / nx);
    };
    cpu->init_equilibrium(start);
    dev->init_equilibrium(start);
  }
  void set_discs(const std::vector<lbm::Disc>& d) {
    cpu->set_discs(d);
    dev->set_discs(d);
  }
  void step() {
    cpu->step(1);
    dev->step(1);
  }
};

// the unshifted populations of every node a fluid node in `f`'s geometry (others 0)
std::vector<double> fluid_populations(const lbm::Fluid& f) {
  const lbm::Geometry& g = f.geometry();
  std::vector<double> out(std::size_t(9) * g.nx() * g.ny(), 0.0);
  double d[9];
  for (int y = 0; y < g.ny(); ++y)
    for (int x = 0; x < g.nx(); ++x)
      if (g.type(x, y) == lbm::Node::fluid) {
        f.distributions(x, y, d);
        for (int k = 0; k < 9; ++k) out[std::size_t(k) * g.nx() * g.ny() + x + std::size_t(g.nx()) * y] = d[k];
      }
  return out;
}

// the same nodes covered, and the populations the same within `tol` (0: bit for bit)
void expect_same_fluid(const lbm::Fluid& a, const lbm::Fluid& b, double tol, const std::string& what) {
  const auto& ta = a.geometry().types();
  const auto& tb = b.geometry().types();
  ASSERT_EQ(ta.size(), tb.size());
  std::size_t differ_types = 0;
  for (std::size_t p = 0; p < ta.size(); ++p) differ_types += ta[p] != tb[p];
  EXPECT_EQ(differ_types, 0u) << what << ": nodes covered on one backend and not the other";
  const auto fa = fluid_populations(a), fb = fluid_populations(b);
  std::size_t differ = 0, first = 0;
  double worst = 0;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    const double e = std::abs(fa[i] - fb[i]);
    if (e > tol && differ++ == 0) first = i;
    worst = std::max(worst, e);
  }
  EXPECT_EQ(differ, 0u) << what << ": " << differ << " populations differ by more than " << tol << " (largest " << worst
                        << "), first at population " << first / (fa.size() / 9) << ", node " << first % (fa.size() / 9)
                        << ": cpu " << fa[first] << ", device " << fb[first];
}

// every disc's force and torque within rel of the largest (or 1e-14 absolute)
void expect_same_forces(const lbm::Fluid& a, const lbm::Fluid& b, double rel, const std::string& what) {
  const auto& fa = a.disc_forces();
  const auto& fb = b.disc_forces();
  ASSERT_EQ(fa.size(), fb.size());
  double scale = 0, worst = 0;
  for (const auto& f : fa) scale = std::max({scale, std::abs(f.fx), std::abs(f.fy), std::abs(f.torque)});
  ASSERT_GT(scale, 0.0) << what << ": no force on any disc";
  for (std::size_t n = 0; n < fa.size(); ++n)
    worst = std::max({worst, std::abs(fa[n].fx - fb[n].fx), std::abs(fa[n].fy - fb[n].fy),
                      std::abs(fa[n].torque - fb[n].torque)});
  EXPECT_LE(worst, rel * scale + 1e-14) << what << ": forces differ by " << worst << " (largest force " << scale << ")";
}

void run_moving(bool single) {
  for (const bool fast : {false, true}) {
    Pair p(61, 47, single);
    const std::string what = std::string(single ? "float" : "double") + (fast ? ", fast" : "");
    for (long s = 0; s < (fast ? 16 : 120); ++s) {
      p.set_discs(discs_at(s < 10 ? 17 : 14, s, fast));  // three discs taken out on the way
      p.step();
    }
    expect_same_fluid(*p.cpu, *p.dev, 0.0, what);
    expect_same_forces(*p.cpu, *p.dev, single ? 2e-5 : 1e-12, what);
    EXPECT_EQ(p.cpu->hash(), p.dev->hash()) << what;
  }
}

}  // namespace

TEST(OpenClDiscs, MovingDiscsMatchTheCpuBitForBitInDouble) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  run_moving(false);
}

TEST(OpenClDiscs, MovingDiscsMatchTheCpuBitForBitInFloat) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  run_moving(true);
}

TEST(OpenClDiscs, NoFluidNodeReadsWhatACoveredNodeHolds) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  Pair p(45, 37, false);
  for (long s = 0; s < 40; ++s) {
    p.set_discs(discs_at(9, s));
    p.dev->fill_covered(std::numeric_limits<double>::quiet_NaN());
    p.step();
    ASSERT_TRUE(p.dev->finite()) << "step " << s;
  }
  expect_same_fluid(*p.cpu, *p.dev, 0.0, "NaN in the covered nodes");
}

TEST(OpenClDiscs, TheMassCorrectionHoldsTheMassAsTheCpuDoes) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  Pair p(61, 47, false);
  p.set_discs(discs_at(12, 0));
  p.cpu->hold_mass(5);
  p.dev->hold_mass(5);
  const double target = p.dev->total_mass();
  EXPECT_NEAR(target, p.cpu->total_mass(), 1e-11 * target);
  for (long s = 1; s <= 100; ++s) {
    p.set_discs(discs_at(12, s));
    p.step();
  }
  // the masses are summed in another order: the corrections agree to round-off
  EXPECT_NE(p.dev->mass_corrected(), 0.0);
  EXPECT_NEAR(p.dev->mass_corrected(), p.cpu->mass_corrected(), 1e-9 * std::abs(p.cpu->mass_corrected()) + 1e-12);
  EXPECT_NEAR(p.dev->total_mass(), p.cpu->total_mass(), 1e-11 * target);
  expect_same_fluid(*p.cpu, *p.dev, 1e-13, "mass correction");
}

TEST(OpenClDiscs, TheAbsorbingLayerMatchesTheCpuBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  for (const bool single : {false, true}) {
    Pair p(61, 47, single);
    // the collapse's layers: under the lid and before the end wall, growing as the square
    const auto sigma = [](int x, int y) {
      const double a = std::max(0.0, double(y - 37)) / 10, b = std::max(0.0, double(x - 50)) / 11;
      const double depth = std::min(1.0, std::max(a, b));
      return 0.05 * depth * depth;
    };
    p.cpu->set_sponge(sigma);
    p.dev->set_sponge(sigma);
    for (long s = 0; s < 80; ++s) {
      p.set_discs(discs_at(8, s));
      p.step();
    }
    expect_same_fluid(*p.cpu, *p.dev, 0.0, single ? "sponge, float" : "sponge, double");
  }
}

TEST(OpenClDiscs, EitherBackendResumesTheOthersCheckpoint) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  for (const bool single : {false, true})
    for (const long split : {30L, 31L}) {  // both parities of the AA layout
      Pair p(53, 41, single);
      p.cpu->hold_mass(7);
      p.dev->hold_mass(7);
      for (long s = 0; s < split; ++s) {
        p.set_discs(discs_at(10, s));
        p.step();
      }
      Archive from_cpu, from_dev;
      p.cpu->save(from_cpu, "fluid/");
      p.dev->save(from_dev, "fluid/");
      auto dev2 = opencl::make_device_fluid(box(53, 41), params(single), "0");
      auto cpu2 = lbm::make_fluid(box(53, 41), params(single));
      dev2->load(from_cpu, "fluid/");
      cpu2->load(from_dev, "fluid/");
      EXPECT_EQ(dev2->steps(), split);
      for (long s = split; s < split + 30; ++s) {
        const auto d = discs_at(10, s);
        for (auto* f : {p.cpu.get(), dev2.get(), cpu2.get()}) {
          f->set_discs(d);
          f->step(1);
        }
      }
      const std::string what = std::string(single ? "float" : "double") + ", split at " + std::to_string(split);
      // (the mass corrections differ by round-off: the masses are summed in another order)
      const double tol = single ? 1e-7 : 1e-13;
      expect_same_fluid(*p.cpu, *dev2, tol, "cpu -> device, " + what);
      expect_same_fluid(*p.cpu, *cpu2, tol, "device -> cpu, " + what);
    }
}
