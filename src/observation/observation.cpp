#include "observation/observation.hpp"

#include <cmath>
#include <limits>

#include "core/assert.hpp"

namespace rampmerge::observation {

using scenario::LaneGroup;
using scenario::Role;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The nearest vehicle in `lane` (excluding self) whose front is ahead of self's front, or at or
// behind it.
const VehicleState* nearest(const TrafficSnapshot& snap, const VehicleState& self, LaneGroup lane,
                            bool ahead) {
  const VehicleState* best = nullptr;
  for (const VehicleState& v : snap.vehicles) {
    if (v.slot == self.slot || v.lane != lane) continue;
    if (ahead ? v.x_m > self.x_m : v.x_m <= self.x_m) {
      if (best == nullptr || (ahead ? v.x_m < best->x_m : v.x_m > best->x_m)) best = &v;
    }
  }
  return best;
}

const VehicleState* find_role(const TrafficSnapshot& snap, Role role) {
  for (const VehicleState& v : snap.vehicles) {
    if (v.role == role) return &v;
  }
  return nullptr;
}

// Bumper gap and closing speed from rear to front (docs/model.md §5).
struct Pair {
  double gap_m;
  double closing_mps;
};
Pair pair(const VehicleState& rear, const VehicleState& front) {
  return {front.x_m - front.length_m - rear.x_m, rear.speed_mps - front.speed_mps};
}
constexpr Pair kMissing{kMissingGap_m, 0.0};

// Gap and closing speed between self and other, whichever is ahead, plus proximity:
// +1 when self is ahead of other, -1 when behind.
struct Relation {
  Pair p;
  double proximity;
};
Relation relate(const VehicleState& self, const VehicleState* other) {
  if (other == nullptr) return {kMissing, 1.0};
  if (self.x_m > other->x_m) return {pair(*other, self), 1.0};
  return {pair(self, *other), -1.0};
}

double time_to_goal(const VehicleState& self) {
  const double d = -self.x_m;
  if (self.speed_mps > 0.0) return d / self.speed_mps;
  return d > 0.0 ? kInf : 0.0;
}

// The feature groups sensor noise is set for (docs/model.md §5, "Variants").
enum class Group { kGap, kSpeed, kTime };

class Builder {
 public:
  explicit Builder(const SensorNoise* noise) : noise_(noise) {}

  // sensor noise, before the clip; a group of std 0 leaves the value and the engine untouched
  void add(double raw, VarRange r, Group g) {
    RM_ASSERT(o_.size < kMaxSize, "observation too long");
    if (noise_ != nullptr) {
      const double sd = std_of(g);
      if (sd > 0.0) raw += sd * standard_normal(noise_->rng);
    }
    o_.raw[o_.size] = raw;
    o_.scaled[o_.size] = scale(raw, r);
    ++o_.size;
  }
  void add_sign(double s) {
    RM_ASSERT(o_.size < kMaxSize, "observation too long");
    o_.raw[o_.size] = s;
    o_.scaled[o_.size] = static_cast<float>(s);
    ++o_.size;
  }
  Observation done() const { return o_; }

 private:
  double std_of(Group g) const {
    switch (g) {
      case Group::kGap: return noise_->stds.noise_gap_m;
      case Group::kSpeed: return noise_->stds.noise_speed_mps;
      case Group::kTime: return noise_->stds.noise_time_s;
    }
    return 0.0;
  }

  const SensorNoise* noise_;
  Observation o_;
};

}  // namespace

int merge_size(SceneKind kind) {
  switch (kind) {
    case SceneKind::kTwoVehicle: return 4;
    case SceneKind::kThreeVehicle: return 6;
    case SceneKind::kFullScene: return 7;
  }
  return 0;
}

int traffic_size(SceneKind kind) { return kind == SceneKind::kFullScene ? 8 : 5; }

int merge_size(const config::Config& config) {
  return merge_size(config.scene.kind) + int(config.observation.previous_action(true));
}

int traffic_size(const config::Config& config) {
  return traffic_size(config.scene.kind) + int(config.observation.previous_action(false));
}

std::vector<std::string_view> merge_names(SceneKind kind) {
  switch (kind) {
    case SceneKind::kTwoVehicle:
      return {"offset_to_traffic_m", "relative_speed_mps", "gap_to_goal_m", "speed_mps"};
    case SceneKind::kThreeVehicle:
      return {"gap_rear_m",        "closing_rear_mps", "gap_front_m",
              "closing_front_mps", "gap_to_goal_m",    "speed_mps"};
    case SceneKind::kFullScene:
      return {"gap_rear_m",    "closing_rear_mps", "gap_front_m",   "closing_front_mps",
              "gap_to_goal_m", "speed_mps",        "tiv_own_lane_s"};
  }
  return {};
}

