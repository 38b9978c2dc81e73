#include "training/trainer.hpp"

#include <cmath>
#include <cstring>

#include "agent/state_record.hpp"
#include "core/assert.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "ideal/plan.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::training {

using config::TrafficPolicy;
using scenario::Role;

namespace {

constexpr uint32_t kTrainerFormat = 1;

}  // namespace

agent::DdpgConfig ddpg_config(const config::LearnerConfig& l, const Limits& lim) {
  agent::DdpgConfig c;
  static_cast<config::LearnerConfig&>(c) = l;
  c.a_min = lim.a_min_mps2;
  c.a_max = lim.a_max_mps2;
  return c;
}

std::string Trainer::resume_key(const config::Config& config) {
  config::Config c = config;
  c.train.episodes = 0;
  c.train.progress_interval_s = 0;
  // over the departures from the defaults: a key added in a later build (at a default that keeps
  // the old behaviour) does not orphan an older run's resume.ckpt
  return config::departures_hash(c);
}

Trainer::Trainer(const config::Config& config, env::MergeEnv& env)
    : config_(config),
      env_(env),
      stream_seed_(config.seed),
      episodes_total_(config.train.episodes) {
  const auto dcfg = ddpg_config(config.learner, config.scene.limits);
  merge_ = std::make_unique<agent::DdpgAgent>(observation::merge_size(config), dcfg,
                                              derive_seed(config.seed, "merge_agent"));
  traffic_ = std::make_unique<agent::DdpgAgent>(observation::traffic_size(config), dcfg,
                                                derive_seed(config.seed, "traffic_agent"));
  constant_ = policy::make_traffic_policy(TrafficPolicy::kConstant, config.scene.limits);
  random_ = policy::make_traffic_policy(TrafficPolicy::kRandom, config.scene.limits);
  if (config.train.demo_fraction > 0.0) {
    // the teacher drives within the scene's limits (the test's under-powered ego is not its), and
    // its episodes draw the traffic its world holds
    demo_world_ = config;
    demo_world_.test.ego_limits_mps2 = config::Range{};
    demo_world_.sampling.traffic_policies = config::demo_traffic_policies(config);
    teacher_ = std::make_unique<ideal::Oracle>(demo_world_);
  }
}

void Trainer::set_rank_stream(int rank) {
  RM_ASSERT(rank >= 0 && episodes_done_ == 0 && !in_episode_,
            "set_rank_stream: a rank, before the first step");
  if (rank == 0) return;
  stream_seed_ = derive_seed(config_.seed, "train/rank", uint64_t(rank));
  merge_->reseed_streams(derive_seed(stream_seed_, "merge_agent"));
  traffic_->reseed_streams(derive_seed(stream_seed_, "traffic_agent"));
}

void Trainer::learn(int64_t merge, int64_t traffic) {
  for (int64_t i = 0; i < merge; ++i) {
    const bool learned = merge_->learn().has_value();
    RM_ASSERT(learned, "learn: the merge replay holds less than a batch");
  }
  for (int64_t i = 0; i < traffic; ++i) {
    const bool learned = traffic_->learn().has_value();
    RM_ASSERT(learned, "learn: the traffic replay holds less than a batch");
  }
}

bool Trainer::remember(bool merge, std::span<const float> s, double a, double r,
                       std::span<const float> s_next, bool done, int steps, bool demo) {
  agent::DdpgAgent& agent = merge ? *merge_ : *traffic_;
  RM_ASSERT(int(s.size()) == agent.state_dim() && int(s_next.size()) == agent.state_dim(),
            "remember: a transition of another state size");
  RM_ASSERT(merge || !demo, "remember: the teacher drives merge vehicles only");
  agent.remember(s, a, r, s_next, done, steps, demo);
  return agent.replay().size() >= config_.learner.batch_size;
}

void Trainer::decay_noise(int64_t merge, int64_t traffic) {
  for (int64_t i = 0; i < merge; ++i) merge_->decay_noise();
  for (int64_t i = 0; i < traffic; ++i) traffic_->decay_noise();
}

