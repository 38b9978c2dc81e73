#include "config/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <toml++/toml.h>

#include "config/schema.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/rng.hpp"

namespace rampmerge::config {

namespace {

using format::toml_number;

std::string toml_list(const std::vector<double>& v) {
  std::vector<std::string> t;
  for (double x : v) t.push_back(toml_number(x));
  return "[" + format::join(t, ", ") + "]";
}

std::string toml_policies(const std::vector<TrafficPolicy>& v) {
  std::vector<std::string> t;
  for (auto p : v) t.push_back("\"" + std::string(to_string(p)) + "\"");
  return "[" + format::join(t, ", ") + "]";
}

std::string toml_mixes(const std::vector<TrafficMix>& v) {
  std::vector<std::string> t;
  for (const auto& m : v) t.push_back("\"" + m.name() + "\"");
  return "[" + format::join(t, ", ") + "]";
}

std::string toml_range(double lo, double hi) {
  return "[" + toml_number(lo) + ", " + toml_number(hi) + "]";
}
std::string toml_range(const Range& r) { return toml_range(r.lo, r.hi); }

// ---------------------------------------------------------------------------------------------
// The schema, written once as a visit over the Config. Three visitors read it: the parser, the
// TOML writer and the documenter.

template <class V>
void visit_schema(Config& c, V& v) {
  constexpr Origin P = Origin::kPaper;
  constexpr Origin D = Origin::kDefault;

  v.table("");
  v.integer_u64("seed", c.seed, "", D, "the one seed every random draw derives from");

  v.table("scene");
  v.choice("kind", c.scene.kind, kSceneKindNames, D,
           "two_vehicle: ego + 1 traffic; three_vehicle: ego + rear and front traffic; "
           "full_scene: 2 merge vehicles + a regenerating traffic stream");
  v.path("network", c.scene.network_dir, D,
         "network folder (geometry.toml + .net.xml), relative to this file");
  v.number("dt_s", c.scene.limits.dt_s, 0.01, 1.0, "s", P, "simulation step");
  v.number("a_min_mps2", c.scene.limits.a_min_mps2, -20.0, 0.0, "m/s^2", P, "strongest braking");
  v.number("a_max_mps2", c.scene.limits.a_max_mps2, 0.0, 20.0, "m/s^2", P,
           "strongest acceleration");
  v.number("v_max_mps", c.scene.limits.v_max_mps, 1.0, 100.0, "m/s", D, "speed cap");
  v.integer("max_steps", c.scene.max_steps, 1, 100000, "steps", D,
            "episode ends as a stall after this many steps without reaching the goal");
  v.number("collision_tolerance_m", c.scene.collision_tolerance_m, 0.0, 0.1, "m", D,
           "an overlap must exceed this to count as a collision");
  v.number("stream_extent_m", c.scene.stream_extent_m, 0.0, 1000.0, "m", D,
           "full scene: the stream covers L + this on both sides of the reference vehicle");

  v.table("sampling");
  v.range("ramp_length_m", c.sampling.ramp_length_m, 0.0, 1000.0, "m", D, "ramp length L");
  v.range("differential_m", c.sampling.differential_m, -500.0, 500.0, "m", D,
          "start differential d = x_ego - x_ref");
  v.range("gap_m", c.sampling.gap_m, 0.0, 500.0, "m", D, "bumper-to-bumper traffic gap");
  v.range("speed_mps", c.sampling.speed_mps, 0.0, 100.0, "m/s", D, "initial speed of each vehicle");
  v.range("traffic_length_m", c.sampling.traffic_length_m, 1.0, 30.0, "m", D,
          "length of each traffic vehicle");
  v.number("merge_length_m", c.sampling.merge_length_m, 1.0, 30.0, "m", D,
           "length of the merge vehicles");
  v.range("tiv_threshold_s", c.sampling.tiv_threshold_s, 0.0, 10.0, "s", P,
          "constant policy brakes below this TIV");
  v.range("front_merge_gap_m", c.sampling.front_merge_gap_m, 0.0, 500.0, "m", D,
          "full scene: bumper gap from the ego to the front merge vehicle");
  v.boolean("shared_traffic_speed", c.sampling.shared_traffic_speed, D,
            "the traffic vehicles of an episode share one speed draw from speed_mps (the full "
            "scene's stream then drives at one speed, as in the test); false: each vehicle draws "
            "its own [paper]");
  v.number("shared_policy_fraction", c.sampling.shared_policy_fraction, 0.0, 1.0, "", D,
           "the share of training episodes whose traffic vehicles all drive one policy, drawn "
           "uniformly from traffic_policies (the test's streams are uniform); 0: each vehicle "
           "draws its own [paper]");
  v.policies("traffic_policies", c.sampling.traffic_policies, P,
             "policies a traffic vehicle draws from, uniformly");
  v.range("ego_a_min_mps2", c.sampling.ego_a_min_mps2, -20.0, 20.0, "m/s^2", D,
          "domain randomization of the ego's limits: each training episode draws its strongest "
          "braking from [lo, hi], within [scene.a_min_mps2, scene.a_max_mps2] ([0, 0]: off, the "
          "scene's; the paper's Future Work)");
  v.range("ego_a_max_mps2", c.sampling.ego_a_max_mps2, -20.0, 20.0, "m/s^2", D,
          "domain randomization: each training episode draws the ego's strongest acceleration "
          "from [lo, hi], above every a_min draw ([0, 0]: off, the scene's)");

  v.table("test");
  v.list("ramp_lengths_m", c.test.ramp_lengths_m, 0.0, 1000.0, "m", D, "grid: ramp lengths L");
  v.list("differentials_m", c.test.differentials_m, -500.0, 500.0, "m", D,
         "grid: start differentials d");
  v.list("gaps_m", c.test.gaps_m, 0.0, 500.0, "m", D, "grid: traffic gaps");
  v.list("speeds_mps", c.test.speeds_mps, 0.0, 100.0, "m/s", D,
         "grid: initial speed of every vehicle; several speeds are a grid axis (the paper's "
         "Future Work)");
  v.synonym("speed_mps", c.test.speeds_mps, "speeds_mps", 0.0, 100.0, "m/s", D,
            "the earlier single test speed: v reads as test.speeds_mps = [v] (not with it)");
  v.number("length_m", c.test.length_m, 1.0, 30.0, "m", D, "length of every vehicle");
  v.number("tiv_threshold_s", c.test.tiv_threshold_s, 0.0, 10.0, "s", P,
           "constant-policy TIV threshold in test");
  v.integer("random_episodes", c.test.random_episodes, 1, 10000, "episodes", D,
            "seeded episodes per cell under the random policy");
  v.policies("traffic_policies", c.test.traffic_policies, P, "policies every cell is run under");
  v.mixes("traffic_mixes", c.test.traffic_mixes, D,
          "mixed traffic, run in every cell beside the policies: \"constant+random\" gives R the "
          "first name, the vehicle ahead the second, repeating (docs/model.md §8; the paper's "
          "Future Work)");
  v.number("post_merge_s", c.test.post_merge_s, 0.0, 60.0, "s", D,
           "run on this long after the ego merges, counting post-merge collisions apart (0: end "
           "at the merge, as the paper)");
  v.range("ego_limits_mps2", c.test.ego_limits_mps2, -20.0, 20.0, "m/s^2", D,
          "an under-powered ego: its commanded acceleration is clipped to [lo, hi], within "
          "[scene.a_min_mps2, scene.a_max_mps2] ([0, 0]: off; the paper's Future Work)");
  v.integer("replan_every_steps", c.test.replan_every_steps, 1, 1000, "steps", D,
            "the causal `replan` reference ego (and train.demo_fraction's teacher) decides every "
            "this many steps");
  v.integer("replan_futures", c.test.replan_futures, 1, 1000, "futures", D,
            "each `replan` decision counts merge collisions over this many sampled futures of "
            "the traffic");

  v.table("observation");
  v.number("noise_gap_m", c.observation.noise_gap_m, 0.0, 100.0, "m", D,
           "sensor noise: std of the Gaussian noise on gaps, offsets and the gap to goal, added "
           "before clipping (0: off; the paper's Future Work)");
  v.number("noise_speed_mps", c.observation.noise_speed_mps, 0.0, 100.0, "m/s", D,
           "sensor noise: std on closing and relative speeds and the speed (0: off)");
  v.number("noise_time_s", c.observation.noise_time_s, 0.0, 100.0, "s", D,
           "sensor noise: std on TIVs and the time to goal (0: off)");
  v.boolean("noise_in_test", c.observation.noise_in_test, D,
            "the standard test adds the sensor noise too (training, simulate and the Python env "
            "always do)");
  v.choice("include_previous_action", c.observation.include_previous_action, kPreviousActionNames,
           D,
           "the merge and/or traffic network's state ends in the vehicle's previous action (its "
           "applied acceleration of the last step, 0 at the first, scaled from [a_min, a_max] "
           "onto [-1, 1]) (none: off, Table 1; the paper's Future Work)");

  v.table("reward");
  v.number("success", c.reward.success, -1e9, 1e9, "", P, "successful merge");
  v.number("collision_at_fault", c.reward.collision_at_fault, -1e9, 1e9, "", P,
           "collision, this vehicle at fault");
  v.number("collision_not_at_fault", c.reward.collision_not_at_fault, -1e9, 1e9, "", P,
           "collision, the other vehicle at fault");
  v.number("stall", c.reward.stall, -1e9, 1e9, "", D, "ego did not reach the goal in time");
  v.number("action_weight", c.reward.action_weight, 0.0, 1e6, "1/(m/s^2)", P,
           "every step costs action_weight * |a|");

  v.table("learner");
  v.choice(
      "algorithm", c.learner.algorithm, kAlgorithmNames, P,
      "ddpg: the paper's; td3: twin critics, clipped double-Q target, target-policy smoothing, "
      "delayed actor updates (Fujimoto et al. 2018)");
  v.ints("hidden", c.learner.hidden, 1, 4096, "units", P, "hidden layer widths (actor and critic)");
  v.number("actor_lr", c.learner.actor_lr, 1e-8, 1.0, "", P, "actor Adam learning rate");
  v.number("critic_lr", c.learner.critic_lr, 1e-8, 1.0, "", P, "critic Adam learning rate");
  v.number("gamma", c.learner.gamma, 0.0, 1.0, "", P, "discount factor");
  v.number("tau", c.learner.tau, 0.0, 1.0, "", D, "soft target update rate");
  v.integer("replay_capacity", c.learner.replay_capacity, 1, 100000000, "transitions", P,
            "replay buffer capacity");
  v.integer("batch_size", c.learner.batch_size, 1, 65536, "transitions", P, "minibatch size");
  v.number("sigma0_mps2", c.learner.sigma0_mps2, 0.0, 100.0, "m/s^2", D,
           "initial exploration noise std");
  v.number("sigma_decay", c.learner.sigma_decay, 0.0, 1.0, "per step", P,
           "noise std multiplier per vehicle-step");
  v.number("reward_scale", c.learner.reward_scale, 1e-12, 1e6, "", D,
           "critic trains on reward * reward_scale");
  v.number("actor_saturation_penalty", c.learner.actor_saturation_penalty, 0.0, 1e3, "", D,
           "actor loss adds this * mean log cosh of its tanh pre-activation (0: off)");
  v.number("action_margin", c.learner.action_margin, 0.0, 1.0, "", D,
           "the actor's tanh output is mapped onto [a_min, a_max] widened by this share of its "
           "half-range on each side, then clipped, so that a finite output reaches a limit "
           "exactly (0: onto [a_min, a_max], the paper's)");
  v.number("sigma_min_mps2", c.learner.sigma_min_mps2, 0.0, 100.0, "m/s^2", D,
           "exploration noise std never decays below this (0: pure decay)");
  v.boolean("bootstrap_external_ends", c.learner.bootstrap_external_ends, D,
            "a merge vehicle's episode ended by another vehicle's event (a traffic-only "
            "collision, the other merge vehicle's collision or merge) bootstraps, not terminal");
  v.integer(
      "n_step", c.learner.n_step, 1, 255, "steps", D,
      "critic targets bootstrap after n steps: the discounted sum of n rewards, then gamma^n Q'");
  v.number("bc_weight", c.learner.bc_weight, 0.0, 1e6, "", D,
           "the actor's loss adds this * (1/batch_size) * the sum of (mu(s) - a)^2, in tanh units, "
           "over the minibatch's teacher transitions (train.demo_fraction) that pass bc_filter "
           "(behaviour cloning, Nair et al. 2018; 0: off)");
  v.choice("bc_filter", c.learner.bc_filter, kBcFilterNames, D,
           "the teacher transitions bc_weight clones: q, where Q(s, a) > Q(s, mu(s)) (Nair et al. "
           "2018); return, where the transition's critic target (its n-step return of the "
           "teacher's actions, then bootstrapped) > Q(s, mu(s))");
  v.number("target_noise_mps2", c.learner.target_noise_mps2, 0.0, 100.0, "m/s^2", D,
           "td3: std of the noise on the target action (Fujimoto et al.: 0.2 of the half range)");
  v.number("target_noise_clip_mps2", c.learner.target_noise_clip_mps2, 0.0, 100.0, "m/s^2", D,
           "td3: that noise is clipped to +- this (Fujimoto et al.: 0.5 of the half range)");
  v.integer("policy_delay", c.learner.policy_delay, 1, 1000, "updates", D,
            "td3: critic updates per actor and target-network update");

  v.table("train");
  v.integer64("episodes", c.train.episodes, 1, int64_t{1} << 40, "episodes", D,
              "training episodes (rampmerge train --episodes overrides)");
  v.integer64("checkpoint_every", c.train.checkpoint_every, 1, int64_t{1} << 40, "episodes", P,
              "checkpoint period");
  v.integer("eval_random_episodes", c.train.eval_random_episodes, 1, 10000, "episodes", D,
            "random-policy episodes per cell when a checkpoint is scored");
  v.number("eval_grid_fraction", c.train.eval_grid_fraction, 0.0, 1.0, "", D,
           "share of the standard grid used to score each checkpoint (0: no scoring)");
  v.integer64("capture_every", c.train.capture_every, 0, int64_t{1} << 40, "episodes", D,
              "capture one training episode every N (0: none)");
  v.number("progress_interval_s", c.train.progress_interval_s, 0.0, 3600.0, "s", D,
           "period of the progress line");
  v.integer(
      "finalists", c.train.finalists, 0, 100000, "checkpoints", D,
      "at the end, re-test the K best scored checkpoints on the full standard test; they decide "
      "best.ckpt (0: off)");
  v.integer("keep_checkpoints", c.train.keep_checkpoints, 0, 100000, "checkpoints", D,
            "keep only the K best scored periodic checkpoints and the newest (0: keep all)");
  v.number("demo_fraction", c.train.demo_fraction, 0.0, 1.0, "", D,
           "share of episodes in which the merge vehicles play the causal replanning teacher "
           "(the test's `replan` ego) instead of their network plus noise, against traffic drawn "
           "without reactive vehicles; their transitions train the networks as any others (0: "
           "none)");

  v.table("select");
  v.number("max_stall_fraction", c.select.max_stall_fraction, 0.0, 1.0, "", D,
           "only checkpoints that stall in at most this share of the test's episodes compete on "
           "collisions; if none does, the fewest collisions + stalls wins");

  v.table("safety");
  v.number("rss_rho_s", c.safety.rss_rho_s, 0.0, 10.0, "s", D,
           "RSS response time (ad-rss-lib default)");
  v.number("rss_a_max_mps2", c.safety.rss_a_max_mps2, 0.0, 20.0, "m/s^2", D,
           "RSS: the rear car's worst acceleration during the response time (ad-rss-lib default)");
  v.number("rss_b_min_mps2", c.safety.rss_b_min_mps2, 0.1, 20.0, "m/s^2", D,
           "RSS: the rear car's least braking after the response time (ad-rss-lib default)");
  v.number("rss_b_max_mps2", c.safety.rss_b_max_mps2, 0.1, 20.0, "m/s^2", D,
           "RSS: the front car's strongest braking (ad-rss-lib default)");
  v.number("shield_rho_s", c.safety.shield_rho_s, 0.0, 10.0, "s", D,
           "the RSS shield's response time (--shield rss; its other parameters are rss_*)");
  v.choice("shield_fallback", c.safety.shield_fallback, kShieldFallbackNames, D,
           "RSS shield, when no action is predicted RSS-safe: keep the controller's action, or "
           "take the least violating one");
  v.number("ssm_ttc_s", c.safety.ssm_ttc_s, 0.0, 100.0, "s", D,
           "SUMO's SSM device (test --ssm): TTC below which an encounter is a conflict (SUMO's "
           "default)");
  v.number("ssm_drac_mps2", c.safety.ssm_drac_mps2, 0.0, 100.0, "m/s^2", D,
           "SUMO's SSM device: DRAC above which an encounter is a conflict (SUMO's default)");
  v.number("ssm_pet_s", c.safety.ssm_pet_s, 0.0, 100.0, "s", D,
           "SUMO's SSM device: PET below which an encounter is a conflict (SUMO's default)");
  v.number("ssm_range_m", c.safety.ssm_range_m, 1.0, 1000.0, "m", D,
           "SUMO's SSM device: how far it looks for foes (SUMO's default)");

  v.table("traffic");
  v.choice("sumo_car_follow_model", c.traffic.sumo_car_follow_model, kCarFollowModelNames, D,
           "car-following model of `sumo` traffic, which SUMO drives itself (SUMO's default "
           "speed and lane-change modes, LC2013 lane changes; the paper's Future Work)");
}

// ---------------------------------------------------------------------------------------------
// Parser: reads a toml table strictly.

class Parser {
 public:
  Parser(const toml::table& root, std::string file, std::filesystem::path base)
      : root_(root), file_(std::move(file)), base_(std::move(base)) {}