std::vector<std::string_view> traffic_names(SceneKind kind) {
  if (kind == SceneKind::kFullScene) {
    return {"gap_ego_m", "closing_ego_mps", "gap_front_merge_m", "closing_front_merge_mps",
            "tiv_s",     "time_to_goal_s",  "proximity_ego",     "proximity_front_merge"};
  }
  return {"gap_ego_m", "closing_ego_mps", "tiv_s", "time_to_goal_s", "proximity_ego"};
}

void add_previous_action(Observation& o, double accel_mps2, const Limits& limits) {
  RM_ASSERT(o.size < kMaxSize, "observation too long");
  o.raw[o.size] = accel_mps2;
  o.scaled[o.size] = scale(accel_mps2, {limits.a_min_mps2, limits.a_max_mps2});
  ++o.size;
}

double gap_to_leader(const TrafficSnapshot& snap, const VehicleState& self) {
  const VehicleState* lead = nearest(snap, self, self.lane, true);
  return lead ? pair(self, *lead).gap_m : kMissingGap_m;
}

double tiv_to_leader(const TrafficSnapshot& snap, const VehicleState& self) {
  const double gap = gap_to_leader(snap, self);
  if (self.speed_mps > 0.0) return gap / self.speed_mps;
  return gap > 0.0 ? kInf : 0.0;
}

Observation observe_merge(SceneKind kind, const TrafficSnapshot& snap, const VehicleState& self,
                          const SensorNoise* noise) {
  RM_ASSERT(scenario::is_merge(self.role), "observe_merge on a traffic vehicle");
  Builder b(noise);
  if (kind == SceneKind::kTwoVehicle) {
    // one traffic vehicle: where it is (front to front) and how fast relative to the ego
    const VehicleState* t = find_role(snap, Role::kTraffic);
    b.add(t ? t->x_m - self.x_m : kMissingGap_m, kOffsetRange, Group::kGap);
    b.add(t ? t->speed_mps - self.speed_mps : 0.0, kClosingRange, Group::kSpeed);
  } else {
    // the traffic-lane vehicles behind and ahead of self's front
    const VehicleState* rear = nearest(snap, self, LaneGroup::kTraffic, false);
    const VehicleState* front = nearest(snap, self, LaneGroup::kTraffic, true);
    const Pair r = rear ? pair(*rear, self) : kMissing;
    const Pair f = front ? pair(self, *front) : kMissing;
    b.add(r.gap_m, kGapRange, Group::kGap);
    b.add(r.closing_mps, kClosingRange, Group::kSpeed);
    b.add(f.gap_m, kGapRange, Group::kGap);
    b.add(f.closing_mps, kClosingRange, Group::kSpeed);
  }
  b.add(-self.x_m, kGoalGapRange, Group::kGap);
  b.add(self.speed_mps, kGoalSpeedRange, Group::kSpeed);
  if (kind == SceneKind::kFullScene) b.add(tiv_to_leader(snap, self), kTivRange, Group::kTime);
  return b.done();
}

Observation observe_traffic(SceneKind kind, const TrafficSnapshot& snap, const VehicleState& self,
                            const SensorNoise* noise) {
  RM_ASSERT(self.role == Role::kTraffic, "observe_traffic on a merge vehicle");
  // merge vehicles still in the next (ramp) lane; once merged they are own-lane vehicles
  auto on_ramp = [&](Role role) {
    const VehicleState* v = find_role(snap, role);
    return v != nullptr && v->lane == LaneGroup::kRamp ? v : nullptr;
  };
  const Relation ego = relate(self, on_ramp(Role::kEgo));
  Builder b(noise);
  b.add(ego.p.gap_m, kGapRange, Group::kGap);
  b.add(ego.p.closing_mps, kClosingRange, Group::kSpeed);
  if (kind == SceneKind::kFullScene) {
    const Relation fm = relate(self, on_ramp(Role::kFrontMerge));
    b.add(fm.p.gap_m, kGapRange, Group::kGap);
    b.add(fm.p.closing_mps, kClosingRange, Group::kSpeed);
    b.add(tiv_to_leader(snap, self), kTivRange, Group::kTime);
    b.add(time_to_goal(self), kTimeToGoalRange, Group::kTime);
    b.add_sign(ego.proximity);
    b.add_sign(fm.proximity);
  } else {
    b.add(tiv_to_leader(snap, self), kTivRange, Group::kTime);
    b.add(time_to_goal(self), kTimeToGoalRange, Group::kTime);
    b.add_sign(ego.proximity);
  }
  return b.done();
}

}  // namespace rampmerge::observation