std::string Trainer::actor_parameters(bool merge) const {
  const auto& flat = (merge ? *merge_ : *traffic_).actor().flat();
  return std::string(reinterpret_cast<const char*>(flat.data()),
                     size_t(flat.size()) * sizeof(float));
}

void Trainer::set_actor_parameters(bool merge, std::string_view bytes) {
  auto& flat = (merge ? *merge_ : *traffic_).actor().flat();
  RM_ASSERT(bytes.size() == size_t(flat.size()) * sizeof(float),
            "set_actor_parameters: the bytes of another network shape");
  std::memcpy(flat.data(), bytes.data(), bytes.size());
}

void Trainer::begin_episode() {
  if (keep_start_) {
    merge_->mark();
    traffic_->mark();
    marked_ = true;
    start_global_steps_ = global_steps_;
  }
  const uint64_t ep = uint64_t(episodes_done_);
  // the teacher's episodes: a draw of their own, so that demo_fraction = 0 draws as before
  demo_ = false;
  if (teacher_) {
    Rng coin(derive_seed(stream_seed_, "train/demo", ep));
    demo_ = uniform01(coin) < config_.train.demo_fraction;
  }
  Rng draw(derive_seed(stream_seed_, "train/scenario", ep));
  const auto sc = scenario::sample_training_scenario(demo_ ? demo_world_ : config_, draw);
  const uint64_t seed = derive_seed(stream_seed_, "train/episode", ep);
  if (demo_) {
    // the plans the closed-loop teacher commits to against this episode's own draws, which the
    // SUMO episode replays (the oracle's world is SUMO's, docs/model.md §2)
    const ideal::Verdict v = teacher_->replan_episode(sc, seed);
    demo_ego_ = v.ego;
    demo_front_ = v.front_merge;
  }
  observer_ = hook_ ? hook_(int64_t(ep), seed) : nullptr;
  env_.reset(sc, seed);
  if (observer_) observer_->on_reset(env_);
  in_episode_ = true;

  record_ = EpisodeRecord{};
  record_.episode = episodes_done_ + 1;
  record_.ramp_length_m = sc.ramp_length_m;
  record_.differential_m = sc.differential_m;
  record_.gap_m = sc.gap_m;
  record_.demo = demo_;
  merge_critic_sum_ = merge_actor_sum_ = traffic_critic_sum_ = traffic_actor_sum_ = 0.0;
  merge_actor_updates_ = traffic_actor_updates_ = 0;
  traffic_return_sum_ = 0.0;

  for (auto& r : returns_) r.clear();

  // the observations of the start state
  obs_.resize(size_t(env_.num_slots()));
  has_obs_.assign(size_t(env_.num_slots()), 0);
  for (const auto& v : env_.snapshot().vehicles) {
    obs_[size_t(v.slot)] = env_.observe(v);
    has_obs_[size_t(v.slot)] = 1;
  }
}

