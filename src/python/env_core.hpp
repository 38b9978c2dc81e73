#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "config/config.hpp"
#include "env/world.hpp"
#include "policy/policy.hpp"

namespace rampmerge::python {

namespace py = pybind11;

// Loads a config file, applies "table.key=value" overrides and an optional seed.
// Throws: ConfigError naming the file or the override.
config::Config load_config(const std::filesystem::path& file,
                           const std::vector<std::string>& overrides, std::optional<uint64_t> seed);

// How a Core is built: the config, which traffic policies training's scenario draws use, and who
// drives what. Plain values, so that a worker process can be given the same.
struct CoreOptions {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;                       // "table.key=value"
  std::optional<uint64_t> seed;                             // replaces the config's seed
  std::vector<std::string> traffic_policies;                // empty: the config's sampling
  std::optional<int> max_steps;                             // replaces scene.max_steps
  std::optional<std::filesystem::path> traffic_checkpoint;  // drives reactive traffic
  bool ego_only = false;  // only the ego is an agent (Gymnasium); else every merge vehicle and
                          // the reactive traffic without a network (PettingZoo)
  std::string front_merge_policy = "constant";  // ego_only: fixed name or checkpoint:PATH
};

// One SUMO-in-the-loop environment for Python: MergeEnv with the episode bookkeeping of a
// multi-agent API (agent names, who is live, per-agent dicts). Vehicles that are not agents are
// driven here by their policies, exactly as env::EpisodeRunner drives them, so an episode equals
// `rampmerge simulate`'s with the same seed and actions.
//
// Episodes are numbered from the base seed: episode k draws its scenario from
// derive_seed(base, "simulate/scenario", k) and is reset with derive_seed(base,
// "simulate/episode", k), as simulate does; reset(seed) sets the base and k = 0.
class Core {
 public:
  // Starts SUMO in this process. Throws: ConfigError, CheckpointError, NetworkError, SumoError.
  explicit Core(const CoreOptions& options);

  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  // Pins parts of the next scenario (reset's options); unset values are drawn as in training.
  struct Pin {
    std::optional<double> ramp_length_m, differential_m, gap_m;
    std::vector<std::string> policies;  // the traffic policies drawn from
    bool standard_test = false;         // the standard test's scenario of the cell
    std::optional<uint64_t> episode_seed;
    // standard test only: the cell's speed (default: test.speeds_mps's first) and a traffic mix
    // ("constant+random", config::TrafficMix) instead of one policy
    std::optional<double> speed_mps;
    std::string mix;
  };

  // Starts an episode. Returns (observations, infos, agents): dicts keyed by agent, and the live
  // agents.
  py::tuple reset(std::optional<uint64_t> seed, const Pin& pin);
  // reset() without its Python results.
  void start_episode(std::optional<uint64_t> seed, const Pin& pin);

  // One step with one acceleration (m/s^2) per live agent. Returns (observations, rewards,
  // terminations, truncations, infos, agents): PettingZoo's five dicts and the agents still live.
  // Throws: ValueError for an unknown or finished agent, a missing agent, a value that is not one
  // finite number; RuntimeError after the episode ended.
  py::tuple step(const py::dict& actions);

  // The ego alone (Gymnasium): one acceleration. Returns (obs, reward, terminated, truncated,
  // info).
  py::tuple step_ego(const py::handle& action);

  // step_ego for a vector environment, without Python objects: reads the action (a float64 at
  // offset 0) from `row`, a writable buffer laid out as _worker.row_dtype, and writes the results
  // into it: reward, x, speed (float64 at 8, 16, 24), terminated, truncated, fault, outcome
  // (bytes at 32-35, the outcome as its index in kOutcomeNames) and the observation (float32 at
  // 64). Returns whether the episode ended. With `autoreset`, an ended episode is also reset at
  // once (same-step autoreset, as reset() with no arguments): the row's observation, x, speed,
  // fault and outcome are then the new episode's, beside the ended step's reward and flags, and
  // the ended step's info and observation go to the row's final fields (final_step int32 at 36,
  // final_x, final_speed float64 at 40, 48, final_fault, final_collided, final_lane (LaneGroup,
  // 255: none), final_outcome bytes at 56-59, final_obs float32 after the observation). Throws as
  // step_ego and reset, and ValueError for a buffer too small for the row (the whole row,
  // final_obs included, also without autoreset).
  bool step_ego_into(const py::buffer& row, bool autoreset = false);

  const std::vector<std::string>& possible_agents() const { return possible_; }
  py::list agents() const;
  int observation_size(const std::string& agent) const;
  bool done() const { return started_ && env().done(); }
  bool started() const { return started_; }
  std::string outcome() const;
  int steps() const { return started_ ? env().steps() : 0; }
  uint64_t episode_seed() const { return started_ ? env().seed() : 0; }
  const config::Config& config() const { return config_; }

  // Every present vehicle: slot, role (0 ego, 1 front merge, 2 traffic), lane (0 ramp,
  // 1 traffic), x (m), speed (m/s), length (m).
  py::array_t<double> state() const;
  // One text line per present vehicle.
  std::string render_text() const;
  // The scenario of the current episode as a dict.
  py::dict scenario() const;

  // Closes SUMO (idempotent).
  void close();
  bool closed() const { return !world_.env; }

 private:
  env::MergeEnv& env() const;
  void check_open() const;
  void check_steppable() const;  // open, reset, and the episode not over
  int parse_agent(const std::string& name) const;
  void advance();  // accel_ holds the agents' actions; fills in the rest, steps SUMO
  void observe_into(int slot, float* out) const;
  py::array_t<float> obs_array(int slot);
  py::dict info(int slot, const char* outcome_override = nullptr) const;
  // The ego's results now into a row's bytes (see step_ego_into); `final_part`: its final fields.
  void ego_into(unsigned char* row, bool final_part) const;
  // The vehicle of a slot now, else in the previous snapshot (one that just left), else null.
  const scenario::VehicleState* shown(int slot) const;
  // Whether the slot is at fault in a collision of the last step.
  bool at_fault(int slot) const;
  void add_agent(int slot);

  config::Config config_;
  CoreOptions options_;
  env::World world_;
  std::unique_ptr<policy::Policy> constant_, random_, reactive_, front_merge_;
  bool reactive_agents_ = false;  // reactive traffic without a network are agents
  std::vector<std::string> possible_;
  std::unordered_map<std::string, int> possible_index_;

  // the episode
  bool started_ = false;
  uint64_t base_seed_ = 0;
  uint64_t next_episode_ = 0;
  int merge_count_ = 0;
  std::vector<int> agent_of_slot_;  // index into possible_, -1 when not an agent
  std::vector<int> slot_of_agent_;  // by possible_ index, -1 when not in the episode
  std::vector<int> live_;           // live agents' slots, in slot order
  std::vector<char> live_flag_;     // by slot
  std::vector<std::array<float, observation::kMaxSize>> last_obs_;  // by slot
  std::vector<double> accel_;
  std::vector<char> given_;
};

// One acceleration from a Python value: a number, or an array holding exactly one. `who` names
// the agent in messages. Throws: ValueError (wrong shape, not a number, NaN or infinite).
double action_value(const py::handle& value, const std::string& who);

}  // namespace rampmerge::python
