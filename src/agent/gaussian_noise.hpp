#pragma once

#include <cstdint>

#include "agent/checkpoint.hpp"
#include "core/rng.hpp"

namespace rampmerge::agent {

// Gaussian exploration noise N(0, sigma^2) whose sigma decays geometrically: sigma <- max(sigma *
// decay, sigma_min) per decay() call (docs/model.md §7: sigma0 = 2.25 m/s^2, decay 0.999995 per
// vehicle-step; the floor sigma_min is 0 in the paper).
class GaussianNoise {
 public:
  // Precondition: sigma0 >= 0, decay in (0, 1], sigma_min >= 0.
  GaussianNoise(double sigma0, double decay, uint64_t seed, double sigma_min = 0.0);

  // One draw sigma * z, z ~ N(0, 1) (one standard_normal per call). Does not decay sigma.
  double sample();
  // sigma <- max(sigma * decay, sigma_min).
  void decay();

  double sigma() const { return sigma_; }
  double decay_factor() const { return decay_; }
  // How many times decay() has been called.
  uint64_t decays() const { return decays_; }
  // A new engine from `seed`; sigma and the decay count stay.
  void reseed(uint64_t seed) { rng_ = Rng(seed); }

  // Writes sigma, the decay count and the engine state.
  void save(BinaryWriter& w) const;
  // Reads what save() wrote. Throws: CheckpointError. On error the noise is unchanged.
  void load(BinaryReader& r);

  bool operator==(const GaussianNoise&) const = default;

 private:
  double decay_;
  double sigma_min_;
  double sigma_;
  uint64_t decays_ = 0;
  Rng rng_;
};

}  // namespace rampmerge::agent
