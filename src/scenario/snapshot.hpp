#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "core/names.hpp"

namespace rampmerge::scenario {

// What a vehicle is in the scene.
enum class Role : uint8_t {
  kEgo,         // the rear merge vehicle, the one the merge controller is judged on
  kFrontMerge,  // full scene: the merge vehicle ahead of the ego, same network
  kTraffic,     // a vehicle in the traffic lane
};
inline constexpr NameTable<Role, 3> kRoleNames{
    {{{Role::kEgo, "ego"}, {Role::kFrontMerge, "front_merge"}, {Role::kTraffic, "traffic"}}}};
constexpr std::string_view to_string(Role r) { return kRoleNames.name(r); }

// Which lane a vehicle drives in: the ramp (acceleration) lane before the goal line, or the
// traffic lane. A merge vehicle moves from kRamp to kTraffic in the step it crosses the goal.
// kOther is a lane of neither path beside them (another lane of a multi-lane highway), where
// only SUMO-driven traffic goes, by its own lane changes: no vehicle of the scene sees it there,
// and it takes part in no merge-point or in-lane collision (docs/model.md §6).
enum class LaneGroup : uint8_t { kRamp, kTraffic, kOther };
inline constexpr NameTable<LaneGroup, 3> kLaneGroupNames{
    {{{LaneGroup::kRamp, "ramp"}, {LaneGroup::kTraffic, "traffic"}, {LaneGroup::kOther, "other"}}}};
constexpr std::string_view to_string(LaneGroup l) { return kLaneGroupNames.name(l); }

inline bool is_merge(Role r) { return r != Role::kTraffic; }

// One vehicle at one instant. x is the front bumper along the route, relative to the goal line
// (negative before it); the body covers [x - length, x].
struct VehicleState {
  int slot = 0;  // stable index of the vehicle within its episode
  Role role = Role::kTraffic;
  LaneGroup lane = LaneGroup::kTraffic;
  double x_m = 0.0;
  double speed_mps = 0.0;
  double length_m = 5.0;

  bool operator==(const VehicleState&) const = default;
};

// Every vehicle present after a SUMO step (or at episode start), in slot order. Taken once per
// step; observation and reward read only this, never SUMO.
struct TrafficSnapshot {
  int step = 0;  // steps since episode start
  std::vector<VehicleState> vehicles;

  // The vehicle in `slot`, or nullptr if it is not in the scene (not yet inserted, or left).
  const VehicleState* find(int slot) const {
    // slots are sorted; scenes are small, and the ego and front merge vehicle come first
    for (const VehicleState& v : vehicles) {
      if (v.slot == slot) return &v;
      if (v.slot > slot) break;
    }
    return nullptr;
  }

  bool operator==(const TrafficSnapshot&) const = default;
};

std::ostream& operator<<(std::ostream& os, Role r);
std::ostream& operator<<(std::ostream& os, const VehicleState& v);
std::ostream& operator<<(std::ostream& os, const TrafficSnapshot& s);

}  // namespace rampmerge::scenario
