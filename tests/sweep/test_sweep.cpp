// Sweep helpers: folder names from values, the threshold volume, the order and the plans.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "core/run_dir.hpp"
#include "io/files.hpp"
#include "io/run_summary.hpp"
#include "sweep/plan.hpp"
#include "sweep/run.hpp"

using namespace runout::sweep;

// values that could reach outside the sweep folder become plain names
TEST(SweepNames, SanitizeKeepsSafeValues) {
  EXPECT_EQ(sanitize_component("2.5"), "2.5");
  EXPECT_EQ(sanitize_component("true"), "true");
  EXPECT_EQ(sanitize_component("-1e-05"), "-1e-05");
}

TEST(SweepNames, SanitizeRemovesPathsAndControls) {
  const std::vector<std::string> values = {"../../x", "..", ".", "/etc/passwd", "a/b", "a\\b", "a\nb", std::string("a\0b", 3),
                              "", ".hidden", "sp ace", "\xc3\xa9t\xc3\xa9", std::string(300, 'x')};
  for (const auto& v : values) {
    const std::string s = sanitize_component(v);
    SCOPED_TRACE(s);
    EXPECT_FALSE(s.empty());
    EXPECT_EQ(s.find('/'), std::string::npos);
    EXPECT_EQ(s.find('\\'), std::string::npos);
    EXPECT_EQ(s.find(".."), std::string::npos);
    EXPECT_NE(s[0], '.');
    EXPECT_LE(s.size(), 48u + 7u);
    for (unsigned char ch : s) EXPECT_TRUE(std::isalnum(ch) || ch == '.' || ch == '_' || ch == '+' || ch == '-' || ch == '~');
  }
  // distinct values that sanitize alike keep distinct names
  EXPECT_NE(sanitize_component("a/b"), sanitize_component("a b"));
}

TEST(SweepNames, CaseName) {
  EXPECT_EQ(case_name({"bed.slope_deg", "fluid.enabled"}, {"2.5", "true"}), "slope_deg-2.5_enabled-true");
}

// smallest volume where submerged runs further, interpolated on the difference
TEST(SweepThreshold, Interpolated) {
  const auto t = threshold_volume({{0.03, 0.1}, {0.01, -0.2}, {0.02, -0.1}});
  ASSERT_TRUE(t.volume_m2);
  EXPECT_NEAR(*t.volume_m2, 0.025, 1e-12);
}

TEST(SweepThreshold, EdgesOfTheRange) {
  EXPECT_FALSE(threshold_volume({{0.01, -0.2}, {0.02, -0.1}}).volume_m2);
  EXPECT_FALSE(threshold_volume({}).volume_m2);
  const auto below = threshold_volume({{0.01, 0.05}, {0.02, 0.1}});
  ASSERT_TRUE(below.volume_m2);
  EXPECT_DOUBLE_EQ(*below.volume_m2, 0.01);
  // a zero difference is not "further"
  const auto z = threshold_volume({{0.01, -0.1}, {0.02, 0.0}, {0.04, 0.2}});
  ASSERT_TRUE(z.volume_m2);
  EXPECT_NEAR(*z.volume_m2, 0.02, 1e-12);
}

// further at one volume but not at a larger one is no threshold there
TEST(SweepThreshold, OnlyWhereSubmergedRunsFurtherAtEveryLargerVolume) {
  const auto t = threshold_volume({{0.01, -0.1}, {0.02, 0.05}, {0.03, -0.02}, {0.04, 0.1}});
  ASSERT_TRUE(t.volume_m2);
  EXPECT_NEAR(*t.volume_m2, 0.03 + 0.01 * 0.02 / 0.12, 1e-12);
  EXPECT_FALSE(threshold_volume({{0.01, -0.1}, {0.02, 0.05}, {0.03, -0.02}}).volume_m2);
  EXPECT_NE(t.note.find("not measured"), std::string::npos);
}

// a difference inside the spread between deposits does not count
TEST(SweepThreshold, ByMoreThanTheSpreadBetweenDeposits) {
  EXPECT_FALSE(threshold_volume({{0.01, -0.1, 0.02, 2}, {0.02, 0.05, 0.08, 2}}).volume_m2);
  const auto t = threshold_volume({{0.01, 0.05, 0.08, 2}, {0.02, 0.2, 0.08, 2}});
  ASSERT_TRUE(t.volume_m2);
  // diff - spread: -0.03 at 0.01, +0.12 at 0.02
  EXPECT_NEAR(*t.volume_m2, 0.01 + 0.01 * 0.03 / 0.15, 1e-12);
  EXPECT_EQ(t.note.find("not measured"), std::string::npos);
}

// The study's order: the smallest and largest slope first, the longest plan first within
// each; with two slopes every case is an end case, and plans alone decide.
static Sweep slopes_sweep(const std::vector<double>& slopes, int volumes) {
  Sweep sw;
  VaryKey vk{"bed.slope_deg", {}};
  for (double s : slopes) vk.values.push_back({std::to_string(s), std::to_string(s)});
  sw.vary.push_back(vk);
  for (int v = 0; v < volumes; ++v)
    for (double s : slopes) {
      SweepCase c;
      c.index = int(sw.cases.size());
      c.config.bed.slope_deg = s;
      sw.cases.push_back(c);
    }
  return sw;
}

