#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>

namespace rampmerge::replay {

// The FCD file that goes beside a capture: <dir>/<stem>.fcd.xml for <dir>/<stem>.capture.
std::filesystem::path fcd_path_for(const std::filesystem::path& capture);

// Writes SUMO's FCD output beside captures, in a helper process.
//
// Why a helper: the FCD must come from a SUMO that ran exactly that episode from its start, and the
// capturing process already holds its one libsumo simulation (one per process) for many episodes.
// The helper, `rampmerge replay - --fcd`, reads capture paths on its stdin, replays each in a
// fresh SUMO session started with --fcd-output (checking positions as any replay does), and
// writes <stem>.fcd.xml atomically. It starts once, on the first capture, and runs beside the
// command on the other core, so capturing costs one process start, not one per episode.
class FcdWriter {
 public:
  // `rampmerge_bin` empty: this process's own executable.
  explicit FcdWriter(std::filesystem::path rampmerge_bin);
  ~FcdWriter();

  FcdWriter(const FcdWriter&) = delete;
  FcdWriter& operator=(const FcdWriter&) = delete;

  // Queues one capture. Throws: IoError if the helper cannot be started or has died.
  void submit(const std::filesystem::path& capture);

  // Closes the queue and waits for the helper. Returns 0 if every FCD was written and every replay
  // matched its capture, else the helper's exit status (it names each failure on stderr).
  int finish();

 private:
  void start();

  std::filesystem::path bin_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int status_ = 0;
};

}  // namespace rampmerge::replay
