#include "python/env_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/rng.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/network_policy.hpp"
#include "observation/observation.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::python {

using config::TrafficPolicy;
using reward::Outcome;
using scenario::Role;

config::Config load_config(const std::filesystem::path& file,
                           const std::vector<std::string>& overrides,
                           std::optional<uint64_t> seed) {
  config::Config cfg = config::load_config(file);
  for (const std::string& o : overrides)
    cfg = config::with_override(cfg, o, "override '" + o + "'");
  if (seed) cfg.seed = *seed;
  return cfg;
}

namespace {

TrafficPolicy parse_policy(const std::string& name) {
  if (const auto p = config::kTrafficPolicyNames.parse(name)) return *p;
  throw py::value_error("unknown traffic policy '" + name + "' (expected " +
                        config::kTrafficPolicyNames.words() + " or mixed)");
}

std::vector<TrafficPolicy> parse_policies(const std::vector<std::string>& names) {
  std::vector<TrafficPolicy> out;
  for (const auto& n : names) {
    const TrafficPolicy p = parse_policy(n);
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
  return out;
}

bool has(const std::vector<TrafficPolicy>& ps, TrafficPolicy p) {
  return std::find(ps.begin(), ps.end(), p) != ps.end();
}

// The most traffic vehicles an episode of `cfg` can hold, initial and regenerated (full scene):
// the stream spans the ramp plus stream_extent_m on both sides and moves at most v_max for
// max_steps steps, one vehicle per shortest spacing.
int traffic_bound(const config::Config& cfg) {
  switch (cfg.scene.kind) {
    case config::SceneKind::kTwoVehicle: return 1;
    case config::SceneKind::kThreeVehicle: return 2;
    case config::SceneKind::kFullScene: break;
  }
  double gap = cfg.sampling.gap_m.lo, length = cfg.sampling.traffic_length_m.lo;
  double ramp = cfg.sampling.ramp_length_m.hi;
  for (double g : cfg.test.gaps_m) gap = std::min(gap, g);
  for (double L : cfg.test.ramp_lengths_m) ramp = std::max(ramp, L);
  length = std::min(length, cfg.test.length_m);
  const Limits& lim = cfg.scene.limits;
  const double span = 2.0 * (ramp + cfg.scene.stream_extent_m) +
                      lim.v_max_mps * lim.dt_s * double(cfg.scene.max_steps);
  return int(std::ceil(span / std::max(gap + length, 1.0))) + 4;
}

}  // namespace

double action_value(const py::handle& value, const std::string& who) {
  double a = 0.0;
  if (PyFloat_Check(value.ptr())) {
    a = PyFloat_AS_DOUBLE(value.ptr());
  } else if (py::isinstance<py::array>(value) || PyList_Check(value.ptr()) ||
             PyTuple_Check(value.ptr())) {
    // an array, or a list like [0.5]
    py::array arr = py::isinstance<py::array>(value)
                        ? py::reinterpret_borrow<py::array>(value)
                        : py::array(py::reinterpret_borrow<py::object>(value));
    if (arr.ndim() > 1 || arr.size() != 1) {
      std::string shape = "(";
      for (py::ssize_t i = 0; i < arr.ndim(); ++i)
        shape += std::to_string(arr.shape(i)) + (arr.ndim() == 1 || i + 1 < arr.ndim() ? "," : "");
      shape += ")";
      throw py::value_error("action of " + who +
                            ": expected one acceleration (a number, or an array of shape () or "
                            "(1,)), got an array of shape " +
                            shape);
    }
    const char kind = arr.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      throw py::value_error("action of " + who + ": expected a number, got an array of dtype " +
                            std::string(py::str(arr.dtype())));
    }
    a = py::array_t<double, py::array::forcecast>::ensure(arr).data()[0];
  } else {
    a = PyFloat_AsDouble(value.ptr());
    if (a == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error("action of " + who + ": expected a number (m/s^2), got " +
                            std::string(py::repr(value)));
    }
  }
  if (!std::isfinite(a)) {
    throw py::value_error("action of " + who + ": " + format::brief(a) +
                          " is not a finite acceleration");
  }
  return a;
}

