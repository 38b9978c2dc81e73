#include "scenario/snapshot.hpp"

namespace rampmerge::scenario {

std::ostream& operator<<(std::ostream& os, Role r) { return os << to_string(r); }

std::ostream& operator<<(std::ostream& os, const VehicleState& v) {
  return os << "{slot " << v.slot << " " << v.role << " " << to_string(v.lane) << " x=" << v.x_m
            << " v=" << v.speed_mps << " len=" << v.length_m << "}";
}

std::ostream& operator<<(std::ostream& os, const TrafficSnapshot& s) {
  os << "step " << s.step << ":";
  for (const auto& v : s.vehicles) os << " " << v;
  return os;
}

}  // namespace rampmerge::scenario
