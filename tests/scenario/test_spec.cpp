// The collapse compiled from its config (scenario::compile) and the configs the commands
// derive from one: the window's resized column, the benchmark's collapses.
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "core/error.hpp"
#include "scenario/bench_cases.hpp"
#include "scenario/spec.hpp"

namespace runout::scenario {
namespace {

TEST(Spec, TheResizedColumnKeepsItsAspectRatioAndHasTheAreaAskedFor) {
  const Config base = default_config();
  const CollapseSpec a = compile(base);
  const CollapseSpec b = compile(with_column_area(base, 2.5 * a.area_m2));
  EXPECT_NEAR(b.area_m2, 2.5 * a.area_m2, 1e-12 * a.area_m2);
  EXPECT_NEAR(b.column.height_si / b.column.length_si, a.column.height_si / a.column.length_si, 1e-12);
  EXPECT_NEAR(b.tau_c_si, a.tau_c_si * std::sqrt(std::sqrt(2.5)), 1e-12);  // H_i grows as sqrt(area)
  // another column, so another deposit
  EXPECT_NE(b.deposit_key, a.deposit_key);
}

TEST(Spec, TheCoupledBenchFillsTheLatticeItIsGiven) {
  const CollapseSpec s = coupled_bench(default_config(), 300, 700, 350);
  ASSERT_TRUE(s.fluid.has_value());
  EXPECT_EQ(s.fluid->nx, 700);
  EXPECT_EQ(s.fluid->ny, 350);
  EXPECT_NEAR(s.column.height_si / s.column.length_si, 0.5, 1e-12);
}

TEST(Spec, ACoupledBenchLatticeTooSmallForItsGrainsIsAUsageError) {
  try {
    coupled_bench(default_config(), 5000, 100, 50);
    FAIL() << "expected a usage error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::usage);
    EXPECT_NE(std::string(e.what()).find("--size 100x50"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace runout::scenario
