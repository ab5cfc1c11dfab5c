// Grains and water coupled with both on the OpenCL device (opencl::link_on_device, PoCL here)
// against the same fluid on the device with the grains coupled on the host: the forces
// handed over, the substeps, the discs put into the solid map and the record of the last
// steps all made on the device give the host coupling's grains and fluid to the bit, the
// report of a grain that moved too far included, and a step waits for the device once.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"
#include "coupling/coupled.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"
#include "opencl/device.hpp"
#include "opencl/device_grains.hpp"
#include "opencl/fluid_backend.hpp"
#include "opencl/runtime.hpp"

namespace runout {
namespace {

bool have_device() {
  const auto inv = opencl::inventory();
  return inv.loaded && !inv.devices.empty();
}

// a closed box of water, W x H metres, walls on all sides; the fluid on the device, the
// grains on the host (coupled there) or on the device too (coupled on the device)
struct Box {
  FluidUnits units;
  std::unique_ptr<lbm::Fluid> fluid;
  dem::Model model;
  dem::State state;
  std::unique_ptr<dem::Stepper> stepper;
  std::unique_ptr<coupling::DeviceLink> link;
  std::unique_ptr<coupling::Coupled> coupled;

  Box(double w, double h, const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
      bool on_device) {
    FluidConfig fc;  // water, dx = 0.1 mm
    fc.tau = 0.51;
    units = derive_fluid_units(fc, 0.2);
    lbm::FluidParams p;
    p.tau = fc.tau;
    p.smagorinsky = 0.2;
    fluid = opencl::make_device_fluid(lbm::Geometry(int(std::lround(w / fc.dx)), int(std::lround(h / fc.dx))), p, "0");
    fluid->init_equilibrium([](int, int, double&, double&, double&) {});
    dem::Material mat;
    mat.mu_roll = 0.1;
    const double dt_dem = dem::time_step(mat, 0.5e-3, 40);
    const int n = coupling::substeps(units.dt, dt_dem);
    std::vector<dem::Wall> walls = {{0, 0, w, 0, "floor"}, {0, 0, 0, h, "left"}, {w, 0, w, h, "right"},
                                    {0, h, w, h, "top"}};
    model = dem::make_model(mat, walls, 0.0, -9.81, units.dt / n, 1e-4, 1);
    model.fluid_density_si = 1000.0;
    state = dem::make_state(model, x, y, r);
    if (on_device) stepper = opencl::make_device_stepper("0");
    coupled = std::make_unique<coupling::Coupled>(
        *fluid, model, state, coupling::Params{.units = units, .hydro_radius = 0.8, .hold_mass_every = 20}, stepper.get());
    if (on_device) {
      link = opencl::link_on_device(*fluid, *stepper);
      coupled->link(link.get());
    }
  }
};

// 20 grains of 0.5-0.9 mm in a box 10 mm x 12 mm, settling onto its floor
std::vector<double> xs, ys, rs;
void grains() {
  if (!xs.empty()) return;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) {
      xs.push_back(1.2e-3 + i * 1.9e-3 + 0.2e-3 * (j % 2));
      ys.push_back(3e-3 + j * 2.0e-3);
      rs.push_back(0.5e-3 + 0.1e-3 * ((i * 7 + j * 3) % 5));
    }
}

}  // namespace

