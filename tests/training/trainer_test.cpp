#include "training/trainer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "agent/checkpoint.hpp"
#include "agent/state_record.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "ideal/oracle.hpp"
#include "sumo_world.hpp"
#include "training/parallel_loop.hpp"
#include "training/run_folder.hpp"

namespace rampmerge::training {
namespace {

config::Config small(const std::string& scene, int64_t episodes) {
  auto c = testing::shipped_config(scene);
  c.train.episodes = episodes;
  c.learner.replay_capacity = 2000;
  return c;
}

TEST(Trainer, EveryControlledVehicleStepMakesOneUpdate) {
  auto c = small("three_vehicle", 60);
  c.learner.n_step = 1;  // the paper's: a transition enters the replay the step it happens
  testing::SumoWorld w(c);
  Trainer t(w.config, *w.env);
  int64_t merge_updates = 0, traffic_updates = 0, reactive = 0;
  while (!t.step()) {
    if (!t.episode_finished()) continue;
    const auto& r = t.last_episode();
    merge_updates += r.merge_updates;
    traffic_updates += r.traffic_updates;
    reactive += r.reactive_vehicles;
    EXPECT_NE(r.outcome, reward::Outcome::kRunning);
    EXPECT_GT(r.steps, 0);
  }
  EXPECT_EQ(t.episodes_done(), 60);
  // one update per merge vehicle-step once the replay holds a batch (the first 31 wait)
  EXPECT_EQ(merge_updates, t.global_steps() - (w.config.learner.batch_size - 1));
  EXPECT_EQ(t.merge_agent().updates(), uint64_t(merge_updates));
  EXPECT_EQ(t.traffic_agent().updates(), uint64_t(traffic_updates));
  EXPECT_GT(reactive, 0);
  EXPECT_GT(traffic_updates, 0);
  EXPECT_LT(t.merge_agent().sigma(), w.config.learner.sigma0_mps2);
}

// Training with `sumo` traffic (issue 18 item 6): SUMO's drivers act by themselves, so only the
// merge network learns; half the traffic drawn from `sumo`, half `reactive`, and both occur.
TEST(Trainer, TrainsAgainstSumoDrivenTraffic) {
  auto c = small("three_vehicle", 40);
  c.sampling.traffic_policies = {config::TrafficPolicy::kSumo, config::TrafficPolicy::kReactive};
  testing::SumoWorld w(c);
  Trainer t(w.config, *w.env);
  int64_t sumo_vehicles = 0, reactive = 0, traffic_updates = 0, merge_updates = 0;
  std::map<reward::Outcome, int> outcomes;
  while (!t.step()) {
    if (!t.episode_finished()) continue;
    const auto& r = t.last_episode();
    reactive += r.reactive_vehicles;
    traffic_updates += r.traffic_updates;
    merge_updates += r.merge_updates;
    ++outcomes[r.outcome];
    for (int s = 0; s < w.env->num_slots(); ++s)
      sumo_vehicles += scenario::sumo_driven(w.env->spec(s));
  }
  EXPECT_EQ(t.episodes_done(), 40);
  EXPECT_GT(sumo_vehicles, 10);
  EXPECT_GT(reactive, 10);
  EXPECT_EQ(sumo_vehicles + reactive, 80);  // two traffic vehicles an episode
  EXPECT_GT(merge_updates, 0);
  EXPECT_GT(traffic_updates, 0);  // from the reactive ones alone
  EXPECT_EQ(outcomes.count(reward::Outcome::kRunning), 0u);
  EXPECT_GE(outcomes.size(), 2u);  // episodes end in more than one way
}

// With n-step returns (the default n = 3) a transition waits until its window is complete, and
// an episode's end flushes the rest: after whole episodes the replays hold one transition per
// controlled vehicle-step, as with n = 1, and the updates still come one per vehicle-step.
TEST(Trainer, NStepReturnsKeepOneTransitionPerVehicleStep) {
  auto c = small("three_vehicle", 40);
  ASSERT_EQ(c.learner.n_step, 3);
  c.learner.replay_capacity = 100000;
  testing::SumoWorld w(c);
  Trainer t(w.config, *w.env);
  int64_t merge_updates = 0, traffic_updates = 0;
  while (!t.step()) {
    if (!t.episode_finished()) continue;
    merge_updates += t.last_episode().merge_updates;
    traffic_updates += t.last_episode().traffic_updates;
  }
  EXPECT_EQ(int64_t(t.merge_agent().replay().size()), t.global_steps());
  EXPECT_GT(merge_updates, t.global_steps() - c.learner.batch_size - c.learner.n_step);
  EXPECT_LE(merge_updates, t.global_steps() - (c.learner.batch_size - 1));
  EXPECT_GT(t.traffic_agent().replay().size(), 0);
  EXPECT_EQ(t.traffic_agent().updates(), uint64_t(traffic_updates));
}

// learner.bootstrap_external_ends: an episode ended by a traffic-only collision leaves no
// terminal transition in the merge replay (both merge vehicles bootstrap); without the key it
// ends every merge vehicle's value there, as the paper's DDPG does.
TEST(Trainer, ExternalEndsBootstrapWhenAsked) {
  for (const bool bootstrap : {false, true}) {
    auto c = small("full_scene", 40);
    c.learner.n_step = 1;
    c.learner.replay_capacity = 100000;
    c.learner.bootstrap_external_ends = bootstrap;
    testing::SumoWorld w(c);
    Trainer t(w.config, *w.env);
    int traffic_ends = 0, success_ends = 0;
    int from = 0;
    while (!t.step()) {
      if (!t.episode_finished()) continue;
      const auto& replay = t.merge_agent().replay();
      int dones = 0;
      for (int i = from; i < replay.size(); ++i) dones += replay.done(i);
      from = replay.size();
      const auto out = t.last_episode().outcome;
      if (out == reward::Outcome::kTrafficCollision) {
        ++traffic_ends;
        if (bootstrap) {
          EXPECT_EQ(dones, 0) << "episode " << t.episodes_done();
        } else {
          EXPECT_GE(dones, 1) << "episode " << t.episodes_done();
        }
      } else if (out == reward::Outcome::kSuccess) {
        ++success_ends;
        EXPECT_GE(dones, 1) << "the ego's merge is its own end";
      }
    }
    EXPECT_GT(traffic_ends, 0);
    EXPECT_GT(success_ends, 0);
  }
}

// Parallel training: a collector's transitions go to a sink and it makes no update; a learner
// stores them and owes an update per transition once its replay holds a batch; the actors travel
// as bytes; a rank's stream gives other scenarios around the same networks.
TEST(Trainer, CollectorSinksTransitionsAndALearnerStoresThem) {
  auto c = small("three_vehicle", 20);
  c.learner.n_step = 1;
  testing::SumoWorld w(c);
  Trainer collector(w.config, *w.env);
  struct T {
    bool merge;
    std::vector<float> s, s1;
    double a, r;
    bool done;
    int k;
  };
  std::vector<T> got;
  collector.set_transition_sink([&](bool merge, std::span<const float> s, double a, double r,
                                    std::span<const float> s1, bool done, int k, bool demo) {
    EXPECT_FALSE(demo) << "no teacher without train.demo_fraction";
    got.push_back({merge, {s.begin(), s.end()}, {s1.begin(), s1.end()}, a, r, done, k});
  });
  std::vector<double> ramps;
  while (!collector.step()) {
    if (collector.episode_finished()) ramps.push_back(collector.last_episode().ramp_length_m);
  }
  EXPECT_EQ(collector.merge_agent().updates(), 0u);
  EXPECT_EQ(collector.merge_agent().replay().size(), 0);
  int64_t merge = 0;
  for (const auto& t : got) merge += t.merge;
  EXPECT_EQ(merge, collector.global_steps());  // the ego: one transition per step
  EXPECT_GT(int64_t(got.size()), merge);       // and reactive traffic's

  Trainer learner(w.config, *w.env);
  int64_t owed = 0;
  for (const auto& t : got) {
    const bool ready = learner.remember(t.merge, t.s, t.a, t.r, t.s1, t.done, t.k, false);
    const auto& agent = t.merge ? learner.merge_agent() : learner.traffic_agent();
    EXPECT_EQ(ready, agent.replay().size() >= c.learner.batch_size);
    owed += ready && t.merge;
  }
  EXPECT_EQ(learner.merge_agent().replay().size(), merge);
  EXPECT_EQ(owed, merge - (c.learner.batch_size - 1));
  learner.learn(7, 3);
  EXPECT_EQ(learner.merge_agent().updates(), 7u);
  EXPECT_EQ(learner.traffic_agent().updates(), 3u);
  EXPECT_NE(learner.merge_agent().actor().flat(), collector.merge_agent().actor().flat());
  EXPECT_NE(learner.traffic_agent().actor().flat(), collector.traffic_agent().actor().flat());
  collector.set_actor_parameters(true, learner.actor_parameters(true));
  EXPECT_EQ(learner.merge_agent().actor().flat(), collector.merge_agent().actor().flat());
  EXPECT_NE(learner.traffic_agent().actor().flat(), collector.traffic_agent().actor().flat());
  collector.set_actor_parameters(false, learner.actor_parameters(false));
  EXPECT_EQ(learner.traffic_agent().actor().flat(), collector.traffic_agent().actor().flat());

  Trainer r1(w.config, *w.env);
  r1.set_rank_stream(1);
  Trainer r0(w.config, *w.env);
  r0.set_rank_stream(0);
  EXPECT_EQ(r1.merge_agent().actor().flat(), r0.merge_agent().actor().flat());
  r1.set_episodes_total(1);
  while (!r1.step()) {
  }
  r0.set_episodes_total(1);
  while (!r0.step()) {
  }
  EXPECT_EQ(r0.last_episode().ramp_length_m, ramps[0]);  // rank 0: the single-process stream
  EXPECT_NE(r1.last_episode().ramp_length_m, ramps[0]);
}

TEST(Trainer, FullSceneFeedsBothMergeVehiclesToTheMergeNetwork) {
  auto c = small("full_scene", 30);
  c.sampling.ramp_length_m = {120.0, 150.0};  // long ramps: the front merge vehicle fits
  testing::SumoWorld w(c);
  Trainer t(w.config, *w.env);
  int64_t merge_updates = 0, steps = 0;
  while (!t.step()) {
    if (t.episode_finished()) {
      merge_updates += t.last_episode().merge_updates;
      steps += t.last_episode().steps;
    }
  }
  // two merge vehicles per step while both are in the scene
  EXPECT_GT(merge_updates, steps + steps / 2);
}

TEST(Trainer, CheckpointBetweenEpisodesContinuesBitExactly) {
  auto c = small("three_vehicle", 80);
  std::string straight, resumed;
  {
    testing::SumoWorld w(c);
    Trainer t(w.config, *w.env);
    while (!t.step()) {
    }
    agent::CheckpointFile f;
    t.save(f);
    straight = f.serialize();
  }
  {
    testing::SumoWorld w(c);
    agent::CheckpointFile mid;
    {
      Trainer t(w.config, *w.env);
      t.set_episodes_total(35);
      while (!t.step()) {
      }
      t.save(mid);
    }
    Trainer t2(w.config, *w.env);
    t2.load(agent::CheckpointFile::parse(mid.serialize(), "mid"));
    EXPECT_EQ(t2.episodes_done(), 35);
    t2.set_episodes_total(80);
    while (!t2.step()) {
    }
    agent::CheckpointFile f;
    t2.save(f);
    resumed = f.serialize();
  }
  EXPECT_EQ(straight, resumed);
}

TEST(Trainer, RefusesACheckpointOfAnotherSceneOrConfig) {
  auto c = small("three_vehicle", 3);
  agent::CheckpointFile f;
  {
    testing::SumoWorld w(c);
    Trainer t(w.config, *w.env);
    while (!t.step()) {
    }
    t.save(f);
  }
  auto other = c;
  other.learner.gamma = 0.5;
  testing::SumoWorld w(other);
  Trainer t(w.config, *w.env);
  try {
    t.load(agent::CheckpointFile::parse(f.serialize(), "old.ckpt"));
    FAIL() << "expected CheckpointError";
  } catch (const CheckpointError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("another config")) << e.what();
  }
  EXPECT_EQ(t.episodes_done(), 0);
}

// The previous action in the state (observation.include_previous_action): the networks take one
// more input, the replays hold it, and the checkpoint records it (a section only then, so a
// default checkpoint is as before).
TEST(Trainer, ThePreviousActionWidensTheNetworksAndTheCheckpointRecordsIt) {
  auto c = small("three_vehicle", 20);
  c.observation.include_previous_action = config::PreviousAction::kMerge;
  agent::CheckpointFile f;
  {
    testing::SumoWorld w(c);
    Trainer t(w.config, *w.env);
    EXPECT_EQ(t.merge_agent().state_dim(), 7);
    EXPECT_EQ(t.traffic_agent().state_dim(), 5);
    while (!t.step()) {
    }
    EXPECT_GT(t.merge_agent().updates(), 0u);
    t.save(f);
  }
  EXPECT_TRUE(f.has_section(agent::kStateSection));
  const auto read = agent::CheckpointFile::parse(f.serialize(), "prev.ckpt");
  EXPECT_EQ(agent::read_state_record(read), config::PreviousAction::kMerge);

  agent::CheckpointFile plain;
  {
    testing::SumoWorld w(small("three_vehicle", 2));
    Trainer t(w.config, *w.env);
    while (!t.step()) {
    }
    t.save(plain);
  }
  EXPECT_FALSE(plain.has_section(agent::kStateSection));
  EXPECT_EQ(agent::read_state_record(plain), config::PreviousAction::kNone);
}

// Domain randomization of the ego's limits in a training episode: every step's applied action
// lies within the episode's drawn limits, a command beyond them is clipped to them, and SUMO
// moves the ego at the clipped acceleration.
TEST(Trainer, DrawnEgoLimitsClipTheEgoInSumoInTrainingEpisodes) {
  auto c = small("three_vehicle", 6);
  c.sampling.ego_a_min_mps2 = {-3.0, -2.0};
  c.sampling.ego_a_max_mps2 = {1.0, 2.0};
  testing::SumoWorld w(c);
  struct Check : env::StepObserver {
    std::vector<Limits> limits;
    int steps = 0, clipped = 0;
    void on_reset(const env::MergeEnv& e) override {
      ASSERT_NE(e.ego_limits(), nullptr);
      limits.push_back(*e.ego_limits());
    }
    void on_step(const env::MergeEnv& e, std::span<const double> asked) override {
      const Limits& lim = limits.back();
      const double a = e.applied_accel(env::MergeEnv::kEgoSlot);
      EXPECT_GE(a, lim.a_min_mps2);
      EXPECT_LE(a, lim.a_max_mps2);
      EXPECT_EQ(a, std::clamp(asked[0], lim.a_min_mps2, lim.a_max_mps2));
      clipped += a != asked[0];
      ++steps;
      // SUMO's speed change is the clipped acceleration (away from the speed bounds)
      const auto* before = e.previous().find(env::MergeEnv::kEgoSlot);
      const auto* after = e.snapshot().find(env::MergeEnv::kEgoSlot);
      if (before && after && after->speed_mps > 0.0 && after->speed_mps < lim.v_max_mps) {
        EXPECT_NEAR(after->speed_mps - before->speed_mps, a * lim.dt_s, 1e-9);
      }
    }
  } check;
  Trainer t(w.config, *w.env);
  t.set_episode_hook([&](int64_t, uint64_t) { return &check; });
  while (!t.step()) {
  }
  ASSERT_EQ(check.limits.size(), 6u);
  for (const Limits& lim : check.limits) {
    EXPECT_GE(lim.a_min_mps2, -3.0);
    EXPECT_LE(lim.a_min_mps2, -2.0);
    EXPECT_GE(lim.a_max_mps2, 1.0);
    EXPECT_LE(lim.a_max_mps2, 2.0);
  }
  EXPECT_NE(check.limits[0], check.limits[1]);
  EXPECT_GT(check.steps, 0);
  EXPECT_GT(check.clipped, 0);  // exploration asks beyond the narrower limits
}

constexpr double kNone = 1e9;  // a step in which the front merge vehicle's slot asks nothing

// train.demo_fraction (the replanning teacher): about that share of the episodes are the
// teacher's; theirs hold no reactive vehicle, the merge vehicles ask exactly the accelerations of
// ideal::Oracle::replan_episode for the episode (scenario and seed rebuilt here as the trainer
// draws them), and SUMO ends the episode as the oracle's world does. Every episode draws the same
// cell (L, d, gap) as in a run without the key.
TEST(Trainer, TeacherEpisodesPlayTheReplanningPlansInSumo) {
  constexpr int kEpisodes = 24;
  auto c = small("full_scene", kEpisodes);
  c.learner.replay_capacity = 100000;  // every transition stays, to count the flagged ones
  std::vector<EpisodeRecord> plain;
  {
    testing::SumoWorld w(c);
    Trainer t(w.config, *w.env);
    while (!t.step()) {
      if (t.episode_finished()) plain.push_back(t.last_episode());
    }
  }

  c.train.demo_fraction = 0.5;
  testing::SumoWorld w(c);
  struct Asked : env::StepObserver {
    std::vector<double> ego, front;
    void on_reset(const env::MergeEnv&) override { ego.clear(), front.clear(); }
    void on_step(const env::MergeEnv& e, std::span<const double> a) override {
      ego.push_back(a[0]);
      const auto* f = e.previous().find(1);  // the front merge vehicle, while it drives
      front.push_back(f != nullptr && f->role == scenario::Role::kFrontMerge ? a[1] : kNone);
    }
  } asked;
  uint64_t episode_seed = 0;
  Trainer t(w.config, *w.env);
  t.set_episode_hook([&](int64_t, uint64_t seed) {
    episode_seed = seed;
    return &asked;
  });
  config::Config world = w.config;
  world.sampling.traffic_policies = config::demo_traffic_policies(w.config);
  ideal::Oracle teacher(world);
  int demos = 0, compared_front = 0;
  std::vector<std::pair<int64_t, bool>> episodes;  // merge vehicle-steps, teacher's or not
  while (!t.step()) {
    if (!t.episode_finished()) continue;
    const EpisodeRecord& r = t.last_episode();
    const size_t k = size_t(r.episode - 1);
    episodes.emplace_back(
        int64_t(asked.ego.size()) + std::count_if(asked.front.begin(), asked.front.end(),
                                                  [](double a) { return a != kNone; }),
        r.demo);
    ASSERT_LT(k, plain.size());
    EXPECT_EQ(r.ramp_length_m, plain[k].ramp_length_m);
    EXPECT_EQ(r.differential_m, plain[k].differential_m);
    EXPECT_EQ(r.gap_m, plain[k].gap_m);
    if (!r.demo) continue;
    ++demos;
    EXPECT_EQ(r.reactive_vehicles, 0);
    Rng draw(derive_seed(w.config.seed, "train/scenario", uint64_t(k)));
    const auto sc = scenario::sample_training_scenario(world, draw);
    const ideal::Verdict v = teacher.replan_episode(sc, episode_seed);
    ASSERT_EQ(asked.ego.size(), size_t(r.steps));
    for (size_t n = 0; n < asked.ego.size(); ++n) {
      EXPECT_EQ(asked.ego[n], v.ego.accel(int(n))) << "episode " << r.episode << " step " << n;
    }
    const bool front_on_ramp =
        sc.vehicles.size() > 1 && sc.vehicles[1].role == scenario::Role::kFrontMerge;
    if (front_on_ramp) {
      ASSERT_TRUE(v.front_merge.has_value());
      for (size_t n = 0; n < asked.front.size(); ++n) {
        if (asked.front[n] == kNone) continue;
        EXPECT_EQ(asked.front[n], v.front_merge->accel(int(n)))
            << "episode " << r.episode << " step " << n;
        ++compared_front;
      }
    }
    EXPECT_EQ(r.outcome, v.outcome) << "episode " << r.episode;
    EXPECT_EQ(r.steps, v.steps) << "episode " << r.episode;
  }
  EXPECT_GE(demos, 4);
  EXPECT_LE(demos, kEpisodes - 4);
  EXPECT_GT(compared_front, 0);
  // each merge vehicle-step is one transition, in episode order (the replay does not wrap here),
  // flagged iff its episode was the teacher's; traffic's never are
  const auto& merge = t.merge_agent().replay();
  int64_t slot = 0;
  for (const auto& [steps, demo] : episodes) {
    for (int64_t n = 0; n < steps; ++n, ++slot) {
      ASSERT_LT(slot, merge.size());
      ASSERT_EQ(merge.demo(int(slot)), demo) << "slot " << slot;
    }
  }
  EXPECT_EQ(slot, merge.size());
  const auto& traffic = t.traffic_agent().replay();
  for (int i = 0; i < traffic.size(); ++i) ASSERT_FALSE(traffic.demo(i)) << i;
}

// Parallel training: a collector's bytes carry the teacher's flag to the learner's replay.
TEST(Trainer, TheTeachersFlagCrossesFromACollectorToTheLearner) {
  auto c = small("full_scene", 12);
  c.learner.replay_capacity = 100000;
  c.train.demo_fraction = 0.5;
  c.learner.bc_weight = 1.0;
  testing::SumoWorld w(c);
  Trainer collector(w.config, *w.env);
  collector.set_rank_stream(1);
  std::string bytes;
  int64_t sent[2][2] = {{0, 0}, {0, 0}};  // [merge][demo]
  std::vector<bool> merge_flags;          // the merge transitions' flags, in order
  collector.set_transition_sink([&](bool merge, std::span<const float> s, double a, double r,
                                    std::span<const float> s1, bool done, int k, bool demo) {
    ++sent[merge][demo];
    if (merge) merge_flags.push_back(demo);
    write_transition(bytes, merge, s, a, r, s1, done, k, demo);
  });
  while (!collector.step()) {
  }
  EXPECT_GT(sent[1][1], 0);
  EXPECT_GT(sent[1][0], 0);
  EXPECT_EQ(sent[0][1], 0) << "the teacher drives merge vehicles only";

  Trainer learner(w.config, *w.env);
  int64_t merge_owed = 0, traffic_owed = 0;
  insert_transitions(learner, bytes, 1, true, false, merge_owed, traffic_owed);
  const auto& replay = learner.merge_agent().replay();
  ASSERT_EQ(replay.size(), int64_t(merge_flags.size()));
  for (int i = 0; i < replay.size(); ++i) ASSERT_EQ(replay.demo(i), merge_flags[size_t(i)]) << i;
  EXPECT_EQ(learner.traffic_agent().replay().size(), 0) << "rank 0 does not learn traffic";
  EXPECT_THROW(insert_transitions(learner, bytes.substr(0, bytes.size() - 3), 1, true, false,
                                  merge_owed, traffic_owed),
               Error);
}

TEST(RunFolder, MetricsRowsFollowTheHeader) {
  EpisodeRecord r;
  r.episode = 3;
  r.outcome = reward::Outcome::kStall;
  const std::string row = metrics_row(r);
  const std::string header = kMetricsHeader;
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(header.begin(), header.end(), ','));
  EXPECT_EQ(header.rfind("episode,global_step,steps,outcome,ego_return", 0), 0u);
  for (const char* col : {"sigma", "critic_loss", "actor_loss", "traffic_return"}) {
    EXPECT_THAT(header, ::testing::HasSubstr(col)) << col;
  }
  EXPECT_THAT(row, ::testing::HasSubstr(",stall,"));
}

}  // namespace
}  // namespace rampmerge::training
