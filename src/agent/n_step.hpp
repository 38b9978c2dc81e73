#pragma once

#include <span>
#include <vector>

#include "core/assert.hpp"

namespace rampmerge::agent {

// n-step returns for one vehicle's stream of steps (Sutton & Barto 2018, ch. 7): the transition
// that starts at step t carries R = r_t + gamma r_{t+1} + ... + gamma^(k-1) r_{t+k-1} and the
// state k steps later, and its critic target bootstraps with gamma^k. k = n once n steps are
// known; the last steps of an episode are emitted at its end with the k that remain (done, so
// nothing is bootstrapped). With n = 1 every step is emitted as it comes, unchanged.
//
// Storage is allocated in the constructor; add() does not allocate. A value type.
class NStepReturns {
 public:
  // Precondition: n >= 1, state_dim >= 1.
  NStepReturns(int n, double gamma, int state_dim)
      : n_(n),
        gamma_(gamma),
        dim_(state_dim),
        states_(size_t(n) * size_t(state_dim)),
        actions_(size_t(n)),
        rewards_(size_t(n)) {
    RM_ASSERT(n >= 1 && state_dim >= 1, "n-step returns: n and state_dim must be >= 1");
  }

  // Adds one step: in state s the vehicle took action a and got reward r, reaching s_next;
  // `terminal` ends its episode. Calls emit(s0, a0, R, s_next, done, k) for every transition
  // that is now complete, oldest first.
  template <class Emit>
  void add(std::span<const float> s, double a, double r, std::span<const float> s_next,
           bool terminal, Emit&& emit) {
    add(s, a, r, s_next, terminal, false, emit);
  }

  // The same, where `truncated` (without `terminal`) also ends the episode, but from outside the
  // vehicle: every pending transition is emitted then, not terminal, so its target bootstraps from
  // s_next after its k < n steps.
  template <class Emit>
  void add(std::span<const float> s, double a, double r, std::span<const float> s_next,
           bool terminal, bool truncated, Emit&& emit) {
    RM_ASSERT(int(s.size()) == dim_ && int(s_next.size()) == dim_,
              "n-step returns: state of the wrong size");
    const int slot = (head_ + count_) % n_;
    std::copy(s.begin(), s.end(), states_.begin() + std::ptrdiff_t(slot) * dim_);
    actions_[size_t(slot)] = a;
    rewards_[size_t(slot)] = r;
    ++count_;
    if (terminal || truncated) {
      while (count_ > 0) emit_front(s_next, terminal, emit);
    } else if (count_ == n_) {
      emit_front(s_next, false, emit);
    }
  }

  // Forgets the steps not emitted yet (a new episode).
  void clear() {
    head_ = 0;
    count_ = 0;
  }
  int pending() const { return count_; }
  int state_dim() const { return dim_; }

 private:
  template <class Emit>
  void emit_front(std::span<const float> s_next, bool done, Emit& emit) {
    // R = sum_j gamma^j r_j over the pending steps, oldest first
    double ret =
        rewards_[size_t((head_ + count_ - 1) % n_)];  // (a 1-step return is r itself, bit for bit)
    for (int j = count_ - 2; j >= 0; --j) ret = rewards_[size_t((head_ + j) % n_)] + gamma_ * ret;
    const std::span<const float> s0(states_.data() + size_t(head_) * size_t(dim_), size_t(dim_));
    emit(s0, actions_[size_t(head_)], ret, s_next, done, count_);
    head_ = (head_ + 1) % n_;
    --count_;
  }

  int n_;
  double gamma_;
  int dim_;
  std::vector<float> states_;  // ring of n states
  std::vector<double> actions_;
  std::vector<double> rewards_;
  int head_ = 0;
  int count_ = 0;
};

}  // namespace rampmerge::agent
