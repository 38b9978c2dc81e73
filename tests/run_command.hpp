#pragma once
// Test helper: runs the rampmerge binary (RAMPMERGE_BIN, set by CTest) and captures its output.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rampmerge::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string rampmerge_bin() {
  const char* bin = std::getenv("RAMPMERGE_BIN");
  return bin ? bin : RAMPMERGE_BINARY_DIR "/rampmerge";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `rampmerge <args>` from the source folder.
inline CommandResult run_rampmerge(const std::string& args) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path base = fs::temp_directory_path() / ("rampmerge_cmd_" + std::to_string(::getpid()) +
                                                     "_" + std::to_string(counter++));
  const std::string cmd = "cd '" RAMPMERGE_SOURCE_DIR "' && '" + rampmerge_bin() + "' " + args +
                          " >'" + base.string() + ".out' 2>'" + base.string() + ".err'";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base.string() + ".out");
  r.err = slurp(base.string() + ".err");
  fs::remove(base.string() + ".out");
  fs::remove(base.string() + ".err");
  return r;
}

}  // namespace rampmerge::testing