Core::Core(const CoreOptions& options)
    : config_(load_config(options.config_file, options.overrides, options.seed)),
      options_(options) {
  if (options.max_steps) {
    if (*options.max_steps < 1)
      throw py::value_error("max_steps must be at least 1, got " +
                            std::to_string(*options.max_steps));
    config_.scene.max_steps = *options.max_steps;
  }
  if (!options.traffic_policies.empty()) {
    config_.sampling.traffic_policies = parse_policies(options.traffic_policies);
  }
  const Limits& lim = config_.scene.limits;
  constant_ = policy::make_traffic_policy(TrafficPolicy::kConstant, lim);
  random_ = policy::make_traffic_policy(TrafficPolicy::kRandom, lim);
  if (options.traffic_checkpoint) {
    reactive_ = evaluation::load_network_policy(*options.traffic_checkpoint,
                                                evaluation::Network::kTraffic, config_);
  }
  const bool reactive_drawn = has(config_.sampling.traffic_policies, TrafficPolicy::kReactive);
  if (options.ego_only) {
    if (reactive_drawn && !reactive_) {
      throw ConfigError(
          "reactive traffic needs a trained traffic network: give traffic_checkpoint=PATH, or "
          "traffic_policy='constant', 'random' or 'mixed'");
    }
    const auto spec = evaluation::EgoSpec::parse(options.front_merge_policy);
    if (spec.kind == evaluation::EgoSpec::Kind::kCheckpoint) {
      front_merge_ =
          evaluation::load_network_policy(spec.checkpoint, evaluation::Network::kMerge, config_);
    } else if (spec.kind == evaluation::EgoSpec::Kind::kFixed) {
      front_merge_ = policy::make_fixed_ego_policy(spec.name, lim);
    } else {
      throw ConfigError("front_merge_policy '" + options.front_merge_policy +
                        "': expected constant, accel, brake, random or checkpoint:PATH");
    }
  }
  reactive_agents_ = !options.ego_only && !reactive_;

  // every agent an episode can have
  possible_.push_back("ego");
  if (!options.ego_only && config_.scene.kind == config::SceneKind::kFullScene)
    possible_.push_back("front_merge");
  if (reactive_agents_ && reactive_drawn) {
    const int n = traffic_bound(config_);
    for (int i = 0; i < n; ++i) possible_.push_back("traffic_" + std::to_string(i));
  }
  for (size_t i = 0; i < possible_.size(); ++i) possible_index_[possible_[i]] = int(i);
  base_seed_ = config_.seed;

  world_ = env::make_world(config_);
}

env::MergeEnv& Core::env() const { return *world_.env; }

void Core::check_open() const {
  if (!world_.env) throw std::runtime_error("the environment is closed");
}

void Core::check_steppable() const {
  check_open();
  if (!started_) throw std::runtime_error("step() before reset()");
  if (env().done()) {
    throw std::runtime_error("step() after the episode ended (" + outcome() +
                             "); call reset() first");
  }
}

void Core::close() { world_.close(); }

py::list Core::agents() const {
  py::list out;
  if (!started_) return out;
  for (int slot : live_) out.append(py::str(possible_[size_t(agent_of_slot_[size_t(slot)])]));
  return out;
}

int Core::observation_size(const std::string& agent) const {
  const auto it = possible_index_.find(agent);
  if (it == possible_index_.end()) throw py::value_error("unknown agent '" + agent + "'");
  return agent == "ego" || agent == "front_merge" ? observation::merge_size(config_)
                                                  : observation::traffic_size(config_);
}

std::string Core::outcome() const {
  return started_ ? std::string(reward::to_string(env().outcome())) : "running";
}

void Core::add_agent(int slot) {
  const auto& spec = env().spec(slot);
  if (size_t(slot) >= agent_of_slot_.size()) {
    agent_of_slot_.resize(size_t(slot) + 1, -1);
    live_flag_.resize(size_t(slot) + 1, 0);
    last_obs_.resize(size_t(slot) + 1);
  }
  std::string name;
  if (spec.role == Role::kEgo) {
    name = "ego";
  } else if (spec.role == Role::kFrontMerge) {
    if (!options_.ego_only) name = "front_merge";
  } else if (spec.policy == TrafficPolicy::kReactive && reactive_agents_) {
    name = "traffic_" + std::to_string(slot - merge_count_);
  }
  if (name.empty()) return;
  const auto it = possible_index_.find(name);
  if (it == possible_index_.end()) {
    throw std::runtime_error("agent '" + name +
                             "' is beyond possible_agents (the stream grew beyond its bound)");
  }
  agent_of_slot_[size_t(slot)] = it->second;
  slot_of_agent_[size_t(it->second)] = slot;
  live_flag_[size_t(slot)] = 1;
  live_.push_back(slot);
}

