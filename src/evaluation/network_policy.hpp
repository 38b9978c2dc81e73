#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "config/config.hpp"
#include "policy/policy.hpp"

namespace rampmerge::evaluation {

// A trained actor as a policy: it maps the vehicle's scaled state vector to an acceleration.
// The DDPG learner's `double DdpgAgent::act(std::span<const float>) const` plugs in as `act`.
class ActorPolicy final : public policy::Policy {
 public:
  using ActFn = std::function<double(std::span<const float>)>;
  ActorPolicy(std::string name, ActFn act) : name_(std::move(name)), act_(std::move(act)) {}
  double act(const policy::PolicyInput& in, Rng&) override { return act_(in.obs.values()); }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  ActFn act_;
};

// Which of a checkpoint's two networks to drive with (docs/model.md §7: they are separate).
enum class Network { kMerge, kTraffic };

// Loads one network of a training checkpoint (its merge_agent or traffic_agent section) as a
// policy, without exploration noise; `config` gives the scene whose state size it must take.
// Throws: CheckpointError naming the file when it is missing, cannot be read, or belongs to
// another scene.
std::unique_ptr<policy::Policy> load_network_policy(const std::filesystem::path& checkpoint,
                                                    Network which, const config::Config& config);

}  // namespace rampmerge::evaluation
