#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/kinematics.hpp"
#include "core/names.hpp"

namespace rampmerge::config {

// The three scenes of docs/model.md §3.
enum class SceneKind { kTwoVehicle, kThreeVehicle, kFullScene };
inline constexpr NameTable<SceneKind, 3> kSceneKindNames{
    {{{SceneKind::kTwoVehicle, "two_vehicle"},
      {SceneKind::kThreeVehicle, "three_vehicle"},
      {SceneKind::kFullScene, "full_scene"}}}};
constexpr std::string_view to_string(SceneKind kind) { return kSceneKindNames.name(kind); }

// A traffic vehicle's policy, picked at episode start and kept (docs/model.md §4). `sumo` is not
// commanded: SUMO's own driver models drive it (the paper's Future Work, issue 18).
enum class TrafficPolicy { kConstant, kRandom, kReactive, kSumo };
inline constexpr NameTable<TrafficPolicy, 4> kTrafficPolicyNames{
    {{{TrafficPolicy::kConstant, "constant"},
      {TrafficPolicy::kRandom, "random"},
      {TrafficPolicy::kReactive, "reactive"},
      {TrafficPolicy::kSumo, "sumo"}}}};
constexpr std::string_view to_string(TrafficPolicy policy) {
  return kTrafficPolicyNames.name(policy);
}

// A combination of traffic policies for the standard test, written "constant+random" (docs/model.md
// §8, "Variants"; the paper's Future Work). The traffic vehicles take the names in turn, counting
// from the reference vehicle R (d = x_ego - x_ref) downstream: R drives the first name, the
// vehicle ahead of it the second, and so on, the names repeating when the scene has more vehicles
// than names; vehicles behind R count backwards (R's follower drives the last name). In the full
// scene, a vehicle the stream inserts later draws one of the names uniformly, from the episode's
// RNG, as training's stream draws from sampling.traffic_policies.
struct TrafficMix {
  std::vector<TrafficPolicy> policies;  // at least two, not all the same

  // "constant+random".
  std::string name() const;
  // The policy of the traffic vehicle k places ahead of R (k < 0: behind it).
  TrafficPolicy at(int64_t k) const;
  bool has(TrafficPolicy p) const;

  bool operator==(const TrafficMix&) const = default;
};

// Parses names joined by '+' ("constant+random"); nullopt if a name is unknown or empty.
std::optional<TrafficMix> parse_mix(std::string_view text);

// A closed interval [lo, hi] to sample from uniformly; lo == hi is a fixed value.
struct Range {
  double lo = 0.0;
  double hi = 0.0;

  bool operator==(const Range&) const = default;
};

// The road, the vehicles' limits and the episode rules (docs/model.md §1, §2, §6).
struct SceneConfig {
  SceneKind kind = SceneKind::kThreeVehicle;
  std::filesystem::path network_dir;    // folder with geometry.toml and the .net.xml
  Limits limits;                        // dt [paper], action bounds [paper], v_max [default]
  int max_steps = 300;                  // stall after 30 s without reaching the goal [default]
  double collision_tolerance_m = 1e-6;  // overlap that counts as a collision [default]
  double stream_extent_m = 100.0;  // full scene: stream covers L + this on both sides [default]

  bool operator==(const SceneConfig&) const = default;
};

// How training scenarios are drawn (docs/model.md §7); simulate uses the same draws.
struct SamplingConfig {
  Range ramp_length_m{10.0, 150.0};
  Range differential_m{-30.0, 30.0};
  Range gap_m{5.0, 100.0};
  Range speed_mps{20.0, 30.0};
  Range traffic_length_m{4.5, 5.5};
  double merge_length_m = 5.0;
  Range tiv_threshold_s{0.5, 2.5};
  Range front_merge_gap_m{5.0, 50.0};
  // the traffic vehicles of an episode share one speed draw, as the test's stream drives at one
  // speed [default: off, each draws its own, the paper's]
  bool shared_traffic_speed = false;
  // the share of episodes whose traffic vehicles all drive one policy, drawn uniformly from
  // traffic_policies, as in the test's streams [default: 0, each vehicle draws its own, the
  // paper's]
  double shared_policy_fraction = 0.0;
  std::vector<TrafficPolicy> traffic_policies{TrafficPolicy::kConstant, TrafficPolicy::kRandom,
                                              TrafficPolicy::kReactive};
  // domain randomization of the ego's acceleration limits (the paper's Future Work): each
  // episode its a_min ~ U[ego_a_min_mps2] and its a_max ~ U[ego_a_max_mps2], within the scene's
  // limits ([0, 0]: off, that limit is the scene's)
  Range ego_a_min_mps2{0.0, 0.0};
  Range ego_a_max_mps2{0.0, 0.0};

