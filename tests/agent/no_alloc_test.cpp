// The hot path (act, explore, remember, learn, update) must not touch the heap. This binary
// interposes malloc and friends (glibc) to count every allocation: operator new, std::vector and
// Eigen's aligned_malloc all end up there. The counter is the one global of this test program.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "agent/ddpg_agent.hpp"
#include "agent/n_step.hpp"
#include "agent_test_util.hpp"
#include "sanitizer.hpp"

// a sanitizer brings its own malloc, which this one would replace
#if defined(__GLIBC__) && !defined(RAMPMERGE_ASAN)
#define RAMPMERGE_COUNT_MALLOC 1
#endif

#ifdef RAMPMERGE_COUNT_MALLOC
namespace {
bool g_counting = false;
uint64_t g_allocations = 0;
}  // namespace

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);

void* malloc(size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  if (g_counting) ++g_allocations;
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}
#endif

namespace rampmerge::agent {
namespace {

#ifdef RAMPMERGE_COUNT_MALLOC
// Runs f with the counter on and returns the number of allocations it made.
template <class F>
uint64_t allocations_in(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations;
}
#endif

TEST(NoAlloc, TheCounterSeesAllocations) {
#ifndef RAMPMERGE_COUNT_MALLOC
  GTEST_SKIP() << "needs glibc without sanitizers";
#else
  std::vector<int>* v = nullptr;
  const uint64_t n = allocations_in([&] {
    v = new std::vector<int>(100);
    Eigen::VectorXf* e = new Eigen::VectorXf(64);
    delete e;
  });
  delete v;
  EXPECT_GE(n, 4u);
#endif
}

template <class Agent>
void check_hot_path(int state_dim, Algorithm algorithm = Algorithm::kDdpg, int n_step = 1,
                    double bc_weight = 0.0) {
#ifndef RAMPMERGE_COUNT_MALLOC
  (void)state_dim, (void)algorithm, (void)n_step, (void)bc_weight;
  GTEST_SKIP() << "needs glibc without sanitizers";
#else
  DdpgConfig cfg = testing::paper_config();
  cfg.algorithm = algorithm;
  cfg.bc_weight = bc_weight;
  Agent agent(state_dim, cfg, 1);
  NStepReturns returns(n_step, cfg.gamma, state_dim);
  Rng rng(2);
  std::vector<std::vector<float>> states;
  for (int i = 0; i < 64; ++i) {
    std::vector<float> s(static_cast<size_t>(state_dim));
    for (auto& v : s) v = static_cast<float>(uniform(rng, -1.0, 1.0));
    states.push_back(s);
  }
  // warm up past the first full batch
  for (int i = 0; i < 100; ++i) {
    agent.remember(states[i % 64], 0.5, -1.0, states[(i + 1) % 64], i % 10 == 9, 1, i % 3 == 0);
    agent.learn();
  }
  Batch batch = testing::random_batch(rng, cfg.batch_size, state_dim);
  batch.demos.assign(size_t(cfg.batch_size), 0);
  for (size_t j = 0; j < batch.demos.size(); j += 2) batch.demos[j] = 1;
  double sink = 0.0;
  const uint64_t n = allocations_in([&] {
    for (int i = 0; i < 500; ++i) {
      const auto& s = states[i % 64];
      const double a = agent.explore(s);
      sink += agent.act(s) + agent.q_value(s, a);
      returns.add(s, a, -std::abs(a), states[(i + 7) % 64], i % 50 == 49,
                  [&](std::span<const float> s0, double a0, double r, std::span<const float> s1,
                      bool done, int k) { agent.remember(s0, a0, r, s1, done, k, i % 2 == 0); });
      const auto stats = agent.learn();
      if (stats) sink += stats->critic_loss;
      agent.decay_noise();
    }
    for (int i = 0; i < 50; ++i) sink += agent.update(batch).actor_loss;
  });
  EXPECT_EQ(n, 0u) << "allocations in 500 steps and 50 updates";
  EXPECT_TRUE(std::isfinite(sink));
#endif
}

TEST(NoAlloc, FloatAgentHotPathDoesNotAllocate) { check_hot_path<DdpgAgent>(6); }
TEST(NoAlloc, DoubleAgentHotPathDoesNotAllocate) { check_hot_path<BasicDdpgAgent<double>>(5); }
TEST(NoAlloc, Td3WithNStepReturnsDoesNotAllocate) {
  check_hot_path<DdpgAgent>(6, Algorithm::kTd3, 3);
}
TEST(NoAlloc, BehaviourCloningDoesNotAllocate) {
  check_hot_path<DdpgAgent>(6, Algorithm::kDdpg, 3, 2.0);
}

}  // namespace
}  // namespace rampmerge::agent
