#include "sumo/session.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include "core/atomic_file.hpp"
#include "core/format.hpp"

#include "sumo/guard.hpp"

namespace rampmerge::sumo {
namespace {

// libsumo holds one simulation per process; this flag makes that rule explicit.
std::atomic<bool> g_session_live{false};

// The additional file that defines SUMO's drivers' vehicle type, one per process (a process holds
// at most one session); it lives only while SUMO loads it.
std::filesystem::path drivers_file() {
  return std::filesystem::temp_directory_path() /
         ("rampmerge_drivers_" + std::to_string(::getpid()) + ".add.xml");
}

// Its text: the model, and for Krauss no driver imperfection (sigma 0), so that SUMO's drivers
// are deterministic and an episode depends on its seed alone (docs/model.md §4).
std::string drivers_xml(const std::string& model) {
  return std::string("<additional>\n    <vType id=\"") + kDriverVehicleType +
         "\" carFollowModel=\"" + model + "\"" + (model == "Krauss" ? " sigma=\"0\"" : "") +
         "/>\n</additional>\n";
}

}  // namespace

namespace detail {

std::string describe_failure(std::string_view call, std::string_view vehicle, const char* what) {
  std::string msg = "libsumo " + std::string(call);
  if (!vehicle.empty()) msg += " (vehicle '" + std::string(vehicle) + "')";
  try {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", libsumo::Simulation::getTime());
    msg += " failed at t=" + std::string(buf) + " s";
  } catch (...) {
    msg += " failed";
  }
  return msg + ": " + what;
}

}  // namespace detail

std::vector<std::string> sumo_args(const SessionOptions& o) {
  std::vector<std::string> a = {
      o.gui ? "sumo-gui" : "sumo",
      "--net-file",
      o.net_file.string(),
      "--step-length",
      format::number(o.step_length_s),
      "--seed",
      std::to_string(o.seed % 2147483647),
      "--step-method.ballistic",
      "true",
      "--no-step-log",
      "true",
      "--no-warnings",
      "true",
      "--duration-log.disable",
      "true",
      "--collision.action",
      "warn",
      "--collision.check-junctions",
      "true",
      "--collision.mingap-factor",
      "0",
      "--time-to-teleport",
      "-1",
  };
  if (!o.fcd_output.empty()) {
    a.insert(a.end(), {"--fcd-output", o.fcd_output.string(), "--fcd-output.acceleration", "true"});
  }
  if (!o.ssm.file.empty()) {
    // the device itself is given to the merge vehicles only, through their vehicle type (Bridge)
    a.insert(a.end(), {"--device.ssm.file", o.ssm.file.string(), "--device.ssm.measures",
                       "TTC DRAC PET", "--device.ssm.thresholds",
                       format::number(o.ssm.ttc_s) + " " + format::number(o.ssm.drac_mps2) + " " +
                           format::number(o.ssm.pet_s),
                       "--device.ssm.range", format::number(o.ssm.range_m)});
  }
  if (!o.driver_car_follow_model.empty()) {
    a.insert(a.end(), {"--additional-files", drivers_file().string()});
  }
  if (o.gui) {
    a.insert(a.end(), {"--start", "true", "--quit-on-end", "true"});
    if (!o.gui_settings.empty())
      a.insert(a.end(), {"--gui-settings-file", o.gui_settings.string()});
  }
  a.insert(a.end(), o.extra_args.begin(), o.extra_args.end());
  // libsumo 1.15's GUI::start copies the arguments with no room for a terminator and FOX writes
  // one past the end: with an odd count that corrupts the heap. Keep the count even.
  if (o.gui && a.size() % 2 == 1) a.push_back("--verbose=false");
  return a;
}

SumoSession::SumoSession(const SessionOptions& options) : options_(options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.net_file, ec)) {
    throw SumoError("SUMO network file '" + options.net_file.string() + "' does not exist");
  }
  if (!options.gui_settings.empty() &&
      !std::filesystem::is_regular_file(options.gui_settings, ec)) {
    throw SumoError("sumo-gui settings file '" + options.gui_settings.string() +
                    "' does not exist");
  }
  if (g_session_live.exchange(true)) {
    throw SumoError(
        "a SUMO session is already live in this process (libsumo runs one simulation per "
        "process; use one process per simulation)");
  }
  // netconvert and sumo warn without SUMO_HOME; Debian installs SUMO here
  ::setenv("SUMO_HOME", "/usr/share/sumo", 0);
  args_ = sumo_args(options);
  const bool drivers = !options.driver_car_follow_model.empty();
  try {
    if (drivers) write_file_atomic(drivers_file(), drivers_xml(options.driver_car_follow_model));
    detail::guarded("Simulation::start", "", [&] { libsumo::Simulation::start(args_); });
  } catch (...) {
    if (drivers) std::filesystem::remove(drivers_file(), ec);
    g_session_live = false;
    throw;
  }
  if (drivers) std::filesystem::remove(drivers_file(), ec);  // SUMO has read it
}

SumoSession::~SumoSession() {
  try {
    libsumo::Simulation::close();
  } catch (...) {
    // closing must not throw; SUMO has already reported what went wrong
  }
  g_session_live = false;
}

double SumoSession::time_s() const { return libsumo::Simulation::getTime(); }

void SumoSession::step() {
  detail::guarded("Simulation::step", "", [] { libsumo::Simulation::step(); });
}

std::string SumoSession::version() {
  try {
    return libsumo::Simulation::getVersion().second;
  } catch (...) {
    return "unknown";
  }
}

}  // namespace rampmerge::sumo
