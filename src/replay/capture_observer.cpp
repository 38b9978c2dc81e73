#include "replay/capture_observer.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "config/config.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "rampmerge/version.hpp"
#include "replay/fcd_writer.hpp"
#include "sumo/session.hpp"

namespace rampmerge::replay {

bool should_keep(Keep keep, reward::Outcome outcome) {
  switch (keep) {
    case Keep::kAll: return true;
    case Keep::kCollisions:
      return outcome == reward::Outcome::kCollision ||
             outcome == reward::Outcome::kTrafficCollision;
  }
  return false;
}

CaptureObserver::CaptureObserver(CaptureOptions options, env::MergeEnv& env)
    : options_(std::move(options)) {
  const config::Config& cfg = env.config();
  sumo::Bridge& bridge = env.bridge();
  base_.source = options_.source;
  base_.rampmerge_version = std::string(kVersion) + " (" + kGitSha + ")";
  base_.sumo_version = sumo::SumoSession::version();
  base_.network = network_info(bridge.geometry());
  base_.config_hash = config::config_hash(cfg);
  base_.config_toml = config::to_toml(cfg);
  base_.run_seed = cfg.seed;
  base_.sumo_seed = bridge.session().options().seed;
  base_.limits = cfg.scene.limits;
  base_.collision_tolerance_m = cfg.scene.collision_tolerance_m;
  base_.max_steps = cfg.scene.max_steps;
  layout_ = bridge.layout();
  session_ = &bridge.session();

  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec)
    throw IoError("cannot create capture folder '" + options_.dir.string() + "': " + ec.message());
}

CaptureObserver::~CaptureObserver() {
  try {
    finish();
  } catch (...) {
    // the helper's failures were reported on stderr; a destructor must not throw
  }
}

void CaptureObserver::next_episode(std::string name, uint64_t seed) {
  const bool ok =
      !name.empty() && name.front() != '.' &&
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") ==
          std::string::npos;
  if (!ok) {
    throw CaptureError("capture name '" + name +
                       "' is not a plain file stem (letters, digits, '.', '_', '-')");
  }
  current_ = base_;
  current_.name = std::move(name);
  current_.episode_seed = seed;
  armed_ = true;
  recording_ = false;
}

void CaptureObserver::record_state(const env::MergeEnv& env, StepRecord& out) const {
  for (const scenario::VehicleState& v : env.snapshot().vehicles) {
    VehicleRecord r;
    r.slot = v.slot;
    r.x_m = v.x_m;
    r.lane = v.lane;
    r.speed_mps = v.speed_mps;
    if (const scenario::LaneSpan* lane =
            layout_.locate(v.lane == scenario::LaneGroup::kTraffic, v.x_m)) {
      r.sumo_lane = lane->id;
      r.lane_pos_m = v.x_m - lane->x_start_m;
    } else {
      r.lane_pos_m = std::nan("");
    }
    out.vehicles.push_back(std::move(r));
  }
}

void CaptureObserver::on_reset(const env::MergeEnv& env) {
  if (!armed_) return;
  armed_ = false;
  recording_ = true;
  last_written_.reset();
  current_.scenario = env.scenario();
  current_.ego_limits.reset();
  if (env.ego_limits() != nullptr) current_.ego_limits = *env.ego_limits();
  current_.sumo_start_time_s = session_->time_s();
  current_.steps.clear();
  known_slots_ = env.num_slots();
  StepRecord start;
  start.step = env.steps();
  record_state(env, start);
  current_.steps.push_back(std::move(start));
}

void CaptureObserver::on_step(const env::MergeEnv& env, std::span<const double> accel_by_slot) {
  if (!recording_) return;
  StepRecord s;
  s.step = env.steps();

  // the vehicles that acted in this step are the ones present before it
  for (const scenario::VehicleState& v : env.previous().vehicles) {
    const size_t i = static_cast<size_t>(v.slot);
    const double asked = i < accel_by_slot.size() ? accel_by_slot[i] : std::nan("");
    s.actions.push_back({v.slot, asked, env.applied_accel(v.slot)});
  }
  // stream vehicles that entered after it
  for (int slot = known_slots_; slot < env.num_slots(); ++slot)
    s.inserted.push_back({slot, env.spec(slot)});
  known_slots_ = env.num_slots();
  record_state(env, s);
  s.merges = env.events().merges;
  s.collisions = env.events().collisions;
  current_.steps.push_back(std::move(s));

  if (!env.done()) return;
  recording_ = false;
  current_.outcome = env.outcome();
  current_.front_merged = env.front_merged();
  if (should_keep(options_.keep, current_.outcome)) write();
}

void CaptureObserver::write() {
  const std::filesystem::path file =
      options_.dir / (current_.name + std::string(kCaptureExtension));
  save_capture(file, current_);
  last_written_ = file;
  ++written_;
  spdlog::debug("capture: wrote '{}' ({}, {} steps)", file.string(),
                reward::to_string(current_.outcome), current_.num_steps());
  if (options_.fcd) {
    if (!fcd_) fcd_ = std::make_unique<FcdWriter>(options_.rampmerge_bin);
    fcd_->submit(file);
  }
}

int CaptureObserver::finish() {
  if (!fcd_) return 0;
  const int status = fcd_->finish();
  return status;
}

namespace {}  // namespace

std::string test_capture_name(const scenario::GridCell& cell, std::string_view traffic, int episode,
                              bool with_speed) {
  char index[16];
  std::snprintf(index, sizeof index, "%02d", episode);
  return "gap" + format::number(cell.gap_m) + "_L" + format::number(cell.ramp_length_m) + "_d" +
         format::number(cell.differential_m) +
         (with_speed ? "_v" + format::number(cell.speed_mps) : std::string()) + "_" +
         std::string(traffic) + "_" + index;
}

std::string test_capture_name(const scenario::GridCell& cell, config::TrafficPolicy policy,
                              int episode) {
  return test_capture_name(cell, config::to_string(policy), episode);
}

std::string run_capture_name(std::string_view command, int64_t episode) {
  char index[32];
  std::snprintf(index, sizeof index, "%06lld", static_cast<long long>(episode));
  return std::string(command) + "_" + index;
}

bool capture_due(int64_t episode, int64_t every) { return every > 0 && (episode + 1) % every == 0; }

}  // namespace rampmerge::replay