  // Whether training draws the ego's limits per episode.
  bool ego_limits_drawn() const {
    return !(ego_a_min_mps2 == Range{}) || !(ego_a_max_mps2 == Range{});
  }

  bool operator==(const SamplingConfig&) const = default;
};

// The standard test grid and its conditions (docs/model.md §8).
struct TestConfig {
  std::vector<double> ramp_lengths_m{10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 125, 150};
  std::vector<double> differentials_m{-20, -15, -10, -5, 0, 5, 10, 15, 20};
  std::vector<double> gaps_m{5, 10, 15, 25, 50, 100};
  // grid: the initial speed of every vehicle; several speeds are a grid axis (the paper's Future
  // Work). The old key test.speed_mps = v is read as [v].
  std::vector<double> speeds_mps{25.0};
  double length_m = 5.0;
  double tiv_threshold_s = 0.8;
  int random_episodes = 20;
  std::vector<TrafficPolicy> traffic_policies{TrafficPolicy::kConstant, TrafficPolicy::kRandom,
                                              TrafficPolicy::kReactive};
  // rows beside the paper's one-policy-per-episode rows: each mix is run in every cell (empty:
  // none; the paper's Future Work)
  std::vector<TrafficMix> traffic_mixes;
  double post_merge_s = 0.0;  // run on this long after the ego merges (0: the paper's protocol)
  // an under-powered ego: its commanded acceleration is clipped to [lo, hi] in test, within the
  // training limits ([0, 0]: off, the training limits; the paper's Future Work)
  Range ego_limits_mps2{0.0, 0.0};
  // the causal `replan` reference (and train.demo_fraction's teacher): a decision every this many
  // steps, each over this many sampled futures (ideal::Oracle::replan_episode)
  int replan_every_steps = 5;
  int replan_futures = 10;

  // Whether the test narrows the ego's limits.
  bool ego_limited() const { return !(ego_limits_mps2 == Range{}); }

  bool operator==(const TestConfig&) const = default;
};

// Which networks' states end in the vehicle's previous action (observation.include_previous_action;
// docs/model.md §5, "Variants"; the paper's Future Work): none (Table 1, the paper's), the merge
// network's, the traffic network's, or both.
enum class PreviousAction { kNone, kMerge, kTraffic, kBoth };
inline constexpr NameTable<PreviousAction, 4> kPreviousActionNames{
    {{{PreviousAction::kNone, "none"},
      {PreviousAction::kMerge, "merge"},
      {PreviousAction::kTraffic, "traffic"},
      {PreviousAction::kBoth, "both"}}}};
constexpr std::string_view to_string(PreviousAction p) { return kPreviousActionNames.name(p); }

// Whether `p` puts the previous action in the merge network's state (merge) or the traffic's.
constexpr bool includes(PreviousAction p, bool merge) {
  return p == PreviousAction::kBoth ||
         p == (merge ? PreviousAction::kMerge : PreviousAction::kTraffic);
}

// What the networks see beyond Table 1 (docs/model.md §5, "Variants"; the paper's Future Work).
// Sensor noise: Gaussian noise with these standard deviations, per feature group, added to each
// variable before it is clipped; 0 is off. The previous action: appended to the state of the
// networks include_previous_action names; none is off.
struct ObservationConfig {
  double noise_gap_m = 0.0;      // gaps, offsets and the gap to goal
  double noise_speed_mps = 0.0;  // closing and relative speeds, the speed
  double noise_time_s = 0.0;     // TIVs and the time to goal
  bool noise_in_test = false;    // the standard test adds the noise too (training always does)
  PreviousAction include_previous_action = PreviousAction::kNone;

  // Whether any group is noisy.
  bool noisy() const { return noise_gap_m > 0.0 || noise_speed_mps > 0.0 || noise_time_s > 0.0; }
  // Whether the merge network's (merge) or the traffic network's state ends in the previous
  // action.
  bool previous_action(bool merge) const { return includes(include_previous_action, merge); }
  bool operator==(const ObservationConfig&) const = default;
};

// SUMO's car-following model for `sumo` traffic, spelled as SUMO's vType attribute
// carFollowModel spells it.
enum class CarFollowModel { kKrauss, kIdm };
inline constexpr NameTable<CarFollowModel, 2> kCarFollowModelNames{
    {{{CarFollowModel::kKrauss, "Krauss"}, {CarFollowModel::kIdm, "IDM"}}}};
constexpr std::string_view to_string(CarFollowModel m) { return kCarFollowModelNames.name(m); }

// Traffic driven by SUMO itself (the `sumo` policy; docs/model.md §4, "SUMO-driven traffic").
struct TrafficConfig {
  CarFollowModel sumo_car_follow_model = CarFollowModel::kKrauss;

