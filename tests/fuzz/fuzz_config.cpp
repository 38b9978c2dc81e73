// libFuzzer harness: the TOML config, parsed and validated (config::parse_config). A config
// that parses must write back (to_toml) as text that parses to the same config.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "config/config.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rampmerge;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  config::Config c;
  try {
    c = config::parse_config(text, "fuzz.toml", RAMPMERGE_SOURCE_DIR "/configs");
  } catch (const ConfigError&) {
    return 0;  // refused with a message: what a bad config should get
  }
  // round trip: what parses writes back as the same config
  const config::Config again = config::parse_config(config::to_toml(c), "again.toml", "/");
  if (!(again == c)) std::abort();
  return 0;
}
