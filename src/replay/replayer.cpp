#include "replay/replayer.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "rampmerge/version.hpp"
#include "reward/reward.hpp"
#include "reward/step_rule.hpp"
#include "sumo/session.hpp"

namespace rampmerge::replay {

using scenario::LaneGroup;
using scenario::Role;
using scenario::TrafficSnapshot;
using scenario::VehicleState;

namespace {

constexpr size_t kKeptMismatches = 12;

std::string describe(const std::vector<reward::Collision>& cs) {
  if (cs.empty()) return "none";
  std::ostringstream os;
  for (size_t i = 0; i < cs.size(); ++i) os << (i ? "; " : "") << cs[i];
  return os.str();
}

class Comparer {
 public:
  explicit Comparer(ReplayReport& r) : r_(r) {}

  void mismatch(const std::string& what) {
    ++r_.mismatch_count;
    if (r_.mismatches.size() < kKeptMismatches) r_.mismatches.push_back(what);
  }

  void states(int step, const StepRecord& captured, const TrafficSnapshot& replayed) {
    for (const VehicleRecord& c : captured.vehicles) {
      const VehicleState* v = replayed.find(c.slot);
      if (v == nullptr) {
        mismatch("step " + std::to_string(step) + ": slot " + std::to_string(c.slot) +
                 " is in the capture but not in the replay");
        continue;
      }
      const double dx = std::abs(v->x_m - c.x_m);
      if (!(dx <= r_.max_position_error_m)) {  // NaN counts as the worst
        r_.max_position_error_m = std::isnan(dx) ? std::numeric_limits<double>::infinity() : dx;
        r_.worst_step = step;
        r_.worst_slot = c.slot;
      }
      const double dv = std::abs(v->speed_mps - c.speed_mps);
      if (!(dv <= r_.max_speed_error_mps))
        r_.max_speed_error_mps = std::isnan(dv) ? std::numeric_limits<double>::infinity() : dv;
      if (v->lane != c.lane) {
        mismatch("step " + std::to_string(step) + ": slot " + std::to_string(c.slot) +
                 " is on the " + (c.lane == LaneGroup::kRamp ? "ramp" : "traffic lane") +
                 " in the capture but on the " +
                 (v->lane == LaneGroup::kRamp ? "ramp" : "traffic lane") + " in the replay");
      }
    }
    for (const VehicleState& v : replayed.vehicles) {
      const bool known = std::any_of(captured.vehicles.begin(), captured.vehicles.end(),
                                     [&](const VehicleRecord& c) { return c.slot == v.slot; });
      if (!known) {
        mismatch("step " + std::to_string(step) + ": slot " + std::to_string(v.slot) +
                 " is in the replay but not in the capture");
      }
    }
  }

  void events(int step, const StepRecord& captured, const reward::StepEvents& ev,
              double tolerance_m) {
    bool same = captured.collisions.size() == ev.collisions.size();
    for (size_t i = 0; same && i < ev.collisions.size(); ++i) {
      const auto& a = captured.collisions[i];
      const auto& b = ev.collisions[i];
      same = a.first_slot == b.first_slot && a.second_slot == b.second_slot &&
             a.at_fault_slot == b.at_fault_slot && a.kind == b.kind &&
             std::abs(a.overlap_m - b.overlap_m) <= tolerance_m;
    }
    if (!same) {
      mismatch("step " + std::to_string(step) + ": collisions differ: capture " +
               describe(captured.collisions) + ", replay " + describe(ev.collisions));
    }
    auto slots = [](const std::vector<reward::Merge>& ms) {
      std::vector<int> s;
      for (const auto& m : ms) s.push_back(m.slot);
      std::sort(s.begin(), s.end());
      return s;
    };
    if (slots(captured.merges) != slots(ev.merges)) {
      mismatch("step " + std::to_string(step) + ": the merges differ (" +
               std::to_string(captured.merges.size()) + " in the capture, " +
               std::to_string(ev.merges.size()) + " in the replay)");
    }
  }