bool Trainer::step() {
  episode_finished_ = false;
  if (!in_episode_) {
    if (episodes_done_ >= episodes_total_) return true;
    begin_episode();
  }

  // every vehicle acts: merge vehicles and reactive traffic through their networks, with noise
  const auto& snap = env_.snapshot();
  accel_.assign(size_t(env_.num_slots()), 0.0);
  pending_.clear();
  const observation::Observation none;
  for (const auto& v : snap.vehicles) {
    const auto& spec = env_.spec(v.slot);
    const size_t s = size_t(v.slot);
    if (scenario::sumo_driven(spec)) continue;  // SUMO's driver acts by itself
    agent::DdpgAgent* learner = nullptr;
    if (scenario::is_merge(v.role)) {
      learner = merge_.get();
    } else if (spec.policy == TrafficPolicy::kReactive) {
      learner = traffic_.get();
    }
    if (learner != nullptr) {
      RM_ASSERT(has_obs_[s], "observation of a present vehicle");
      double a = 0.0;
      if (demo_ && scenario::is_merge(v.role)) {
        // the teacher's plan; the noise decays on the same schedule as in other episodes
        const ideal::Plan* plan = &demo_ego_;
        if (v.role == Role::kFrontMerge) {
          RM_ASSERT(demo_front_.has_value(), "the teacher planned no front merge vehicle");
          plan = &*demo_front_;
        }
        a = plan->accel(env_.steps());
      } else {
        a = learner->explore(obs_[s].values());
      }
      learner->decay_noise();
      accel_[s] = a;
      pending_.push_back({v.slot, learner, obs_[s], a});
    } else {
      policy::Policy& p = spec.policy == TrafficPolicy::kConstant ? *constant_ : *random_;
      accel_[s] = p.act({none, snap, v, spec, env_.steps()}, env_.rng());
    }
  }

  env_.step(accel_);
  if (observer_) observer_->on_step(env_, accel_);
  ++global_steps_;
  vehicle_steps_ += int64_t(env_.snapshot().vehicles.size());
  const bool done = env_.done();

  // the next observations (the stream may have added slots)
  obs_.resize(size_t(env_.num_slots()));
  has_obs_.assign(size_t(env_.num_slots()), 0);
  for (const auto& v : env_.snapshot().vehicles) {
    if (v.role == Role::kTraffic && env_.spec(v.slot).policy != TrafficPolicy::kReactive) continue;
    obs_[size_t(v.slot)] = env_.observe(v);
    has_obs_[size_t(v.slot)] = 1;
  }

  // one transition (n-step: once its window is complete) and one update per controlled
  // vehicle-step (docs/model.md §7)
  for (const Pending& p : pending_) {
    const double r = env_.reward(p.slot).total();
    const bool gone = !has_obs_[size_t(p.slot)];  // drove off the network: terminal for it
    const auto& next = gone ? p.obs : obs_[size_t(p.slot)];
    // (a slot's network may differ between episodes: the full scene's slot 1 is traffic on ramps
    // too short for the front merge vehicle)
    const size_t s = size_t(p.slot);
    if (s >= returns_.size() || returns_[s].state_dim() != p.agent->state_dim()) {
      const agent::NStepReturns fresh(config_.learner.n_step, config_.learner.gamma,
                                      p.agent->state_dim());
      if (s >= returns_.size()) returns_.resize(s + 1, fresh);
      returns_[s] = fresh;
    }
    const bool merge = p.agent == merge_.get();
    const bool demo = demo_ && merge;  // the teacher's action
    // an end from outside the vehicle may bootstrap instead (learner.bootstrap_external_ends)
    const bool external = done && !gone && merge && config_.learner.bootstrap_external_ends &&
                          !reward::own_end(env_.events(), p.slot,
                                           env_.spec(p.slot).role == Role::kEgo, env_.outcome());
    returns_[s].add(p.obs.values(), p.action, r, next.values(), (done || gone) && !external,
                    external,
                    [&](std::span<const float> s0, double a0, double ret, std::span<const float> s1,
                        bool terminal, int k) {
                      if (sink_) {
                        sink_(merge, s0, a0, ret, s1, terminal, k, demo);
                      } else {
                        p.agent->remember(s0, a0, ret, s1, terminal, k, demo);
                      }
                    });
    if (sink_) continue;  // the learner makes the update
    if (const auto st = p.agent->learn()) {
      ++(merge ? record_.merge_updates : record_.traffic_updates);
      (merge ? merge_critic_sum_ : traffic_critic_sum_) += st->critic_loss;
      if (st->actor_updated) {
        ++(merge ? merge_actor_updates_ : traffic_actor_updates_);
        (merge ? merge_actor_sum_ : traffic_actor_sum_) += st->actor_loss;
      }
    }
  }

  // returns of every vehicle, in paper units
  for (const auto& v : env_.previous().vehicles) {
    const double r = env_.reward(v.slot).total();
    switch (env_.spec(v.slot).role) {
      case Role::kEgo: record_.ego_return += r; break;
      case Role::kFrontMerge: record_.front_return += r; break;
      case Role::kTraffic: traffic_return_sum_ += r; break;
    }
  }

  if (done) end_episode();
  return false;
}

