// libFuzzer harness: geometry.toml (scenario::load_geometry), in a scratch network folder that
// holds a network file and a route file for the input to name.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "scenario/geometry.hpp"

namespace {

const std::filesystem::path& folder() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    auto d = base / ("rampmerge_fuzz_geometry_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "taper.net.xml") << "<net/>\n";
    std::ofstream(d / "bg.rou.xml") << "<routes/>\n";
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rampmerge;
  const auto& dir = folder();
  {
    std::ofstream out(dir / "geometry.toml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    (void)scenario::load_geometry(dir);
  } catch (const NetworkError&) {
  }
  return 0;
}
