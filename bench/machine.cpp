#include "machine.hpp"

#include <fstream>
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

}  // namespace rampmerge::bench