  void table(const std::string& name) {
    name_ = name;
    if (name.empty()) {
      current_ = &root_;
      return;
    }
    seen_tables_.insert(name);
    const toml::node* n = root_.get(name);
    if (n == nullptr) {
      current_ = nullptr;  // whole table defaulted
      return;
    }
    current_ = n->as_table();
    if (current_ == nullptr) fail(name, *n, "must be a table [" + name + "]");
  }

  void number(const char* key, double& out, double lo, double hi, const char*, Origin,
              const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    out = as_double(key, *n);
    check_bounds(key, *n, out, lo, hi);
  }

  void integer(const char* key, int& out, int lo, int hi, const char*, Origin, const char*) {
    int64_t v = out;
    integer64(key, v, lo, hi, "", Origin::kDefault, "");
    out = static_cast<int>(v);
  }

  void integer64(const char* key, int64_t& out, int64_t lo, int64_t hi, const char*, Origin,
                 const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const auto v = n->value_exact<int64_t>();
    if (!v) fail(key, *n, "must be an integer");
    if (*v < lo || *v > hi) {
      fail(key, *n, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out = *v;
  }

  void integer_u64(const char* key, uint64_t& out, const char*, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const auto v = n->value_exact<int64_t>();
    if (!v || *v < 0) fail(key, *n, "must be a non-negative integer");
    out = static_cast<uint64_t>(*v);
  }

  void boolean(const char* key, bool& out, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const auto v = n->value_exact<bool>();
    if (!v) fail(key, *n, "must be true or false");
    out = *v;
  }

  template <class E, size_t N>
  void choice(const char* key, E& out, const NameTable<E, N>& names, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const auto s = n->value_exact<std::string>();
    const auto v = s ? names.parse(*s) : std::nullopt;
    if (!v) fail(key, *n, "must be one of " + names.words());
    out = *v;
  }

  void path(const char* key, std::filesystem::path& out, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const auto s = n->value_exact<std::string>();
    if (!s || s->empty()) fail(key, *n, "must be a non-empty string (a folder path)");
    std::filesystem::path p = *s;
    out = p.is_absolute() ? p : (base_ / p).lexically_normal();
  }

  void range(const char* key, Range& out, double lo, double hi, const char*, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 2) fail(key, *n, "must be a pair [lo, hi]");
    const double x = as_double(key, *a->get(0));
    const double y = as_double(key, *a->get(1));
    check_bounds(key, *n, x, lo, hi);
    check_bounds(key, *n, y, lo, hi);
    if (x > y) fail(key, *n, "must have lo <= hi");
    out = {x, y};
  }

  void list(const char* key, std::vector<double>& out, double lo, double hi, const char*, Origin,
            const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) fail(key, *n, "must be a non-empty list of numbers");
    std::vector<double> v;
    for (const toml::node& e : *a) {
      const double x = as_double(key, e);
      check_bounds(key, e, x, lo, hi);
      v.push_back(x);
    }
    out = std::move(v);
  }

