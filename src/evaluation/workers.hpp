#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/eval_table.hpp"

namespace rampmerge::evaluation {

// Runs one child process per entry of `args`, each the running binary (/proc/self/exe) with
// those arguments, at the same time; parallel rollouts are processes, never threads (libsumo is
// one simulation per process). A child reports progress by writing one byte per finished unit
// to its stdout; `on_progress` gets the total over all children whenever that grows. The
// children inherit stderr and die with the parent. Call before this process starts SUMO.
// Throws: Error naming the worker and how it ended if one fails (the others are then stopped).
void run_workers(const std::vector<std::vector<std::string>>& args,
                 const std::function<void(int64_t)>& on_progress);

// Runs the running binary once per entry of `args`, at most `parallel` at a time, each child's
// stdout and stderr appended to its entry of `logs`; `on_start(i)` as each starts and
// `on_done(i, ok)` as it ends. Children
// are plain processes (never MPI ranks) and die with this one. Returns how many failed.
// Throws: Error if a child cannot be started.
int run_jobs(const std::vector<std::vector<std::string>>& args,
             const std::vector<std::filesystem::path>& logs, int parallel,
             const std::function<void(size_t)>& on_start,
             const std::function<void(size_t, bool)>& on_done);

// One child process (the running binary with `args`) that works beside this one and reads
// lines from its stdin: the training run's checkpoint scorer. It inherits stdout and stderr and
// dies with this process. Not copyable.
class BackgroundWorker {
 public:
  // Starts the child. Throws: Error if it cannot.
  explicit BackgroundWorker(const std::vector<std::string>& args, std::string what);
  BackgroundWorker(const BackgroundWorker&) = delete;
  BackgroundWorker& operator=(const BackgroundWorker&) = delete;
  // Stops the child (SIGTERM) unless finish() returned.
  ~BackgroundWorker();

  // Sends one line. Throws: Error naming the worker and how it ended if it has stopped.
  void send(const std::string& line);
  // Closes the child's stdin and waits for it to exit. Throws: Error unless it exited with 0.
  void finish();

 private:
  [[noreturn]] void failed(int status);

  std::string what_;
  int pid_ = -1;
  int fd_ = -1;  // our end of its stdin
};

// A standard test run in worker processes: `rampmerge test --config FILE --ego EGO [...]` in its
// hidden --shard mode, one SUMO per worker; the shard files go to `scratch_dir` and are removed.
struct WorkerTest {
  std::filesystem::path config_file;
  std::string ego;  // an EgoSpec text
  std::optional<std::filesystem::path> traffic_checkpoint;
  std::vector<std::string> extra_args;  // e.g. --capture DIR
  std::filesystem::path scratch_dir;
};

// Runs `test` split over `jobs` workers and returns their results, one per worker. Progress: the
// cells finished so far. Call before this process starts SUMO. Throws: Error, IoError.
std::vector<ShardResults> run_test_workers(const WorkerTest& test, int jobs,
                                           const std::function<void(int64_t)>& on_progress);

}  // namespace rampmerge::evaluation
