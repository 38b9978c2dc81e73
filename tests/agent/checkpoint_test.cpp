#include "agent/checkpoint.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace rampmerge::agent {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the system temp folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("rampmerge_ckpt_test_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

// Expects f() to throw CheckpointError whose message contains every given part.
template <class F>
void expect_refused(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no CheckpointError";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts)
      EXPECT_THAT(msg, ::testing::HasSubstr(p)) << "'" << p << "' not in: " << msg;
  }
}

CheckpointFile small_file() {
  CheckpointFile f;
  BinaryWriter a;
  a.write_u32(7);
  a.write_string("hello");
  f.add_section("alpha", std::move(a));
  BinaryWriter b;
  b.write_f64(3.5);
  f.add_section("beta", std::move(b));
  return f;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926U);
  EXPECT_EQ(crc32(""), 0U);
  // incremental use continues the same checksum
  EXPECT_EQ(crc32("6789", crc32("12345")), 0xCBF43926U);
}

TEST(BinaryWriterReader, RoundTripEveryType) {
  BinaryWriter w;
  w.write_u8(250);
  w.write_u32(0xDEADBEEF);
  w.write_u64(1ULL << 60);
  w.write_i32(-7);
  w.write_i64(-(1LL << 50));
  w.write_f32(-1.25f);
  w.write_f64(0.1);
  w.write_bool(true);
  w.write_string(std::string_view("ramp\0merge", 10));
  const std::vector<float> arr{1.0f, -2.0f, 3.5f};
  w.write_array(std::span<const float>(arr));
  Rng rng(12345);
  rng();
  w.write_rng(rng);

  BinaryReader r(w.bytes(), "test");
  EXPECT_EQ(r.read_u8("a"), 250);
  EXPECT_EQ(r.read_u32("b"), 0xDEADBEEFU);
  EXPECT_EQ(r.read_u64("c"), 1ULL << 60);
  EXPECT_EQ(r.read_i32("d"), -7);
  EXPECT_EQ(r.read_i64("e"), -(1LL << 50));
  EXPECT_EQ(r.read_f32("f"), -1.25f);
  EXPECT_EQ(r.read_f64("g"), 0.1);
  EXPECT_TRUE(r.read_bool("h"));
  EXPECT_EQ(r.read_string("i"), std::string("ramp\0merge", 10));
  std::vector<float> back(3);
  r.read_array(std::span<float>(back), "j");
  EXPECT_EQ(back, arr);
  Rng again = r.read_rng("k");
  EXPECT_EQ(again, rng);
  EXPECT_EQ(again(), rng());
  r.expect_end();
}

TEST(BinaryWriterReader, IsLittleEndian) {
  BinaryWriter w;
  w.write_u32(0x01020304);
  EXPECT_EQ(w.bytes(), std::string("\x04\x03\x02\x01", 4));
}

TEST(BinaryWriterReader, ShortReadNamesSourceAndWhat) {
  BinaryWriter w;
  w.write_u8(1);
  BinaryReader r(w.bytes(), "checkpoint 'x.ckpt', section 'merge'");
  expect_refused([&] { r.read_u32("actor parameters"); },
                 {"checkpoint 'x.ckpt', section 'merge'", "truncated", "actor parameters"});
}

TEST(BinaryWriterReader, ArrayOfTheWrongLengthIsAShapeError) {
  BinaryWriter w;
  const std::vector<double> v(5, 1.0);
  w.write_array(std::span<const double>(v));
  BinaryReader r(w.bytes(), "src");
  std::vector<double> out(4);
  expect_refused([&] { r.read_array(std::span<double>(out), "critic parameters"); },
                 {"src", "wrong shape", "critic parameters", "5", "4"});
}

TEST(BinaryWriterReader, HugeLengthPrefixIsTruncationNotACrash) {
  BinaryWriter w;
  w.write_u64(1ULL << 62);  // a string "length" far beyond the data
  BinaryReader r(w.bytes(), "src");
  expect_refused([&] { r.read_string("name"); }, {"truncated", "name"});
  BinaryReader r2(w.bytes(), "src");
  expect_refused([&] { r2.read_vector<double>("values"); }, {"truncated", "values"});
}

