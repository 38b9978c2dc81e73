#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "agent/checkpoint.hpp"
#include "core/rng.hpp"

namespace rampmerge::agent {

// A minibatch of transitions (s, a, r, s', done, k, demo), sample-major: sample j's state is
// states[j * state_dim, (j + 1) * state_dim). Actions and rewards are in paper units; k is the
// number of env steps between s and s' (1, or n for an n-step return); demo marks a teacher's
// action (train.demo_fraction), which learner.bc_weight clones. An empty `steps` reads as every
// k = 1, an empty `demos` as no demonstration.
struct Batch {
  int state_dim = 0;
  std::vector<float> states;
  std::vector<double> actions;
  std::vector<double> rewards;
  std::vector<float> next_states;
  std::vector<uint8_t> dones;
  std::vector<uint8_t> steps;
  std::vector<uint8_t> demos;

  int size() const { return static_cast<int>(actions.size()); }
  // Sets the size; keeps the capacity, so a reused batch stops allocating.
  void resize(int n, int dim);
  bool operator==(const Batch&) const = default;
};

// The replay memory: a ring buffer of transitions that overwrites the oldest when full
// (capacity 10,000 in docs/model.md §7). Storage is allocated once, in the constructor.
class ReplayBuffer {
 public:
  // An empty buffer. Precondition: capacity >= 1, state_dim >= 1.
  ReplayBuffer(int capacity, int state_dim);

  // Stores one transition in the slot at cursor() and advances the cursor (wrapping). `demo`: the
  // action is a teacher's. Precondition: s and s_next have state_dim() values; 1 <= steps <= 255.
  void add(std::span<const float> s, double a, double r, std::span<const float> s_next, bool done,
           int steps = 1, bool demo = false);

  // Draws n transitions uniformly with replacement from the size() stored, into out (resized to
  // n). Each draw is one uniform_index(rng, size()). Precondition: size() >= 1.
  void sample(Rng& rng, int n, Batch& out) const;
  // The slots that sample() would copy, one uniform_index(rng, size()) each, into out.
  void sample_slots(Rng& rng, std::span<int> out) const;
  // Copies the transitions in the given slots into out. Precondition: every slot < size().
  void gather(std::span<const int> slots, Batch& out) const;

  int capacity() const { return capacity_; }
  int state_dim() const { return state_dim_; }
  int size() const { return size_; }
  // The slot the next add() writes.
  int cursor() const { return cursor_; }
  bool full() const { return size_ == capacity_; }

  // The transition in a slot (slot < size()).
  std::span<const float> state(int slot) const;
  std::span<const float> next_state(int slot) const;
  double action(int slot) const { return actions_[slot]; }
  double reward(int slot) const { return rewards_[slot]; }
  bool done(int slot) const { return dones_[slot] != 0; }
  int steps(int slot) const { return steps_[slot]; }
  bool demo(int slot) const { return demos_[slot] != 0; }

  // Writes capacity, state_dim, size, cursor and the stored transitions.
  void save(BinaryWriter& w) const;
  // Reads what save() wrote; `with_steps = false` reads the older layout without the step
  // counts (every k = 1), `with_demos = false` the one without the demonstration flags (none is
  // a teacher's). Throws: CheckpointError if the capacity or state_dim differ from this
  // buffer's, or the data is inconsistent. On error the buffer is unchanged.
  void load(BinaryReader& r, bool with_steps = true, bool with_demos = true);

  // Equality of shape, cursor and the stored transitions.
  bool operator==(const ReplayBuffer& other) const;

  // Starts a journal: from here on add() keeps the transition it overwrites, so that rollback()
  // can return the buffer to its state at this call. A second mark() starts a new journal.
  void mark();
  // Returns the buffer to its state at the last mark() (size, cursor and every stored
  // transition) and ends the journal. Precondition: mark() was called since the last load().
  void rollback();

 private:
  // keeps the transition in `slot` in the journal (it is about to be overwritten)
  void journal(int slot);

  int capacity_;
  int state_dim_;
  int size_ = 0;
  int cursor_ = 0;
  std::vector<float> states_;  // capacity x state_dim
  std::vector<double> actions_;
  std::vector<double> rewards_;
  std::vector<float> next_states_;
  std::vector<uint8_t> dones_;
  std::vector<uint8_t> steps_;
  std::vector<uint8_t> demos_;

  // the journal since mark(): the state then, and the overwritten transitions in order
  bool marked_ = false;
  int marked_size_ = 0;
  int marked_cursor_ = 0;
  std::vector<int> journal_slots_;
  std::vector<float> journal_states_;
  std::vector<float> journal_next_states_;
  std::vector<double> journal_actions_;
  std::vector<double> journal_rewards_;
  std::vector<uint8_t> journal_dones_;
  std::vector<uint8_t> journal_steps_;
  std::vector<uint8_t> journal_demos_;
};

}  // namespace rampmerge::agent
