#include "evaluation/selection.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace rampmerge::evaluation {
namespace {

SelectionRow row(int64_t episode, int64_t collisions, int64_t excess, int64_t excess_cells,
                 int64_t stalls = 0) {
  SelectionRow r;
  r.checkpoint = "ckpt_" + std::to_string(episode) + ".ckpt";
  r.episode = episode;
  r.episodes = 1000;
  r.collisions = collisions;
  r.stalls = stalls;
  r.excess = excess;
  r.excess_cells = excess_cells;
  return r;
}

const SelectionRule kRule;  // at most 1 % stalls

TEST(Selection, PicksFewestCollisionsThenLowestExcessThenEarliest) {
  // fewest collisions wins outright
  EXPECT_EQ(pick_best({row(25, 40, 30, 9), row(50, 12, 10, 5), row(75, 30, 0, 0)}, kRule), 1u);
  // a tie on collisions goes to the lower excess over the best achievable
  EXPECT_EQ(pick_best({row(25, 12, 9, 5), row(50, 12, 7, 6), row(75, 40, 0, 0)}, kRule), 1u);
  // then to fewer cells with excess
  EXPECT_EQ(pick_best({row(25, 12, 7, 6), row(50, 12, 7, 4)}, kRule), 1u);
  // then to the earliest
  EXPECT_EQ(pick_best({row(75, 12, 7, 4), row(25, 12, 7, 4), row(50, 12, 7, 4)}, kRule), 1u);
}

// docs/model.md §7: a controller that waits on the ramp has not merged. Of 1,000 episodes, 10
// stalls are within the 1 % cap and 11 are not.
TEST(Selection, StallsAboveTheCapDoNotCompeteOnCollisions) {
  EXPECT_TRUE(qualifies(row(25, 12, 0, 0, 10), kRule));
  EXPECT_FALSE(qualifies(row(25, 12, 0, 0, 11), kRule));
  // the fewest collisions stalls too often: the next one wins
  EXPECT_EQ(pick_best({row(25, 5, 0, 0, 400), row(50, 12, 0, 0, 10), row(75, 30, 0, 0, 0)}, kRule),
            1u);
  // a looser cap lets it compete again
  EXPECT_EQ(pick_best({row(25, 5, 0, 0, 400), row(50, 12, 0, 0, 10)}, SelectionRule{0.5}), 0u);
  // at cap 0 only a stall-free row qualifies
  EXPECT_EQ(pick_best({row(25, 5, 0, 0, 1), row(50, 12, 0, 0, 0)}, SelectionRule{0.0}), 1u);
}

TEST(Selection, WhenNoneQualifiesTheFewestCollisionsPlusStallsWins) {
  // 5 + 400 = 405, 30 + 60 = 90, 80 + 20 = 100
  EXPECT_EQ(pick_best({row(25, 5, 0, 0, 400), row(50, 30, 0, 0, 60), row(75, 80, 0, 0, 20)}, kRule),
            1u);
  // and a qualifying row beats them all, whatever its collisions
  EXPECT_EQ(pick_best({row(25, 5, 0, 0, 400), row(50, 30, 0, 0, 60), row(75, 900, 0, 0, 0)}, kRule),
            2u);
}

TEST(Selection, BestRowsAreTheFinalistsInPickOrder) {
  const std::vector<SelectionRow> rows{row(25, 40, 30, 9), row(50, 12, 10, 5), row(75, 12, 7, 4),
                                       row(100, 30, 0, 0), row(125, 1, 0, 0, 500)};
  EXPECT_EQ(best_rows(rows, 3, kRule), (std::vector<size_t>{2, 1, 3}));
  EXPECT_EQ(best_rows(rows, 10, kRule), (std::vector<size_t>{2, 1, 3, 0, 4}));
  EXPECT_TRUE(best_rows(rows, 0, kRule).empty());
  EXPECT_EQ(best_rows(rows, 1, kRule).front(), pick_best(rows, kRule));
}

TEST(Selection, ScoreSumsRowsAndTakesExcessOverTheBestAchievable) {
  ShardResults r;
  CellStats a;  // cell 0: avoidable, 2 collisions of 3 random episodes, 1 of them unavoidable
  a.cell = 0;
  a.policy = TrafficPolicy::kRandom;
  a.episodes = 3;
  a.collisions = 2;
  a.accel_steps = 10;
  a.accel_sum = 20.0;
  CellStats b = a;  // cell 1: the constant episode is unavoidable and collides: no excess
  b.cell = 1;
  b.policy = TrafficPolicy::kConstant;
  b.episodes = 1;
  b.collisions = 1;
  b.decel_steps = 4;
  b.decel_sum = 10.0;
  CellStats c = b;  // cell 1 again: reactive, cooperatively avoidable, collides: excess 1
  c.policy = TrafficPolicy::kReactive;
  c.decel_steps = 0;
  c.decel_sum = 0.0;
  r.rows = {a, b, c};
  r.ideal = {{0, false, false, 1}, {1, false, true, 0}};
  const SelectionRow s = score(r);
  EXPECT_EQ(s.cells, 2);
  EXPECT_EQ(s.episodes, 5);
  EXPECT_EQ(s.collisions, 4);
  EXPECT_EQ(s.excess, (2 - 1) + (2 - 1));
  EXPECT_EQ(s.excess_cells, 2);
  EXPECT_DOUBLE_EQ(s.mean_accel, 2.0);
  EXPECT_DOUBLE_EQ(s.mean_decel, 2.5);
}

TEST(Selection, EvaluationCellsSpreadOverTheGrid) {
  EXPECT_TRUE(evaluation_cells(648, 0.0).empty());
  EXPECT_EQ(evaluation_cells(648, 1.0).size(), 648u);
  const auto tenth = evaluation_cells(648, 0.1);
  EXPECT_EQ(tenth.size(), 64u);
  EXPECT_LT(tenth.front(), 10u);
  EXPECT_GT(tenth.back(), 630u);
  EXPECT_EQ(evaluation_cells(648, 1e-6).size(), 1u);
}

TEST(Selection, CsvRoundTripAndMalformedFiles) {
  std::vector<SelectionRow> rows = {row(25000, 12, 7, 4), row(50000, 3, 1, 1)};
  rows[0].mean_accel = 3.25;
  rows[1].mean_decel = 1.0 / 3.0;
  const std::string text = selection_csv(rows);
  EXPECT_EQ(text.substr(0, text.find('\n')), kSelectionHeader);
  EXPECT_EQ(parse_selection(text, "s.csv"), rows);
  EXPECT_THROW(parse_selection("checkpoint,episode\n", "s.csv"), IoError);
  try {
    parse_selection(std::string(kSelectionHeader) + "\nckpt_1.ckpt,1,2\n", "s.csv");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("s.csv:2")) << e.what();
  }
  EXPECT_EQ(checkpoint_episode("runs/x/checkpoints/ckpt_0000025000.ckpt"), 25000);
  EXPECT_EQ(checkpoint_episode("best.ckpt"), -1);
  EXPECT_EQ(checkpoint_episode("resume.ckpt"), -1);
}

}  // namespace
}  // namespace rampmerge::evaluation
