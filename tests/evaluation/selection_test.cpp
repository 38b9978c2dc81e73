#include "evaluation/selection.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace rampmerge::evaluation {
namespace {

SelectionRow row(int64_t episode, int64_t collisions, int64_t excess, int64_t excess_cells) {
  SelectionRow r;
  r.checkpoint = "ckpt_" + std::to_string(episode) + ".ckpt";
  r.episode = episode;
  r.collisions = collisions;
  r.excess = excess;
  r.excess_cells = excess_cells;
  return r;
}

TEST(Selection, PicksFewestCollisionsThenLowestExcessThenEarliest) {
  // fewest collisions wins outright
  EXPECT_EQ(pick_best({row(25, 40, 30, 9), row(50, 12, 10, 5), row(75, 30, 0, 0)}), 1u);
  // a tie on collisions goes to the lower excess over the cooperative ideal
  EXPECT_EQ(pick_best({row(25, 12, 9, 5), row(50, 12, 7, 6), row(75, 40, 0, 0)}), 1u);
  // then to fewer cells with excess
  EXPECT_EQ(pick_best({row(25, 12, 7, 6), row(50, 12, 7, 4)}), 1u);
  // then to the earliest
  EXPECT_EQ(pick_best({row(75, 12, 7, 4), row(25, 12, 7, 4), row(50, 12, 7, 4)}), 1u);
}

TEST(Selection, BestRowsAreTheFinalistsInPickOrder) {
  const std::vector<SelectionRow> rows{row(25, 40, 30, 9), row(50, 12, 10, 5), row(75, 12, 7, 4), row(100, 30, 0, 0)};
  EXPECT_EQ(best_rows(rows, 3), (std::vector<size_t>{2, 1, 3}));
  EXPECT_EQ(best_rows(rows, 10), (std::vector<size_t>{2, 1, 3, 0}));
  EXPECT_TRUE(best_rows(rows, 0).empty());
  EXPECT_EQ(best_rows(rows, 1).front(), pick_best(rows));
}

TEST(Selection, ScoreSumsRowsAndTakesExcessOverTheCooperativeIdeal) {
  ShardResults r;
  CellStats a;  // cell 0: avoidable, 2 collisions of 3 episodes
  a.cell = 0;
  a.episodes = 3;
  a.collisions = 2;
  a.accel_steps = 10;
  a.accel_sum = 20.0;
  CellStats b = a;  // cell 1: unavoidable cooperatively, 3 of 3: no excess
  b.cell = 1;
  b.collisions = 3;
  b.decel_steps = 4;
  b.decel_sum = 10.0;
  r.rows = {a, b};
  r.ideal = {{0, false, false}, {1, true, true}};
  const SelectionRow s = score(r);
  EXPECT_EQ(s.cells, 2);
  EXPECT_EQ(s.episodes, 6);
  EXPECT_EQ(s.collisions, 5);
  EXPECT_EQ(s.excess, 2);
  EXPECT_EQ(s.excess_cells, 1);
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
    EXPECT_NE(std::string(e.what()).find("s.csv:2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(checkpoint_episode("runs/x/checkpoints/ckpt_0000025000.ckpt"), 25000);
  EXPECT_EQ(checkpoint_episode("best.ckpt"), -1);
  EXPECT_EQ(checkpoint_episode("resume.ckpt"), -1);
}

}  // namespace
}  // namespace rampmerge::evaluation
