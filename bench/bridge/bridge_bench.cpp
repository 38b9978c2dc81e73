// Benchmark: env steps/s of the three-vehicle scene with every vehicle controlled through the
// bridge (MergeEnv: commands, SUMO step, snapshot, events, observations), against a bare libsumo
// loop that steps the same vehicles with the same calls and no bridge. Same process, same SUMO
// session, interleaved repeats; also the cost of one episode reset through the bridge.
#include <libsumo/libsumo.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "machine.hpp"
#include "scenario/geometry.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

using namespace rampmerge;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kEpisodes = 400;
constexpr int kSteps = 50;  // L = 125 m at 25 m/s: the ego merges in step 50

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The bridged loop: returns steps/s and the mean reset time (us).
std::pair<double, double> bridged(env::MergeEnv& env, const scenario::Scenario& sc) {
  std::vector<double> accel(3, 0.0);
  double reset_s = 0.0;
  float sink = 0.0f;
  int steps = 0;
  const auto t0 = Clock::now();
  for (int e = 0; e < kEpisodes; ++e) {
    const auto r0 = Clock::now();
    env.reset(sc, uint64_t(e));
    reset_s += seconds(r0, Clock::now());
    while (!env.done()) {
      for (const auto& v : env.snapshot().vehicles) sink += env.observe(v).scaled[0];
      env.step(accel);
      ++steps;
    }
  }
  const double total = seconds(t0, Clock::now());
  if (sink == 12345.0f) std::printf(" ");
  return {steps / total, 1e6 * reset_s / kEpisodes};
}

// The bare loop: the same vehicles, routes and calls straight on libsumo.
double bare(const sumo::Bridge& bridge, uint64_t& episode) {
  const auto& L = bridge.layout();
  const std::string ramp_lane = L.ramp.back().id, traffic_lane = L.traffic[2].id;
  const double lane_x = L.ramp.back().x_start_m;
  std::vector<std::string> ids(3);
  int steps = 0;
  double sink = 0.0;
  const auto t0 = Clock::now();
  for (int e = 0; e < kEpisodes; ++e) {
    // reset: remove, one empty step, re-add with fresh ids
    for (const auto& id : ids) {
      if (!id.empty()) libsumo::Vehicle::remove(id);
    }
    libsumo::Simulation::step();
    ++episode;
    const double xs[3] = {-125.0, -125.0 - 5.0, -125.0 + 15.0 + 5.0};
    for (int i = 0; i < 3; ++i) {
      ids[i] = "b" + std::to_string(episode) + "." + std::to_string(i);
      libsumo::Vehicle::add(ids[i], i == 0 ? "rampmerge.merge" : "rampmerge.traffic",
                            "rampmerge.car", "now", "first", "base", "0");
      libsumo::Vehicle::moveTo(ids[i], i == 0 ? ramp_lane : traffic_lane, xs[i] - lane_x);
      libsumo::Vehicle::setSpeedMode(ids[i], 0);
      libsumo::Vehicle::setLaneChangeMode(ids[i], 0);
      libsumo::Vehicle::setPreviousSpeed(ids[i], 25.0);
    }
    for (int s = 0; s < kSteps; ++s) {
      for (int i = 0; i < 3; ++i) libsumo::Vehicle::setSpeed(ids[i], 25.0);
      if (s == kSteps - 1) libsumo::Vehicle::changeLane(ids[0], 1, 0.1);
      libsumo::Simulation::step();
      for (int i = 0; i < 3; ++i) {
        sink += libsumo::Vehicle::getLaneID(ids[i]).size() +
                libsumo::Vehicle::getLanePosition(ids[i]) + libsumo::Vehicle::getSpeed(ids[i]);
      }
      ++steps;
    }
  }
  const double total = seconds(t0, Clock::now());
  for (const auto& id : ids) libsumo::Vehicle::remove(id);
  libsumo::Simulation::step();
  if (sink == 0.125) std::printf(" ");
  return steps / total;
}

}  // namespace

int main() {
  config::Config cfg =
      config::load_config(std::string(RAMPMERGE_SOURCE_DIR) + "/configs/three_vehicle.toml");
  const auto geometry = scenario::load_geometry(cfg.scene.network_dir);
  sumo::SessionOptions o;
  o.net_file = geometry.net_file;
  sumo::SumoSession session(o);
  sumo::Bridge bridge(session, geometry, cfg.scene.limits);
  env::MergeEnv env(cfg, bridge);
  // R 5 m behind the ego's front, F with a 15 m gap: nobody collides, the ego merges at step 50
  const auto sc =
      scenario::test_scenario(cfg, {15.0, 125.0, 5.0}, config::TrafficPolicy::kConstant);

  std::printf("bridge_step: three-vehicle scene, %d episodes x %d steps per repeat\n", kEpisodes,
              kSteps);
  std::printf("machine: %s\n", bench::machine().c_str());
  uint64_t bare_episodes = 0;
  bridged(env, sc);  // warm up both
  bare(bridge, bare_episodes);
  std::vector<double> ours, theirs, resets;
  for (int rep = 0; rep < 7; ++rep) {
    const auto [sps, reset_us] = bridged(env, sc);
    ours.push_back(sps);
    resets.push_back(reset_us);
    theirs.push_back(bare(bridge, bare_episodes));
    std::printf("  repeat %d: bridged %.0f steps/s, bare %.0f steps/s, reset %.1f us\n", rep,
                ours.back(), theirs.back(), reset_us);
  }
  const double b = bench::median(ours), r = bench::median(theirs), reset = bench::median(resets);
  std::printf(
      "median: bridged %.0f steps/s, bare libsumo %.0f steps/s, ratio %.3f (target >= 0.77); reset "
      "%.1f us (target <= 100)\n",
      b, r, b / r, reset);
  std::printf(
      "RESULT name=bridge_step ratio=%.3f bridged_steps_per_s=%.0f bare_steps_per_s=%.0f "
      "reset_us=%.1f\n",
      b / r, b, r, reset);
  return 0;
}
