#include "reward/reward.hpp"

#include <gtest/gtest.h>

namespace rampmerge::reward {
namespace {

const config::RewardConfig kCfg;  // paper units

StepEvents with_collision(int a, int b, int at_fault) {
  StepEvents ev;
  ev.collisions.push_back({a, b, at_fault, CollisionKind::kMergePoint, 0.5});
  return ev;
}

TEST(Outcome, EpisodeEndRules) {
  StepEvents none;
  EXPECT_EQ(step_outcome(none, 0, 10, 300), Outcome::kRunning);
  EXPECT_EQ(step_outcome(none, 0, 300, 300), Outcome::kStall);
  StepEvents merged;
  merged.merges.push_back({0, 0.05});
  EXPECT_EQ(step_outcome(merged, 0, 300, 300), Outcome::kSuccess);
  EXPECT_EQ(step_outcome(with_collision(0, 1, 1), 0, 5, 300), Outcome::kCollision);
  EXPECT_EQ(step_outcome(with_collision(1, 2, 2), 0, 5, 300), Outcome::kTrafficCollision);
  // the front merge vehicle's own merge does not end the episode
  StepEvents front;
  front.merges.push_back({1, 0.02});
  EXPECT_EQ(step_outcome(front, 0, 5, 300), Outcome::kRunning);
}

TEST(Reward, SuccessAndActionCostInPaperUnits) {
  StepEvents merged;
  merged.merges.push_back({0, 0.05});
  const RewardTerms r = step_reward(kCfg, merged, 0, true, true, -2.5, Outcome::kSuccess);
  EXPECT_EQ(r.success, 1e3);
  EXPECT_EQ(r.action, -2.5);
  EXPECT_EQ(r.total(), 1e3 - 2.5);
  // a plain step costs |a|
  EXPECT_EQ(step_reward(kCfg, StepEvents{}, 0, true, true, 4.0, Outcome::kRunning).total(), -4.0);
}

TEST(Reward, CollisionPenaltiesFollowFault) {
  const StepEvents ev = with_collision(0, 1, 1);
  const RewardTerms ego = step_reward(kCfg, ev, 0, true, true, 0.0, Outcome::kCollision);
  const RewardTerms tr = step_reward(kCfg, ev, 1, false, false, 0.0, Outcome::kCollision);
  EXPECT_EQ(ego.collision, -1e6);  // not at fault [paper]
  EXPECT_EQ(tr.collision, -1e5);   // at fault [paper]
  EXPECT_EQ(tr.success, 0.0);
  // a traffic vehicle not in the collision gets its end-of-episode bonus
  EXPECT_EQ(step_reward(kCfg, ev, 2, false, false, 0.0, Outcome::kCollision).success, 1e3);
}

TEST(Reward, MergeIntoACollisionEarnsNoSuccess) {
  StepEvents ev = with_collision(0, 1, 0);
  ev.merges.push_back({0, 0.05});
  const RewardTerms r = step_reward(kCfg, ev, 0, true, true, 1.0, Outcome::kCollision);
  EXPECT_EQ(r.success, 0.0);
  EXPECT_EQ(r.collision, -1e5);
}

TEST(Reward, StallGivesTheStallBonusToTheEgoOnly) {
  config::RewardConfig cfg;
  cfg.stall = -7.0;
  EXPECT_EQ(step_reward(cfg, StepEvents{}, 0, true, true, 0.0, Outcome::kStall).stall, -7.0);
  EXPECT_EQ(step_reward(cfg, StepEvents{}, 1, true, false, 0.0, Outcome::kStall).stall, 0.0);
  EXPECT_EQ(step_reward(cfg, StepEvents{}, 2, false, false, 0.0, Outcome::kStall).success, 1e3);
  EXPECT_EQ(to_string(Outcome::kTrafficCollision), "traffic_collision");
}

}  // namespace
}  // namespace rampmerge::reward