  void ints(const char* key, std::vector<int>& out, int lo, int hi, const char*, Origin,
            const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) fail(key, *n, "must be a non-empty list of integers");
    std::vector<int> v;
    for (const toml::node& e : *a) {
      const auto x = e.value_exact<int64_t>();
      if (!x) fail(key, e, "must hold integers only");
      if (*x < lo || *x > hi) {
        fail(key, e,
             "must hold integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      v.push_back(static_cast<int>(*x));
    }
    out = std::move(v);
  }

  void policies(const char* key, std::vector<TrafficPolicy>& out, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) fail(key, *n, "must be a non-empty list of policy names");
    std::vector<TrafficPolicy> v;
    for (const toml::node& e : *a) {
      const auto s = e.value_exact<std::string>();
      const auto p = s ? kTrafficPolicyNames.parse(*s) : std::nullopt;
      if (!p) fail(key, e, "must hold " + kTrafficPolicyNames.words());
      if (std::find(v.begin(), v.end(), *p) != v.end()) fail(key, e, "lists a policy twice");
      v.push_back(*p);
    }
    out = std::move(v);
  }

  // The old name of a one-element list: `key` = v reads as `target` = [v]; both given is refused.
  void synonym(const char* key, std::vector<double>& out, const char* target, double lo, double hi,
               const char*, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    if (current_->get(target) != nullptr)
      fail(key, *n, std::string("gives the same as '") + full(target) + "': give only one");
    const double x = as_double(key, *n);
    check_bounds(key, *n, x, lo, hi);
    out = {x};
  }

