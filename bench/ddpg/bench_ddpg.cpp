// Benchmark: DDPG and TD3 updates per second of rampmerge_agent against libtorch C++ doing the
// identical update (same networks, batch, Adam, soft updates; TD3's twin critics, smoothing and
// delay), in the same run, for the merge network (state 6) and the traffic network (state 5). Also
// times our double build and a plain Eigen DDPG update in both layouts, and checks that all
// implementations compute the same update.
//
// Each figure is the median of interleaved repeats. The output ends with
//   RESULT name=ddpg_update ratio=<ours/libtorch> ours_per_s=<v> libtorch_per_s=<v>
//   RESULT name=td3_update ratio=<ours/libtorch> ours_per_s=<v> libtorch_per_s=<v>
// where a "per second" counts updates alternating between the merge and traffic networks, as in
// training, and libtorch is credited with its faster thread setting.
//
// Usage: bench_ddpg [--repeats N] [--ms-per-repeat T]

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "agent/ddpg_agent.hpp"
#include "core/rng.hpp"
#include "plain_eigen_ddpg.hpp"

#ifdef RAMPMERGE_HAVE_LIBTORCH
#include "libtorch_ddpg.hpp"
#endif

namespace rampmerge::bench {
namespace {

using Clock = std::chrono::steady_clock;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

int cpu_count() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.rfind("processor", 0) == 0;
  return n > 0 ? n : static_cast<int>(std::thread::hardware_concurrency());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The paper's DDPG update (docs/model.md §7): no saturation penalty, a 10,000-transition replay,
// as libtorch's baseline computes it.
agent::DdpgConfig paper_config() {
  agent::DdpgConfig cfg;
  cfg.replay_capacity = 10000;
  cfg.actor_saturation_penalty = 0.0;
  return cfg;
}

// Random minibatches with the paper's reward terms.
std::vector<agent::Batch> make_batches(int state_dim, int count, int size, uint64_t seed) {
  Rng rng(seed);
  std::vector<agent::Batch> out(static_cast<size_t>(count));
  const double terms[] = {1e3, -1e5, -1e6};
  for (auto& b : out) {
    b.resize(size, state_dim);
    for (auto& s : b.states) s = static_cast<float>(uniform(rng, -1.0, 1.0));
    for (auto& s : b.next_states) s = static_cast<float>(uniform(rng, -1.0, 1.0));
    for (int j = 0; j < size; ++j) {
      b.actions[j] = uniform(rng, -5.0, 4.0);
      const bool done = uniform01(rng) < 0.05;
      b.dones[j] = done ? 1 : 0;
      b.rewards[j] = -std::abs(b.actions[j]) + (done ? terms[uniform_index(rng, 3)] : 0.0);
    }
  }
  return out;
}

// One implementation under test: an update function over a batch index.
struct Contender {
  std::string name;
  std::function<void(int)> update;
  std::function<void()> before;  // e.g. set libtorch's threads
  int per_repeat = 0;            // updates per timed repeat, calibrated
  std::vector<double> us;        // microseconds per update, one per repeat
  bool baseline = false;         // a libtorch variant
};

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? m : std::numeric_limits<double>::infinity();
}

template <class S>
std::vector<double> logical(const agent::Mlp<S>& net) {
  std::vector<S> p(static_cast<size_t>(net.num_parameters()));
  net.pack(net.flat(), p);
  return {p.begin(), p.end()};
}

struct ArchResult {
  std::string arch;
  std::vector<Contender> contenders;
};

// Calibrates each contender to about ms_per_repeat per repeat, then times interleaved repeats.
void time_contenders(ArchResult& res, int repeats, double ms_per_repeat) {
  // --- calibrate: enough updates per repeat for ms_per_repeat
  for (Contender& c : res.contenders) {
    if (c.before) c.before();
    for (int i = 0; i < 20; ++i) c.update(i);  // warm-up
    int n = 10;
    for (;;) {
      const auto t0 = Clock::now();
      for (int i = 0; i < n; ++i) c.update(i);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (ms > 5.0 || n > (1 << 22)) {
        c.per_repeat = std::max(10, static_cast<int>(n * ms_per_repeat / ms));
        break;
      }
      n *= 4;
    }
  }
  // --- interleaved repeats
  for (int r = 0; r < repeats; ++r) {
    for (Contender& c : res.contenders) {
      if (c.before) c.before();
      const auto t0 = Clock::now();
      for (int i = 0; i < c.per_repeat; ++i) c.update(i);
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      c.us.push_back(us / c.per_repeat);
    }
  }
}

ArchResult run_arch(const std::string& arch, int state_dim, int repeats, double ms_per_repeat) {
  const agent::DdpgConfig cfg = paper_config();  // 30-30, batch 32, Adam 1e-3, gamma 0.9, tau 1e-3
  const uint64_t seed = derive_seed(7, arch);
  const agent::DdpgAgent fresh(state_dim, cfg, seed);
  const std::vector<agent::Batch> batches =
      make_batches(state_dim, 64, cfg.batch_size, derive_seed(seed, "batches"));
  const int nb = static_cast<int>(batches.size());

  // --- the same update everywhere: 20 updates from the same start, compared with ours in double
  {
    agent::BasicDdpgAgent<double> ref(state_dim, cfg, seed);
    ref.actor().unpack(std::vector<double>(logical(fresh.actor())), ref.actor().flat());
    ref.critic().unpack(std::vector<double>(logical(fresh.critic())), ref.critic().flat());
    // (targets equal the online networks at the start, in both)
    agent::DdpgAgent ours = fresh;
    PlainEigenDdpg<float, true> fm(fresh, cfg.batch_size);
    PlainEigenDdpg<float, false> bm(fresh, cfg.batch_size);
    PlainEigenDdpg<double, true> fmd(fresh, cfg.batch_size);
    for (int i = 0; i < 20; ++i) {
      ref.update(batches[static_cast<size_t>(i)]);
      ours.update(batches[static_cast<size_t>(i)]);
      fm.update(batches[static_cast<size_t>(i)]);
      bm.update(batches[static_cast<size_t>(i)]);
      fmd.update(batches[static_cast<size_t>(i)]);
    }
    const auto ra = logical(ref.actor()), rc = logical(ref.critic());
    std::printf(
        "  check (%s): max |parameter - double reference| after 20 updates, actor / critic:\n",
        arch.c_str());
    std::printf("    ours float           %.2e / %.2e\n", max_abs_diff(logical(ours.actor()), ra),
                max_abs_diff(logical(ours.critic()), rc));
    std::printf("    plain Eigen, feature %.2e / %.2e\n", max_abs_diff(fm.actor_parameters(), ra),
                max_abs_diff(fm.critic_parameters(), rc));
    std::printf("    plain Eigen, batch   %.2e / %.2e\n", max_abs_diff(bm.actor_parameters(), ra),
                max_abs_diff(bm.critic_parameters(), rc));
    std::printf("    plain Eigen, feature, double %.2e / %.2e\n",
                max_abs_diff(fmd.actor_parameters(), ra),
                max_abs_diff(fmd.critic_parameters(), rc));
#ifdef RAMPMERGE_HAVE_LIBTORCH
    TorchDdpgSpec spec;
    spec.state_dim = state_dim;
    auto f32 = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
    spec.actor = f32(logical(fresh.actor()));
    spec.critic = f32(logical(fresh.critic()));
    spec.actor_target = f32(logical(fresh.actor_target()));
    spec.critic_target = f32(logical(fresh.critic_target()));
    TorchDdpg torch(spec);
    for (int i = 0; i < 20; ++i) {
      const auto& b = batches[static_cast<size_t>(i)];
      torch.update(torch.add_batch({b.states, b.next_states, b.actions, b.rewards, b.dones}));
    }
    std::printf("    libtorch             %.2e / %.2e\n",
                max_abs_diff(torch.actor_parameters(), ra),
                max_abs_diff(torch.critic_parameters(), rc));
    const double moved = max_abs_diff(logical(fresh.actor()), ra);
    std::printf("    (the actor itself moved by %.2e)\n", moved);
#endif
  }

  // --- contenders, each with its own copy of the start state
  ArchResult res{arch, {}};
  auto ours = std::make_shared<agent::DdpgAgent>(fresh);
  res.contenders.push_back(
      {"ours (float)",
       [ours, &batches, nb](int i) { ours->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
  auto ours_d = std::make_shared<agent::BasicDdpgAgent<double>>(state_dim, cfg, seed);
  res.contenders.push_back(
      {"ours (double)",
       [ours_d, &batches, nb](int i) { ours_d->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
  auto fm = std::make_shared<PlainEigenDdpg<float, true>>(fresh, cfg.batch_size);
  res.contenders.push_back(
      {"plain Eigen, feature-major (float)",
       [fm, &batches, nb](int i) { fm->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
  auto bm = std::make_shared<PlainEigenDdpg<float, false>>(fresh, cfg.batch_size);
  res.contenders.push_back(
      {"plain Eigen, batch-major (float)",
       [bm, &batches, nb](int i) { bm->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
  auto fmd = std::make_shared<PlainEigenDdpg<double, true>>(fresh, cfg.batch_size);
  res.contenders.push_back(
      {"plain Eigen, feature-major (double)",
       [fmd, &batches, nb](int i) { fmd->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
#ifdef RAMPMERGE_HAVE_LIBTORCH
  for (int threads : {1, 0}) {
    TorchDdpgSpec spec;
    spec.state_dim = state_dim;
    auto f32 = [](const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); };
    spec.actor = f32(logical(fresh.actor()));
    spec.critic = f32(logical(fresh.critic()));
    spec.actor_target = f32(logical(fresh.actor_target()));
    spec.critic_target = f32(logical(fresh.critic_target()));
    auto torch = std::make_shared<TorchDdpg>(spec);
    // tensors are made before timing, which favours libtorch
    for (const auto& b : batches)
      torch->add_batch({b.states, b.next_states, b.actions, b.rewards, b.dones});
    const int n = threads > 0 ? threads : cpu_count();
    res.contenders.push_back({"libtorch " + TorchDdpg::version() + " (" + std::to_string(n) +
                                  " thread" + (n > 1 ? "s" : "") + ")",
                              [torch, nb](int i) { torch->update(i % nb); },
                              [n] { TorchDdpg::set_threads(n); },
                              0,
                              {},
                              true});
  }
#endif

  time_contenders(res, repeats, ms_per_repeat);
  return res;
}

// The same for TD3 (Fujimoto et al. 2018: twin critics, clipped double-Q, smoothing, delay 2):
// ours and libtorch. The check runs without target noise, so both compute the same numbers; the
// timed updates draw it (each from its own generator).
ArchResult run_td3(const std::string& arch, int state_dim, int repeats, double ms_per_repeat) {
  agent::DdpgConfig cfg = paper_config();
  cfg.algorithm = config::Algorithm::kTd3;
  const uint64_t seed = derive_seed(8, arch);
  const std::vector<agent::Batch> batches =
      make_batches(state_dim, 64, cfg.batch_size, derive_seed(seed, "batches"));
  const int nb = static_cast<int>(batches.size());
  [[maybe_unused]] auto f32 = [](const std::vector<double>& v) {
    return std::vector<float>(v.begin(), v.end());
  };
  [[maybe_unused]] auto torch_spec = [&](const agent::DdpgAgent& a, double noise) {
#ifdef RAMPMERGE_HAVE_LIBTORCH
    TorchDdpgSpec spec;
    spec.state_dim = state_dim;
    spec.actor = f32(logical(a.actor()));
    spec.critic = f32(logical(a.critic()));
    spec.actor_target = f32(logical(a.actor_target()));
    spec.critic_target = f32(logical(a.critic_target()));
    spec.td3 = true;
    spec.critic2 = f32(logical(a.critic2()));
    spec.critic2_target = f32(logical(a.critic2_target()));
    spec.target_noise = noise;
    spec.target_noise_clip = cfg.target_noise_clip_mps2;
    spec.policy_delay = cfg.policy_delay;
    return spec;
#else
    (void)a;
    (void)noise;
    return 0;
#endif
  };

  // --- the same update: 20 noise-free updates against a double reference
  {
    agent::DdpgConfig quiet = cfg;
    quiet.target_noise_mps2 = 0.0;
    const agent::DdpgAgent fresh(state_dim, quiet, seed);
    agent::BasicDdpgAgent<double> ref(state_dim, quiet, seed);
    for (auto [to, from] :
         {std::pair{&ref.actor(), &fresh.actor()}, std::pair{&ref.critic(), &fresh.critic()},
          std::pair{&ref.critic2(), &fresh.critic2()}}) {
      to->unpack(logical(*from), to->flat());
    }
    ref.actor_target() = ref.actor();
    ref.critic_target() = ref.critic();
    ref.critic2_target() = ref.critic2();
    agent::DdpgAgent ours = fresh;
    for (int i = 0; i < 20; ++i) {
      ref.update(batches[static_cast<size_t>(i)]);
      ours.update(batches[static_cast<size_t>(i)]);
    }
    const auto ra = logical(ref.actor()), rc = logical(ref.critic()), rc2 = logical(ref.critic2());
    std::printf(
        "  check (td3, %s): max |parameter - double reference| after 20 updates, actor / critic 1 "
        "/ 2:\n",
        arch.c_str());
    std::printf("    ours float           %.2e / %.2e / %.2e\n",
                max_abs_diff(logical(ours.actor()), ra), max_abs_diff(logical(ours.critic()), rc),
                max_abs_diff(logical(ours.critic2()), rc2));
#ifdef RAMPMERGE_HAVE_LIBTORCH
    TorchDdpg torch(torch_spec(fresh, 0.0));
    for (int i = 0; i < 20; ++i) {
      const auto& b = batches[static_cast<size_t>(i)];
      torch.update(torch.add_batch({b.states, b.next_states, b.actions, b.rewards, b.dones}));
    }
    std::printf(
        "    libtorch             %.2e / %.2e / %.2e\n", max_abs_diff(torch.actor_parameters(), ra),
        max_abs_diff(torch.critic_parameters(), rc), max_abs_diff(torch.critic2_parameters(), rc2));
    std::printf("    (the actor itself moved by %.2e)\n", max_abs_diff(logical(fresh.actor()), ra));
#endif
  }

  const agent::DdpgAgent fresh(state_dim, cfg, seed);
  ArchResult res{arch, {}};
  auto ours = std::make_shared<agent::DdpgAgent>(fresh);
  res.contenders.push_back(
      {"ours (float)",
       [ours, &batches, nb](int i) { ours->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
  auto ours_d = std::make_shared<agent::BasicDdpgAgent<double>>(state_dim, cfg, seed);
  res.contenders.push_back(
      {"ours (double)",
       [ours_d, &batches, nb](int i) { ours_d->update(batches[static_cast<size_t>(i % nb)]); },
       {},
       0,
       {},
       false});
#ifdef RAMPMERGE_HAVE_LIBTORCH
  for (int threads : {1, 0}) {
    auto torch = std::make_shared<TorchDdpg>(torch_spec(fresh, cfg.target_noise_mps2));
    for (const auto& b : batches)
      torch->add_batch({b.states, b.next_states, b.actions, b.rewards, b.dones});
    const int n = threads > 0 ? threads : cpu_count();
    res.contenders.push_back({"libtorch " + TorchDdpg::version() + " (" + std::to_string(n) +
                                  " thread" + (n > 1 ? "s" : "") + ")",
                              [torch, nb](int i) { torch->update(i % nb); },
                              [n] { TorchDdpg::set_threads(n); },
                              0,
                              {},
                              true});
  }
#endif
  time_contenders(res, repeats, ms_per_repeat);
  return res;
}

// Prints the table of one algorithm's contenders and returns (ours/s, libtorch/s, merge and
// traffic speed-ups) for its RESULT line.
struct Summary {
  double ours_per_s, torch_per_s, merge_x, traffic_x;
};
Summary print_table(const char* title, const std::vector<ArchResult>& results) {
  std::printf("\n%s\n%-40s %12s %12s %14s\n", title, "implementation", "merge us", "traffic us",
              "updates/s");
  double ours_us = std::numeric_limits<double>::quiet_NaN();
  double torch_us = std::numeric_limits<double>::quiet_NaN();
  double ours_m = 0, ours_t = 0, torch_m = 0, torch_t = 0;
  for (size_t k = 0; k < results[0].contenders.size(); ++k) {
    const double m = median(results[0].contenders[k].us);
    const double t = median(results[1].contenders[k].us);
    const double per_s = 2e6 / (m + t);
    std::printf("%-40s %12.2f %12.2f %14.0f\n", results[0].contenders[k].name.c_str(), m, t, per_s);
    if (k == 0) {
      ours_us = m + t;
      ours_m = m;
      ours_t = t;
    }
    if (results[0].contenders[k].baseline && !(torch_us <= m + t)) {
      torch_us = m + t;
      torch_m = m;
      torch_t = t;
    }
  }
  return {2e6 / ours_us, 2e6 / torch_us, torch_m / ours_m, torch_t / ours_t};
}

}  // namespace
}  // namespace rampmerge::bench

int main(int argc, char** argv) {
  using namespace rampmerge::bench;
  int repeats = 7;
  double ms = 60.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--ms-per-repeat") == 0 && i + 1 < argc)
      ms = std::max(1.0, std::atof(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--repeats N] [--ms-per-repeat T]\n", argv[0]);
      return 2;
    }
  }

  std::printf("DDPG update benchmark (batch 32, 30-30 networks, Adam, soft target updates)\n");
  std::printf("machine: %s, %d cores (hardware_concurrency %u)\n", cpu_model().c_str(), cpu_count(),
              std::thread::hardware_concurrency());
  std::printf("build: %s, Eigen %d.%d.%d, SIMD %s\n",
#ifdef __VERSION__
              "g++ " __VERSION__,
#else
              "unknown compiler",
#endif
              EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION,
              Eigen::SimdInstructionSetsInUse());
#ifndef RAMPMERGE_HAVE_LIBTORCH
  std::printf("libtorch: not found at configure time; the baseline is missing\n");
#endif
  std::printf("%d interleaved repeats of about %.0f ms per contender and network; medians\n\n",
              repeats, ms);

  // the trainer's other call per vehicle-step: one greedy action for one state
  {
    const rampmerge::agent::DdpgAgent agent(6, paper_config(), 1);
    std::vector<float> s(6, 0.25f);
    std::vector<double> us;
    double sink = 0.0;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      for (int i = 0; i < 100000; ++i) {
        s[static_cast<size_t>(i % 6)] = static_cast<float>(i % 7) * 0.1f;
        sink += agent.act(s);
      }
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / 1e5);
    }
    std::printf("act() for one merge state: %.3f us (median)%s\n\n", median(us),
                sink == 0.123 ? " " : "");
  }

  std::vector<ArchResult> results;
  results.push_back(run_arch("merge", 6, repeats, ms));
  results.push_back(run_arch("traffic", 5, repeats, ms));
  std::vector<ArchResult> td3;
  td3.push_back(run_td3("merge", 6, repeats, ms));
  td3.push_back(run_td3("traffic", 5, repeats, ms));

  const Summary d = print_table("DDPG", results);
  const Summary t = print_table("TD3 (policy delay 2)", td3);
  if (std::isnan(d.torch_per_s)) {
    std::printf("\nlibtorch baseline missing (not found when the benchmark was configured)\n");
  } else {
    std::printf(
        "\nours (float) vs libtorch (its faster thread setting): DDPG %.1fx (merge %.1fx, traffic "
        "%.1fx); "
        "TD3 %.1fx (merge %.1fx, traffic %.1fx)\n",
        d.ours_per_s / d.torch_per_s, d.merge_x, d.traffic_x, t.ours_per_s / t.torch_per_s,
        t.merge_x, t.traffic_x);
  }
  std::printf("RESULT name=ddpg_update ratio=%.2f ours_per_s=%.0f libtorch_per_s=%.0f\n",
              d.ours_per_s / d.torch_per_s, d.ours_per_s, d.torch_per_s);
  std::printf("RESULT name=td3_update ratio=%.2f ours_per_s=%.0f libtorch_per_s=%.0f\n",
              t.ours_per_s / t.torch_per_s, t.ours_per_s, t.torch_per_s);
  return 0;
}
