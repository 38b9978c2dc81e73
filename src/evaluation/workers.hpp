#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rampmerge::evaluation {

// Runs one child process per entry of `args`, each the running binary (/proc/self/exe) with
// those arguments, at the same time; parallel rollouts are processes, never threads (libsumo is
// one simulation per process). A child reports progress by writing one byte per finished unit
// to its stdout; `on_progress` gets the total over all children whenever that grows. The
// children inherit stderr and die with the parent. Call before this process starts SUMO.
// Throws: Error naming the worker and how it ended if one fails (the others are then stopped).
void run_workers(const std::vector<std::vector<std::string>>& args,
                 const std::function<void(int64_t)>& on_progress);

}  // namespace rampmerge::evaluation