  void mixes(const char* key, std::vector<TrafficMix>& out, Origin, const char*) {
    const toml::node* n = get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, *n, "must be a list of mixes such as \"constant+random\"");
    std::vector<TrafficMix> v;
    for (const toml::node& e : *a) {
      const auto s = e.value_exact<std::string>();
      const auto m = s ? parse_mix(*s) : std::nullopt;
      if (!m) {
        fail(key, e,
             "must hold policy names joined by '+' (each one of " + kTrafficPolicyNames.words() +
                 "), such as \"constant+random\"");
      }
      if (std::all_of(m->policies.begin(), m->policies.end(),
                      [&](TrafficPolicy p) { return p == m->policies.front(); })) {
        fail(key, e, "names one policy: list it in test.traffic_policies");
      }
      if (m->has(TrafficPolicy::kSumo)) {
        // SUMO's drivers are no rule the oracle can bound beside rule-based or learned vehicles
        fail(key, e,
             "holds sumo traffic, which does not mix: list sumo in test.traffic_policies (its rows "
             "have no best achievable)");
      }
      if (std::find(v.begin(), v.end(), *m) != v.end()) fail(key, e, "lists a mix twice");
      v.push_back(*m);
    }
    out = std::move(v);
  }

  // Fails on any key or table the schema did not read.
  void finish() {
    for (const auto& [k, node] : root_) {
      const std::string key(k.str());
      if (node.is_table()) {
        if (!seen_tables_.count(key)) fail_unknown(key, node);
        for (const auto& [k2, node2] : *node.as_table()) {
          const std::string full = key + "." + std::string(k2.str());
          if (!seen_keys_.count(full)) fail_unknown(full, node2);
        }
      } else if (!seen_keys_.count(key)) {
        fail_unknown(key, node);
      }
    }
  }

