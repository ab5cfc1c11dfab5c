#include <gtest/gtest.h>

#include "analysis/runout.hpp"

using namespace runout;

TEST(Analysis, ClustersAreLabelledByTheirSmallestGrain) {
  std::vector<std::pair<int, int>> c = {{0, 1}, {3, 4}, {1, 2}};
  std::vector<int> sizes;
  const auto l = analysis::clusters(6, c, sizes);
  EXPECT_EQ(l, (std::vector<int>{0, 0, 0, 1, 1, 2}));
  EXPECT_EQ(sizes, (std::vector<int>{3, 2, 1}));
}

TEST(Analysis, FrontNeedsThreeContactsWithTheMainMass) {
  // a 2x3 block of touching grains (main mass), one grain further right touching only one
  // block grain, and a far cluster of two grains that is not the main mass
  const std::vector<double> x = {0, 1, 2, 0, 1, 2, 3, 10, 11};
  const std::vector<double> r(9, 0.5);
  const std::vector<std::pair<int, int>> c = {{0, 1}, {1, 2}, {3, 4}, {4, 5}, {0, 3}, {1, 4},
                                              {2, 5}, {1, 5}, {2, 6}, {7, 8}};
  const auto f = analysis::runout_front(x, r, c, 3);
  EXPECT_EQ(f.main_size, 7);
  // grain 6 has one contact, grain 2 has three (1, 5, 6), grain 5 has three (4, 2, 1)
  EXPECT_EQ(f.grain, 2);
  EXPECT_DOUBLE_EQ(f.position, 2.5);
  EXPECT_EQ(analysis::runout_front(x, r, c, 1).grain, 6);
}

TEST(Analysis, PackingFractionAndTop) {
  const std::vector<double> x = {0.5, 1.5}, y = {0.5, 0.5}, r = {0.5, 0.5};
  EXPECT_NEAR(analysis::packing_fraction(x, y, r, 0, 2, 0, 1), 3.14159265358979 / 4, 1e-12);
  EXPECT_DOUBLE_EQ(analysis::top(y, r), 1.0);
}
