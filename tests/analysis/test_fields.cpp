// Coarse-graining of the averaged pore pressure (src/analysis/fields.hpp): the box mean
// against sums by hand, the grains' cover against the discs' area, and the smoothing and
// the solid-fraction mask on a constructed snapshot; the pore water's flow in a static pack
// (pack_flow) on a constructed pack.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "analysis/fields.hpp"

namespace runout::analysis {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(BoxMean, MatchesSumsByHandWithEdgesAndHoles) {
  const int nx = 7, ny = 5, h = 2;
  std::vector<float> v(nx * ny);
  for (int k = 0; k < nx * ny; ++k) v[std::size_t(k)] = float((k * 37) % 11) - 4.0f;
  v[8] = v[20] = kNaN;
  const std::vector<float> m = box_mean(v, nx, ny, h);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double s = 0;
      int n = 0;
      for (int b = std::max(0, j - h); b <= std::min(ny - 1, j + h); ++b)
        for (int a = std::max(0, i - h); a <= std::min(nx - 1, i + h); ++a)
          if (const float x = v[std::size_t(a + nx * b)]; std::isfinite(x)) s += x, ++n;
      EXPECT_NEAR(m[std::size_t(i + nx * j)], s / n, 1e-6) << i << ", " << j;
    }
  // h = 0 is the field itself; a square without any finite value is NaN
  EXPECT_EQ(box_mean(v, nx, ny, 0)[3], v[3]);
  std::vector<float> holes(9, kNaN);
  holes[0] = 1.0f;
  const std::vector<float> mh = box_mean(holes, 3, 3, 1);
  EXPECT_FLOAT_EQ(mh[4], 1.0f);
  EXPECT_TRUE(std::isnan(mh[8]));
}

snapshot::Snapshot grid(int nx, int ny, double dx) {
  snapshot::Snapshot s;
  s.field.nx = nx;
  s.field.ny = ny;
  s.field.dx = s.field.dy = dx;
  s.field.x0 = s.field.y0 = 0.5 * dx;
  s.field.pore_pressure.assign(s.field.nodes(), 0.0f);
  return s;
}

void add_grain(snapshot::Grains& g, double x, double y, double r) {
  g.resize(g.size() + 1);
  g.x.back() = x;
  g.y.back() = y;
  g.r.back() = r;
}

TEST(GrainCover, CoversTheDiscsArea) {
  snapshot::Snapshot s = grid(200, 200, 1e-4);
  add_grain(s.grains, 0.01, 0.01, 0.006);
  const std::vector<float> c = grain_cover(s.grains, s.field);
  double area = 0;
  for (float x : c) area += x * 1e-8;
  EXPECT_NEAR(area / (std::numbers::pi * 0.006 * 0.006), 1.0, 0.01);
}

TEST(CoarseGrain, SmoothsTheWaterAndFillsTheGrains) {
  // a row of water nodes at 1 and one at 3 around a grain whose nodes are NaN; a wall row
  // (NaN, no grain) at the top stays NaN
  snapshot::Snapshot s = grid(40, 20, 1e-4);
  add_grain(s.grains, 20.5e-4, 10.5e-4, 3e-4);  // mean diameter 6e-4 m: 2 diameters = 12 nodes
  const std::vector<float> cover = grain_cover(s.grains, s.field);
  auto& pp = s.field.pore_pressure;
  for (std::size_t k = 0; k < pp.size(); ++k) pp[k] = cover[k] > 0 ? kNaN : (k % 40 < 20 ? 1.0f : 3.0f);
  for (int i = 0; i < 40; ++i) pp[std::size_t(i + 40 * 19)] = kNaN;
  const std::vector<float> before = pp;
  EXPECT_EQ(box_half_width(s, 2.0), 6);
  coarse_grain_pore_pressure(s, 2.0, 0.0);
  const std::vector<float> by_hand = box_mean(before, 40, 20, 6);
  const std::size_t centre = 20 + 40 * 10;
  ASSERT_TRUE(std::isnan(before[centre]));
  EXPECT_FLOAT_EQ(pp[centre], by_hand[centre]);  // the grain's node gets the water around it
  EXPECT_GT(pp[centre], 1.0f);
  EXPECT_LT(pp[centre], 3.0f);
  EXPECT_FLOAT_EQ(pp[5 + 40 * 5], 1.0f);    // far from the step, the water's own value
  EXPECT_TRUE(std::isnan(pp[3 + 40 * 19]));  // the wall
}

