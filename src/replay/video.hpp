#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rampmerge::replay {

// The PNG of step k (1-based) in a frames folder: frame_000001.png shows the state after step 1.
std::filesystem::path frame_path(const std::filesystem::path& dir, int step);

// Removes earlier frame_NNNNNN.png files from a frames folder (nothing else), so that a shorter
// episode does not leave stale frames behind. Returns how many it removed.
int clear_frames(const std::filesystem::path& dir);

// Width and height from a PNG file's header, or nullopt if it is not a PNG.
std::optional<std::pair<int, int>> png_size(const std::filesystem::path& file);

// Whether a file is a whole PNG: its signature, and the IEND chunk at its end.
bool png_complete(const std::filesystem::path& file);

// The program's path if it is on PATH.
std::optional<std::filesystem::path> find_program(const std::string& name);

// Runs a program (looked up on PATH) with arguments and waits; returns its exit status (127 if
// it could not be started, 128 + n if signal n ended it). stdin reads /dev/null.
int run_program(const std::vector<std::string>& args);

// Video containers assemble_video writes, by file extension.
bool video_extension_supported(const std::filesystem::path& file);

// Assembles frame_000001.png ... frame_<last>.png of `frames_dir` into `out` at `fps` frames per
// second with ffmpeg (.mp4/.mkv/.mov: H.264; .webm: VP9; .gif: palette GIF). Written atomically.
// Throws: IoError if ffmpeg is missing (naming the package) or fails.
void assemble_video(const std::filesystem::path& frames_dir, int last_step, double fps,
                    const std::filesystem::path& out);

}  // namespace rampmerge::replay