 private:
  std::string full(const char* key) const { return name_.empty() ? key : name_ + "." + key; }

  const toml::node* get(const char* key) {
    seen_keys_.insert(full(key));
    return current_ ? current_->get(key) : nullptr;
  }

  double as_double(const char* key, const toml::node& n) const {
    if (auto d = n.value_exact<double>()) {
      if (!std::isfinite(*d)) fail(key, n, "must be a finite number");
      return *d;
    }
    if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
    fail(key, n, "must be a number");
  }

  void check_bounds(const char* key, const toml::node& n, double x, double lo, double hi) const {
    if (x < lo || x > hi) fail(key, n, "must be in " + toml_range(lo, hi));
  }

  std::string where(const toml::node& n) const {
    const auto& src = n.source();
    return src.begin.line ? file_ + ":" + std::to_string(src.begin.line) : file_;
  }

  static std::string show(const toml::node& n) {
    std::ostringstream ss;
    n.visit([&](const auto& value) { ss << value; });
    std::string s = ss.str();
    return s.size() > 60 ? s.substr(0, 57) + "..." : s;
  }

  [[noreturn]] void fail(const std::string& key, const toml::node& n,
                         const std::string& why) const {
    const std::string k =
        key.find('.') != std::string::npos || name_.empty() ? key : name_ + "." + key;
    throw ConfigError(where(n) + ": key '" + k + "' = " + show(n) + ": " + why);
  }

  [[noreturn]] void fail_unknown(const std::string& key, const toml::node& n) const {
    throw ConfigError(where(n) + ": unknown key '" + key + "' = " + show(n) +
                      " (see docs/config.md, or run `rampmerge config --keys`)");
  }

  const toml::table& root_;
  std::string file_;
  std::filesystem::path base_;
  std::string name_;
  const toml::table* current_ = nullptr;
  std::set<std::string> seen_tables_;
  std::set<std::string> seen_keys_;
};

// ---------------------------------------------------------------------------------------------
// Writer: emits every key as TOML.

class Writer {
 public:
  void table(const std::string& name) {
    if (!name.empty()) out_ << "\n[" << name << "]\n";
  }
  void number(const char* key, double& v, double, double, const char* unit, Origin, const char*) {
    line(key, toml_number(v), unit);
  }
  void integer(const char* key, int& v, int, int, const char* unit, Origin, const char*) {
    line(key, std::to_string(v), unit);
  }
  void integer64(const char* key, int64_t& v, int64_t, int64_t, const char* unit, Origin,
                 const char*) {
    line(key, std::to_string(v), unit);
  }
  void integer_u64(const char* key, uint64_t& v, const char*, Origin, const char*) {
    line(key, std::to_string(v), "");
  }
  void boolean(const char* key, bool& v, Origin, const char*) {
    line(key, v ? "true" : "false", "");
  }
  template <class E, size_t N>
  void choice(const char* key, E& v, const NameTable<E, N>& names, Origin, const char*) {
    line(key, "\"" + std::string(names.name(v)) + "\"", "");
  }
  void path(const char* key, std::filesystem::path& v, Origin, const char*) {
    line(key, toml_string(v.string()), "");
  }
  void range(const char* key, Range& v, double, double, const char* unit, Origin, const char*) {
    line(key, toml_range(v), unit);
  }
  void list(const char* key, std::vector<double>& v, double, double, const char* unit, Origin,
            const char*) {
    line(key, toml_list(v), unit);
  }
  void ints(const char* key, std::vector<int>& v, int, int, const char* unit, Origin, const char*) {
    line(key, "[" + format::join(v, ", ") + "]", unit);
  }
  void policies(const char* key, std::vector<TrafficPolicy>& v, Origin, const char*) {
    line(key, toml_policies(v), "");
  }
  // a synonym is read, never written: its target holds the value
  void synonym(const char*, std::vector<double>&, const char*, double, double, const char*, Origin,
               const char*) {}
  void mixes(const char* key, std::vector<TrafficMix>& v, Origin, const char*) {
    line(key, toml_mixes(v), "");
  }
  std::string str() const { return out_.str(); }

