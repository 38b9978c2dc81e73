#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "core/kinematics.hpp"
#include "core/rng.hpp"
#include "observation/observation.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::policy {

// What a policy sees when it picks one vehicle's acceleration for the coming step.
struct PolicyInput {
  const observation::Observation& obs;  // the vehicle's state vector (scaled and raw)
  const scenario::TrafficSnapshot& snap;
  const scenario::VehicleState& self;
  const scenario::VehicleSpec& spec;  // the vehicle's fixed episode data (TIV threshold, ...)
  int step = 0;                       // steps since episode start
};

// A controller: any rule or network that maps what a vehicle sees to an acceleration (m/s^2).
// The result is clipped to the action bounds by the environment. The DDPG actor plugs in here.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual double act(const PolicyInput& in, Rng& rng) = 0;
  virtual std::string name() const = 0;
};

// a = constant (the `constant` ego: 0; `accel`: +4; `brake`: -5).
class FixedAccel final : public Policy {
 public:
  FixedAccel(std::string name, double accel_mps2) : name_(std::move(name)), accel_(accel_mps2) {}
  double act(const PolicyInput&, Rng&) override { return accel_; }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  double accel_;
};

// The `random` policy's draw (docs/model.md §4): a ~ U[a_min, a_max], one uniform from rng. The
// oracle's random drivers draw with it too, so they replay a SUMO episode's traffic exactly.
inline double random_accel(Rng& rng, const Limits& lim) {
  return uniform(rng, lim.a_min_mps2, lim.a_max_mps2);
}

// a ~ U[a_min, a_max] every step (docs/model.md §4's `random`).
class UniformRandom final : public Policy {
 public:
  explicit UniformRandom(const Limits& lim) : lim_(lim) {}
  double act(const PolicyInput&, Rng& rng) override { return random_accel(rng, lim_); }
  std::string name() const override { return "random"; }

 private:
  Limits lim_;
};

// How far below threshold * speed a gap must be for the TIV rule to brake (m). A stream that
// settles exactly on the threshold (gap 10 m at 12.5 m/s for 0.8 s) must not brake or not by
// rounding: SUMO's lane positions and the oracle's sums differ by ~1e-14 m.
inline constexpr double kTivTolerance_m = 1e-6;

// The TIV rule: brake while gap / speed < threshold, i.e. gap < threshold * speed, by more than
// the tolerance. At speed 0 only an overlap brakes.
inline bool tiv_rule_brakes(double gap_m, double speed_mps, double threshold_s) {
  return gap_m < threshold_s * speed_mps - kTivTolerance_m;
}

// Traffic `constant`: a = 0, except a = a_min while the TIV to the vehicle ahead in its own lane
// is below the vehicle's threshold (docs/model.md §4).
class TivConstant final : public Policy {
 public:
  explicit TivConstant(const Limits& lim) : brake_(lim.a_min_mps2) {}
  double act(const PolicyInput& in, Rng&) override {
    const double gap = observation::gap_to_leader(in.snap, in.self);
    return tiv_rule_brakes(gap, in.self.speed_mps, in.spec.tiv_threshold_s) ? brake_ : 0.0;
  }
  std::string name() const override { return "constant"; }

 private:
  double brake_;
};

// The fixed ego policies for baselines and tests: constant (a = 0), random, accel (a_max) and
// brake (a_min). Throws: ConfigError for another name.
std::unique_ptr<Policy> make_fixed_ego_policy(std::string_view name, const Limits& lim);

// The rule-based traffic policies: constant (TIV rule) and random. Reactive traffic needs a
// trained network and is built by the caller; `sumo` traffic has no policy (SUMO drives it).
std::unique_ptr<Policy> make_traffic_policy(config::TrafficPolicy kind, const Limits& lim);

}  // namespace rampmerge::policy
