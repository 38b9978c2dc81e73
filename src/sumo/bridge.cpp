#include "sumo/bridge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include <unistd.h>

#include "core/assert.hpp"
#include "core/format.hpp"
#include "sumo/guard.hpp"

namespace rampmerge::sumo {

using detail::guarded;
using scenario::LaneGroup;
using scenario::LaneSpan;
using scenario::Role;

namespace {

// A lane's index on its edge: SUMO names every lane "<edge>_<index>".
int lane_index(const std::string& lane) {
  const std::string edge =
      guarded("Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(lane); });
  int index = 0;
  if (lane.size() <= edge.size() + 1 || lane[edge.size()] != '_') return 0;
  for (size_t i = edge.size() + 1; i < lane.size(); ++i) index = index * 10 + (lane[i] - '0');
  return index;
}

}  // namespace

Bridge::Bridge(SumoSession& session, const scenario::Geometry& geometry, const Limits& limits)
    : session_(session), geometry_(geometry), limits_(limits) {
  if (const char* hook = std::getenv(kVanishHookVariable)) {
    unsigned long long e = 0;
    int s = -1, slot = -1;
    if (std::sscanf(hook, "%llu:%d:%d", &e, &s, &slot) == 3) vanish_ = {e, s, slot};
  }
  // SUMO-driven background traffic comes from the route files SUMO was started with
  if (!geometry_.route_files.empty()) {
    const auto& args = session_.args();
    const auto want = scenario::sumo_options(geometry_);
    const auto it = std::search(args.begin(), args.end(), want.begin(), want.end());
    if (it == args.end()) {
      throw NetworkError(
          (geometry_.dir / "geometry.toml").string() + ": key 'routes' names " + want.back() +
          ", but SUMO was started without them: pass scenario::sumo_options(geometry) in "
          "SessionOptions::extra_args (app::make_world does)");
    }
  }
  build_layout();

  // routes: the ramp path, then on along the traffic path after the goal edge
  auto edge_of = [](const std::string& lane) {
    return guarded("Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(lane); });
  };
  std::vector<std::string> merge_edges, traffic_edges;
  auto push_edge = [](std::vector<std::string>& edges, const std::string& e) {
    if (edges.empty() || edges.back() != e) edges.push_back(e);
  };
  for (const auto& l : geometry_.merge_lanes) push_edge(merge_edges, edge_of(l));
  bool after_goal = false;
  for (const auto& l : geometry_.traffic_lanes) {
    push_edge(traffic_edges, edge_of(l));
    if (after_goal) push_edge(merge_edges, edge_of(l));
    if (l == geometry_.merge_target_lane) after_goal = true;
  }
  merge_route_ = "rampmerge.merge";
  traffic_route_ = "rampmerge.traffic";
  guarded("Route::add", "", [&] {
    libsumo::Route::add(merge_route_, merge_edges);
    libsumo::Route::add(traffic_route_, traffic_edges);
  });

  // one vehicle type: no speed deviation, the project's speed cap and action bounds; lengths are
  // set per vehicle
  auto set_limits = [&](const std::string& type) {
    libsumo::VehicleType::setMaxSpeed(type, limits_.v_max_mps);
    libsumo::VehicleType::setSpeedFactor(type, 1.0);
    libsumo::VehicleType::setSpeedDeviation(type, 0.0);
    libsumo::VehicleType::setAccel(type, std::max(1.0, limits_.a_max_mps2));
    libsumo::VehicleType::setDecel(type, std::max(1.0, -limits_.a_min_mps2));
    libsumo::VehicleType::setEmergencyDecel(type, std::max(1.0, -limits_.a_min_mps2));
  };
  vtype_ = "rampmerge.car";
  guarded("VehicleType::copy", "", [&] {
    libsumo::VehicleType::copy("DEFAULT_VEHTYPE", vtype_);
    libsumo::VehicleType::setLength(vtype_, 5.0);
    libsumo::VehicleType::setMinGap(vtype_, 0.0);
    set_limits(vtype_);
  });
  // SUMO's SSM device on the merge vehicles alone: a copy of the type that asks for it (a device
  // is chosen when the vehicle is built, so a parameter set after Vehicle::add would be too late)
  merge_vtype_ = vtype_;
  if (!session_.options().ssm.file.empty()) {
    merge_vtype_ = vtype_ + ".ssm";
    guarded("VehicleType::copy", "", [&] {
      libsumo::VehicleType::copy(vtype_, merge_vtype_);
      libsumo::VehicleType::setParameter(merge_vtype_, "has.ssm.device", "true");
    });
  }

  // SUMO's own drivers (`sumo` traffic): the session loaded their type with its car-following
  // model; they get the same speed cap and action bounds, and keep SUMO's minGap (2.5 m) and
  // tau (1 s)
  if (!session_.options().driver_car_follow_model.empty()) {
    driver_vtype_ = kDriverVehicleType;
    guarded("VehicleType::setAccel", "", [&] { set_limits(driver_vtype_); });
    // x of any lane of a path edge: SUMO's drivers may change to a lane beside the paths
    for (const auto* path : {&layout_.traffic, &layout_.ramp}) {
      for (const LaneSpan& l : *path) {
        const std::string edge =
            guarded("Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(l.id); });
        edge_x_.emplace(edge, l.x_start_m);
      }
    }
    if (!geometry_.route_files.empty()) {
      // every `sumo` episode starts from this one state: the background just entering upstream
      state_file_ = std::filesystem::temp_directory_path() /
                    ("rampmerge_state_" + std::to_string(::getpid()) + ".xml");
      guarded("Simulation::saveState", "",
              [&] { libsumo::Simulation::saveState(state_file_.string()); });
    }
  }
}

Bridge::~Bridge() {
  std::error_code ec;
  if (!state_file_.empty()) std::filesystem::remove(state_file_, ec);
}

std::vector<LaneSpan> Bridge::walk(const std::vector<std::string>& lanes, bool traffic,
                                   const char* key) const {
  const std::string file = (geometry_.dir / "geometry.toml").string();
  std::vector<LaneSpan> spans;
  double x = 0.0;  // from the path start; build_layout lays x out again from the goal line
  for (size_t i = 0; i < lanes.size(); ++i) {
    const std::string& id = lanes[i];
    LaneSpan s;
    s.id = id;
    s.traffic = traffic;
    s.x_start_m = x;
    s.length_m = guarded("Lane::getLength", "", [&] { return libsumo::Lane::getLength(id); });
    s.index = lane_index(id);
    spans.push_back(s);
    x += s.length_m;
    if (i + 1 == lanes.size()) break;

    // the connection to the next lane, through any internal junction lanes
    const std::string& next = lanes[i + 1];
    const auto links = guarded("Lane::getLinks", "", [&] { return libsumo::Lane::getLinks(id); });
    auto link = std::find_if(links.begin(), links.end(), [&](const libsumo::TraCIConnection& c) {
      return c.approachedLane == next;
    });
    if (link == links.end()) {
      std::string leads;
      for (const auto& c : links) leads += (leads.empty() ? "" : ", ") + c.approachedLane;
      throw NetworkError(file + ": " + key + ": the lanes don't connect: '" +
                         geometry_.net_file.filename().string() + "' has no connection from '" +
                         id + "' to '" + next + "' (" +
                         (leads.empty() ? "'" + id + "' leads nowhere: the lane ends"
                                        : "'" + id + "' leads to " + leads) +
                         "); list the lanes in driving order, upstream first");
    }
    std::string via = link->approachedInternal;
    for (int guard = 0; !via.empty() && guard < 16; ++guard) {
      LaneSpan in;
      in.id = via;
      in.traffic = traffic;
      in.x_start_m = x;
      in.length_m = guarded("Lane::getLength", "", [&] { return libsumo::Lane::getLength(via); });
      in.index = lane_index(via);
      spans.push_back(in);
      x += in.length_m;
      const auto inner =
          guarded("Lane::getLinks", "", [&] { return libsumo::Lane::getLinks(via); });
      auto l2 = std::find_if(inner.begin(), inner.end(), [&](const libsumo::TraCIConnection& c) {
        return c.approachedLane == next;
      });
      via = l2 == inner.end() ? std::string() : l2->approachedInternal;
    }
  }
  return spans;
}

void Bridge::build_layout() {
  const std::string file = (geometry_.dir / "geometry.toml").string();
  const auto ids = guarded("Lane::getIDList", "", [] { return libsumo::Lane::getIDList(); });
  const std::set<std::string> known(ids.begin(), ids.end());
  auto check = [&](const std::vector<std::string>& lanes, const char* key) {
    for (const auto& l : lanes) {
      if (!known.count(l)) {
        // the lanes of the edge it would be on ("<edge>_<index>"), to show what is there
        const std::string edge = l.substr(0, l.rfind('_'));
        std::string siblings;
        for (const auto& k : ids) {
          if (k.size() > edge.size() && k.compare(0, edge.size(), edge) == 0 &&
              k[edge.size()] == '_' && k.find('_', edge.size() + 1) == std::string::npos) {
            siblings += (siblings.empty() ? "" : ", ") + k;
          }
        }
        throw NetworkError(file + ": " + key + " names lane '" + l + "', which is not in '" +
                           geometry_.net_file.string() + "' (" +
                           (siblings.empty() ? "nor is any lane of an edge '" + edge + "'"
                                             : "edge '" + edge + "' has " + siblings) +
                           ")");
      }
    }
  };
  check(geometry_.merge_lanes, "merge_lanes");
  check(geometry_.traffic_lanes, "traffic_lanes");

  layout_.ramp = walk(geometry_.merge_lanes, false, "merge_lanes");
  layout_.traffic = walk(geometry_.traffic_lanes, true, "traffic_lanes");

  // the goal line must sit on its lane with room after it for one step at full speed
  const LaneSpan& goal = layout_.ramp.back();
  const double runout = goal.length_m - geometry_.goal_pos_m;
  const double need = limits_.v_max_mps * limits_.dt_s + 1.0;
  if (geometry_.goal_pos_m > goal.length_m) {
    throw NetworkError(file + ": goal_pos_m = " + format::fixed3(geometry_.goal_pos_m) +
                       " lies beyond the end of goal lane '" + goal.id + "' (" +
                       format::fixed3(goal.length_m) + " m long)");
  }
  if (runout < need) {
    throw NetworkError(file + ": the goal line leaves only " + format::fixed3(runout) +
                       " m of lane '" + goal.id +
                       "' after it; a vehicle crossing it in one step at v_max needs at least " +
                       format::fixed3(need) + " m, or SUMO stops it at the lane end");
  }

  // the merge target lane sits beside the goal lane, on the same edge, with the same length
  const std::string goal_edge =
      guarded("Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(goal.id); });
  const std::string target_edge = guarded(
      "Lane::getEdgeID", "", [&] { return libsumo::Lane::getEdgeID(geometry_.merge_target_lane); });
  if (goal_edge != target_edge) {
    throw NetworkError(file + ": merge_target_lane '" + geometry_.merge_target_lane +
                       "' is on edge '" + target_edge + "', not beside the goal lane on edge '" +
                       goal_edge + "'");
  }
  auto target =
      std::find_if(layout_.traffic.begin(), layout_.traffic.end(),
                   [&](const LaneSpan& s) { return s.id == geometry_.merge_target_lane; });
  RM_ASSERT(target != layout_.traffic.end(), "merge target lane missing from the traffic path");
  if (std::abs(target->length_m - goal.length_m) > 1e-6) {
    throw NetworkError(file + ": goal lane '" + goal.id + "' (" + format::fixed3(goal.length_m) +
                       " m) and merge_target_lane '" + target->id + "' (" +
                       format::fixed3(target->length_m) +
                       " m) differ in length, so x would jump at the merge; pin the edge length");
  }
  if (std::abs(target->index - goal.index) != 1) {
    throw NetworkError(file + ": merge_target_lane '" + target->id + "' (lane index " +
                       std::to_string(target->index) + ") is not next to the goal lane '" +
                       goal.id + "' (lane index " + std::to_string(goal.index) +
                       "): a merge moves exactly one lane, in the step the goal line is crossed");
  }
  layout_.merge_target_index = target->index;

  // lay x over both paths from the goal line outwards, so that the goal lane and the lane beside
  // it start at exactly -goal_pos_m (x = 0 exactly where SUMO's lane position is goal_pos_m,
  // whatever rounding the lengths upstream carry)
  auto anchor = [&](std::vector<LaneSpan>& path, size_t at) {
    path[at].x_start_m = -geometry_.goal_pos_m;
    for (size_t i = at; i-- > 0;) path[i].x_start_m = path[i + 1].x_start_m - path[i].length_m;
    for (size_t i = at + 1; i < path.size(); ++i) {
      path[i].x_start_m = path[i - 1].x_start_m + path[i - 1].length_m;
    }
  };
  anchor(layout_.traffic, size_t(target - layout_.traffic.begin()));
  anchor(layout_.ramp, layout_.ramp.size() - 1);

  for (const auto& s : layout_.ramp) lanes_[s.id] = {false, s.x_start_m};
  for (const auto& s : layout_.traffic) lanes_[s.id] = {true, s.x_start_m};
}

void Bridge::refuse(const std::string& call, int slot, const std::string& why) const {
  std::string who = slot >= 0 && slot < int(slots_.size()) && !slots_[slot].id.empty()
                        ? " (vehicle '" + slots_[slot].id + "')"
                        : " (slot " + std::to_string(slot) + ")";
  char t[32];
  std::snprintf(t, sizeof t, "%.2f", session_.time_s());
  throw SumoError("bridge refused " + call + who + " at t=" + t + " s: " + why);
}

const std::string& Bridge::vehicle_id(int slot) const {
  RM_ASSERT(slot >= 0 && slot < int(slots_.size()), "slot out of range");
  return slots_[slot].id;
}

void Bridge::begin_episode(bool sumo_traffic) {
  if (sumo_traffic && !state_file_.empty()) {
    // back to the saved state: it holds none of the last episode's vehicles
    guarded("Simulation::loadState", "",
            [&] { libsumo::Simulation::loadState(state_file_.string()); });
  } else if (!present_slots_.empty()) {
    // unsubscribe is not needed: the bridge never subscribes (subscriptions make libsumo
    // slower); vehicles may have left the network since the bridge last stepped, so ask SUMO who
    // is there
    const auto live =
        guarded("Vehicle::getIDList", "", [] { return libsumo::Vehicle::getIDList(); });
    for (int slot : present_slots_) {
      const std::string& id = slots_[slot].id;
      if (std::find(live.begin(), live.end(), id) == live.end()) continue;
      guarded("Vehicle::remove", id,
              [&] { libsumo::Vehicle::remove(id, libsumo::REMOVE_VAPORIZED); });
    }
  }
  present_slots_.clear();
  slots_.clear();
  if (!sumo_traffic || state_file_.empty()) session_.step();  // between removing and re-adding
  ++episode_;
  episode_step_ = 0;
  prefix_ = "e" + std::to_string(episode_) + ".";
}

void Bridge::insert(int slot, const scenario::VehicleSpec& spec) {
  if (slot < 0 || slot > 100000) refuse("insert", slot, "slot out of range");
  if (slot >= int(slots_.size())) slots_.resize(size_t(slot) + 1);
  Slot& s = slots_[slot];
  if (s.present || !s.id.empty()) refuse("insert", slot, "slot is already used in this episode");
  s.id = prefix_ + std::to_string(slot);
  s.role = spec.role;
  s.length_m = spec.length_m;
  s.on_traffic = spec.lane == LaneGroup::kTraffic;
  s.sumo_driven = spec.role == Role::kTraffic && spec.policy == config::TrafficPolicy::kSumo;
  s.last_x_m = spec.x_m;

  // validate before SUMO sees it: moveTo with a position off the lane aborts the process
  if (!std::isfinite(spec.x_m) || !std::isfinite(spec.speed_mps) || spec.speed_mps < 0.0 ||
      spec.speed_mps > limits_.v_max_mps) {
    refuse("insert", slot,
           "position " + format::fixed3(spec.x_m) + " m or speed " +
               format::fixed3(spec.speed_mps) + " m/s is not valid");
  }
  if (!(spec.length_m > 0.0) || spec.length_m > 50.0) {
    refuse("insert", slot, "length " + format::fixed3(spec.length_m) + " m is not valid");
  }
  if (spec.role == Role::kTraffic && spec.lane != LaneGroup::kTraffic) {
    refuse("insert", slot, "traffic vehicles start in the traffic lane");
  }
  const scenario::LaneSpan* lane = layout_.locate(s.on_traffic, spec.x_m);
  if (lane == nullptr) {
    const bool t = s.on_traffic;
    refuse("insert", slot,
           "x = " + format::fixed3(spec.x_m) + " m lies off the " + (t ? "traffic" : "ramp") +
               " path, which covers [" +
               format::fixed3(t ? layout_.traffic_start_x() : layout_.ramp_start_x()) + ", " +
               format::fixed3(t ? layout_.traffic_end_x() : layout_.ramp_end_x()) + "] m");
  }
  const double pos = std::clamp(spec.x_m - lane->x_start_m, 0.0, lane->length_m);
  const std::string& route = s.on_traffic && is_merge(spec.role) ? merge_route_
                             : s.on_traffic                      ? traffic_route_
                                                                 : merge_route_;
  if (s.sumo_driven && driver_vtype_.empty()) {
    refuse("insert", slot,
           "a `sumo` traffic vehicle needs SUMO's drivers, but SUMO was started without them: set "
           "SessionOptions::driver_car_follow_model (env::make_world does when the config uses "
           "`sumo` traffic)");
  }
  const std::string& id = s.id;
  const std::string& type = is_merge(spec.role) ? merge_vtype_
                            : s.sumo_driven     ? driver_vtype_
                                                : vtype_;
  guarded("Vehicle::add", id,
          [&] { libsumo::Vehicle::add(id, route, type, "now", "first", "base", "0"); });
  // the length before the placement: SUMO 1.15 aborts (getBackPositionOnLane) when a body placed
  // at the default length spans other lanes than at its own, e.g. across a 0.1 m junction lane
  if (spec.length_m != 5.0) {
    guarded("Vehicle::setLength", id, [&] { libsumo::Vehicle::setLength(id, spec.length_m); });
  }
  guarded("Vehicle::moveTo", id, [&] { libsumo::Vehicle::moveTo(id, lane->id, pos); });
  if (s.sumo_driven) {
    // SUMO's driver: default speed mode (it brakes for what is ahead in its lane) and lane-change
    // mode (LC2013), cruising at its start speed
    guarded("Vehicle::setMaxSpeed", id, [&] {
      libsumo::Vehicle::setMaxSpeed(id, spec.speed_mps);
      libsumo::Vehicle::setPreviousSpeed(id, spec.speed_mps);
    });
  } else {
    guarded("Vehicle::setSpeedMode", id, [&] {
      libsumo::Vehicle::setSpeedMode(id, 0);
      libsumo::Vehicle::setLaneChangeMode(id, 0);
      libsumo::Vehicle::setPreviousSpeed(id, spec.speed_mps);
    });
  }
  s.present = true;
  present_slots_.insert(std::upper_bound(present_slots_.begin(), present_slots_.end(), slot), slot);
}

void Bridge::command_speed(int slot, double speed_mps) {
  if (!present(slot)) refuse("setSpeed", slot, "vehicle is not in the simulation");
  if (slots_[slot].sumo_driven) refuse("setSpeed", slot, "SUMO drives it (policy `sumo`)");
  if (!std::isfinite(speed_mps) || speed_mps < 0.0 || speed_mps > limits_.v_max_mps + 1e-9) {
    refuse("setSpeed", slot, "speed " + format::fixed3(speed_mps) + " m/s is outside [0, v_max]");
  }
  const std::string& id = slots_[slot].id;
  guarded("Vehicle::setSpeed", id, [&] { libsumo::Vehicle::setSpeed(id, speed_mps); });
}

void Bridge::request_merge(int slot) {
  if (!present(slot)) refuse("changeLane", slot, "vehicle is not in the simulation");
  Slot& s = slots_[slot];
  if (!is_merge(s.role) || s.on_traffic)
    refuse("changeLane", slot, "only a merge vehicle on the ramp merges");
  guarded("Vehicle::changeLane", s.id,
          [&] { libsumo::Vehicle::changeLane(s.id, layout_.merge_target_index, limits_.dt_s); });
  s.merge_requested = true;
}

int Bridge::slot_of(const std::string& id) const {
  if (id.compare(0, prefix_.size(), prefix_) != 0) return -1;
  int slot = 0;
  for (size_t i = prefix_.size(); i < id.size(); ++i) {
    if (id[i] < '0' || id[i] > '9') return -1;
    slot = slot * 10 + (id[i] - '0');
  }
  return slot < int(slots_.size()) ? slot : -1;
}

void Bridge::step(scenario::TrafficSnapshot& out) {
  session_.step();
  ++episode_step_;
  if (episode_ == vanish_.episode && episode_step_ == vanish_.step && present(vanish_.slot)) {
    const std::string& id = slots_[vanish_.slot].id;  // the fault tests' hook
    guarded("Vehicle::remove", id,
            [&] { libsumo::Vehicle::remove(id, libsumo::REMOVE_VAPORIZED); });
  }

  // vehicles that drove off the end of the network
  if (libsumo::Simulation::getArrivedNumber() > 0) {
    for (const std::string& id : libsumo::Simulation::getArrivedIDList()) {
      const int slot = slot_of(id);
      if (slot < 0 || !slots_[slot].present) continue;
      // vehicles leave only off the end of the traffic path: one that goes before it was
      // removed by SUMO (or behind the bridge's back), and the episode would go on without it
      const double end = layout_.traffic_end_x();
      if (slots_[slot].last_x_m < end - (limits_.v_max_mps * limits_.dt_s + 1.0)) {
        refuse("Simulation::step", slot,
               "SUMO removed the vehicle at x = " + format::fixed3(slots_[slot].last_x_m) +
                   " m, before the end of the traffic path at x = " + format::fixed3(end) +
                   " m, the only place vehicles leave");
      }
      slots_[slot].present = false;
      present_slots_.erase(std::find(present_slots_.begin(), present_slots_.end(), slot));
    }
  }
  read(out);

  // a merge SUMO did not execute would leave the vehicle to an emergency stop at the lane end
  for (int slot : present_slots_) {
    Slot& s = slots_[slot];
    if (s.merge_requested && !s.on_traffic) {
      refuse("changeLane", slot, "the vehicle crossed the goal line but SUMO kept it on the ramp");
    }
    s.merge_requested = false;
  }
}

scenario::VehicleState Bridge::read_slot(int slot) {
  Slot& s = slots_[slot];
  const std::string& id = s.id;
  scenario::VehicleState v;
  v.slot = slot;
  v.role = s.role;
  v.length_m = s.length_m;
  const std::string lane =
      guarded("Vehicle::getLaneID", id, [&] { return libsumo::Vehicle::getLaneID(id); });
  const double pos = guarded("Vehicle::getLanePosition", id,
                             [&] { return libsumo::Vehicle::getLanePosition(id); });
  v.speed_mps = guarded("Vehicle::getSpeed", id, [&] { return libsumo::Vehicle::getSpeed(id); });
  const auto it = lanes_.find(lane);
  if (it != lanes_.end()) {
    v.x_m = it->second.x_start_m + pos;
    s.on_traffic = it->second.traffic;
    v.lane = s.on_traffic ? LaneGroup::kTraffic : LaneGroup::kRamp;
  } else {
    // only SUMO's drivers change lanes: to a lane beside the paths, on one of their edges (whose
    // lanes have one length, so x runs on as along the path)
    const std::string edge =
        s.sumo_driven
            ? guarded("Vehicle::getRoadID", id, [&] { return libsumo::Vehicle::getRoadID(id); })
            : std::string();
    const auto e = edge_x_.find(edge);
    if (e == edge_x_.end()) {
      refuse("getLaneID", slot,
             "SUMO reports lane '" + lane + "', which is on neither path of geometry.toml" +
                 (s.sumo_driven ? " nor beside one" : ""));
    }
    v.x_m = e->second + pos;
    v.lane = LaneGroup::kOther;
  }
  s.last_x_m = v.x_m;
  return v;
}

void Bridge::read(scenario::TrafficSnapshot& out) {
  out.vehicles.clear();
  for (int slot : present_slots_) out.vehicles.push_back(read_slot(slot));
}

scenario::VehicleState Bridge::read_one(int slot) {
  if (!present(slot)) refuse("read", slot, "vehicle is not in the simulation");
  return read_slot(slot);
}

std::vector<SumoCollision> Bridge::sumo_collisions() const {
  std::vector<SumoCollision> out;
  for (const auto& c : guarded("Simulation::getCollisions", "",
                               [] { return libsumo::Simulation::getCollisions(); })) {
    out.push_back({slot_of(c.collider), slot_of(c.victim), c.type, c.lane});
  }
  return out;
}

}  // namespace rampmerge::sumo
