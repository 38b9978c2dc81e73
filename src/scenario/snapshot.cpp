#include "scenario/snapshot.hpp"

namespace rampmerge::scenario {

std::ostream& operator<<(std::ostream& os, Role r) {
  switch (r) {
    case Role::kEgo: return os << "ego";
    case Role::kFrontMerge: return os << "front_merge";
    case Role::kTraffic: return os << "traffic";
  }
  return os << "?";
}

std::ostream& operator<<(std::ostream& os, const VehicleState& v) {
  return os << "{slot " << v.slot << " " << v.role << (v.lane == LaneGroup::kRamp ? " ramp" : " traffic")
            << " x=" << v.x_m << " v=" << v.speed_mps << " len=" << v.length_m << "}";
}

std::ostream& operator<<(std::ostream& os, const TrafficSnapshot& s) {
  os << "step " << s.step << ":";
  for (const auto& v : s.vehicles) os << " " << v;
  return os;
}

}  // namespace rampmerge::scenario