  bool operator==(const TrafficConfig&) const = default;
};

// Rewards in paper units (docs/model.md §6).
struct RewardConfig {
  double success = 1e3;
  double collision_at_fault = -1e5;
  double collision_not_at_fault = -1e6;
  double stall = 0.0;
  double action_weight = 1.0;  // every step: -action_weight * |a|

  bool operator==(const RewardConfig&) const = default;
};

// The learning algorithm (docs/model.md §7: the paper's DDPG; TD3 (Fujimoto et al. 2018) is ours).
enum class Algorithm { kDdpg, kTd3 };
inline constexpr NameTable<Algorithm, 2> kAlgorithmNames{
    {{{Algorithm::kDdpg, "ddpg"}, {Algorithm::kTd3, "td3"}}}};
constexpr std::string_view to_string(Algorithm a) { return kAlgorithmNames.name(a); }

// Which teacher transitions learner.bc_weight clones: where the critic rates the stored action
// above the actor's, Q(s, a) > Q(s, mu(s)) (Nair et al. 2018), or where the transition's critic
// target (its n-step return, then bootstrapped) is above Q(s, mu(s)).
enum class BcFilter { kQ, kReturn };
inline constexpr NameTable<BcFilter, 2> kBcFilterNames{
    {{{BcFilter::kQ, "q"}, {BcFilter::kReturn, "return"}}}};
constexpr std::string_view to_string(BcFilter f) { return kBcFilterNames.name(f); }

// DDPG hyperparameters (docs/model.md §7), one set shared by the merge and traffic networks.
struct LearnerConfig {
  Algorithm algorithm = Algorithm::kDdpg;
  std::vector<int> hidden{30, 30};
  double actor_lr = 1e-3;
  double critic_lr = 1e-3;
  double gamma = 0.9;
  double tau = 1e-3;
  int replay_capacity = 200000;  // [default; paper: 10,000]
  int batch_size = 32;
  double sigma0_mps2 = 2.25;
  double sigma_decay = 0.999995;
  double reward_scale = 1e-3;
  double actor_saturation_penalty = 1e-3;  // [default; paper: 0]
  // the actor's tanh output spans [a_min, a_max] widened by this share of its half-range on each
  // side, then clipped, so that a finite output reaches a limit exactly [default: 0, the paper's]
  double action_margin = 0.0;
  double target_noise_mps2 = 0.9;        // TD3 target-policy smoothing std
  double target_noise_clip_mps2 = 2.25;  // and its clip
  int policy_delay = 2;                  // TD3: critic updates per actor and target update
  int n_step = 3;                        // transitions carry n-step returns [default; paper: 1]
  double sigma_min_mps2 = 0.0;           // exploration std floor
  // a merge vehicle whose episode ends by another vehicle's event (a traffic-only collision, the
  // other merge vehicle's collision, the ego's merge for the front one) bootstraps its last
  // transitions from its next state instead of ending them (Pardo et al. 2018) [default: off]
  bool bootstrap_external_ends = false;
  // the actor's loss adds this * (1/batch_size) * the sum of (mu(s) - a)^2, in tanh units, over
  // the minibatch's teacher transitions (train.demo_fraction) that pass bc_filter (behaviour
  // cloning, Nair et al. 2018) [default: 0, off]
  double bc_weight = 0.0;
  BcFilter bc_filter = BcFilter::kQ;  // which of them it clones

  bool operator==(const LearnerConfig&) const = default;
};

// The training run (issue: self-play training).
struct TrainConfig {
  int64_t episodes = 2000;
  int64_t checkpoint_every = 5000;  // [default; paper: 25,000]
  int eval_random_episodes = 20;    // random-policy episodes per grid cell when scoring checkpoints
  double eval_grid_fraction = 1.0;  // share of the standard grid used to score checkpoints
  int64_t capture_every = 0;        // capture one training episode every N (0: none)
  double progress_interval_s = 2.0;  // progress line period
  int finalists = 3;                 // at the end, re-test the K best on the full standard test
  int keep_checkpoints = 10;  // keep only the K best scored checkpoints and the newest (0: all)
  // share of episodes in which the merge vehicles play the causal replanning teacher
  // (ideal::Oracle::replan_episode) instead of their network plus noise (0: none)
  double demo_fraction = 0.0;

