#pragma once
// Test helper: paths under the temporary folder that the test process removes when it exits
// normally, so a test run leaves nothing behind in /tmp. (A forked child that _Exit()s removes
// nothing: its parent owns the paths.)

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace rampmerge::testing {

class ScratchPaths {
 public:
  ScratchPaths() = default;
  ScratchPaths(const ScratchPaths&) = delete;
  ScratchPaths& operator=(const ScratchPaths&) = delete;
  ~ScratchPaths() {
    std::error_code ec;
    for (const auto& p : paths_) std::filesystem::remove_all(p, ec);
  }
  void add(const std::filesystem::path& p) { paths_.push_back(p); }

 private:
  std::vector<std::filesystem::path> paths_;
};

// temp_directory_path()/<prefix>_<pid>_<name>, removed first if it exists (a file or a folder,
// left for the caller to create) and again when the process exits.
inline std::filesystem::path scratch_path(const std::string& prefix, const std::string& name) {
  static ScratchPaths scratch;
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  (prefix + "_" + std::to_string(::getpid()) + "_" + name);
  std::error_code ec;
  std::filesystem::remove_all(p, ec);
  scratch.add(p);
  return p;
}

}  // namespace rampmerge::testing
