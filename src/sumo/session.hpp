#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rampmerge::sumo {

// SUMO's SSM device (surrogate safety measures) on the merge vehicles: TTC, DRAC and PET of every
// conflict, written to `file` as SUMO closes (sumo/ssm.hpp reads it). Empty file: off.
struct SsmOptions {
  std::filesystem::path file;
  double ttc_s = 3.0;  // conflict thresholds (SUMO's defaults)
  double drac_mps2 = 3.0;
  double pet_s = 2.0;
  double range_m = 50.0;  // how far the device looks for foes
};

// How to start SUMO.
struct SessionOptions {
  std::filesystem::path net_file;
  uint64_t seed = 1;
  double step_length_s = 0.1;
  bool gui = false;                    // sumo-gui in-process (needs a display, e.g. Xvfb)
  std::filesystem::path fcd_output;    // SUMO's own trajectory output (empty: none)
  std::filesystem::path gui_settings;  // sumo-gui view settings file (empty: default)
  SsmOptions ssm;                      // SUMO's SSM device on the merge vehicles (Bridge)
  // SUMO's own drivers for `sumo` traffic: the car-following model of their vehicle type,
  // spelled as SUMO's carFollowModel ("Krauss", "IDM"); empty: none (the default)
  std::string driver_car_follow_model;
  std::vector<std::string> extra_args;  // passed on verbatim, after the project's options
};

// The one live SUMO simulation of this process (RAII over libsumo). libsumo is a process-wide
// singleton, so a second live session throws; parallel work means processes. It cannot be
// copied or moved. Every libsumo call of the project goes through sumo/ and this session.
class SumoSession {
 public:
  // Checks the files first (libsumo reports a missing file only as "Process Error"), then starts.
  // Throws: SumoError if another session is live, a file is missing or SUMO refuses to start.
  explicit SumoSession(const SessionOptions& options);
  ~SumoSession();

  SumoSession(const SumoSession&) = delete;
  SumoSession& operator=(const SumoSession&) = delete;
  SumoSession(SumoSession&&) = delete;
  SumoSession& operator=(SumoSession&&) = delete;

  // The command line SUMO was started with.
  const std::vector<std::string>& args() const { return args_; }
  const SessionOptions& options() const { return options_; }

  // Simulation time in seconds.
  double time_s() const;

  // One simulation step. Throws: SumoError.
  void step();

  // SUMO's version string, e.g. "SUMO v1_15_0".
  static std::string version();

 private:
  SessionOptions options_;
  std::vector<std::string> args_;
};

// The project's fixed SUMO options (SUMO_NOTES.md) for `options`, starting with the binary name.
std::vector<std::string> sumo_args(const SessionOptions& options);

// The vehicle type of SUMO's own drivers (`sumo` traffic), which a session started with
// SessionOptions::driver_car_follow_model defines: a car-following model can only be chosen
// when a type is loaded (libsumo 1.15 has no setter for it), so the session writes the type to a
// file of its own and loads it as an additional file.
inline constexpr const char* kDriverVehicleType = "rampmerge.driver";

}  // namespace rampmerge::sumo
