// Corruption sweep (issue 16 item 2): a real checkpoint and a real capture, cut at every 1/1000 of
// their length and with 1,000 seeded single-bit flips. In process, every variant is refused with
// a message naming the file and what it was reading (none loads, none with other contents); the
// real binary refuses every 20th with exit status 1 and that message, or every one with
// RAMPMERGE_FAULT_BINARY_EVERY=1 (the full run of docs/testing.md: 0.35 s of library loading a
// run makes 4,000 runs too slow for the suite).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "core/error.hpp"
#include "fault_util.hpp"
#include "replay/capture.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::fault_path;
using testing::read_bytes;
using testing::run_rampmerge;
using testing::write_bytes;

constexpr int kVariants = 1000;

// Every how many variants the real binary is run too.
int binary_every() {
  const char* e = std::getenv("RAMPMERGE_FAULT_BINARY_EVERY");
  return e && std::atoi(e) > 0 ? std::atoi(e) : 20;
}

// A real checkpoint: a short training run's resume.ckpt.
std::string real_checkpoint(const fs::path& config) {
  const fs::path run = fault_path("run");
  const auto r = run_rampmerge("train --config " + config.string() + " --out " + run.string() +
                               " --episodes 3 --checkpoint-every 3");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_bytes(run / "resume.ckpt");
}

// A real capture: one simulated episode.
std::string real_capture(const fs::path& config) {
  const fs::path dir = fault_path("captures");
  const auto r = run_rampmerge("simulate --config " + config.string() +
                               " --episodes 1 --no-fcd --capture " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == replay::kCaptureExtension) return read_bytes(e.path());
  }
  ADD_FAILURE() << "no capture in " << dir;
  return {};
}

// The variants: cut at k/1000 of the length, k = 0..999, or one seeded bit flipped.
std::vector<std::string> truncations(const std::string& bytes) {
  std::vector<std::string> out;
  for (int k = 0; k < kVariants; ++k) out.push_back(bytes.substr(0, bytes.size() * k / kVariants));
  return out;
}

std::vector<std::string> bit_flips(const std::string& bytes, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> bit(0, bytes.size() * 8 - 1);
  std::vector<std::string> out;
  for (int k = 0; k < kVariants; ++k) {
    const size_t b = bit(rng);
    std::string v = bytes;
    v[b / 8] = static_cast<char>(static_cast<unsigned char>(v[b / 8]) ^ (1U << (b % 8)));
    out.push_back(std::move(v));
  }
  return out;
}

// What the message says it was reading, for a checkpoint.
const std::vector<std::string> kCheckpointWhat = {
    "bad magic", "truncated", "wrong size", "unsupported format version", "checksum mismatch"};
const std::vector<std::string> kCaptureWhat = {
    "is empty",     "is truncated", "is not a rampmerge capture", "format version", "is damaged",
    "is corrupted", "is malformed"};

bool says_what(const std::string& err, const std::vector<std::string>& whats) {
  return std::any_of(whats.begin(), whats.end(),
                     [&](const std::string& w) { return err.find(w) != std::string::npos; });
}

// In process: a checkpoint variant either throws CheckpointError naming it, or reads back as
// the very same sections (and both networks restore).
bool expect_checkpoint_refused_in_process(const fs::path& file, const std::string& original) {
  try {
    const auto read = agent::CheckpointFile::read(file);
    auto merge = read.section("merge_agent");  // what `test --ego checkpoint:` reads
    (void)agent::DdpgAgent::restore(merge);
    const auto good = agent::CheckpointFile::parse(original, "original");
    EXPECT_EQ(read.section_names(), good.section_names()) << file;
    for (const auto& name : read.section_names()) {
      auto a = read.section(name), b = good.section(name);
      EXPECT_EQ(a.remaining(), b.remaining()) << name;
    }
    ADD_FAILURE() << file << " loaded: a corrupted checkpoint must be refused";
  } catch (const CheckpointError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, ::testing::HasSubstr("checkpoint '" + file.string() + "'"));
    EXPECT_TRUE(says_what(what, kCheckpointWhat)) << what;
    return what.find("checkpoint '" + file.string() + "'") != std::string::npos &&
           says_what(what, kCheckpointWhat);
  }
  return false;
}

bool expect_capture_refused_in_process(const fs::path& file, const replay::Capture& original) {
  try {
    const replay::Capture c = replay::load_capture(file);
    EXPECT_EQ(c, original) << file << " loaded with other contents";
    ADD_FAILURE() << file << " loaded: a corrupted capture must be refused";
  } catch (const CaptureError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, ::testing::HasSubstr("capture '" + file.string() + "'"));
    EXPECT_TRUE(says_what(what, kCaptureWhat)) << what;
    return what.find("capture '" + file.string() + "'") != std::string::npos &&
           says_what(what, kCaptureWhat);
  }
  return false;
}