py::tuple Core::reset(std::optional<uint64_t> seed, const Pin& pin) {
  start_episode(seed, pin);
  py::dict obs, infos;
  for (int slot : live_) {
    const py::str name(possible_[size_t(agent_of_slot_[size_t(slot)])]);
    obs[name] = obs_array(slot);
    infos[name] = info(slot);
  }
  return py::make_tuple(std::move(obs), std::move(infos), agents());
}

void Core::start_episode(std::optional<uint64_t> seed, const Pin& pin) {
  check_open();
  if (seed) {
    base_seed_ = *seed;
    next_episode_ = 0;
  }
  // the scenario: training's draws, with the pinned parts fixed
  scenario::Scenario sc;
  const double ramp = -world_.bridge->layout().ramp_start_x();
  if (pin.ramp_length_m && (*pin.ramp_length_m <= 0.0 || *pin.ramp_length_m > ramp)) {
    throw py::value_error("options['ramp_length']: " + format::brief(*pin.ramp_length_m) +
                          " m does not fit the ramp (0 < L <= " + format::brief(ramp) + " m)");
  }
  if (pin.gap_m && *pin.gap_m <= 0.0)
    throw py::value_error("options['gap']: must be positive, got " + format::brief(*pin.gap_m));
  if ((pin.speed_mps || !pin.mix.empty()) && !pin.standard_test)
    throw py::value_error("options['speed'] and options['mix'] need options['standard_test']");
  if (pin.speed_mps && !(*pin.speed_mps >= 0.0 && *pin.speed_mps <= config_.scene.limits.v_max_mps))
    throw py::value_error("options['speed']: " + format::brief(*pin.speed_mps) +
                          " m/s is not in [0, scene.v_max_mps = " +
                          format::brief(config_.scene.limits.v_max_mps) + "]");
  if (pin.standard_test) {
    if (!pin.ramp_length_m || !pin.differential_m || !pin.gap_m ||
        pin.policies.size() != (pin.mix.empty() ? 1u : 0u)) {
      throw py::value_error(
          "options['standard_test']: needs ramp_length, differential, gap and one policy (or a "
          "mix)");
    }
    const scenario::GridCell cell{*pin.gap_m, *pin.ramp_length_m, *pin.differential_m,
                                  pin.speed_mps.value_or(config_.test.speeds_mps.front())};
    if (pin.mix.empty()) {
      sc = scenario::test_scenario(config_, cell, parse_policy(pin.policies.front()));
    } else {
      const auto mix = config::parse_mix(pin.mix);
      if (!mix) {
        throw py::value_error("options['mix']: '" + pin.mix +
                              "' is not policy names joined by '+' (constant, random, reactive)");
      }
      sc = scenario::test_scenario(config_, cell, *mix);
    }
  } else {
    config::Config draw_cfg = config_;
    auto& sm = draw_cfg.sampling;
    if (pin.ramp_length_m) sm.ramp_length_m = {*pin.ramp_length_m, *pin.ramp_length_m};
    if (pin.differential_m) sm.differential_m = {*pin.differential_m, *pin.differential_m};
    if (pin.gap_m) sm.gap_m = {*pin.gap_m, *pin.gap_m};
    if (!pin.policies.empty()) sm.traffic_policies = parse_policies(pin.policies);
    Rng draw(derive_seed(base_seed_, "simulate/scenario", next_episode_));
    sc = scenario::sample_training_scenario(draw_cfg, draw);
  }
  for (const auto& v : sc.vehicles) {
    if (v.role != Role::kTraffic || v.policy != TrafficPolicy::kReactive || reactive_) continue;
    if (!reactive_agents_) {
      throw py::value_error(
          "reactive traffic needs a trained traffic network: give traffic_checkpoint=PATH");
    }
    if (possible_.size() == 1 || possible_.back().rfind("traffic_", 0) != 0) {
      throw py::value_error(
          "options: reactive traffic, but this environment was made without it (its traffic "
          "agents are not among possible_agents): make it with traffic_policy including "
          "'reactive'");
    }
  }
  const uint64_t episode_seed =
      pin.episode_seed.value_or(derive_seed(base_seed_, "simulate/episode", next_episode_));
  ++next_episode_;

  started_ = false;
  env().reset(sc, episode_seed);
  started_ = true;

  // the agents of this episode
  merge_count_ = 0;
  for (const auto& v : sc.vehicles) merge_count_ += scenario::is_merge(v.role);
  agent_of_slot_.assign(size_t(env().num_slots()), -1);
  live_flag_.assign(size_t(env().num_slots()), 0);
  last_obs_.assign(size_t(env().num_slots()), {});
  slot_of_agent_.assign(possible_.size(), -1);
  live_.clear();
  for (int slot = 0; slot < env().num_slots(); ++slot) add_agent(slot);
}

