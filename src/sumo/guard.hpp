#pragma once

#include <string>
#include <string_view>

#include <libsumo/libsumo.h>

#include "core/error.hpp"

namespace rampmerge::sumo::detail {

// "libsumo Vehicle::moveTo (vehicle 'e3.1') failed at t=12.30 s: <what>"
std::string describe_failure(std::string_view call, std::string_view vehicle, const char* what);

// Runs one libsumo call and turns its exceptions into SumoError with the call, the vehicle and
// the simulation time. Only for sumo/ sources.
template <class F>
decltype(auto) guarded(std::string_view call, std::string_view vehicle, F&& f) {
  try {
    return f();
  } catch (const libsumo::TraCIException& e) {
    throw SumoError(describe_failure(call, vehicle, e.what()));
  } catch (const libsumo::FatalTraCIError& e) {
    throw SumoError(describe_failure(call, vehicle, e.what()));
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const Error*>(&e) != nullptr) throw;
    throw SumoError(describe_failure(call, vehicle, e.what()));
  }
}

}  // namespace rampmerge::sumo::detail