  bool operator==(const TrainConfig&) const = default;
};

// Best-controller selection (docs/model.md §7).
struct SelectConfig {
  double max_stall_fraction = 0.01;  // only checkpoints stalling at most this share compete

  bool operator==(const SelectConfig&) const = default;
};

// What the RSS shield does when no action of its grid is predicted to merge RSS-safe: leave the
// controller's action [default], or take the least violating one.
enum class ShieldFallback { kKeep, kLeastViolating };
inline constexpr NameTable<ShieldFallback, 2> kShieldFallbackNames{
    {{{ShieldFallback::kKeep, "keep"}, {ShieldFallback::kLeastViolating, "least_violating"}}}};
constexpr std::string_view to_string(ShieldFallback f) { return kShieldFallbackNames.name(f); }

// RSS safety evaluation (docs/model.md §8, "Safety"): the longitudinal safe distance's
// parameters, Intel ad-rss-lib's defaults.
struct SafetyConfig {
  double rss_rho_s = 1.0;       // response time
  double rss_a_max_mps2 = 3.5;  // rear car's worst acceleration during the response time
  double rss_b_min_mps2 = 4.0;  // rear car's least braking after it
  double rss_b_max_mps2 = 8.0;  // front car's strongest braking
  double shield_rho_s = 1.0;    // the RSS shield's response time (its other parameters: rss_*)
  ShieldFallback shield_fallback = ShieldFallback::kKeep;
  // SUMO's SSM device (`rampmerge test --ssm`): a conflict is logged while TTC < ssm_ttc_s,
  // DRAC > ssm_drac_mps2 or PET < ssm_pet_s with a foe within ssm_range_m (SUMO's defaults)
  double ssm_ttc_s = 3.0;
  double ssm_drac_mps2 = 3.0;
  double ssm_pet_s = 2.0;
  double ssm_range_m = 50.0;

  bool operator==(const SafetyConfig&) const = default;
};

// A whole resolved config file.
struct Config {
  std::filesystem::path source_file;  // where it was read from (empty for the built-in default)
  uint64_t seed = 1;
  SceneConfig scene;
  SamplingConfig sampling;
  TestConfig test;
  ObservationConfig observation;
  RewardConfig reward;
  LearnerConfig learner;
  TrainConfig train;
  SelectConfig select;
  SafetyConfig safety;
  TrafficConfig traffic;

  bool operator==(const Config& o) const {
    return seed == o.seed && scene == o.scene && sampling == o.sampling && test == o.test &&
           observation == o.observation && reward == o.reward && learner == o.learner &&
           train == o.train && select == o.select && safety == o.safety && traffic == o.traffic;
  }
};

// The policies of sampling.traffic_policies that the replanning teacher's world holds (constant,
// random): train.demo_fraction's episodes draw their traffic from these.
std::vector<TrafficPolicy> demo_traffic_policies(const Config& config);

// Whether any traffic vehicle of training or the test may be driven by SUMO (the `sumo` policy in
// sampling.traffic_policies or test.traffic_policies): SUMO must then be started with its drivers.
bool uses_sumo_traffic(const Config& config);

// Reads and validates a config file. Relative paths in it resolve against the file's folder.
// Throws: ConfigError naming the file, the key and the bad value (unknown key, wrong type,
// out-of-range value, missing network folder).
Config load_config(const std::filesystem::path& file);

// Parses config text as if read from `name`; relative paths resolve against `base_dir`.
Config parse_config(std::string_view text, const std::string& name,
                    const std::filesystem::path& base_dir);

// The config as TOML text with every key written out; loading it again gives the same Config.
std::string to_toml(const Config& config);

// `config` with one key set from text "table.key=value" (the value in TOML syntax, e.g. 0.5,
// "td3", [64, 64]; a bare word is read as a string), checked as a config file's key would be.
// `what` names the override in messages. Throws: ConfigError (unknown key, bad value).
Config with_override(const Config& config, const std::string& assignment, const std::string& what);

// A stable hash of the resolved config (hex), for run folders and captures.
std::string config_hash(const Config& config);

// The lines of to_toml(config) whose value differs from the default's, each under its table's
// header: empty for Config{}. A key added later at a default that keeps the old behaviour leaves
// it unchanged, so hashing it (as a run's resume key does) stays valid across such additions.
std::string departures_toml(const Config& config);

// A stable hash (hex) of departures_toml(config).
std::string departures_hash(const Config& config);

}  // namespace rampmerge::config