TEST(SweepOrder, EndSlopesFirstThenTheLongestPlan) {
  const Sweep sw = slopes_sweep({0.0, 2.5, 5.0, 7.5}, 2);  // cases 0-3 volume 1, 4-7 volume 2
  const std::vector<double> planned = {10, 11, 12, 13, 20, 21, 22, 23};
  const std::vector<int> all = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(run_order(sw, all, planned), (std::vector<int>{7, 4, 3, 0, 6, 5, 2, 1}));
  // equal plans: by index
  EXPECT_EQ(run_order(sw, all, std::vector<double>(8, 1.0)), (std::vector<int>{0, 3, 4, 7, 1, 2, 5, 6}));
  // only some cases (a rank's share)
  EXPECT_EQ(run_order(sw, {1, 2, 4}, planned), (std::vector<int>{4, 2, 1}));
  const Sweep two = slopes_sweep({0.0, 5.0}, 2);
  EXPECT_EQ(run_order(two, {0, 1, 2, 3}, {1, 4, 2, 3}), (std::vector<int>{1, 3, 2, 0}));
}

// A case is planned to the latest rest time of the finished cases like it (the same slope and
// state, other deposits) times the margin, once two of them are in and all came to rest;
// else to its run.t_end.
TEST(SweepPlan, ToTheLatestRestOfTheFinishedCasesLikeIt) {
  namespace fs = std::filesystem;
  const Sweep sw = load_sweep(RUNOUT_SOURCE_DIR "/tests/sweep/further.toml");  // slope 5, dry/wet x seeds 1-3
  const fs::path results = fs::temp_directory_path() / ("runout_plan_cases_" + std::to_string(::getpid()));
  fs::remove_all(results);
  const auto finish = [&](int index, bool at_rest, double t_tc) {
    runout::io::RunSummary s;
    s.at_rest = at_rest;
    if (at_rest) s.at_rest_t_tc = t_tc;
    s.t_end_tau_c = t_tc;
    runout::io::make_dir((results / sw.cases[std::size_t(index)].name).string());
    runout::io::write_summary((results / sw.cases[std::size_t(index)].name / runout::run_dir::summary).string(), s);
  };
  const auto find = [&](bool wet, const std::string& seed) {
    for (const auto& c : sw.cases)
      if (c.config.fluid.enabled == wet && c.name.find("seed-" + seed) != std::string::npos) return c.index;
    return -1;
  };
  const int dry1 = find(false, "1"), dry2 = find(false, "2"), dry3 = find(false, "3");
  const int wet1 = find(true, "1"), wet2 = find(true, "2"), wet3 = find(true, "3");
  ASSERT_TRUE(dry1 >= 0 && dry2 >= 0 && dry3 >= 0 && wet1 >= 0 && wet2 >= 0 && wet3 >= 0);
  const double t_end = sw.cases[std::size_t(dry3)].config.run.t_end;  // 0.6 tau_c
  const std::vector<CasePlan> before = plan_cases(sw, 1, {}, results);
  for (const auto& p : before) {
    EXPECT_DOUBLE_EQ(p.t_end_tau_c, t_end);
    EXPECT_EQ(p.like_finished, 0);
    EXPECT_GT(p.seconds, 0.0);
  }
  finish(dry1, true, 0.30);
  finish(dry2, true, 0.40);
  finish(wet1, true, 0.20);
  finish(wet2, false, 0.6);  // ran to t_end
  const std::vector<CasePlan> after = plan_cases(sw, 1, {}, results);
  EXPECT_NEAR(after[std::size_t(dry3)].t_end_tau_c, 0.40 * kRestMargin, 1e-12);
  EXPECT_EQ(after[std::size_t(dry3)].like_finished, 2);
  EXPECT_LT(after[std::size_t(dry3)].seconds, before[std::size_t(dry3)].seconds);
  EXPECT_GT(after[std::size_t(dry3)].seconds, 0.5 * before[std::size_t(dry3)].seconds);  // 0.46 of 0.6 tau_c, and the fixed costs
  // one of the submerged ones did not come to rest: their plans stay at t_end
  EXPECT_DOUBLE_EQ(after[std::size_t(wet3)].t_end_tau_c, t_end);
  EXPECT_EQ(after[std::size_t(wet3)].like_finished, 0);
  EXPECT_DOUBLE_EQ(after[std::size_t(wet3)].seconds, before[std::size_t(wet3)].seconds);
  // a margin past t_end leaves the plan at t_end
  finish(dry2, true, 0.58);
  EXPECT_DOUBLE_EQ(plan_cases(sw, 1, {}, results)[std::size_t(dry3)].t_end_tau_c, t_end);
  fs::remove_all(results);
}
