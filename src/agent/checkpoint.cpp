#include "agent/checkpoint.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace rampmerge::agent {

namespace {

constexpr std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? (0xEDB88320U ^ (c >> 1)) : (c >> 1);
    table[i] = c;
  }
  return table;
}

constexpr std::array<uint32_t, 256> kCrcTable = make_crc_table();

// Little-endian encoding of an arithmetic value.
template <class T>
void encode(T v, char* out) {
  using U = std::conditional_t<sizeof(T) == 1, uint8_t,
                               std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
  static_assert(sizeof(T) == sizeof(U));
  U u;
  std::memcpy(&u, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T); ++i) out[i] = static_cast<char>((u >> (8 * i)) & 0xFFU);
}

template <class T>
T decode(const char* in) {
  using U = std::conditional_t<sizeof(T) == 1, uint8_t,
                               std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
  U u = 0;
  for (size_t i = 0; i < sizeof(T); ++i)
    u |= static_cast<U>(static_cast<U>(static_cast<uint8_t>(in[i])) << (8 * i));
  T v;
  std::memcpy(&v, &u, sizeof(T));
  return v;
}

}  // namespace

uint32_t crc32(std::string_view bytes, uint32_t crc) {
  uint32_t c = ~crc;
  for (char ch : bytes) c = kCrcTable[(c ^ static_cast<uint8_t>(ch)) & 0xFFU] ^ (c >> 8);
  return ~c;
}

// ---------------------------------------------------------------------------------------------
// BinaryWriter

template <class T>
void BinaryWriter::put(T v) {
  char buf[sizeof(T)];
  encode(v, buf);
  bytes_.append(buf, sizeof(T));
}

template void BinaryWriter::put(uint8_t);
template void BinaryWriter::put(uint32_t);
template void BinaryWriter::put(uint64_t);
template void BinaryWriter::put(int32_t);
template void BinaryWriter::put(int64_t);
template void BinaryWriter::put(float);
template void BinaryWriter::put(double);

void BinaryWriter::write_string(std::string_view s) {
  write_u64(s.size());
  bytes_.append(s);
}

void BinaryWriter::write_rng(const Rng& rng) {
  // the standard's textual form of the engine state: portable across standard libraries
  std::ostringstream os;
  os << rng;
  write_string(os.str());
}

// ---------------------------------------------------------------------------------------------
// BinaryReader

BinaryReader::BinaryReader(std::string_view bytes, std::string source)
    : bytes_(bytes), source_(std::move(source)) {}

void BinaryReader::fail(const std::string& message) const {
  throw CheckpointError(source_ + ": " + message);
}

void BinaryReader::truncated(std::string_view what, uint64_t need) const {
  fail("truncated while reading " + std::string(what) + " (needs " + std::to_string(need) +
       " bytes at offset " + std::to_string(pos_) + ", " + std::to_string(remaining()) + " left)");
}

template <class T>
T BinaryReader::get(std::string_view what) {
  if (remaining() < sizeof(T)) truncated(what, sizeof(T));
  const T v = decode<T>(bytes_.data() + pos_);
  pos_ += sizeof(T);
  return v;
}

template uint8_t BinaryReader::get(std::string_view);
template uint32_t BinaryReader::get(std::string_view);
template uint64_t BinaryReader::get(std::string_view);
template int32_t BinaryReader::get(std::string_view);
template int64_t BinaryReader::get(std::string_view);
template float BinaryReader::get(std::string_view);
template double BinaryReader::get(std::string_view);

bool BinaryReader::read_bool(std::string_view what) {
  const uint8_t v = read_u8(what);
  if (v > 1)
    fail("bad value " + std::to_string(v) + " for " + std::string(what) + " (a flag: 0 or 1)");
  return v == 1;
}

std::string BinaryReader::read_string(std::string_view what) {
  const uint64_t n = read_u64(what);
  if (n > remaining()) truncated(what, n);
  std::string s(bytes_.substr(pos_, n));
  pos_ += n;
  return s;
}

Rng BinaryReader::read_rng(std::string_view what) {
  const std::string text = read_string(what);
  std::istringstream is(text);
  Rng rng;
  is >> rng;
  if (is.fail()) fail("bad random-engine state for " + std::string(what));
  is >> std::ws;
  if (!is.eof()) fail("bad random-engine state for " + std::string(what) + " (trailing data)");
  return rng;
}

void BinaryReader::expect_i32(int32_t expected, std::string_view what) {
  const int32_t v = read_i32(what);
  if (v != expected) {
    fail("wrong shape: " + std::string(what) + " is " + std::to_string(v) + " in the file, " +
         std::to_string(expected) + " here");
  }
}

void BinaryReader::expect_end() {
  if (remaining() != 0) {
    fail(std::to_string(remaining()) + " unexpected bytes at offset " + std::to_string(pos_) +
         " (written by another format?)");
  }
}

// ---------------------------------------------------------------------------------------------
// CheckpointFile

