#include "training/parallel_loop.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/error.hpp"

// round_shares: how a round's env steps are split over the ranks (the loop itself runs under
// mpirun in tests/dist/mpi_cli_test.sh).
namespace rampmerge::training {
namespace {

int64_t sum(const std::vector<int64_t>& v) {
  return std::accumulate(v.begin(), v.end(), int64_t(0));
}

TEST(RoundShares, NothingOwedSplitsEvenlyWithTheRestToLowRanks) {
  EXPECT_EQ(round_shares(500, {0, 0}), (std::vector<int64_t>{250, 250}));
  EXPECT_EQ(round_shares(7, {0, 0, 0}), (std::vector<int64_t>{3, 2, 2}));
  EXPECT_EQ(round_shares(0, {0, 4}), (std::vector<int64_t>{0, 0}));
}

TEST(RoundShares, TheRanksFinishTogether) {
  // three-vehicle-like: the merge learner owes ~1 update per env step, the traffic learner ~0.65
  const auto s = round_shares(500, {500, 325});
  EXPECT_EQ(s, (std::vector<int64_t>{163, 337}));  // level 662.5: 662 and 663 in total
  EXPECT_EQ(sum(s), 500);
  EXPECT_LE(std::abs((500 + s[0]) - (325 + s[1])), 1);
}

TEST(RoundShares, ALearnerWithTooMuchWorkCollectsNothing) {
  // one learned network on 2 ranks: the Ape-X split (rank 0 learns, rank 1 collects)
  EXPECT_EQ(round_shares(500, {825, 0}), (std::vector<int64_t>{0, 500}));
  // two learners and two collectors
  const auto s = round_shares(1000, {900, 300, 0, 0});
  EXPECT_EQ(s, (std::vector<int64_t>{0, 134, 433, 433}));
  EXPECT_EQ(sum(s), 1000);
}

TEST(RoundShares, DearerStepsGoToTheLearnersLess) {
  // full-scene-like: a step costs 3.9 updates (11.8 vehicles); the traffic learner owes the most
  const StepCost cost{39, 10};
  const auto s = round_shares(500, {965, 1695}, cost);
  EXPECT_EQ(sum(s), 500);
  // both end at ~2,305 updates of work: 965 + 3.9 * 344 and 1,695 + 3.9 * 156
  EXPECT_EQ(s, (std::vector<int64_t>{344, 156}));
  // at one update a step the traffic learner, above the level, would collect nothing
  EXPECT_EQ(round_shares(500, {965, 1695}), (std::vector<int64_t>{500, 0}));
  // a cost of 2/2 is a cost of 1
  EXPECT_EQ(round_shares(500, {500, 325}, {2, 2}), round_shares(500, {500, 325}));
}

TEST(RoundShares, AlwaysSumToTheTotalAndLevelTheLoads) {
  for (int64_t total : {0, 1, 13, 250, 1001}) {
    for (const auto& owed : std::vector<std::vector<int64_t>>{
             {0}, {5, 0}, {0, 5}, {1000, 1}, {3, 3, 3}, {10, 0, 7, 2}, {0, 0, 0, 0, 999}}) {
      for (const StepCost cost : {StepCost{}, StepCost{39, 10}, StepCost{1, 3}}) {
        const auto s = round_shares(total, owed, cost);
        ASSERT_EQ(s.size(), owed.size());
        EXPECT_EQ(sum(s), total);
        // loads in units of 1/den update; a step adds num
        auto load = [&](size_t r) { return owed[r] * cost.den + s[r] * cost.num; };
        // the ranks that take steps end close together, and every rank that takes none starts
        // there already
        int64_t top = 0;
        for (size_t r = 0; r < s.size(); ++r)
          if (s[r] > 0) top = std::max(top, load(r));
        // every load lies in (L - num, L - 1 + num] for the level L: within two steps' cost
        const int64_t slack = 2 * cost.num - 1;
        for (size_t r = 0; r < s.size(); ++r) {
          EXPECT_GE(s[r], 0);
          EXPECT_GE(load(r), top - slack) << "total " << total << " rank " << r;
        }
      }
    }
  }
}

// A rank's checkpoint as Trainer::save lays it out, with payloads that name the rank.
agent::CheckpointFile rank_file(int r) {
  agent::CheckpointFile f;
  for (const char* name : {"trainer", "merge_agent", "traffic_agent", "state_record"})
    f.add_section(name, std::string(name) + " of rank " + std::to_string(r));
  return f;
}

TEST(ComposeCheckpoint, EachNetworkComesFromItsLearnerAndEveryRankComesBack) {
  const std::vector<agent::CheckpointFile> ranks{rank_file(0), rank_file(1), rank_file(2)};
  const auto file = agent::CheckpointFile::parse(compose_checkpoint(ranks).serialize(), "composed");
  // what test, select and replay read: a single-process layout, the traffic agent from rank 1
  EXPECT_EQ(file.payload("trainer"), "trainer of rank 0");
  EXPECT_EQ(file.payload("merge_agent"), "merge_agent of rank 0");
  EXPECT_EQ(file.payload("traffic_agent"), "traffic_agent of rank 1");
  EXPECT_EQ(file.payload("state_record"), "state_record of rank 0");
  for (int r = 0; r < 3; ++r) EXPECT_EQ(rank_checkpoint(file, r), ranks[size_t(r)].serialize());
  // each section is stored once: rank 0's section holds only its traffic agent
  const auto rest0 = agent::CheckpointFile::parse(file.section("rank0").read_string("r"), "rank0");
  EXPECT_EQ(rest0.section_names(), (std::vector<std::string>{"traffic_agent"}));
  try {
    (void)rank_checkpoint(file, 3);
    FAIL() << "a rank the file does not hold";
  } catch (const CheckpointError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no section 'rank3'"));
  }
}

}  // namespace
}  // namespace rampmerge::training
