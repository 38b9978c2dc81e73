#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace rampmerge {

// Writes `contents` to `path` atomically: a temp file beside it, fsync, rename, fsync of the
// folder. A reader sees either the old file or the whole new one, never a part. Creates missing
// folders. Throws: IoError naming the file.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file. Throws: IoError naming the file.
std::string read_file(const std::filesystem::path& path);

}  // namespace rampmerge
