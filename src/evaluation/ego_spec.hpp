#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace rampmerge::evaluation {

// Which controller drives the merge vehicles in a standard test (`rampmerge test --ego SPEC`).
struct EgoSpec {
  enum class Kind {
    kFixed,       // constant (a = 0), accel (a_max), brake (a_min), random (U[a_min, a_max])
    kIdeal,       // the oracle's ego_vs_constant plan of each cell, played open loop
    kCellPlan,    // a causal reference: one plan per cell and policy, chosen without the test's
                  // draws (ideal::Oracle::best_shared_plan), played open loop
    kReplan,      // a closed-loop causal reference: replans every 0.5 s over sampled futures of
                  // random traffic (ideal::Oracle::replan_episode)
    kCheckpoint,  // a trained merge network from a checkpoint file
  };
  Kind kind = Kind::kFixed;
  std::string name = "constant";     // fixed: the policy name; else the kind's (ideal, ...)
  std::filesystem::path checkpoint;  // kCheckpoint only

  // The spec as it was written: "constant", "ideal", "checkpoint:runs/x/ckpt_000025000.ckpt".
  std::string text() const;

  // Parses constant|accel|brake|random|ideal|cell_plan|replan|checkpoint:PATH. Does not open the
  // checkpoint. Throws: ConfigError naming the spec and the accepted forms.
  static EgoSpec parse(std::string_view spec);

  bool operator==(const EgoSpec&) const = default;
};

}  // namespace rampmerge::evaluation
