#include "policy/policy.hpp"

#include "core/error.hpp"

namespace rampmerge::policy {

std::unique_ptr<Policy> make_fixed_ego_policy(std::string_view name, const Limits& lim) {
  if (name == "constant") return std::make_unique<FixedAccel>("constant", 0.0);
  if (name == "accel") return std::make_unique<FixedAccel>("accel", lim.a_max_mps2);
  if (name == "brake") return std::make_unique<FixedAccel>("brake", lim.a_min_mps2);
  if (name == "random") return std::make_unique<UniformRandom>(lim);
  throw ConfigError("unknown ego policy '" + std::string(name) +
                    "' (expected constant, random, accel or brake)");
}

std::unique_ptr<Policy> make_traffic_policy(config::TrafficPolicy kind, const Limits& lim) {
  switch (kind) {
    case config::TrafficPolicy::kConstant: return std::make_unique<TivConstant>(lim);
    case config::TrafficPolicy::kRandom: return std::make_unique<UniformRandom>(lim);
    case config::TrafficPolicy::kReactive:
      throw ConfigError("reactive traffic needs a trained traffic network (a checkpoint)");
    case config::TrafficPolicy::kSumo:
      throw ConfigError("sumo traffic has no policy of ours: SUMO's own drivers drive it");
  }
  throw ConfigError("unknown traffic policy");
}

}  // namespace rampmerge::policy
