// libFuzzer harness: the checkpoint reader. Each input is read twice: as it is
// (CheckpointFile::parse), and with its size field and CRC-32 made right, so that the fuzzer
// gets past the checksum into the section table and the agent sections (DdpgAgent::restore),
// which a file that is corrupted on purpose, not by accident, reaches.
#include <cstddef>
#include <cstdint>
#include <string>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "core/error.hpp"

namespace {

using rampmerge::agent::BinaryWriter;
using rampmerge::agent::CheckpointFile;

void read_all(std::string bytes) {
  try {
    const CheckpointFile f = CheckpointFile::parse(std::move(bytes), "checkpoint 'fuzz.ckpt'");
    for (const std::string& name : f.section_names()) {
      if (name == "trainer") continue;  // read by Trainer::load, against the run's config
      auto r = f.section(name);
      (void)rampmerge::agent::DdpgAgent::restore(r);
    }
  } catch (const rampmerge::CheckpointError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read_all(bytes);
  // the same bytes with the declared size and the checksum that make them pass
  constexpr size_t kHeader = CheckpointFile::kMagic.size() + 4 + 4 + 8;
  if (bytes.size() < kHeader + 4) return 0;
  std::string fixed = bytes.substr(0, bytes.size() - 4);
  BinaryWriter size_field;
  size_field.write_u64(bytes.size());
  fixed.replace(CheckpointFile::kMagic.size() + 8, 8, size_field.bytes());
  BinaryWriter crc;
  crc.write_u32(rampmerge::agent::crc32(fixed));
  read_all(fixed + crc.bytes());
  return 0;
}
