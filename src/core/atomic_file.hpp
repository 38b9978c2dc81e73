#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace rampmerge {

// Writes `contents` to `path` atomically: a temp file beside it, fsync, rename, fsync of the
// folder. A reader sees either the old file or the whole new one, never a part. Creates missing
// folders. Throws: IoError naming the file.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// Removes the temp files that write_file_atomic left in `dir` when its process was killed
// mid-write (".<name>.tmpXXXXXX"); call it only where no other process writes into `dir`.
// Returns how many it removed.
int remove_stale_temp_files(const std::filesystem::path& dir);

// Reads a whole file. Throws: IoError naming the file.
std::string read_file(const std::filesystem::path& path);

}  // namespace rampmerge
