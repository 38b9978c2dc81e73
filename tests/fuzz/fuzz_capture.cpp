// libFuzzer harness: the capture reader (replay::parse_capture). Each input is read as it is,
// and with a correct end record appended (line and byte count, FNV-1a), so that the fuzzer gets
// past the checksum into the header and step lines. A capture that parses must serialise back
// to a capture that parses to the same contents.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "replay/capture.hpp"

namespace {

void read_one(const std::string& text) {
  using namespace rampmerge;
  replay::Capture c;
  try {
    c = replay::parse_capture(text, "fuzz.capture");
  } catch (const CaptureError&) {
    return;
  }
  const replay::Capture again = replay::parse_capture(replay::serialize(c), "again.capture");
  if (!(again == c)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  read_one(text);
  // the input as the body of a capture, with the end record it needs
  if (text.empty() || text.back() != '\n') return 0;
  const size_t lines = size_t(std::count(text.begin(), text.end(), '\n'));
  read_one(text + "{\"end\":\"rampmerge-capture\",\"lines\":" + std::to_string(lines) +
           ",\"bytes\":" + std::to_string(text.size()) + ",\"fnv1a64\":\"" +
           rampmerge::replay::fnv1a64_hex(text) + "\"}\n");
  return 0;
}
