#pragma once
// Helpers of the fault tests: a quick config, and real files made by the real binary.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "run_command.hpp"
#include "scratch.hpp"

namespace rampmerge::testing {

inline std::filesystem::path fault_path(const std::string& name) {
  return scratch_path("rampmerge_fault", name);
}

// A three-vehicle config that trains in seconds (no checkpoint scoring) and whose standard test
// is one cell of constant traffic, so that a checkpoint that loads is tested at once.
inline std::filesystem::path quick_fault_config(const std::string& extra = "") {
  const std::filesystem::path p = fault_path("config.toml");
  std::ofstream(p)
      << "seed = 5\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" RAMPMERGE_SOURCE_DIR
         "/sumo_networks/taper\"\n"
         "[test]\nramp_lengths_m = [50]\ndifferentials_m = [0]\ngaps_m = [25]\n"
         "traffic_policies = [\"constant\"]\n"
         "[train]\nprogress_interval_s = 0.0\neval_grid_fraction = 0.0\n"
         "finalists = 0\nkeep_checkpoints = 0\n"
      << extra;
  return p;
}

// Writes bytes to a file (not atomically: the tests make broken files on purpose).
inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs `<prefix> rampmerge <args>` from the source folder, e.g. prefix "prlimit --fsize=100".
// Its stdout and stderr go through pipes, so that a file-size limit in the prefix cannot cut
// what it says.
inline CommandResult run_rampmerge_under(const std::string& prefix, const std::string& args) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const std::string base =
      (fs::temp_directory_path() /
       ("rampmerge_fault_cmd_" + std::to_string(::getpid()) + "_" + std::to_string(counter++)))
          .string();
  std::ofstream(base + ".sh") << "cd '" RAMPMERGE_SOURCE_DIR "' || exit 99\n"
                              << "( " << prefix << " '" << rampmerge_bin() << "' " << args
                              << " | cat >'" << base
                              << ".out'; exit ${PIPESTATUS[0]} ) 2>&1 | cat >'" << base
                              << ".err'\nexit ${PIPESTATUS[0]}\n";
  const int status = std::system(("bash '" + base + ".sh'").c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  for (const char* ext : {".sh", ".out", ".err"}) fs::remove(base + ext);
  return r;
}

// The files under `dir` (relative paths), recursively, sorted.
inline std::vector<std::string> files_under(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file()) out.push_back(std::filesystem::relative(e.path(), dir).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Temp files write_file_atomic left behind (".<name>.tmpXXXXXX"), which there must never be.
inline std::vector<std::string> temp_files_under(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& f : files_under(dir)) {
    if (std::filesystem::path(f).filename().string().find(".tmp") != std::string::npos)
      out.push_back(f);
  }
  return out;
}

}  // namespace rampmerge::testing
