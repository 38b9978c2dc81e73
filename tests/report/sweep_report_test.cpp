#include "report/sweep_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace rampmerge::report {
namespace {

// Values worked by hand: {700, 735, 922, 739, 810}: mean 781.2, sample sd 88.2649, n 5,
// t(4) = 2.776, half-width 2.776 * 88.2649 / sqrt(5) = 109.578.
TEST(SweepReport, MeanCiIsStudentTOnTheSampleSd) {
  const std::vector<double> v{700, 735, 922, 739, 810};
  const MeanCi m = mean_ci95(v);
  EXPECT_EQ(m.n, 5);
  EXPECT_DOUBLE_EQ(m.mean, 781.2);
  EXPECT_NEAR(m.half_width, 109.578, 5e-3);
  // two values: t(1) = 12.706, sd = |a - b| / sqrt(2), so the half-width is 12.706 |a - b| / 2
  const std::vector<double> two{19, 13};
  EXPECT_NEAR(mean_ci95(two).half_width, 12.706 * 3.0, 1e-9);
  const std::vector<double> one{5};
  EXPECT_EQ(mean_ci95(one).half_width, 0.0);
  EXPECT_EQ(mean_ci95(one).mean, 5.0);
  EXPECT_EQ(mean_ci95({}).n, 0);
  EXPECT_EQ(student_t975(1), 12.706);
  EXPECT_EQ(student_t975(4), 2.776);
  EXPECT_EQ(student_t975(30), 2.042);
  EXPECT_EQ(student_t975(1000), 1.960);
}

TEST(SweepReport, TablesHaveOneRowPerJobAndOnePerVariant) {
  std::vector<SweepRow> rows;
  for (uint64_t s : {1, 2}) {
    rows.push_back({"learner.algorithm=ddpg", s, 100, "ckpt_0000000100.ckpt", 100, 88,
                    int64_t(10 + 6 * s), 0, int64_t(2 + 6 * s), 1.5});
    rows.push_back(
        {"learner.algorithm=td3", s, 100, "ckpt_0000000050.ckpt", 50, 88, 9, int64_t(s), 1, 2.0});
  }
  const std::string csv = sweep_csv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_THAT(csv, ::testing::HasSubstr(
                       "learner.algorithm=ddpg,2,100,ckpt_0000000100.ckpt,100,88,22,0,14,1.5\n"));
  const std::string md = sweep_markdown(rows);
  // ddpg: collisions 16 and 22 -> mean 19, half-width 12.706 * 3 = 38.118
  EXPECT_THAT(md,
              ::testing::HasSubstr("| learner.algorithm=ddpg | 1, 2 | 19.0 ± 38.1 [-19.1, 57.1]"))
      << md;
  // td3: collisions 9 and 9 -> no spread; stalls 1 and 2 -> 1.5 +- 6.4
  EXPECT_THAT(md, ::testing::HasSubstr("| learner.algorithm=td3 | 1, 2 | 9.0 ± 0.0 [9.0, 9.0] | "
                                       "1.5 ± 6.4 [-4.9, 7.9]"))
      << md;
}

}  // namespace
}  // namespace rampmerge::report