TEST(BinaryWriterReader, BadRngStateIsRefused) {
  BinaryWriter w;
  w.write_string("not an engine state");
  BinaryReader r(w.bytes(), "src");
  expect_refused([&] { r.read_rng("noise engine"); }, {"noise engine"});
}

TEST(CheckpointFile, RoundTripThroughAFile) {
  TempDir dir;
  const fs::path path = dir.path() / "sub" / "a.ckpt";
  small_file().write(path);
  const CheckpointFile f = CheckpointFile::read(path);
  EXPECT_EQ(f.section_names(), (std::vector<std::string>{"alpha", "beta"}));
  BinaryReader a = f.section("alpha");
  EXPECT_EQ(a.read_u32("x"), 7U);
  EXPECT_EQ(a.read_string("y"), "hello");
  a.expect_end();
  EXPECT_EQ(f.section("beta").read_f64("z"), 3.5);
  EXPECT_THAT(f.source(), ::testing::HasSubstr(path.string()));
  // no temp files are left beside it
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(path.parent_path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(CheckpointFile, MissingAndRepeatedSectionsAreRefused) {
  CheckpointFile f = small_file();
  expect_refused([&] { f.add_section("alpha", std::string("again")); }, {"alpha", "twice"});
  const CheckpointFile g = CheckpointFile::parse(f.serialize(), "checkpoint 'mem'");
  expect_refused([&] { g.section("gamma"); }, {"checkpoint 'mem'", "no section 'gamma'"});
  expect_refused([&] { (void)g.payload("gamma"); }, {"checkpoint 'mem'", "no section 'gamma'"});
}

TEST(CheckpointFile, APayloadCopiesASectionIntoAnotherFile) {
  const CheckpointFile f = small_file();
  CheckpointFile g;
  g.add_section("beta", f.payload("beta"));
  const CheckpointFile h = CheckpointFile::parse(g.serialize(), "copy");
  EXPECT_EQ(h.section_names(), (std::vector<std::string>{"beta"}));
  EXPECT_EQ(h.section("beta").read_f64("z"), 3.5);
  EXPECT_EQ(h.payload("beta"), f.payload("beta"));
}

TEST(CheckpointFile, EveryTruncationIsRefused) {
  const std::string bytes = small_file().serialize();
  for (size_t n = 0; n < bytes.size(); ++n) {
    expect_refused([&] { CheckpointFile::parse(bytes.substr(0, n), "checkpoint 't.ckpt'"); },
                   {"checkpoint 't.ckpt'"});
  }
  // and the message says so once the header is there
  expect_refused([&] { CheckpointFile::parse(bytes.substr(0, bytes.size() - 1), "c"); },
                 {"truncated"});
}

TEST(CheckpointFile, EveryFlippedByteIsRefused) {
  const std::string bytes = small_file().serialize();
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (unsigned char mask : {0x01, 0x80, 0xFF}) {
      std::string bad = bytes;
      bad[i] = static_cast<char>(static_cast<unsigned char>(bad[i]) ^ mask);
      EXPECT_THROW(CheckpointFile::parse(bad, "c"), CheckpointError)
          << "byte " << i << " mask " << int{mask};
    }
  }
}

TEST(CheckpointFile, WrongVersionIsRefusedEvenWithAValidChecksum) {
  std::string bytes = small_file().serialize();
  bytes[8] = 2;  // the version field follows the 8-byte magic
  BinaryWriter crc;
  crc.write_u32(crc32(std::string_view(bytes).substr(0, bytes.size() - 4)));
  bytes.replace(bytes.size() - 4, 4, crc.bytes());
  expect_refused([&] { CheckpointFile::parse(bytes, "checkpoint 'v.ckpt'"); },
                 {"checkpoint 'v.ckpt'", "unsupported format version 2", "reads version 1"});
}

TEST(CheckpointFile, OtherFilesAreRefused) {
  expect_refused(
      [] { CheckpointFile::parse("hello world, this is no checkpoint", "checkpoint 'n'"); },
      {"not a rampmerge checkpoint"});
  TempDir dir;
  EXPECT_THROW(CheckpointFile::read(dir.path() / "missing.ckpt"), IoError);
}

}  // namespace
}  // namespace rampmerge::agent
