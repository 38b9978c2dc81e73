#pragma once
// Test helper: a real SUMO world on any geometry folder, started with the network's own SUMO
// inputs (its route files), exactly as the commands start theirs.

#include "geometry/geometry_util.hpp"
#include "sumo_world.hpp"

namespace rampmerge::testing {

using GeometryWorld = SumoWorld;

}  // namespace rampmerge::testing