 private:
  static std::string toml_string(const std::string& s) {
    std::string r = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') r += '\\';
      r += c;
    }
    return r + "\"";
  }
  void line(const char* key, const std::string& value, const char* unit) {
    out_ << key << " = " << value;
    if (unit && *unit) out_ << "  # " << unit;
    out_ << "\n";
  }
  std::ostringstream out_;
};

// ---------------------------------------------------------------------------------------------
// Documenter: one KeyDoc per key.

class Documenter {
 public:
  void table(const std::string& name) { name_ = name; }
  void number(const char* key, double& v, double lo, double hi, const char* unit, Origin o,
              const char* doc) {
    add(key, "number", toml_number(v), unit, toml_range(lo, hi), o, doc);
  }
  void integer(const char* key, int& v, int lo, int hi, const char* unit, Origin o,
               const char* doc) {
    add(key, "integer", std::to_string(v), unit,
        "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", o, doc);
  }
  void integer64(const char* key, int64_t& v, int64_t lo, int64_t hi, const char* unit, Origin o,
                 const char* doc) {
    add(key, "integer", std::to_string(v), unit,
        "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", o, doc);
  }
  void integer_u64(const char* key, uint64_t& v, const char* unit, Origin o, const char* doc) {
    add(key, "integer", std::to_string(v), unit, ">= 0", o, doc);
  }
  void boolean(const char* key, bool& v, Origin o, const char* doc) {
    add(key, "boolean", v ? "true" : "false", "", "true, false", o, doc);
  }
  template <class E, size_t N>
  void choice(const char* key, E& v, const NameTable<E, N>& names, Origin o, const char* doc) {
    add(key, "string", std::string(names.name(v)), "", names.words(), o, doc);
  }
  void path(const char* key, std::filesystem::path&, Origin o, const char* doc) {
    add(key, "string", "(required)", "", "existing folder", o, doc);
  }
  void range(const char* key, Range& v, double lo, double hi, const char* unit, Origin o,
             const char* doc) {
    add(key, "[lo, hi]", toml_range(v), unit, "within " + toml_range(lo, hi), o, doc);
  }
  void list(const char* key, std::vector<double>& v, double lo, double hi, const char* unit,
            Origin o, const char* doc) {
    add(key, "list of numbers", toml_list(v), unit, "each in " + toml_range(lo, hi), o, doc);
  }
  void ints(const char* key, std::vector<int>& v, int lo, int hi, const char* unit, Origin o,
            const char* doc) {
    add(key, "list of integers", "[" + format::join(v, ", ") + "]", unit,
        "each in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", o, doc);
  }
  void policies(const char* key, std::vector<TrafficPolicy>& v, Origin o, const char* doc) {
    add(key, "list of strings", toml_policies(v), "", kTrafficPolicyNames.words(), o, doc);
  }
  void synonym(const char* key, std::vector<double>&, const char*, double lo, double hi,
               const char* unit, Origin o, const char* doc) {
    add(key, "number", "(unset)", unit, toml_range(lo, hi), o, doc);
  }
  void mixes(const char* key, std::vector<TrafficMix>& v, Origin o, const char* doc) {
    add(key, "list of strings", toml_mixes(v), "",
        "names of " + kTrafficPolicyNames.words() + " joined by '+', at least two different", o,
        doc);
  }
  std::vector<KeyDoc> docs;

 private:
  void add(const char* key, std::string type, std::string def, const char* unit,
           std::string allowed, Origin o, const char* doc) {
    docs.push_back({name_.empty() ? key : name_ + "." + key, std::move(type), std::move(def), unit,
                    std::move(allowed), o, doc, ""});
  }
  std::string name_;
};