void sweep_checkpoint(const std::vector<std::string>& variants, const std::string& original,
                      const fs::path& config) {
  ASSERT_EQ(variants.size(), size_t(kVariants));
  const fs::path out = fault_path("test_out");
  // the original loads and is tested
  const fs::path good = fault_path("good.ckpt");
  write_bytes(good, original);
  const auto ok = run_rampmerge("test --config " + config.string() +
                                " --ego checkpoint:" + good.string() + " --out " + out.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  int refused = 0, runs = 0, binary_refused = 0;
  for (size_t i = 0; i < variants.size(); ++i) {
    SCOPED_TRACE("variant " + std::to_string(i) + " of " + std::to_string(original.size()) +
                 " bytes, " + std::to_string(variants[i].size()) + " kept");
    const fs::path v = fault_path("variant.ckpt");
    write_bytes(v, variants[i]);
    refused += expect_checkpoint_refused_in_process(v, original);
    if (int(i) % binary_every() != 0) continue;
    ++runs;
    const auto r = run_rampmerge("test --config " + config.string() +
                                 " --ego checkpoint:" + v.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("checkpoint '" + v.string() + "'")) << r.err;
    EXPECT_TRUE(says_what(r.err, kCheckpointWhat)) << r.err;
    EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("internal error"))) << r.err;
    binary_refused += r.exit_code == 1 && says_what(r.err, kCheckpointWhat);
  }
  EXPECT_EQ(refused, kVariants);
  EXPECT_EQ(binary_refused, runs);
  std::printf("checkpoint variants refused: %d/%d in process, %d/%d by the binary\n", refused,
              kVariants, binary_refused, runs);
}

void sweep_capture(const std::vector<std::string>& variants, const std::string& original) {
  ASSERT_EQ(variants.size(), size_t(kVariants));
  const fs::path good = fault_path("good.capture");
  write_bytes(good, original);
  const replay::Capture parsed = replay::load_capture(good);
  const auto ok = run_rampmerge("replay " + good.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  int refused = 0, runs = 0, binary_refused = 0;
  for (size_t i = 0; i < variants.size(); ++i) {
    SCOPED_TRACE("variant " + std::to_string(i) + " of " + std::to_string(original.size()) +
                 " bytes, " + std::to_string(variants[i].size()) + " kept");
    const fs::path v = fault_path("variant.capture");
    write_bytes(v, variants[i]);
    refused += expect_capture_refused_in_process(v, parsed);
    if (int(i) % binary_every() != 0) continue;
    ++runs;
    const auto r = run_rampmerge("replay " + v.string());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("capture '" + v.string() + "'")) << r.err;
    EXPECT_TRUE(says_what(r.err, kCaptureWhat)) << r.err;
    EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("internal error"))) << r.err;
    binary_refused += r.exit_code == 1 && says_what(r.err, kCaptureWhat);
  }
  EXPECT_EQ(refused, kVariants);
  EXPECT_EQ(binary_refused, runs);
  std::printf("capture variants refused: %d/%d in process, %d/%d by the binary\n", refused,
              kVariants, binary_refused, runs);
}

TEST(CorruptionSweep, CheckpointCutAtEveryThousandth) {
  const fs::path config = testing::quick_fault_config();
  const std::string ckpt = real_checkpoint(config);
  ASSERT_GT(ckpt.size(), size_t(kVariants));
  sweep_checkpoint(truncations(ckpt), ckpt, config);
}

TEST(CorruptionSweep, CheckpointWithOneFlippedBit) {
  const fs::path config = testing::quick_fault_config();
  const std::string ckpt = real_checkpoint(config);
  ASSERT_GT(ckpt.size(), size_t(kVariants));
  sweep_checkpoint(bit_flips(ckpt, 16), ckpt, config);
}

TEST(CorruptionSweep, CaptureCutAtEveryThousandth) {
  const std::string cap = real_capture(testing::quick_fault_config());
  ASSERT_GT(cap.size(), size_t(kVariants));
  sweep_capture(truncations(cap), cap);
}

TEST(CorruptionSweep, CaptureWithOneFlippedBit) {
  const std::string cap = real_capture(testing::quick_fault_config());
  ASSERT_GT(cap.size(), size_t(kVariants));
  sweep_capture(bit_flips(cap, 16), cap);
}

}  // namespace
}  // namespace rampmerge
