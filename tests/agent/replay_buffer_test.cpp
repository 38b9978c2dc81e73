#include "agent/replay_buffer.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.hpp"

namespace rampmerge::agent {
namespace {

// Adds transition i: state (i, -i), action i, reward 10 i, next state (i + 0.5, 0), done if odd,
// 1 + i % 4 steps, a demonstration if i is a multiple of 3.
void add(ReplayBuffer& rb, int i) {
  const float f = static_cast<float>(i);
  const std::vector<float> s{f, -f}, sn{f + 0.5f, 0.0f};
  rb.add(s, i, 10.0 * i, sn, i % 2 == 1, 1 + i % 4, i % 3 == 0);
}

TEST(ReplayBuffer, WrapsAroundAtCapacity) {
  ReplayBuffer rb(5, 2);
  for (int i = 0; i < 3; ++i) add(rb, i);
  EXPECT_EQ(rb.size(), 3);
  EXPECT_EQ(rb.cursor(), 3);
  EXPECT_FALSE(rb.full());
  for (int i = 3; i < 7; ++i) add(rb, i);
  // 7 added into 5 slots: slots 0, 1 now hold 5, 6; slots 2..4 still hold 2..4
  EXPECT_EQ(rb.size(), 5);
  EXPECT_TRUE(rb.full());
  EXPECT_EQ(rb.cursor(), 2);
  const int expected[] = {5, 6, 2, 3, 4};
  for (int slot = 0; slot < 5; ++slot) {
    const int i = expected[slot];
    EXPECT_EQ(rb.action(slot), i);
    EXPECT_EQ(rb.reward(slot), 10.0 * i);
    EXPECT_EQ(rb.state(slot)[0], static_cast<float>(i));
    EXPECT_EQ(rb.state(slot)[1], static_cast<float>(-i));
    EXPECT_EQ(rb.next_state(slot)[0], static_cast<float>(i) + 0.5f);
    EXPECT_EQ(rb.done(slot), i % 2 == 1);
  }
}

TEST(ReplayBuffer, SamplesUniformlyWithReplacementFromTheFilledSlots) {
  ReplayBuffer rb(100, 2);
  for (int i = 0; i < 10; ++i) add(rb, i);  // only 10 of 100 slots filled
  Rng rng(7);
  Batch batch;
  std::vector<int> counts(10, 0);
  constexpr int kDraws = 100000;
  for (int k = 0; k < kDraws / 32 + 1; ++k) {
    rb.sample(rng, 32, batch);
    ASSERT_EQ(batch.size(), 32);
    for (int j = 0; j < 32; ++j) {
      const int i = static_cast<int>(batch.actions[j]);
      ASSERT_GE(i, 0);
      ASSERT_LT(i, 10);
      // the sample is the whole transition of one slot
      ASSERT_EQ(batch.states[2 * j], static_cast<float>(i));
      ASSERT_EQ(batch.next_states[2 * j], static_cast<float>(i) + 0.5f);
      ASSERT_EQ(batch.rewards[j], 10.0 * i);
      ++counts[i];
    }
  }
  // chi-square with 9 degrees of freedom; 27.9 is its 0.999 quantile
  const double n = 32.0 * (kDraws / 32 + 1);
  double chi2 = 0.0;
  for (int c : counts) chi2 += (c - n / 10) * (c - n / 10) / (n / 10);
  EXPECT_LT(chi2, 27.9);
}

TEST(ReplayBuffer, SamplingIsDeterministicInTheRng) {
  ReplayBuffer rb(50, 2);
  for (int i = 0; i < 50; ++i) add(rb, i);
  Rng a(3), b(3), c(4);
  Batch ba, bb, bc;
  rb.sample(a, 32, ba);
  rb.sample(b, 32, bb);
  rb.sample(c, 32, bc);
  EXPECT_EQ(ba, bb);
  EXPECT_NE(ba, bc);
}

TEST(ReplayBuffer, GatherCopiesTheGivenSlots) {
  ReplayBuffer rb(10, 2);
  for (int i = 0; i < 4; ++i) add(rb, i);
  Batch b;
  const std::vector<int> slots{3, 1, 3};
  rb.gather(slots, b);
  ASSERT_EQ(b.size(), 3);
  EXPECT_EQ(b.actions, (std::vector<double>{3, 1, 3}));
  EXPECT_EQ(b.dones, (std::vector<uint8_t>{1, 1, 1}));
  EXPECT_EQ(b.steps, (std::vector<uint8_t>{4, 2, 4}));
  EXPECT_EQ(b.demos, (std::vector<uint8_t>{1, 0, 1}));
  for (int slot = 0; slot < 4; ++slot) EXPECT_EQ(rb.demo(slot), slot % 3 == 0) << slot;
}

TEST(ReplayBuffer, SaveLoadRoundTripAndShapeCheck) {
  ReplayBuffer rb(5, 2);
  for (int i = 0; i < 7; ++i) add(rb, i);
  BinaryWriter w;
  rb.save(w);
  ReplayBuffer copy(5, 2);
  BinaryReader r(w.bytes(), "test");
  copy.load(r);
  r.expect_end();
  EXPECT_TRUE(copy == rb);
  // the cursor came along: the next add overwrites the same slot in both
  add(rb, 7);
  add(copy, 7);
  EXPECT_TRUE(copy == rb);

  // a flag that is not 0 or 1 is refused, naming it; the last byte is the last slot's flag
  std::string bad = w.bytes();
  bad.back() = 2;
  ReplayBuffer refused(5, 2);
  BinaryReader rb2(bad, "test");
  try {
    refused.load(rb2);
    ADD_FAILURE() << "no CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("demonstration flag 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(refused.size(), 0);

  ReplayBuffer other(6, 2);
  BinaryReader r2(w.bytes(), "test");
  EXPECT_THROW(other.load(r2), CheckpointError);
  EXPECT_EQ(other.size(), 0);
}

// The trainer marks each episode's start and rolls back an episode SUMO broke.
TEST(ReplayBuffer, RollbackReturnsToTheMarkedState) {
  ReplayBuffer rb(5, 2);
  for (int i = 0; i < 3; ++i) add(rb, i);
  const ReplayBuffer at_mark = rb;
  rb.mark();
  // 9 adds into 5 slots: every slot overwritten, slots 3 and 4 of the mark twice
  for (int i = 3; i < 12; ++i) add(rb, i);
  ASSERT_FALSE(rb == at_mark);
  rb.rollback();
  EXPECT_TRUE(rb == at_mark);
  EXPECT_EQ(rb.size(), 3);
  EXPECT_EQ(rb.cursor(), 3);

  // a full buffer, and going on after the rollback
  for (int i = 3; i < 8; ++i) add(rb, i);
  const ReplayBuffer full = rb;
  rb.mark();
  add(rb, 100);
  add(rb, 101);
  rb.rollback();
  EXPECT_TRUE(rb == full);
  ReplayBuffer same = full;
  add(rb, 8);
  add(same, 8);
  EXPECT_TRUE(rb == same);
}

}  // namespace
}  // namespace rampmerge::agent