void CheckpointFile::add_section(std::string name, std::string payload) {
  if (name.empty()) throw CheckpointError(source_ + ": a section needs a name");
  if (has_section(name)) throw CheckpointError(source_ + ": section '" + name + "' added twice");
  sections_.push_back({std::move(name), std::move(payload)});
}

std::string CheckpointFile::serialize() const {
  BinaryWriter w;
  size_t total = kMagic.size() + 4 + 4 + 8 + 4;
  for (const Section& s : sections_) total += 4 + s.name.size() + 8 + s.payload.size();
  for (char c : kMagic) w.write_u8(static_cast<uint8_t>(c));
  w.write_u32(kFormatVersion);
  w.write_u32(static_cast<uint32_t>(sections_.size()));
  w.write_u64(total);
  std::string bytes = std::move(w).take();
  bytes.reserve(total);
  for (const Section& s : sections_) {
    BinaryWriter h;
    h.write_u32(static_cast<uint32_t>(s.name.size()));
    bytes += h.bytes();
    bytes += s.name;
    BinaryWriter len;
    len.write_u64(s.payload.size());
    bytes += len.bytes();
    bytes += s.payload;
  }
  BinaryWriter tail;
  tail.write_u32(crc32(bytes));
  bytes += tail.bytes();
  return bytes;
}

void CheckpointFile::write(const std::filesystem::path& path) const {
  write_file_atomic(path, serialize());
}

CheckpointFile CheckpointFile::read(const std::filesystem::path& path) {
  return parse(read_file(path), "checkpoint '" + path.string() + "'");
}

CheckpointFile CheckpointFile::parse(std::string bytes, std::string source) {
  CheckpointFile file;
  file.source_ = std::move(source);
  auto fail = [&](const std::string& msg) -> void {
    throw CheckpointError(file.source_ + ": " + msg);
  };

  // header: magic, version, declared size; then the checksum over everything before it
  constexpr size_t kHeader = kMagic.size() + 4 + 4 + 8;
  const std::string_view head = std::string_view(bytes).substr(0, kMagic.size());
  if (head != kMagic.substr(0, head.size())) {
    fail("not a rampmerge checkpoint (bad magic; " + std::to_string(bytes.size()) + " bytes)");
  }
  if (bytes.size() < kHeader + 4) {
    fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header");
  }
  BinaryReader header(std::string_view(bytes).substr(kMagic.size(), kHeader - kMagic.size()),
                      file.source_);
  const uint32_t version = header.read_u32("format version");
  if (version != kFormatVersion) {
    fail("unsupported format version " + std::to_string(version) + " (this build reads version " +
         std::to_string(kFormatVersion) + ")");
  }
  const uint32_t count = header.read_u32("section count");
  const uint64_t declared = header.read_u64("file size");
  if (declared != bytes.size()) {
    fail(std::string(declared > bytes.size() ? "truncated" : "wrong size") + ": " +
         std::to_string(bytes.size()) + " bytes, the header says " + std::to_string(declared));
  }
  const std::string_view body(bytes.data(), bytes.size() - 4);
  const uint32_t stored = decode<uint32_t>(bytes.data() + bytes.size() - 4);
  const uint32_t actual = crc32(body);
  if (stored != actual) fail("checksum mismatch (file corrupted)");

  // section table
  BinaryReader r(body.substr(kHeader), file.source_);
  for (uint32_t i = 0; i < count; ++i) {
    const std::string what = "section " + std::to_string(i);
    const uint32_t name_len = r.read_u32(what + " name length");
    if (name_len > r.remaining()) r.fail("malformed " + what + " name");
    std::string name;
    for (uint32_t k = 0; k < name_len; ++k)
      name.push_back(static_cast<char>(r.read_u8(what + " name")));
    std::string payload = r.read_string("section '" + name + "'");
    if (name.empty() || file.has_section(name))
      r.fail("malformed section table: bad or repeated name '" + name + "'");
    file.sections_.push_back({std::move(name), std::move(payload)});
  }
  r.expect_end();
  return file;
}

bool CheckpointFile::has_section(std::string_view name) const {
  for (const Section& s : sections_) {
    if (s.name == name) return true;
  }
  return false;
}

std::vector<std::string> CheckpointFile::section_names() const {
  std::vector<std::string> names;
  for (const Section& s : sections_) names.push_back(s.name);
  return names;
}

BinaryReader CheckpointFile::section(std::string_view name) const {
  for (const Section& s : sections_) {
    if (s.name == name) return BinaryReader(s.payload, source_ + ", section '" + s.name + "'");
  }
  throw CheckpointError(source_ + ": no section '" + std::string(name) + "'");
}

const std::string& CheckpointFile::payload(std::string_view name) const {
  for (const Section& s : sections_) {
    if (s.name == name) return s.payload;
  }
  throw CheckpointError(source_ + ": no section '" + std::string(name) + "'");
}

}  // namespace rampmerge::agent