void Core::observe_into(int slot, float* out) const {
  const auto* v = env().snapshot().find(slot);
  auto& cache = const_cast<std::array<float, observation::kMaxSize>&>(last_obs_[size_t(slot)]);
  if (v) {
    const auto o = env().observe(*v);
    std::copy(o.scaled.begin(), o.scaled.end(), cache.begin());
  }
  std::copy(cache.begin(), cache.end(), out);  // a vehicle that left keeps its last observation
}

py::array_t<float> Core::obs_array(int slot) {
  const int n = scenario::is_merge(env().spec(slot).role) ? observation::merge_size(config_)
                                                          : observation::traffic_size(config_);
  std::array<float, observation::kMaxSize> buf{};
  observe_into(slot, buf.data());
  py::array_t<float> a(n);
  std::copy(buf.begin(), buf.begin() + n, a.mutable_data());
  return a;
}

const scenario::VehicleState* Core::shown(int slot) const {
  const auto* v = env().snapshot().find(slot);
  return v ? v : env().previous().find(slot);
}

bool Core::at_fault(int slot) const {
  bool fault = false;
  for (const auto& c : env().events().collisions) fault = fault || c.at_fault_slot == slot;
  return fault;
}

py::dict Core::info(int slot, const char* outcome_override) const {
  const auto& e = env();
  const auto* v = shown(slot);
  const bool fault = at_fault(slot);
  py::dict d;
  d["outcome"] = outcome_override ? std::string(outcome_override)
                                  : std::string(reward::to_string(e.outcome()));
  d["x"] = v ? v->x_m : std::nan("");
  d["speed"] = v ? v->speed_mps : std::nan("");
  d["lane"] = v ? std::string(scenario::to_string(v->lane)) : std::string("none");
  d["fault"] = fault;
  d["collided"] = e.events().collided(slot);
  d["step"] = e.steps();
  return d;
}

int Core::parse_agent(const std::string& name) const {
  const auto it = possible_index_.find(name);
  const int slot = it == possible_index_.end() ? -1 : slot_of_agent_[size_t(it->second)];
  if (slot < 0 || !live_flag_[size_t(slot)]) {
    std::string live;
    for (int s : live_)
      live += (live.empty() ? "" : ", ") + possible_[size_t(agent_of_slot_[size_t(s)])];
    throw py::value_error("actions: " +
                          std::string(it == possible_index_.end()
                                          ? "unknown agent '" + name + "'"
                                          : "agent '" + name + "' is not live") +
                          " (live agents: " + (live.empty() ? "none" : live) + ")");
  }
  return slot;
}

void Core::advance() {
  auto& e = env();
  {
    py::gil_scoped_release release;
    // every vehicle that is not an agent picks its acceleration as EpisodeRunner would
    for (const auto& v : e.snapshot().vehicles) {
      if (agent_of_slot_[size_t(v.slot)] >= 0) continue;
      const auto& spec = e.spec(v.slot);
      if (scenario::sumo_driven(spec)) continue;  // SUMO's driver acts by itself
      const bool merge = scenario::is_merge(v.role);
      policy::Policy* p = merge                                     ? front_merge_.get()
                          : spec.policy == TrafficPolicy::kConstant ? constant_.get()
                          : spec.policy == TrafficPolicy::kRandom   ? random_.get()
                                                                    : reactive_.get();
      const auto obs = e.observe(v);
      Rng& rng = merge ? e.merge_rng() : e.rng();
      accel_[size_t(v.slot)] = p->act({obs, e.snapshot(), v, spec, e.steps()}, rng);
    }
    e.step(accel_);
  }
  // slots the stream added in this step
  for (int slot = int(agent_of_slot_.size()); slot < e.num_slots(); ++slot) add_agent(slot);
}