void validate(const Config& c, const std::string& file) {
  auto bad = [&](const std::string& what) { throw ConfigError(file + ": " + what); };
  if (c.scene.network_dir.empty()) bad("key 'scene.network' is missing: name the network folder");
  std::error_code ec;
  if (!std::filesystem::is_directory(c.scene.network_dir, ec)) {
    bad("key 'scene.network' = \"" + c.scene.network_dir.string() + "\": no such folder");
  }
  if (c.scene.limits.a_min_mps2 >= c.scene.limits.a_max_mps2) {
    bad("keys 'scene.a_min_mps2' and 'scene.a_max_mps2' must satisfy a_min < a_max");
  }
  if (c.test.ego_limited()) {
    const Range& e = c.test.ego_limits_mps2;
    const std::string shown = "key 'test.ego_limits_mps2' = " + toml_range(e);
    if (e.lo >= e.hi) bad(shown + ": must have lo < hi (or be [0.0, 0.0], off)");
    if (e.lo < c.scene.limits.a_min_mps2 || e.hi > c.scene.limits.a_max_mps2) {
      bad(shown + ": an under-powered ego's limits must lie within training's [scene.a_min_mps2, " +
          "scene.a_max_mps2] = " +
          toml_range(c.scene.limits.a_min_mps2, c.scene.limits.a_max_mps2));
    }
  }
  if (c.sampling.ego_limits_drawn()) {
    // each limit drawn (or the scene's, when its key is off) lies within the scene's, and every
    // draw has a_min < a_max
    const Limits& lim = c.scene.limits;
    const Range scene{lim.a_min_mps2, lim.a_max_mps2};
    const Range& lo = c.sampling.ego_a_min_mps2;
    const Range& hi = c.sampling.ego_a_max_mps2;
    const bool lo_on = !(lo == Range{}), hi_on = !(hi == Range{});
    for (const auto& [on, r, key] : {std::tuple{lo_on, lo, "sampling.ego_a_min_mps2"},
                                     std::tuple{hi_on, hi, "sampling.ego_a_max_mps2"}}) {
      if (on && (r.lo < scene.lo || r.hi > scene.hi)) {
        bad("key '" + std::string(key) + "' = " + toml_range(r) +
            ": the ego's drawn limits must lie within the scene's [scene.a_min_mps2, "
            "scene.a_max_mps2] = " +
            toml_range(scene));
      }
    }
    const double lo_max = lo_on ? lo.hi : scene.lo, hi_min = hi_on ? hi.lo : scene.hi;
    if (lo_max >= hi_min) {
      bad(std::string(lo_on ? "key 'sampling.ego_a_min_mps2' = " + toml_range(lo)
                            : "scene.a_min_mps2 = " + toml_number(scene.lo)) +
          (hi_on ? " and key 'sampling.ego_a_max_mps2' = " + toml_range(hi)
                 : " and scene.a_max_mps2 = " + toml_number(scene.hi)) +
          ": every draw must have a_min < a_max, so a_min's hi must lie below a_max's lo");
    }
  }
  for (double g : c.test.gaps_m) {
    if (g < 0) bad("key 'test.gaps_m' holds a negative gap " + toml_number(g));
  }
  const double vmax = c.scene.limits.v_max_mps;
  if (c.sampling.speed_mps.hi > vmax) {
    bad("key 'sampling.speed_mps' = " + toml_range(c.sampling.speed_mps) +
        ": exceeds scene.v_max_mps = " + toml_number(vmax));
  }
  for (size_t i = 0; i < c.test.speeds_mps.size(); ++i) {
    const double v = c.test.speeds_mps[i];
    const std::string shown = "key 'test.speeds_mps' = " + toml_list(c.test.speeds_mps);
    if (v > vmax) {
      bad(shown + ": " + toml_number(v) + " exceeds scene.v_max_mps = " + toml_number(vmax) +
          " (test.speed_mps = v reads as test.speeds_mps = [v])");
    }
    for (size_t k = 0; k < i; ++k) {
      if (c.test.speeds_mps[k] == v) bad(shown + ": lists the speed " + toml_number(v) + " twice");
    }
  }
  if (c.scene.kind == SceneKind::kTwoVehicle && !c.test.traffic_mixes.empty()) {
    bad("key 'test.traffic_mixes' = " + toml_mixes(c.test.traffic_mixes) +
        ": a two_vehicle scene has one traffic vehicle, so a mix needs three_vehicle or "
        "full_scene");
  }
  if (c.train.demo_fraction > 0.0) {
    const std::string shown = "key 'train.demo_fraction' = " + toml_number(c.train.demo_fraction);
    if (demo_traffic_policies(c).empty()) {
      bad(shown +
          ": the teacher's episodes draw their traffic from the constant and random policies of "
          "sampling.traffic_policies, and it lists neither");
    }
    if (c.sampling.ego_limits_drawn()) {
      bad(shown +
          ": the teacher plans within the scene's limits, so it cannot drive an ego whose limits "
          "are drawn (sampling.ego_a_min_mps2, sampling.ego_a_max_mps2); set one or the other");
    }
  }
  if (c.learner.bc_weight > 0.0 && !(c.train.demo_fraction > 0.0)) {
    bad("key 'learner.bc_weight' = " + toml_number(c.learner.bc_weight) +
        ": behaviour cloning imitates the teacher's transitions, and train.demo_fraction = 0 "
        "makes none");
  }
}

// The keys read as another key (Parser::synonym), for with_override.
struct Synonym {
  std::string_view key, target;
};
constexpr Synonym kSynonyms[] = {{"test.speed_mps", "speeds_mps"}};

}  // namespace

std::string TrafficMix::name() const {
  std::vector<std::string> names;
  for (TrafficPolicy p : policies) names.emplace_back(to_string(p));
  return format::join(names, "+");
}

TrafficPolicy TrafficMix::at(int64_t k) const {
  const auto n = int64_t(policies.size());
  return policies[size_t(((k % n) + n) % n)];
}

bool TrafficMix::has(TrafficPolicy p) const {
  return std::find(policies.begin(), policies.end(), p) != policies.end();
}

std::optional<TrafficMix> parse_mix(std::string_view text) {
  TrafficMix m;
  size_t from = 0;
  while (true) {
    const size_t plus = text.find('+', from);
    const auto p = kTrafficPolicyNames.parse(text.substr(from, plus - from));
    if (!p) return std::nullopt;
    m.policies.push_back(*p);
    if (plus == std::string_view::npos) break;
    from = plus + 1;
  }
  return m;
}