void Trainer::abandon_episode() {
  RM_ASSERT(keep_start_, "abandon_episode: episode starts are not kept");
  if (marked_) {
    merge_->rollback();
    traffic_->rollback();
    global_steps_ = start_global_steps_;
    marked_ = false;
  }
  in_episode_ = false;
  episode_finished_ = false;
  observer_ = nullptr;
}

void Trainer::end_episode() {
  in_episode_ = false;
  episode_finished_ = true;
  ++episodes_done_;
  int traffic = 0;
  for (int s = 0; s < env_.num_slots(); ++s) {
    const auto& spec = env_.spec(s);
    if (spec.role != Role::kTraffic) continue;
    ++traffic;
    record_.reactive_vehicles += spec.policy == TrafficPolicy::kReactive;
  }
  record_.global_step = global_steps_;
  record_.steps = env_.steps();
  record_.outcome = env_.outcome();
  record_.traffic_return = traffic > 0 ? traffic_return_sum_ / traffic : 0.0;
  record_.sigma = merge_->sigma();
  record_.traffic_sigma = traffic_->sigma();
  if (record_.merge_updates > 0) record_.critic_loss = merge_critic_sum_ / record_.merge_updates;
  if (merge_actor_updates_ > 0) record_.actor_loss = merge_actor_sum_ / merge_actor_updates_;
  if (record_.traffic_updates > 0)
    record_.traffic_critic_loss = traffic_critic_sum_ / record_.traffic_updates;
  if (traffic_actor_updates_ > 0)
    record_.traffic_actor_loss = traffic_actor_sum_ / traffic_actor_updates_;
}

void Trainer::save(agent::CheckpointFile& file) const {
  RM_ASSERT(!in_episode_, "checkpoints are taken between episodes");
  agent::BinaryWriter w;
  w.write_u32(kTrainerFormat);
  w.write_string(config::to_string(config_.scene.kind));
  w.write_string(resume_key(config_));
  w.write_u64(config_.seed);
  w.write_i64(episodes_done_);
  w.write_i64(global_steps_);
  file.add_section("trainer", std::move(w));
  agent::BinaryWriter m, t;
  merge_->save(m);
  traffic_->save(t);
  file.add_section("merge_agent", std::move(m));
  file.add_section("traffic_agent", std::move(t));
  agent::write_state_record(file, config_.observation.include_previous_action);
}

void Trainer::load(const agent::CheckpointFile& file) {
  auto r = file.section("trainer");
  if (r.read_u32("trainer format") != kTrainerFormat) r.fail("unknown trainer section format");
  const std::string kind = r.read_string("scene kind");
  if (kind != config::to_string(config_.scene.kind)) {
    r.fail("the checkpoint is of scene '" + kind + "', the config is '" +
           std::string(config::to_string(config_.scene.kind)) + "'");
  }
  const std::string key = r.read_string("config key");
  if (key != resume_key(config_)) {
    r.fail(
        "the checkpoint was trained with another config (keys other than train.episodes "
        "differ); resume with the run's own config.toml");
  }
  (void)r.read_u64("seed");
  const int64_t done = r.read_i64("episodes done");
  const int64_t steps = r.read_i64("global steps");
  r.expect_end();
  auto m = file.section("merge_agent");
  auto t = file.section("traffic_agent");
  agent::DdpgAgent merge = *merge_, traffic = *traffic_;
  merge.load(m);
  traffic.load(t);
  *merge_ = std::move(merge);
  *traffic_ = std::move(traffic);
  marked_ = false;
  episodes_done_ = done;
  global_steps_ = steps;
  in_episode_ = false;
  episode_finished_ = false;
}

}  // namespace rampmerge::training
