#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/rng.hpp"

namespace rampmerge::agent {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of bytes, continuing from crc.
uint32_t crc32(std::string_view bytes, uint32_t crc = 0);

// Appends little-endian binary values to a byte string: the payload of one checkpoint section.
class BinaryWriter {
 public:
  void write_u8(uint8_t v) { put(v); }
  void write_u32(uint32_t v) { put(v); }
  void write_u64(uint64_t v) { put(v); }
  void write_i32(int32_t v) { put(v); }
  void write_i64(int64_t v) { put(v); }
  void write_f32(float v) { put(v); }
  void write_f64(double v) { put(v); }
  void write_bool(bool v) { write_u8(v ? 1 : 0); }
  // A length-prefixed string (u64 length, then the bytes).
  void write_string(std::string_view s);
  // A length-prefixed array (u64 count, then the values).
  template <class T>
  void write_array(std::span<const T> values) {
    static_assert(std::is_arithmetic_v<T>);
    write_u64(values.size());
    for (const T& v : values) put(v);
  }
  // A random engine's full state.
  void write_rng(const Rng& rng);

  const std::string& bytes() const { return bytes_; }
  std::string take() && { return std::move(bytes_); }

 private:
  template <class T>
  void put(T v);

  std::string bytes_;
};

// Reads what BinaryWriter wrote, with bounds checks. Every read names what it reads; a short
// read, or a value that does not fit, throws CheckpointError with the source (file and section),
// the offset and that name. The reader views bytes it does not own: keep them alive.
class BinaryReader {
 public:
  // A reader over bytes; source names them in messages, e.g. "checkpoint 'a.ckpt', section 'x'".
  BinaryReader(std::string_view bytes, std::string source);

  uint8_t read_u8(std::string_view what) { return get<uint8_t>(what); }
  uint32_t read_u32(std::string_view what) { return get<uint32_t>(what); }
  uint64_t read_u64(std::string_view what) { return get<uint64_t>(what); }
  int32_t read_i32(std::string_view what) { return get<int32_t>(what); }
  int64_t read_i64(std::string_view what) { return get<int64_t>(what); }
  float read_f32(std::string_view what) { return get<float>(what); }
  double read_f64(std::string_view what) { return get<double>(what); }
  bool read_bool(std::string_view what);
  std::string read_string(std::string_view what);
  // An array whose length must be exactly out.size(). Throws: CheckpointError (wrong shape).
  template <class T>
  void read_array(std::span<T> out, std::string_view what) {
    static_assert(std::is_arithmetic_v<T>);
    const uint64_t n = read_u64(what);
    if (n != out.size()) {
      fail("wrong shape: " + std::string(what) + " has " + std::to_string(n) +
           " values in the file, this build expects " + std::to_string(out.size()));
    }
    for (T& v : out) v = get<T>(what);
  }
  // An array of any length (bounded by the bytes left).
  template <class T>
  std::vector<T> read_vector(std::string_view what) {
    static_assert(std::is_arithmetic_v<T>);
    const uint64_t n = read_u64(what);
    if (n > remaining() / sizeof(T)) truncated(what, n * sizeof(T));
    std::vector<T> out(n);
    for (T& v : out) v = get<T>(what);
    return out;
  }
  // A random engine's state, as write_rng wrote it.
  Rng read_rng(std::string_view what);

  // Reads a value and checks it: fails with "wrong shape" if it differs from expected.
  void expect_i32(int32_t expected, std::string_view what);
  // Fails unless every byte has been read.
  void expect_end();

  size_t remaining() const { return bytes_.size() - pos_; }
  size_t offset() const { return pos_; }
  const std::string& source() const { return source_; }

  // Throws CheckpointError("<source>: <message>").
  [[noreturn]] void fail(const std::string& message) const;

 private:
  template <class T>
  T get(std::string_view what);
  [[noreturn]] void truncated(std::string_view what, uint64_t need) const;

  std::string_view bytes_;
  size_t pos_ = 0;
  std::string source_;
};

// A checkpoint file: a versioned container of named sections with a checksum. Components write
// their own sections (the trainer one, each agent one), so the container knows nothing of them.
//
// Layout, little-endian:
//   magic "RMCKPT\n\x1a" (8 bytes) | u32 format version | u32 section count | u64 file size
//   then per section: u32 name length | name | u64 payload length | payload
//   then u32 CRC-32 of every byte before it.
// Reading checks, in order: size, magic, version, declared size, checksum, section table.
class CheckpointFile {
 public:
  static constexpr uint32_t kFormatVersion = 1;
  static constexpr std::string_view kMagic{"RMCKPT\n\x1a", 8};

  // An empty checkpoint, for writing.
  CheckpointFile() = default;

  // Adds a section. Throws: CheckpointError if the name is empty or already present.
  void add_section(std::string name, std::string payload);
  void add_section(std::string name, BinaryWriter&& writer) {
    add_section(std::move(name), std::move(writer).take());
  }

  // The whole file as bytes.
  std::string serialize() const;
  // Writes the file atomically (temp file, fsync, rename). Throws: IoError.
  void write(const std::filesystem::path& path) const;

  // Reads and validates a file. Throws: CheckpointError naming the file (truncated, corrupted,
  // wrong version, malformed), IoError if it cannot be read.
  static CheckpointFile read(const std::filesystem::path& path);
  // Validates bytes that came from somewhere else; source names them in messages.
  static CheckpointFile parse(std::string bytes, std::string source);

  bool has_section(std::string_view name) const;
  std::vector<std::string> section_names() const;
  // A reader over one section. Throws: CheckpointError naming the file if it is missing.
  BinaryReader section(std::string_view name) const;
  // One section's bytes as they are stored (to copy it into another file). Throws:
  // CheckpointError naming the file if it is missing.
  const std::string& payload(std::string_view name) const;
  // Where this checkpoint came from ("checkpoint 'path'"), for messages.
  const std::string& source() const { return source_; }

 private:
  struct Section {
    std::string name;
    std::string payload;
  };

  std::string source_ = "checkpoint (in memory)";
  std::vector<Section> sections_;
};

}  // namespace rampmerge::agent