py::tuple Core::step(const py::dict& actions) {
  check_steppable();
  auto& e = env();
  accel_.assign(size_t(e.num_slots()), 0.0);
  given_.assign(size_t(e.num_slots()), 0);
  for (const auto& [key, value] : actions) {
    if (!PyUnicode_Check(key.ptr()))
      throw py::value_error("actions: keys are agent names, got " + std::string(py::repr(key)));
    const std::string name = key.cast<std::string>();
    const int slot = parse_agent(name);
    accel_[size_t(slot)] = action_value(value, "'" + name + "'");
    given_[size_t(slot)] = 1;
  }
  for (int slot : live_) {
    if (!given_[size_t(slot)]) {
      throw py::value_error("actions: no action for live agent '" +
                            possible_[size_t(agent_of_slot_[size_t(slot)])] + "'");
    }
  }
  const std::vector<int> before = live_;
  const size_t old_slots = agent_of_slot_.size();
  advance();

  const bool done = e.done();
  const Outcome out = e.outcome();
  py::dict obs, rewards, terms, truncs, infos;
  live_.clear();
  for (int slot : before) {
    const py::str name(possible_[size_t(agent_of_slot_[size_t(slot)])]);
    const bool present = e.snapshot().find(slot) != nullptr;
    const bool term = done ? out != Outcome::kStall : !present;
    const bool trunc = done && out == Outcome::kStall;
    obs[name] = obs_array(slot);
    rewards[name] = e.reward(slot).total();
    terms[name] = term;
    truncs[name] = trunc;
    infos[name] = info(slot, !present && !done ? "left" : nullptr);
    if (term || trunc) {
      live_flag_[size_t(slot)] = 0;
    } else {
      live_.push_back(slot);
    }
  }
  // agents the stream added: their first observation
  for (size_t slot = old_slots; slot < agent_of_slot_.size(); ++slot) {
    if (agent_of_slot_[slot] < 0) continue;
    const py::str name(possible_[size_t(agent_of_slot_[slot])]);
    obs[name] = obs_array(int(slot));
    rewards[name] = 0.0;
    terms[name] = false;
    truncs[name] = false;
    infos[name] = info(int(slot));
  }
  std::sort(live_.begin(), live_.end());
  return py::make_tuple(std::move(obs), std::move(rewards), std::move(terms), std::move(truncs),
                        std::move(infos), agents());
}

py::tuple Core::step_ego(const py::handle& action) {
  check_steppable();
  auto& e = env();
  accel_.assign(size_t(e.num_slots()), 0.0);
  accel_[size_t(env::MergeEnv::kEgoSlot)] = action_value(action, "the ego");
  advance();
  const bool done = e.done();
  const Outcome out = e.outcome();
  const int ego = env::MergeEnv::kEgoSlot;
  return py::make_tuple(obs_array(ego), e.reward(ego).total(), done && out != Outcome::kStall,
                        done && out == Outcome::kStall, info(ego));
}

namespace {

// The byte offsets of a vector environment's row (_worker.row_dtype); the final observation
// follows the observation.
constexpr size_t kRowAction = 0, kRowReward = 8, kRowX = 16, kRowSpeed = 24, kRowFlags = 32,
                 kRowFinalStep = 36, kRowFinalX = 40, kRowFinalSpeed = 48, kRowFinalFlags = 56,
                 kRowObs = 64;
constexpr unsigned char kNoLane = 255;

unsigned char* row_bytes(const py::buffer& row, int obs_size) {
  py::buffer_info b = row.request(true);
  const size_t need = kRowObs + 2 * sizeof(float) * size_t(obs_size);
  if (size_t(b.size) * size_t(b.itemsize) < need) {
    throw py::value_error("step row: expected at least " + std::to_string(need) + " bytes, got " +
                          std::to_string(size_t(b.size) * size_t(b.itemsize)));
  }
  return static_cast<unsigned char*>(b.ptr);
}

}  // namespace

bool Core::step_ego_into(const py::buffer& row, bool autoreset) {
  check_steppable();
  const int ego = env::MergeEnv::kEgoSlot;
  unsigned char* p = row_bytes(row, observation::merge_size(config_));
  double a = 0.0;
  std::memcpy(&a, p + kRowAction, sizeof a);
  auto& e = env();
  accel_.assign(size_t(e.num_slots()), 0.0);
  accel_[size_t(ego)] = action_value(py::float_(a), "the ego");
  advance();
  const bool done = e.done();
  const Outcome out = e.outcome();
  const double reward = e.reward(ego).total();
  const unsigned char flags[2] = {done && out != Outcome::kStall, done && out == Outcome::kStall};
  std::memcpy(p + kRowReward, &reward, sizeof reward);
  std::memcpy(p + kRowFlags, flags, sizeof flags);
  if (done && autoreset) {
    ego_into(p, true);
    start_episode(std::nullopt, Pin{});
  }
  ego_into(p, false);
  return done;
}

