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

// The full scene's roles: the ego (slot 0), the front merge vehicle (1), traffic (2, 3).
TrafficSnapshot full_scene_snapshot() {
  TrafficSnapshot s;
  s.vehicles = {{0, scenario::Role::kEgo, scenario::LaneGroup::kRamp, -20.0, 25.0, 5.0},
                {1, scenario::Role::kFrontMerge, scenario::LaneGroup::kRamp, -5.0, 25.0, 5.0},
                {2, scenario::Role::kTraffic, scenario::LaneGroup::kTraffic, -30.0, 25.0, 5.0},
                {3, scenario::Role::kTraffic, scenario::LaneGroup::kTraffic, -10.0, 25.0, 5.0}};
  return s;
}

TEST(Outcome, EpisodeEndRules) {
  const TrafficSnapshot snap = full_scene_snapshot();
  StepEvents none;
  EXPECT_EQ(step_outcome(none, snap, 10, 300), Outcome::kRunning);
  EXPECT_EQ(step_outcome(none, snap, 300, 300), Outcome::kStall);
  StepEvents merged;
  merged.merges.push_back({0, 0.05});
  EXPECT_EQ(step_outcome(merged, snap, 300, 300), Outcome::kSuccess);
  EXPECT_EQ(step_outcome(with_collision(0, 2, 2), snap, 5, 300), Outcome::kCollision);
  EXPECT_EQ(step_outcome(with_collision(2, 3, 2), snap, 5, 300), Outcome::kTrafficCollision);
  // the front merge vehicle's own merge does not end the episode
  StepEvents front;
  front.merges.push_back({1, 0.02});
  EXPECT_EQ(step_outcome(front, snap, 5, 300), Outcome::kRunning);
}

// docs/model.md §6: the merge network drives both merge vehicles, so the front merge vehicle's
// collision with traffic (or with the ego) is a merge collision, not a traffic collision.
TEST(Outcome, FrontMergeCollisionIsAMergeCollision) {
  const TrafficSnapshot snap = full_scene_snapshot();
  EXPECT_EQ(step_outcome(with_collision(1, 3, 3), snap, 4, 300), Outcome::kCollision);
  EXPECT_EQ(step_outcome(with_collision(0, 1, 0), snap, 4, 300), Outcome::kCollision);
  EXPECT_TRUE(merge_collided(with_collision(1, 3, 3), snap));
  EXPECT_FALSE(merge_collided(with_collision(2, 3, 2), snap));
  // a collision wins over the ego's merge in the same step
  StepEvents both = with_collision(1, 3, 3);
  both.merges.push_back({0, 0.05});
  EXPECT_EQ(step_outcome(both, snap, 7, 300), Outcome::kCollision);
}

// learner.bootstrap_external_ends: whose end an episode's end is (ego slot 0, front merge 1).
TEST(Outcome, OwnEndIsTheVehiclesCollisionOrTheEgosMergeOrStall) {
  StepEvents merged;
  merged.merges.push_back({0, 0.05});
  // the ego's merge ends it for the ego, from outside for the front merge vehicle
  EXPECT_TRUE(own_end(merged, 0, true, Outcome::kSuccess));
  EXPECT_FALSE(own_end(merged, 1, false, Outcome::kSuccess));
  // a stall is the ego's (the task's time limit), not the front vehicle's
  EXPECT_TRUE(own_end(StepEvents{}, 0, true, Outcome::kStall));
  EXPECT_FALSE(own_end(StepEvents{}, 1, false, Outcome::kStall));
  // a collision is the end of the vehicles in it, at fault or not, and of no other merge vehicle
  EXPECT_TRUE(own_end(with_collision(1, 3, 3), 1, false, Outcome::kCollision));
  EXPECT_FALSE(own_end(with_collision(1, 3, 3), 0, true, Outcome::kCollision));
  EXPECT_TRUE(own_end(with_collision(0, 2, 2), 0, true, Outcome::kCollision));
  EXPECT_TRUE(own_end(with_collision(0, 1, 0), 1, false, Outcome::kCollision));
  // a traffic-only collision is nobody's on the ramp
  EXPECT_FALSE(own_end(with_collision(2, 3, 2), 0, true, Outcome::kTrafficCollision));
  EXPECT_FALSE(own_end(with_collision(2, 3, 2), 1, false, Outcome::kTrafficCollision));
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