 private:
  ReplayReport& r_;
};

}  // namespace

ReplayReport replay_episode(const Capture& c, sumo::Bridge& bridge, ReplayHooks* hooks) {
  ReplayReport report;
  Comparer cmp(report);
  const Limits& lim = c.limits;
  if (c.steps.empty()) {
    cmp.mismatch("the capture holds no start state");
    return report;
  }

  // the start state
  bridge.begin_episode();
  for (int slot = 0; slot < int(c.scenario.vehicles.size()); ++slot)
    bridge.insert(slot, c.scenario.vehicles[size_t(slot)]);
  TrafficSnapshot now;
  bridge.read(now);
  now.step = 0;
  cmp.states(0, c.steps[0], now);
  if (hooks) hooks->on_start(bridge, c);

  TrafficSnapshot before;
  reward::StepEvents events;
  std::unordered_map<int, const ActionRecord*> action_of;
  std::vector<double> requested;  // by slot
  std::vector<reward::Command> commands;
  for (int k = 1; k <= c.num_steps(); ++k) {
    const StepRecord& rec = c.steps[size_t(k)];
    const std::string at = "step " + std::to_string(k) + ": ";

    // the captured requests, commanded by the step rule as MergeEnv::step commands them; the
    // capture's applied accelerations must be what the rule made of them
    action_of.clear();
    for (const ActionRecord& a : rec.actions) action_of[a.slot] = &a;
    requested.assign(now.vehicles.empty() ? 0 : size_t(now.vehicles.back().slot) + 1, 0.0);
    for (const VehicleState& v : now.vehicles) {
      if (auto it = action_of.find(v.slot); it == action_of.end()) {
        cmp.mismatch(at + "slot " + std::to_string(v.slot) +
                     " is present but the capture holds no action for it");
      } else {
        requested[size_t(v.slot)] = it->second->requested_mps2;
      }
    }
    reward::command_step(now, requested, lim, commands, c.ego_limits ? &*c.ego_limits : nullptr);
    for (const reward::Command& cmd : commands) {
      if (auto it = action_of.find(cmd.slot);
          it != action_of.end() && it->second->applied_mps2 != cmd.accel_mps2) {
        cmp.mismatch(at + "slot " + std::to_string(cmd.slot) + " asked for " +
                     format::brief(it->second->requested_mps2) + " m/s^2, which clips to " +
                     format::brief(cmd.accel_mps2) + ", but the capture applied " +
                     format::brief(it->second->applied_mps2));
      }
      bridge.command_speed(cmd.slot, cmd.speed_mps);
      if (cmd.merges) bridge.request_merge(cmd.slot);
    }
    for (const ActionRecord& a : rec.actions) {
      if (now.find(a.slot) == nullptr) {
        cmp.mismatch(at + "the capture holds an action for slot " + std::to_string(a.slot) +
                     ", which is not in the replay");
      }
    }
    if (hooks) hooks->before_step(bridge, k);

    // the step, its events and outcome, then the stream's new vehicles
    std::swap(before, now);
    bridge.step(now);
    now.step = k;
    report.outcome =
        reward::judge_step(before, now, {lim.dt_s, c.collision_tolerance_m, c.max_steps}, events);
    for (const auto& m : events.merges) {
      const auto* spec = c.spec(m.slot);
      if (spec && spec->role == Role::kFrontMerge) report.front_merged = true;
    }
    for (const InsertRecord& ins : rec.inserted) {
      bridge.insert(ins.slot, ins.spec);
      now.vehicles.push_back(bridge.read_one(ins.slot));
    }
    std::sort(now.vehicles.begin(), now.vehicles.end(),
              [](const VehicleState& a, const VehicleState& b) { return a.slot < b.slot; });
    report.steps = k;
    cmp.states(k, rec, now);
    cmp.events(k, rec, events, c.collision_tolerance_m);
    if (hooks) hooks->after_step(bridge, rec, now, events);

    if (report.outcome != reward::Outcome::kRunning && k < c.num_steps()) {
      cmp.mismatch("the replay ended at step " + std::to_string(k) + " (" +
                   std::string(reward::to_string(report.outcome)) +
                   "), but the capture runs to step " + std::to_string(c.num_steps()));
      break;
    }
  }
  if (report.outcome != c.outcome) {
    cmp.mismatch("the capture ends as " + std::string(reward::to_string(c.outcome)) +
                 ", the replay as " + std::string(reward::to_string(report.outcome)));
  }
  if (report.front_merged != c.front_merged)
    cmp.mismatch("the front merge vehicle's merge differs");
  return report;
}

scenario::Geometry resolve_network(const Capture& c, const std::string& file,
                                   const std::filesystem::path& override_dir) {
  namespace fs = std::filesystem;
  const NetworkInfo& n = c.network;
  const std::string where = "capture '" + file + "'";
  std::vector<fs::path> candidates;
  if (!override_dir.empty()) {
    candidates.push_back(override_dir);
  } else {
    candidates.push_back(n.dir);
    candidates.push_back(fs::path("sumo_networks") / n.name);
    candidates.push_back(fs::path(kSourceDir) / "sumo_networks" / n.name);
  }

  // the first folder that holds the network with the recorded hash
  std::error_code ec;
  std::optional<scenario::Geometry> first;
  std::string first_hash;
  for (const fs::path& dir : candidates) {
    if (!fs::is_regular_file(dir / "geometry.toml", ec)) continue;
    scenario::Geometry g = scenario::load_geometry(dir);
    const std::string hash = network_file_hash(g.net_file);
    if (hash == n.net_hash) {
      // same network file: geometry.toml must lay x over it the same way
      auto differs = [&](const char* key, const std::string& was, const std::string& is) {
        throw CaptureError(where + " was recorded with " + key + " = " + was +
                           " in geometry.toml, but '" + (dir / "geometry.toml").string() +
                           "' has " + key + " = " + is +
                           ": x would be laid over the network differently");
      };
      auto join = [](const std::vector<std::string>& v) {
        std::string s = "[";
        for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
        return s + "]";
      };
      if (g.merge_lanes != n.merge_lanes)
        differs("merge_lanes", join(n.merge_lanes), join(g.merge_lanes));
      if (g.traffic_lanes != n.traffic_lanes)
        differs("traffic_lanes", join(n.traffic_lanes), join(g.traffic_lanes));
      if (g.goal_lane != n.goal_lane) differs("goal_lane", n.goal_lane, g.goal_lane);
      if (g.goal_pos_m != n.goal_pos_m)
        differs("goal_pos_m", format::brief(n.goal_pos_m), format::brief(g.goal_pos_m));
      if (g.merge_target_lane != n.merge_target_lane)
        differs("merge_target_lane", n.merge_target_lane, g.merge_target_lane);
      // background traffic never reaches the bridge's lanes, so other route files change only the
      // view
      const NetworkInfo now = network_info(g);
      if (now.route_files != n.route_files || now.route_hashes != n.route_hashes) {
        spdlog::warn(
            "{}: the network's route files (SUMO-driven background traffic) differ from the "
            "capture's; "
            "the replayed vehicles are not affected, the background traffic in the view is",
            where);
      }
      return g;
    }
    if (!first) {
      first = g;
      first_hash = hash;
    }
  }
  if (first) {
    throw CaptureError(
        where + " does not match network '" + first->net_file.string() + "': the capture ran on '" +
        n.name + "/" + n.net_file + "' with fnv1a64 " + n.net_hash + ", this file has " +
        first_hash + " (the network changed since the capture; replay it on the network it ran on" +
        (override_dir.empty() ? ", e.g. with --network DIR)" : ")"));
  }
  std::string tried;
  for (const auto& d : candidates) tried += (tried.empty() ? "'" : ", '") + d.string() + "'";
  throw CaptureError(where + " ran on network '" + n.name + "', which is not found here (tried " +
                     tried + "); pass its folder with --network DIR");
}

ReplayReport replay_in_sumo(const Capture& c, const std::string& file, const SumoReplayOptions& o,
                            ReplayHooks* hooks) {
  namespace fs = std::filesystem;
  if (c.scenario.has_sumo_traffic()) {
    // SUMO's drivers take no commands, so there is nothing to re-apply, and on a network with
    // background traffic their episode starts from a SUMO state the capture does not hold
    throw CaptureError(file +
                       ": the episode has `sumo` traffic (SUMO's own drivers), which a replay "
                       "cannot command; replay is for episodes whose every vehicle was commanded");
  }
  const scenario::Geometry geometry = resolve_network(c, file, o.network_dir);

  // SUMO writes FCD as it runs and closes it with the session: write beside, publish after
  fs::path fcd_tmp;
  if (!o.fcd_output.empty()) {
    const fs::path dir =
        o.fcd_output.has_parent_path() ? o.fcd_output.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(dir, ec);
    fcd_tmp = dir / ("." + o.fcd_output.filename().string() + ".tmp" + std::to_string(::getpid()));
  }
  sumo::SessionOptions so;
  so.net_file = geometry.net_file;
  so.extra_args = scenario::sumo_options(geometry);  // the network's route files, as make_world
  so.seed = c.sumo_seed;
  so.step_length_s = c.limits.dt_s;
  so.gui = o.gui;
  so.gui_settings = o.gui_settings;
  so.fcd_output = fcd_tmp;
  // (sumo_args keeps a GUI command line even: libsumo 1.15 corrupts the heap otherwise)

  ReplayReport report;
  std::unique_ptr<sumo::SumoSession> session;
  try {
    session = std::make_unique<sumo::SumoSession>(so);
    sumo::Bridge bridge(*session, geometry, c.limits);
    report = replay_episode(c, bridge, hooks);
  } catch (...) {
    if (o.gui) (void)session.release();  // see below
    std::error_code ec;
    if (!fcd_tmp.empty()) fs::remove(fcd_tmp, ec);
    throw;
  }
  // SUMO 1.15's Simulation::close() of a sumo-gui session can hang for good: it stops FOX's event
  // loop and joins its thread, which may sit in select() with no event to wake it. So a GUI
  // session is left open, and the caller ends the process with std::_Exit. Its screenshots are
  // on disk by then: each is written before the step that renders it returns.
  if (o.gui) {
    (void)session.release();
  } else {
    session.reset();  // closes SUMO, which completes the FCD file
  }
  if (!fcd_tmp.empty()) {
    std::error_code ec;
    fs::rename(fcd_tmp, o.fcd_output, ec);
    if (ec) throw IoError("cannot write FCD file '" + o.fcd_output.string() + "': " + ec.message());
  }
  return report;
}

}  // namespace rampmerge::replay