void Core::ego_into(unsigned char* p, bool final_part) const {
  const int ego = env::MergeEnv::kEgoSlot;
  const int n = observation::merge_size(config_);
  const auto* v = shown(ego);
  const double x = v ? v->x_m : std::nan(""), speed = v ? v->speed_mps : std::nan("");
  const auto code = static_cast<unsigned char>(env().outcome());
  std::array<float, observation::kMaxSize> obs{};
  observe_into(ego, obs.data());
  if (final_part) {
    const int32_t step = env().steps();
    const unsigned char lane = v ? static_cast<unsigned char>(v->lane) : kNoLane;
    const unsigned char flags[4] = {at_fault(ego), env().events().collided(ego), lane, code};
    std::memcpy(p + kRowFinalStep, &step, sizeof step);
    std::memcpy(p + kRowFinalX, &x, sizeof x);
    std::memcpy(p + kRowFinalSpeed, &speed, sizeof speed);
    std::memcpy(p + kRowFinalFlags, flags, sizeof flags);
    std::memcpy(p + kRowObs + sizeof(float) * size_t(n), obs.data(), sizeof(float) * size_t(n));
    return;
  }
  std::memcpy(p + kRowX, &x, sizeof x);
  std::memcpy(p + kRowSpeed, &speed, sizeof speed);
  const unsigned char flags[2] = {at_fault(ego), code};
  std::memcpy(p + kRowFlags + 2, flags, sizeof flags);
  std::memcpy(p + kRowObs, obs.data(), sizeof(float) * size_t(n));
}

py::array_t<double> Core::state() const {
  check_open();
  if (!started_) throw std::runtime_error("no episode: call reset() first");
  const auto& vs = env().snapshot().vehicles;
  py::array_t<double> a({py::ssize_t(vs.size()), py::ssize_t(6)});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < vs.size(); ++i) {
    const auto& v = vs[i];
    const py::ssize_t r = py::ssize_t(i);
    m(r, 0) = v.slot;
    m(r, 1) = double(static_cast<int>(v.role));
    m(r, 2) = double(static_cast<int>(v.lane));
    m(r, 3) = v.x_m;
    m(r, 4) = v.speed_mps;
    m(r, 5) = v.length_m;
  }
  return a;
}

std::string Core::render_text() const {
  check_open();
  if (!started_) return "(no episode: call reset() first)\n";
  const auto& e = env();
  std::ostringstream os;
  os << "step " << e.steps() << " " << reward::to_string(e.outcome()) << "\n";
  for (const auto& v : e.snapshot().vehicles) {
    const int a = agent_of_slot_[size_t(v.slot)];
    const std::string who =
        a >= 0 ? possible_[size_t(a)]
               : std::string(scenario::to_string(v.role)) + "#" + std::to_string(v.slot);
    os << "  " << who << " " << scenario::to_string(v.lane) << " x=" << fmt::format("{:.2f}", v.x_m)
       << " m v=" << fmt::format("{:.2f}", v.speed_mps) << " m/s\n";
  }
  return os.str();
}

py::dict Core::scenario() const {
  check_open();
  if (!started_) throw std::runtime_error("no episode: call reset() first");
  const auto& sc = env().scenario();
  py::dict d;
  d["kind"] = std::string(config::to_string(sc.kind));
  d["ramp_length"] = sc.ramp_length_m;
  d["differential"] = sc.differential_m;
  d["gap"] = sc.gap_m;
  py::list vs;
  for (const auto& v : sc.vehicles) {
    py::dict vd;
    vd["role"] = std::string(scenario::to_string(v.role));
    vd["x"] = v.x_m;
    vd["speed"] = v.speed_mps;
    vd["length"] = v.length_m;
    vd["policy"] = std::string(config::to_string(v.policy));
    vs.append(vd);
  }
  d["vehicles"] = vs;
  d["episode_seed"] = env().seed();
  return d;
}

}  // namespace rampmerge::python
