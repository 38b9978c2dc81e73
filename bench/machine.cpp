#include "machine.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace rampmerge::bench {

std::string machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, g++ " +
         __VERSION__;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string load_average() {
  const std::string s = slurp("/proc/loadavg");
  return s.empty() ? "?" : s.substr(0, s.find(' '));
}

double time_rampmerge_test(const std::string& default_bin, const std::string& source_dir,
                           const std::string& args, const std::filesystem::path& out,
                           const char* bench) {
  const char* env_bin = std::getenv("RAMPMERGE_BIN");
  const std::string bin = env_bin ? env_bin : default_bin;
  std::filesystem::remove_all(out);
  const std::string err = out.string() + ".err";
  const std::string cmd = "cd '" + source_dir + "' && '" + bin + "' test " + args + " --out '" +
                          out.string() + "' >/dev/null 2>'" + err + "'";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "%s: '%s' failed:\n%s\n", bench, cmd.c_str(), slurp(err).c_str());
    std::exit(1);
  }
  return s;
}

}  // namespace rampmerge::bench