TEST(CoarseGrain, MasksWhereTheSolidFractionIsLow) {
  // grains packed in the left half of the grid, none on the right
  snapshot::Snapshot s = grid(60, 30, 1e-4);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b) add_grain(s.grains, (3 + 6 * a) * 1e-4, (3 + 6 * b) * 1e-4, 3e-4);
  for (auto& x : s.field.pore_pressure) x = 0.5f;
  coarse_grain_pore_pressure(s, 0.0, 0.4);
  const auto& pp = s.field.pore_pressure;
  EXPECT_FLOAT_EQ(pp[std::size_t(12 + 60 * 12)], 0.5f);       // inside the packing (fraction ~0.79)
  EXPECT_TRUE(std::isnan(pp[std::size_t(50 + 60 * 12)]));     // open water
  // the mask follows the same solid fraction as the field's own box mean of the cover
  const std::vector<float> f = box_mean(grain_cover(s.grains, s.field), 60, 30, box_half_width(s, 2.0));
  for (std::size_t k = 0; k < pp.size(); ++k) EXPECT_EQ(std::isnan(pp[k]), !(f[k] >= 0.4f)) << k;
}

TEST(CoarseGrain, NothingAskedNothingChanged) {
  snapshot::Snapshot s = grid(10, 10, 1e-4);
  add_grain(s.grains, 5e-4, 5e-4, 2e-4);
  s.field.pore_pressure[7] = 2.0f;
  const auto before = s.field.pore_pressure;
  coarse_grain_pore_pressure(s, 0.0, 0.0);
  EXPECT_EQ(s.field.pore_pressure, before);
  s.field.pore_pressure.clear();  // a dry snapshot
  coarse_grain_pore_pressure(s, 2.0, 0.5);
  EXPECT_TRUE(s.field.pore_pressure.empty());
}

TEST(PackFlow, TheWatersMeanInTheStaticCoreOnly) {
  // a pack of grains (d = 1 mm) 30 mm high over a 100 x 40 mm grid of 1 mm nodes
  snapshot::Snapshot s = grid(100, 40, 1e-3);
  auto& f = s.field;
  f.speed.assign(f.nodes(), 0.0f);
  const auto at = [&](int i, int j) -> float& { return f.speed[std::size_t(i + 100 * j)]; };
  for (int a = 0; a < 50; ++a)
    for (int b = 0; b < 15; ++b) {
      const double x = (1 + 2 * a) * 1e-3, y = (1 + 2 * b) * 1e-3;
      if (x > 0.06 && x < 0.07 && y > 0.01) continue;  // a gap: the pack is low there
      add_grain(s.grains, x, y, 0.5e-3);
      if (x > 0.045 && x < 0.055) s.grains.vx.back() = 1.0;  // these grains move
    }
  EXPECT_EQ(pack_flow(s, 0.08, 0.02, 0.1).speed, 0.0);  // still water
  // the column at x = 30.5 mm: water below y_max (20 nodes, every other one in a grain)
  for (int j = 0; j < 20; ++j) at(30, j) = j % 2 ? 0.0f : 0.4f;
  at(30, 25) = 9.0f;  // above y_max: not counted
  at(50, 5) = 8.0f;   // where the grains move: not counted
  at(65, 5) = 7.0f;   // where the pack is too low: not counted
  at(90, 5) = 5.0f;   // past x_max: not counted
  const PackFlow p = pack_flow(s, 0.08, 0.02, 0.1);
  EXPECT_NEAR(p.speed, 0.4 * 10 / 20, 1e-6);
  EXPECT_NEAR(p.x, 30.5e-3, 1e-12);
  // each one counts once its condition is lifted
  EXPECT_NEAR(pack_flow(s, 0.08, 0.02, 2.0).speed, 8.0 / 20, 1e-6);  // the moving grains count as still
  EXPECT_NEAR(pack_flow(s, 0.1, 0.02, 0.1).speed, 5.0 / 20, 1e-6);
  // no fields, no grains: nothing
  snapshot::Snapshot bare = s;
  bare.field.speed.clear();
  EXPECT_EQ(pack_flow(bare, 0.08, 0.02, 0.1).speed, 0.0);
  bare = s;
  bare.grains.resize(0);
  EXPECT_EQ(pack_flow(bare, 0.08, 0.02, 0.1).speed, 0.0);
}

}  // namespace
}  // namespace runout::analysis
