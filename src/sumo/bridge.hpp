#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/kinematics.hpp"
#include "scenario/geometry.hpp"
#include "scenario/scenario.hpp"
#include "scenario/snapshot.hpp"
#include "sumo/session.hpp"

namespace rampmerge::sumo {

// A collision as SUMO itself reported it, mapped to the episode's slots.
struct SumoCollision {
  int collider_slot = -1;  // the follower, in SUMO's terms
  int victim_slot = -1;
  std::string type;  // "collision", ...
  std::string lane;

  bool operator==(const SumoCollision&) const = default;
};

// The bridge between the project's plain structs and SUMO: it places vehicles, applies speed
// commands, moves merging vehicles into the traffic lane, and reads every vehicle back into a
// TrafficSnapshot. It validates every command before it reaches SUMO (the Debian build aborts
// on some bad calls) and owns the x coordinate laid over the network.
class Bridge {
 public:
  // Builds the layout from the network SUMO has loaded and checks geometry.toml against it:
  // lanes exist, paths connect, the goal line fits its lane, the target lane is next to the goal
  // lane with the same length, and SUMO was started with the network's route files (if any).
  // x is laid from the goal line outwards: the goal lane starts at exactly -goal_pos_m.
  // Throws: NetworkError naming the file and what does not fit.
  // With SUMO's drivers in the session (SessionOptions::driver_car_follow_model) on a network
  // with SUMO-driven background traffic, it also saves SUMO's state as it is now (the background
  // just entering at the network's upstream end), from which every episode with `sumo` traffic
  // starts (begin_episode).
  Bridge(SumoSession& session, const scenario::Geometry& geometry, const Limits& limits);
  ~Bridge();

  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  const scenario::Layout& layout() const { return layout_; }
  const scenario::Geometry& geometry() const { return geometry_; }
  SumoSession& session() { return session_; }

  // Removes the previous episode's vehicles, runs one empty step (SUMO_NOTES: removing and
  // re-adding in one step aborts), and starts a fresh id prefix. Never reloads the network.
  // `sumo_traffic`: the episode has SUMO-driven traffic; on a network with background traffic
  // SUMO then goes back to the state saved at construction instead, so that what SUMO's drivers
  // meet in the other lanes depends on nothing that ran before (docs/model.md §4).
  void begin_episode(bool sumo_traffic = false);

  // Places a vehicle at once, front bumper at spec.x_m, under bridge control: speed mode 0 and
  // lane-change mode 0, so SUMO neither prevents collisions nor changes lanes on its own. A
  // traffic vehicle of policy `sumo` is SUMO's instead: the drivers' vehicle type, SUMO's default
  // speed and lane-change modes, and its start speed as its desired speed; it takes no command.
  // Throws: SumoError if the slot is taken, x lies off its path, or a `sumo` vehicle is asked
  // for in a session started without SUMO's drivers.
  void insert(int slot, const scenario::VehicleSpec& spec);

  // Commands the speed the vehicle reaches at the end of the coming step.
  // Throws: SumoError if the vehicle is absent, driven by SUMO, or the speed is negative or not
  // finite.
  void command_speed(int slot, double speed_mps);

  // Moves a merge vehicle on the ramp into the traffic lane in the coming step.
  void request_merge(int slot);

  // Advances SUMO by one step and reads every vehicle into `out.vehicles`.
  // Throws: SumoError if SUMO fails or leaves a vehicle where the bridge did not put it.
  void step(scenario::TrafficSnapshot& out);

  // Reads every vehicle into `out.vehicles` without stepping.
  void read(scenario::TrafficSnapshot& out);

  // Reads one present vehicle. Throws: SumoError if it is absent.
  scenario::VehicleState read_one(int slot);

  // The collisions SUMO reported in the last step.
  std::vector<SumoCollision> sumo_collisions() const;

  // The SUMO id of a slot in the current episode ("e12.3").
  const std::string& vehicle_id(int slot) const;

  // Whether the slot's vehicle is in the simulation.
  bool present(int slot) const {
    return slot >= 0 && slot < int(slots_.size()) && slots_[slot].present;
  }

  // Episodes begun so far.
  uint64_t episodes() const { return episode_; }

  // The environment variable of the fault tests' hook: "E:S:SLOT" makes the bridge remove that
  // slot's vehicle from SUMO behind its own back after step S of its episode E (docs/testing.md,
  // reliability), as a SUMO that drops a vehicle would.
  static constexpr const char* kVanishHookVariable = "RAMPMERGE_TEST_VANISH";

 private:
  struct Slot {
    std::string id;
    scenario::Role role = scenario::Role::kTraffic;
    double length_m = 5.0;
    bool present = false;
    bool merge_requested = false;
    bool on_traffic = false;
    bool sumo_driven = false;  // policy `sumo`: SUMO's drivers, no commands
    double last_x_m = 0.0;     // where the bridge last saw it
  };
  struct LaneRef {
    bool traffic = false;
    double x_start_m = 0.0;
  };

  void build_layout();
  std::vector<scenario::LaneSpan> walk(const std::vector<std::string>& lanes, bool traffic,
                                       const char* key) const;
  int slot_of(const std::string& id) const;
  scenario::VehicleState read_slot(int slot);
  [[noreturn]] void refuse(const std::string& call, int slot, const std::string& why) const;

  SumoSession& session_;
  scenario::Geometry geometry_;
  Limits limits_;
  scenario::Layout layout_;
  std::unordered_map<std::string, LaneRef> lanes_;
  std::unordered_map<std::string, double> edge_x_;  // x of each path edge's start (any lane)
  std::string merge_route_;
  std::string traffic_route_;
  std::string vtype_;
  std::string merge_vtype_;   // vtype_, or its copy with SUMO's SSM device (SsmOptions)
  std::string driver_vtype_;  // SUMO's drivers (SessionOptions::driver_car_follow_model), or ""
  std::filesystem::path state_file_;  // the state `sumo` episodes start from, or "" (no background)
  uint64_t episode_ = 0;
  int episode_step_ = 0;
  struct Vanish {
    uint64_t episode = 0;
    int step = -1;
    int slot = -1;
  } vanish_;  // the fault tests' hook; step -1: off
  std::string prefix_;
  std::vector<Slot> slots_;
  std::vector<int> present_slots_;  // sorted
};

}  // namespace rampmerge::sumo