TEST(OpenClCoupled, EverythingOnTheDeviceIsTheHostsCouplingToTheBit) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  grains();
  Box host(10e-3, 12e-3, xs, ys, rs, false), dev(10e-3, 12e-3, xs, ys, rs, true);
  ASSERT_NE(dev.link, nullptr) << "the fluid and the grains are on one device";
  const auto ctx = opencl::shared_context("0");  // (theirs: they hold it)
  long rebuilt = 0;
  for (int call = 0; call < 6; ++call) {
    host.coupled->step(40);
    const long fluid0 = dev.fluid->host_syncs(), grains0 = dev.stepper->host_syncs();
    const long long read0 = ctx->bytes_read();
    dev.coupled->step(40);
    const long long read = ctx->bytes_read() - read0;
    // one wait a step (the grains' flag and largest displacement), two more a rebuild, and
    // the state at the end (the first call puts the grains on the device besides)
    const long rebuilds = dev.state.contacts.rebuilds - rebuilt;
    rebuilt = dev.state.contacts.rebuilds;
    std::printf("call %d: %ld waits for the grains, %ld rebuilds, %lld bytes read back\n", call,
                dev.stepper->host_syncs() - grains0, rebuilds, read);
    if (call > 0) EXPECT_LE(dev.stepper->host_syncs() - grains0, 40 + 2 * rebuilds + 1) << "call " << call;
    // what crosses: the flag and the largest displacement a step (12 bytes), a rebuild's
    // counts, and the whole state once at the end; not the grains' motion (20 grains, 2,560
    // bytes a step) nor the discs
    EXPECT_LT(read, 40 * 12 + 64 * rebuilds + 8 * 1024) << "call " << call;
    EXPECT_EQ(dev.fluid->host_syncs() - fluid0, 0) << "call " << call;
    ASSERT_EQ(dem::state_hash(host.state), dem::state_hash(dev.state)) << "call " << call;
    ASSERT_EQ(host.state.fx, dev.state.fx) << "call " << call;
    ASSERT_EQ(host.state.fx_ext, dev.state.fx_ext) << "call " << call;
    ASSERT_EQ(host.coupled->max_displacement_cells(), dev.coupled->max_displacement_cells()) << "call " << call;
    ASSERT_EQ(host.fluid->hash(), dev.fluid->hash()) << "call " << call;
  }
  EXPECT_GT(dev.state.contacts.rebuilds, 1) << "the list was rebuilt on the way";
  // the solid map and the discs (what a checkpoint writes) the same too
  Archive a, b;
  host.fluid->save(a, "f/");
  dev.fluid->save(b, "f/");
  EXPECT_EQ(a.get<double>("f/discs"), b.get<double>("f/discs"));
  EXPECT_EQ(a.get<std::int32_t>("f/owner"), b.get<std::int32_t>("f/owner"));
  EXPECT_EQ(a.get<std::uint8_t>("f/types"), b.get<std::uint8_t>("f/types"));
}

TEST(OpenClCoupled, AGrainMovingTooFarIsReportedFromTheDeviceAsTheHostReportsIt) {
  if (!have_device()) GTEST_SKIP() << "no OpenCL device";
  // three grains at rest; the middle one is given 0.8 cells a step (as
  // Coupling.AGrainMovingHalfACellInOneStepStopsTheRunWithItsRecord)
  const std::vector<double> x{3e-3, 6e-3, 9.5e-3}, y{4e-3, 4e-3, 4e-3}, r{0.8e-3, 0.8e-3, 0.6e-3};
  Box host(12e-3, 8e-3, x, y, r, false), dev(12e-3, 8e-3, x, y, r, true);
  for (Box* b : {&host, &dev}) {
    b->coupled->step(5);
    b->state.vx[1] = 0.8 * b->units.dx / b->units.dt;
    b->state.forces_current = false;  // (the state changed on the host: the device takes it again)
    EXPECT_THROW(b->coupled->step(3), Error);
  }
  const coupling::Instability &a = host.coupled->instability(), &b = dev.coupled->instability();
  EXPECT_EQ(a.grain, 1);
  EXPECT_EQ(b.grain, a.grain);
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.cells, a.cells);
  EXPECT_EQ(b.x, a.x);
  EXPECT_EQ(b.y, a.y);
  EXPECT_EQ(b.neighbours, a.neighbours);
  ASSERT_EQ(b.history.size(), a.history.size());
  ASSERT_EQ(a.history.size(), 12u);
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    const coupling::GrainRecord &p = a.history[k], &q = b.history[k];
    EXPECT_EQ(q.step, p.step) << k;
    EXPECT_EQ(q.grain, p.grain) << k;
    EXPECT_EQ(q.x, p.x) << k;
    EXPECT_EQ(q.y, p.y) << k;
    EXPECT_EQ(q.vx, p.vx) << k;
    EXPECT_EQ(q.vy, p.vy) << k;
    EXPECT_EQ(q.fx_hydro, p.fx_hydro) << k;
    EXPECT_EQ(q.fy_hydro, p.fy_hydro) << k;
    EXPECT_EQ(q.fx_contact, p.fx_contact) << k;
    EXPECT_EQ(q.fy_contact, p.fy_contact) << k;
    EXPECT_EQ(q.fx_weight, p.fx_weight) << k;
    EXPECT_EQ(q.fy_weight, p.fy_weight) << k;
  }
  EXPECT_EQ(dem::state_hash(host.state), dem::state_hash(dev.state)) << "the state where it stopped";
}

}  // namespace runout
