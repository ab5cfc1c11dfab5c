// Checkpoint and resume in process: a collapse stopped after a series row and continued from
// its checkpoint (through an HDF5 file) ends in exactly the state of the uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "core/config.hpp"
#include "io/h5.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"
#include "scenario/collapse.hpp"
#include "scenario/observe.hpp"
#include "scenario/submerged.hpp"
#include <cmath>

using namespace runout;
namespace fs = std::filesystem;

namespace {

Config tiny(bool fluid) {
  const std::string cache = (fs::temp_directory_path() / "runout_resume_cache").string();
  return load_config(RUNOUT_SOURCE_DIR "/configs/tiny.toml",
                     {"fluid.enabled=" + std::string(fluid ? "true" : "false"), "run.t_end=" + std::string(fluid ? "0.3" : "1.0"),
                      "run.threads=1", "setup.cache_dir=" + cache});
}

// the uninterrupted run, then the run stopped at series row `stop_row` and resumed
void check_resume(const Config& c, std::size_t stop_row) {
  const scenario::CollapseResult ref = scenario::run_collapse(c, nullptr, scenario::RunHooks{});
  ASSERT_GT(ref.series.rows.size(), stop_row + 2);

  const std::string file = (fs::temp_directory_path() / ("runout_resume_" + std::to_string(::getpid()) + ".h5")).string();
  scenario::RunHooks first;
  std::size_t rows = 0;
  first.stop_requested = [&] { return ++rows == stop_row; };
  first.checkpoint = [&](const Archive& a, const scenario::Table&) { io::write_archive(file, a); };
  const scenario::CollapseResult part = scenario::run_collapse(c, nullptr, first);
  EXPECT_TRUE(part.interrupted);
  EXPECT_EQ(part.series.rows.size(), stop_row + 1);  // the row at t = 0, then stop_row rows

  const Archive saved = io::read_archive(file);
  scenario::RunHooks second;
  second.resume = &saved;
  const scenario::CollapseResult rest = scenario::run_collapse(c, nullptr, second);
  EXPECT_TRUE(rest.resumed);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.state_hash, ref.state_hash);
  EXPECT_EQ(rest.series.rows, ref.series.rows);
  EXPECT_EQ(rest.steps, ref.steps);
  EXPECT_EQ(rest.fluid_steps, ref.fluid_steps);
  fs::remove(file);
}

}  // namespace

TEST(Resume, DryCollapseContinuesBitForBit) { check_resume(tiny(false), 7); }

TEST(Resume, SubmergedCollapseContinuesBitForBit) { check_resume(tiny(true), 4); }

TEST(Resume, ACheckpointOfTheOtherKindIsRefused) {
  const std::string file = (fs::temp_directory_path() / ("runout_resume_kind_" + std::to_string(::getpid()) + ".h5")).string();
  scenario::RunHooks first;
  first.stop_requested = [] { return true; };
  first.checkpoint = [&](const Archive& a, const scenario::Table&) { io::write_archive(file, a); };
  scenario::run_collapse(tiny(false), nullptr, first);
  const Archive saved = io::read_archive(file);
  scenario::RunHooks second;
  second.resume = &saved;
  try {
    scenario::run_collapse(tiny(true), nullptr, second);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::io);
    EXPECT_NE(std::string(e.what()).find("checkpoint"), std::string::npos);
  }
  fs::remove(file);
}

namespace {
// a fluid at rest at tau but for node (7, 3), which moves at u along x
std::unique_ptr<lbm::Fluid> fluid_with_one_node_at(double u, double tau) {
  lbm::FluidParams p;
  p.tau = tau;
  auto fluid = lbm::make_fluid(lbm::Geometry(20, 10), p);
  fluid->init_equilibrium([&](int x, int y, double& rho, double& ux, double&) {
    rho = 1.0;
    ux = (x == 7 && y == 3) ? u : 0.0;
  });
  return fluid;
}
}  // namespace

// the instability checks name what blew up and where
TEST(Instability, FastOrNonFiniteFluidIsExit3NamingTheNode) {
  for (double u : {0.5, std::nan("")}) {
    auto fluid = fluid_with_one_node_at(u, 0.6);
    try {
      scenario::check_fluid(*fluid, 1e-4, 42, 1.5);
      FAIL() << "no error for u = " << u;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.code(), Exit::unstable) << m;
      EXPECT_NE(m.find("node (7, 3)"), std::string::npos) << m;
      EXPECT_NE(m.find("step 42"), std::string::npos) << m;
      EXPECT_NE(m.find(std::isnan(u) ? "not finite" : "lattice units"), std::string::npos) << m;
    }
  }
  // a calm fluid passes
  lbm::FluidParams p;
  p.tau = 0.6;
  auto fluid = lbm::make_fluid(lbm::Geometry(20, 10), p);
  fluid->init_equilibrium([](int, int, double& rho, double& ux, double&) {
    rho = 1.0;
    ux = 0.1;
  });
  EXPECT_NO_THROW(scenario::check_fluid(*fluid, 1e-4, 1, 0.1));
}