Config parse_config(std::string_view text, const std::string& name,
                    const std::filesystem::path& base_dir) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(name + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                      ": not valid TOML: " + std::string(e.description()));
  }
  Config c;
  c.scene.network_dir.clear();
  Parser parser(root, name, base_dir);
  visit_schema(c, parser);
  parser.finish();
  validate(c, name);
  return c;
}

Config with_override(const Config& config, const std::string& assignment, const std::string& what) {
  const size_t eq = assignment.find('=');
  const std::string key = assignment.substr(0, eq);
  const size_t dot = key.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == key.size() ||
      key.find('.', dot + 1) != std::string::npos) {
    throw ConfigError(what + " '" + assignment + "': expected table.key=value");
  }
  const std::string table = key.substr(0, dot), name = key.substr(dot + 1);
  std::string value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    toml::table t;
    t.insert("v", value);  // a bare word: a string
    parsed = std::move(t);
  }
  toml::table root = toml::parse(to_toml(config));
  toml::table* t = root[table].as_table();
  if (!t) throw ConfigError(what + " '" + assignment + "': unknown table '" + table + "'");
  // a synonym replaces its target (test.speed_mps=20 sets test.speeds_mps to [20])
  bool synonym = false;
  for (const Synonym& s : kSynonyms) {
    if (key == s.key) {
      t->erase(s.target);
      synonym = true;
    }
  }
  if (!synonym && !t->contains(name))
    throw ConfigError(what + " '" + assignment + "': unknown key '" + key + "'");
  t->insert_or_assign(name, *parsed.get("v"));
  std::ostringstream out;
  out << root;
  return parse_config(out.str(), what + " '" + assignment + "'", config.scene.network_dir);
}

Config load_config(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw ConfigError("config file '" + file.string() + "' does not exist");
  }
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw ConfigError("config file '" + file.string() + "' cannot be read");
  const auto base = std::filesystem::absolute(file).parent_path();
  Config c = parse_config(ss.str(), file.string(), base);
  c.source_file = file;
  return c;
}

std::string to_toml(const Config& config) {
  Config c = config;
  Writer w;
  visit_schema(c, w);
  return "# rampmerge resolved config\n" + w.str();
}

std::vector<TrafficPolicy> demo_traffic_policies(const Config& config) {
  std::vector<TrafficPolicy> out;
  for (TrafficPolicy p : config.sampling.traffic_policies) {
    if (p == TrafficPolicy::kConstant || p == TrafficPolicy::kRandom) out.push_back(p);
  }
  return out;
}

bool uses_sumo_traffic(const Config& config) {
  auto has = [](const std::vector<TrafficPolicy>& ps) {
    return std::find(ps.begin(), ps.end(), TrafficPolicy::kSumo) != ps.end();
  };
  return has(config.sampling.traffic_policies) || has(config.test.traffic_policies);
}

namespace {

std::string hex_hash(const std::string& text) {
  const uint64_t h = derive_seed(0, text);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::string config_hash(const Config& config) { return hex_hash(to_toml(config)); }

std::string departures_toml(const Config& config) {
  // (table, line) pairs of a to_toml text; the top level is table ""
  auto lines = [](const std::string& text) {
    std::vector<std::pair<std::string, std::string>> out;
    std::istringstream in(text);
    std::string table, line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line[0] == '[') {
        table = line;
      } else {
        out.emplace_back(table, line);
      }
    }
    return out;
  };
  const auto defaults = lines(to_toml(Config{}));
  const std::set<std::pair<std::string, std::string>> is_default(defaults.begin(), defaults.end());
  std::string out, table;
  for (const auto& [t, line] : lines(to_toml(config))) {
    if (is_default.count({t, line})) continue;
    if (t != table) out += (t.empty() ? "" : t + "\n");
    table = t;
    out += line + "\n";
  }
  return out;
}

std::string departures_hash(const Config& config) { return hex_hash(departures_toml(config)); }

const std::vector<PaperValue>& paper_departures() {
  // the recipe measured on the full standard test, 3 and 5 seeds (docs/results.md)
  static const std::vector<PaperValue> departures = {
      {"learner.replay_capacity", "10000"},
      {"learner.n_step", "1"},
      {"learner.actor_saturation_penalty", "0.0"},
      {"train.checkpoint_every", "25000"},
  };
  return departures;
}

std::vector<KeyDoc> schema() {
  Config c;
  Documenter d;
  visit_schema(c, d);
  for (KeyDoc& k : d.docs) {
    for (const PaperValue& p : paper_departures()) {
      if (k.key == p.key) k.paper_value = std::string(p.value);
    }
  }
  return std::move(d.docs);
}

std::string schema_markdown() {
  std::string out;
  std::string current = "?";
  for (const KeyDoc& k : schema()) {
    const auto dot = k.key.find('.');
    const std::string table = dot == std::string::npos ? "" : k.key.substr(0, dot);
    if (table != current) {
      current = table;
      out += "\n**" + (table.empty() ? std::string("top level") : "[" + table + "]") + "**\n\n";
      out += "| key | default | unit | allowed | origin | meaning |\n";
      out += "|---|---|---|---|---|---|\n";
    }
    out += "| `" + k.key + "` | `" + k.default_value + "` | " + k.unit + " | " + k.allowed + " | " +
           (!k.paper_value.empty()       ? "[default; paper: " + k.paper_value + "]"
            : k.origin == Origin::kPaper ? "[paper]"
                                         : "[default]") +
           " | " + k.description + " |\n";
  }
  return out;
}

}  // namespace rampmerge::config
