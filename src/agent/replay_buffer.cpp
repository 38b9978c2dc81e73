#include "agent/replay_buffer.hpp"

#include <algorithm>
#include <cstring>

#include "core/assert.hpp"

namespace rampmerge::agent {

void Batch::resize(int n, int dim) {
  state_dim = dim;
  const auto un = static_cast<size_t>(n);
  states.resize(un * static_cast<size_t>(dim));
  next_states.resize(un * static_cast<size_t>(dim));
  actions.resize(un);
  rewards.resize(un);
  dones.resize(un);
  steps.resize(un, 1);
  demos.resize(un, 0);
}

ReplayBuffer::ReplayBuffer(int capacity, int state_dim)
    : capacity_(capacity),
      state_dim_(state_dim),
      states_(static_cast<size_t>(capacity) * static_cast<size_t>(state_dim)),
      actions_(static_cast<size_t>(capacity)),
      rewards_(static_cast<size_t>(capacity)),
      next_states_(static_cast<size_t>(capacity) * static_cast<size_t>(state_dim)),
      dones_(static_cast<size_t>(capacity)),
      steps_(static_cast<size_t>(capacity), 1),
      demos_(static_cast<size_t>(capacity), 0) {
  RM_ASSERT(capacity >= 1 && state_dim >= 1, "replay buffer needs capacity and state_dim >= 1");
}

void ReplayBuffer::add(std::span<const float> s, double a, double r, std::span<const float> s_next,
                       bool done, int steps, bool demo) {
  RM_ASSERT(steps >= 1 && steps <= 255, "replay: steps outside [1, 255]");
  RM_ASSERT(
      static_cast<int>(s.size()) == state_dim_ && static_cast<int>(s_next.size()) == state_dim_,
      "replay: state of the wrong size");
  if (marked_ && cursor_ < size_) journal(cursor_);
  const size_t off = static_cast<size_t>(cursor_) * static_cast<size_t>(state_dim_);
  std::copy(s.begin(), s.end(), states_.begin() + static_cast<std::ptrdiff_t>(off));
  std::copy(s_next.begin(), s_next.end(), next_states_.begin() + static_cast<std::ptrdiff_t>(off));
  actions_[cursor_] = a;
  rewards_[cursor_] = r;
  dones_[cursor_] = done ? 1 : 0;
  steps_[cursor_] = static_cast<uint8_t>(steps);
  demos_[cursor_] = demo ? 1 : 0;
  // ring: overwrite the oldest once full
  cursor_ = (cursor_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

void ReplayBuffer::mark() {
  marked_ = true;
  marked_size_ = size_;
  marked_cursor_ = cursor_;
  journal_slots_.clear();
  journal_states_.clear();
  journal_next_states_.clear();
  journal_actions_.clear();
  journal_rewards_.clear();
  journal_dones_.clear();
  journal_steps_.clear();
  journal_demos_.clear();
}

void ReplayBuffer::journal(int slot) {
  const auto off = static_cast<std::ptrdiff_t>(slot) * state_dim_;
  journal_slots_.push_back(slot);
  journal_states_.insert(journal_states_.end(), states_.begin() + off,
                         states_.begin() + off + state_dim_);
  journal_next_states_.insert(journal_next_states_.end(), next_states_.begin() + off,
                              next_states_.begin() + off + state_dim_);
  journal_actions_.push_back(actions_[slot]);
  journal_rewards_.push_back(rewards_[slot]);
  journal_dones_.push_back(dones_[slot]);
  journal_steps_.push_back(steps_[slot]);
  journal_demos_.push_back(demos_[slot]);
}

void ReplayBuffer::rollback() {
  RM_ASSERT(marked_, "replay: rollback without mark");
  // newest first, so that a slot overwritten twice gets its oldest contents back
  for (size_t i = journal_slots_.size(); i-- > 0;) {
    const int slot = journal_slots_[i];
    const auto from = static_cast<std::ptrdiff_t>(i) * state_dim_;
    const auto to = static_cast<std::ptrdiff_t>(slot) * state_dim_;
    std::copy(journal_states_.begin() + from, journal_states_.begin() + from + state_dim_,
              states_.begin() + to);
    std::copy(journal_next_states_.begin() + from, journal_next_states_.begin() + from + state_dim_,
              next_states_.begin() + to);
    actions_[slot] = journal_actions_[i];
    rewards_[slot] = journal_rewards_[i];
    dones_[slot] = journal_dones_[i];
    steps_[slot] = journal_steps_[i];
    demos_[slot] = journal_demos_[i];
  }
  size_ = marked_size_;
  cursor_ = marked_cursor_;
  // end the journal
  mark();
  marked_ = false;
}

std::span<const float> ReplayBuffer::state(int slot) const {
  RM_ASSERT(slot >= 0 && slot < size_, "replay: slot out of range");
  return {states_.data() + static_cast<size_t>(slot) * static_cast<size_t>(state_dim_),
          static_cast<size_t>(state_dim_)};
}

std::span<const float> ReplayBuffer::next_state(int slot) const {
  RM_ASSERT(slot >= 0 && slot < size_, "replay: slot out of range");
  return {next_states_.data() + static_cast<size_t>(slot) * static_cast<size_t>(state_dim_),
          static_cast<size_t>(state_dim_)};
}

void ReplayBuffer::sample_slots(Rng& rng, std::span<int> out) const {
  RM_ASSERT(size_ >= 1, "replay: sampling an empty buffer");
  // uniform with replacement over the stored transitions
  for (int& slot : out) slot = static_cast<int>(uniform_index(rng, static_cast<uint64_t>(size_)));
}

void ReplayBuffer::sample(Rng& rng, int n, Batch& out) const {
  RM_ASSERT(size_ >= 1, "replay: sampling an empty buffer");
  RM_ASSERT(n >= 1, "replay: batch size must be >= 1");
  out.resize(n, state_dim_);
  const size_t d = static_cast<size_t>(state_dim_);
  for (int j = 0; j < n; ++j) {
    const auto slot = static_cast<size_t>(uniform_index(rng, static_cast<uint64_t>(size_)));
    std::memcpy(out.states.data() + j * d, states_.data() + slot * d, d * sizeof(float));
    std::memcpy(out.next_states.data() + j * d, next_states_.data() + slot * d, d * sizeof(float));
    out.actions[j] = actions_[slot];
    out.rewards[j] = rewards_[slot];
    out.dones[j] = dones_[slot];
    out.steps[j] = steps_[slot];
    out.demos[j] = demos_[slot];
  }
}

void ReplayBuffer::gather(std::span<const int> slots, Batch& out) const {
  out.resize(static_cast<int>(slots.size()), state_dim_);
  const size_t d = static_cast<size_t>(state_dim_);
  for (size_t j = 0; j < slots.size(); ++j) {
    RM_ASSERT(slots[j] >= 0 && slots[j] < size_, "replay: slot out of range");
    const auto slot = static_cast<size_t>(slots[j]);
    std::memcpy(out.states.data() + j * d, states_.data() + slot * d, d * sizeof(float));
    std::memcpy(out.next_states.data() + j * d, next_states_.data() + slot * d, d * sizeof(float));
    out.actions[j] = actions_[slot];
    out.rewards[j] = rewards_[slot];
    out.dones[j] = dones_[slot];
    out.steps[j] = steps_[slot];
    out.demos[j] = demos_[slot];
  }
}

void ReplayBuffer::save(BinaryWriter& w) const {
  w.write_i32(capacity_);
  w.write_i32(state_dim_);
  w.write_i32(size_);
  w.write_i32(cursor_);
  const size_t n = static_cast<size_t>(size_);
  const size_t nd = n * static_cast<size_t>(state_dim_);
  w.write_array(std::span<const float>(states_.data(), nd));
  w.write_array(std::span<const double>(actions_.data(), n));
  w.write_array(std::span<const double>(rewards_.data(), n));
  w.write_array(std::span<const float>(next_states_.data(), nd));
  w.write_array(std::span<const uint8_t>(dones_.data(), n));
  w.write_array(std::span<const uint8_t>(steps_.data(), n));
  w.write_array(std::span<const uint8_t>(demos_.data(), n));
}

void ReplayBuffer::load(BinaryReader& r, bool with_steps, bool with_demos) {
  r.expect_i32(capacity_, "replay capacity");
  r.expect_i32(state_dim_, "replay state_dim");
  const int32_t size = r.read_i32("replay size");
  const int32_t cursor = r.read_i32("replay cursor");
  // a buffer that is not full has written exactly slots [0, size)
  if (size < 0 || size > capacity_ || cursor < 0 || cursor >= capacity_ ||
      (size < capacity_ && cursor != size)) {
    r.fail("inconsistent replay buffer: size " + std::to_string(size) + ", cursor " +
           std::to_string(cursor) + ", capacity " + std::to_string(capacity_));
  }
  // read into fresh storage, then commit
  ReplayBuffer next(capacity_, state_dim_);
  const size_t n = static_cast<size_t>(size);
  const size_t nd = n * static_cast<size_t>(state_dim_);
  r.read_array(std::span<float>(next.states_.data(), nd), "replay states");
  r.read_array(std::span<double>(next.actions_.data(), n), "replay actions");
  r.read_array(std::span<double>(next.rewards_.data(), n), "replay rewards");
  r.read_array(std::span<float>(next.next_states_.data(), nd), "replay next states");
  r.read_array(std::span<uint8_t>(next.dones_.data(), n), "replay done flags");
  for (size_t i = 0; i < n; ++i) {
    if (next.dones_[i] > 1) r.fail("bad replay done flag " + std::to_string(next.dones_[i]));
  }
  if (with_steps) {
    r.read_array(std::span<uint8_t>(next.steps_.data(), n), "replay step counts");
    for (size_t i = 0; i < n; ++i) {
      if (next.steps_[i] < 1) r.fail("bad replay step count " + std::to_string(next.steps_[i]));
    }
  }
  if (with_demos) {
    r.read_array(std::span<uint8_t>(next.demos_.data(), n), "replay demonstration flags");
    for (size_t i = 0; i < n; ++i) {
      if (next.demos_[i] > 1)
        r.fail("bad replay demonstration flag " + std::to_string(next.demos_[i]));
    }
  }
  next.size_ = size;
  next.cursor_ = cursor;
  *this = std::move(next);
}

bool ReplayBuffer::operator==(const ReplayBuffer& o) const {
  if (capacity_ != o.capacity_ || state_dim_ != o.state_dim_ || size_ != o.size_ ||
      cursor_ != o.cursor_) {
    return false;
  }
  const size_t n = static_cast<size_t>(size_);
  const size_t nd = n * static_cast<size_t>(state_dim_);
  return std::memcmp(states_.data(), o.states_.data(), nd * sizeof(float)) == 0 &&
         std::memcmp(next_states_.data(), o.next_states_.data(), nd * sizeof(float)) == 0 &&
         std::memcmp(actions_.data(), o.actions_.data(), n * sizeof(double)) == 0 &&
         std::memcmp(rewards_.data(), o.rewards_.data(), n * sizeof(double)) == 0 &&
         std::memcmp(dones_.data(), o.dones_.data(), n) == 0 &&
         std::memcmp(steps_.data(), o.steps_.data(), n) == 0 &&
         std::memcmp(demos_.data(), o.demos_.data(), n) == 0;
}

}  // namespace rampmerge::agent
