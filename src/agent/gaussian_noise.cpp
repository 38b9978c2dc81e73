#include "agent/gaussian_noise.hpp"

#include <algorithm>
#include <cmath>

#include "core/assert.hpp"

namespace rampmerge::agent {

GaussianNoise::GaussianNoise(double sigma0, double decay, uint64_t seed, double sigma_min)
    : decay_(decay), sigma_min_(sigma_min), sigma_(sigma0), rng_(seed) {
  RM_ASSERT(sigma0 >= 0.0 && decay > 0.0 && decay <= 1.0 && sigma_min >= 0.0,
            "noise: sigma0 >= 0, decay in (0, 1], sigma_min >= 0");
}

double GaussianNoise::sample() { return sigma_ * standard_normal(rng_); }

void GaussianNoise::decay() {
  sigma_ = std::max(sigma_ * decay_, sigma_min_);
  ++decays_;
}

void GaussianNoise::save(BinaryWriter& w) const {
  w.write_f64(sigma_);
  w.write_u64(decays_);
  w.write_rng(rng_);
}

void GaussianNoise::load(BinaryReader& r) {
  const double sigma = r.read_f64("noise sigma");
  const uint64_t decays = r.read_u64("noise decay count");
  Rng rng = r.read_rng("noise engine");
  if (!std::isfinite(sigma) || sigma < 0.0) r.fail("bad noise sigma " + std::to_string(sigma));
  sigma_ = sigma;
  decays_ = decays;
  rng_ = rng;
}

}  // namespace rampmerge::agent
