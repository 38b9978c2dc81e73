#include "env/merge_env.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/assert.hpp"
#include "core/error.hpp"

namespace rampmerge::env {

using scenario::LaneGroup;
using scenario::Role;

MergeEnv::MergeEnv(const config::Config& config, sumo::Bridge& bridge)
    : config_(config), bridge_(bridge), rules_(reward::step_rules(config.scene)) {
  if (config.test.ego_limited()) {
    test_limits_ = config.scene.limits;
    test_limits_->a_min_mps2 = config.test.ego_limits_mps2.lo;
    test_limits_->a_max_mps2 = config.test.ego_limits_mps2.hi;
  }
  // the ramp must hold the ego at the largest L the config can ask for
  const double ramp = -bridge.layout().ramp_start_x();
  double need = config.sampling.ramp_length_m.hi;
  const char* key = "sampling.ramp_length_m";
  for (double L : config.test.ramp_lengths_m) {
    if (L > need) {
      need = L;
      key = "test.ramp_lengths_m";
    }
  }
  if (need > ramp) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: the ramp is shorter than the largest L of the grid: its ramp path covers "
                  "%.1f m before the goal line, but %s asks for L = %.1f m",
                  (bridge.geometry().dir / "geometry.toml").c_str(), ramp, key, need);
    throw NetworkError(buf);
  }
  // the traffic path must hold every traffic vehicle's start (the full scene's stream covers
  // L + scene.stream_extent_m on both sides of the reference vehicle)
  const auto& layout = bridge.layout();
  const scenario::TrafficSpan span = scenario::traffic_span_needed(config);
  if (span.lo_m < layout.traffic_start_x() || span.hi_m > layout.traffic_end_x()) {
    const bool rear = span.lo_m < layout.traffic_start_x();
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s: the traffic path is too short for the traffic the config places: it covers "
                  "[%.1f, %.1f] m, but %s.* puts a traffic vehicle at x = %.1f m%s",
                  (bridge.geometry().dir / "geometry.toml").c_str(), layout.traffic_start_x(),
                  layout.traffic_end_x(), rear ? span.lo_from : span.hi_from,
                  rear ? span.lo_m : span.hi_m,
                  config.scene.kind == config::SceneKind::kFullScene
                      ? " (the full scene's stream covers L + scene.stream_extent_m on both sides "
                        "of the reference vehicle)"
                      : "");
    throw NetworkError(buf);
  }
}

void MergeEnv::reset(const scenario::Scenario& scenario, uint64_t seed) {
  scenario_ = scenario;
  specs_ = scenario.vehicles;
  rng_.seed(seed);
  merge_rng_.seed(derive_seed(seed, "merge"));
  seed_ = seed;
  // domain randomization of the ego's limits in training, from an engine of its own
  drawn_limits_.reset();
  if (!in_test_ && config_.sampling.ego_limits_drawn()) {
    Rng draw(derive_seed(seed, "ego_limits"));
    drawn_limits_ = scenario::sample_ego_limits(config_, draw);
  }
  outcome_ = Outcome::kRunning;
  post_left_ = 0;
  post_collision_ = false;
  front_merged_ = false;
  events_.clear();
  bridge_.begin_episode(scenario.has_sumo_traffic());
  for (int slot = 0; slot < int(specs_.size()); ++slot) bridge_.insert(slot, specs_[slot]);
  bridge_.read(now_);
  now_.step = 0;
  before_ = now_;
  applied_.assign(specs_.size(), 0.0);
}