// Near tau = 1/2 a fluid far faster than the collapse's velocity scale is an instability of
// the under-resolved flow, not a high Mach number: the message must not advise a smaller tau
// (which makes it worse) but more Smagorinsky LES (water at tau 0.502 on the teaching lattice).
TEST(Instability, UnderResolvedBlowUpNearHalfTauAdvisesLesNotASmallerTau) {
  for (double u : {0.5, std::nan("")}) {
    auto fluid = fluid_with_one_node_at(u, 0.504);
    const auto message = [&](const scenario::FluidExpect& e) {
      try {
        scenario::check_fluid(*fluid, 1e-4, 42, 1.5, e);
      } catch (const Error& err) {
        EXPECT_EQ(err.code(), Exit::unstable);
        return std::string(err.what());
      }
      ADD_FAILURE() << "no error for u = " << u;
      return std::string();
    };
    // the collapse expected 0.125 lattice units (Mach 0.22) at tau 0.504
    const std::string m = message({0.125, 0.504, 0.1});
    EXPECT_NE(m.find("node (7, 3)"), std::string::npos) << m;
    EXPECT_NE(m.find("not a fast collapse"), std::string::npos) << m;
    EXPECT_NE(m.find("fluid.smagorinsky (now 0.1"), std::string::npos) << m;
    EXPECT_NE(m.find("tau - 1/2 = 0.004"), std::string::npos) << m;
    EXPECT_EQ(m.find("lower fluid.tau"), std::string::npos) << m;
    // far from 1/2, or when the expected flow is itself fast: the Mach number advice
    for (const scenario::FluidExpect& e : {scenario::FluidExpect{0.125, 0.6, 0.0}, scenario::FluidExpect{0.3, 0.504, 0.1},
                                           scenario::FluidExpect{}}) {
      const std::string n = message(e);
      EXPECT_EQ(n.find("not a fast collapse"), std::string::npos) << n;
      EXPECT_NE(n.find(std::isnan(u) ? "larger fluid.tau" : "lower fluid.tau"), std::string::npos) << n;
    }
  }
}

TEST(Instability, DeepOverlapOrNonFiniteGrainIsExit3NamingTheGrains) {
  dem::Model model = dem::make_model(dem::Material{}, {}, 0.0, -9.81, 1e-6, 1e-4, 1);
  dem::State s = dem::make_state(model, {0.0, 1.5e-3, 5e-3}, {0.0, 0.0, 0.0}, {1e-3, 1e-3, 1e-3});
  dem::step(model, s, 1);  // builds the neighbour list
  try {
    scenario::check_grains(s, 7, 0.5);
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.code(), Exit::unstable) << m;
    EXPECT_NE(m.find("grains 0 and 1"), std::string::npos) << m;
    EXPECT_NE(m.find("step 7"), std::string::npos) << m;
  }
  dem::State t = dem::make_state(model, {0.0, 5e-3}, {0.0, 0.0}, {1e-3, 1e-3});
  EXPECT_NO_THROW(scenario::check_grains(t, 1, 0.1));
  t.vx[1] = std::nan("");
  EXPECT_THROW(scenario::check_grains(t, 1, 0.1), Error);
}

// The live readouts of the window (Froude number, lift-off) measure as the run's own
// analysis does: with the config's densities and `[analysis]` keys, not the defaults.
TEST(Metrics, ParamsFollowTheConfig) {
  const Config c = load_config(RUNOUT_SOURCE_DIR "/configs/tiny.toml",
                               {"grains.density=2500", "fluid.density=1020", "analysis.front_diameters=12",
                                "analysis.lift_diameters=4", "analysis.lift_contact=0.2",
                                "analysis.lift_off_fraction=0.7"});
  const analysis::MetricsParams p = scenario::metrics_params(c);
  EXPECT_EQ(p.grain_density, 2500.0);
  EXPECT_EQ(p.fluid_density, 1020.0);
  EXPECT_EQ(p.front_diameters, 12.0);
  EXPECT_EQ(p.lift_diameters, 4.0);
  EXPECT_EQ(p.lift_contact, 0.2);
  EXPECT_EQ(p.lift_off_fraction, 0.7);
}