void MergeEnv::step(std::span<const double> accel_by_slot) {
  RM_ASSERT(!done(), "step after the episode ended");
  RM_ASSERT(accel_by_slot.size() >= specs_.size(), "one acceleration per slot");

  // command every vehicle (the step rule; in test an under-powered ego has its own limits); a
  // merge vehicle whose front reaches the goal line in this step moves into the traffic lane in
  // this same step
  reward::command_step(now_, accel_by_slot, config_.scene.limits, commands_, ego_limits());
  std::fill(applied_.begin(), applied_.end(), 0.0);
  bool sumo_driven = false;
  for (const reward::Command& c : commands_) {
    if (scenario::sumo_driven(specs_[size_t(c.slot)])) {
      sumo_driven = true;  // SUMO's driver: no command
      continue;
    }
    applied_[size_t(c.slot)] = c.accel_mps2;
    bridge_.command_speed(c.slot, c.speed_mps);
    if (c.merges) bridge_.request_merge(c.slot);
  }

  // SUMO moves them; the step rule judges what happened
  std::swap(before_, now_);
  bridge_.step(now_);
  now_.step = before_.step + 1;
  if (sumo_driven) {
    // what SUMO's drivers did: their acceleration over the step
    for (const VehicleState& v : now_.vehicles) {
      const VehicleState* v0 = before_.find(v.slot);
      if (v0 != nullptr && scenario::sumo_driven(specs_[size_t(v.slot)])) {
        applied_[size_t(v.slot)] = (v.speed_mps - v0->speed_mps) / config_.scene.limits.dt_s;
      }
    }
  }
  const Outcome judged = reward::judge_step(before_, now_, rules_, events_);
  if (post_left_ > 0) {
    // the post-merge horizon: the outcome stays a success; a collision ends the horizon, and
    // one involving a merge vehicle is a post-merge collision
    --post_left_;
    if (!events_.collisions.empty()) {
      post_collision_ = reward::merge_collided(events_, now_);
      post_left_ = 0;
    }
  } else {
    outcome_ = judged;
    if (outcome_ == Outcome::kSuccess) post_left_ = post_merge_steps_;
  }
  for (const auto& m : events_.merges) {
    if (specs_[m.slot].role == Role::kFrontMerge) front_merged_ = true;
  }
  if (!done() && scenario_.stream.regenerate) regenerate_stream();
}

void MergeEnv::regenerate_stream() {
  const auto next = scenario::next_stream_vehicle(scenario_.stream, now_, rng_);
  if (!next) return;
  const scenario::VehicleSpec& spec = *next;
  const int slot = static_cast<int>(specs_.size());
  specs_.push_back(spec);
  applied_.push_back(0.0);
  bridge_.insert(slot, spec);
  now_.vehicles.push_back(bridge_.read_one(slot));  // the largest slot: order is kept
}

observation::Observation MergeEnv::observe(const VehicleState& v) const {
  const auto kind = config_.scene.kind;
  const bool merge = scenario::is_merge(v.role);
  const config::ObservationConfig& sensor = config_.observation;
  observation::Observation o;
  if (!sensor.noisy() || (in_test_ && !sensor.noise_in_test)) {
    o = merge ? observation::observe_merge(kind, now_, v)
              : observation::observe_traffic(kind, now_, v);
  } else {
    // one engine per reading: the episode seed, the step and the slot (docs/model.md §5,
    // "Variants")
    Rng rng(derive_seed(seed_, "observation_noise",
                        (uint64_t(uint32_t(now_.step)) << 32) | uint64_t(uint32_t(v.slot))));
    const observation::SensorNoise noise{sensor, rng};
    o = merge ? observation::observe_merge(kind, now_, v, &noise)
              : observation::observe_traffic(kind, now_, v, &noise);
  }
  // the previous action: what the step rule applied in the last step (0 after reset)
  if (sensor.previous_action(merge)) {
    observation::add_previous_action(o, applied_accel(v.slot), config_.scene.limits);
  }
  return o;
}

reward::RewardTerms MergeEnv::reward(int slot) const {
  const Role role = specs_[slot].role;
  return reward::step_reward(config_.reward, events_, slot, scenario::is_merge(role),
                             role == Role::kEgo, applied_accel(slot), outcome_);
}

}  // namespace rampmerge::env
