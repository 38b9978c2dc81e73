#include "replay/video.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/error.hpp"

extern char** environ;

namespace rampmerge::replay {

namespace fs = std::filesystem;

fs::path frame_path(const fs::path& dir, int step) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", step);
  return dir / name;
}

int clear_frames(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  auto is_frame = [](const std::string& n) {
    return n.size() == 16 && n.compare(0, 6, "frame_") == 0 && n.compare(12, 4, ".png") == 0 &&
           std::all_of(n.begin() + 6, n.begin() + 12, [](char c) { return c >= '0' && c <= '9'; });
  };
  int removed = 0;
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec) && is_frame(e.path().filename().string())) frames.push_back(e.path());
  }
  for (const auto& f : frames) {
    fs::remove(f, ec);
    ++removed;
  }
  return removed;
}

std::optional<std::pair<int, int>> png_size(const fs::path& file) {
  // signature (8 bytes), IHDR length and type (8), then width and height, big-endian
  unsigned char h[24];
  std::ifstream in(file, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return std::nullopt;
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(h, kSig, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0) return std::nullopt;
  auto be32 = [&](int at) {
    return int((uint32_t(h[at]) << 24) | (uint32_t(h[at + 1]) << 16) | (uint32_t(h[at + 2]) << 8) |
               uint32_t(h[at + 3]));
  };
  return std::make_pair(be32(16), be32(20));
}

bool png_complete(const fs::path& file) {
  if (!png_size(file)) return false;
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  const std::streamoff size = in.tellg();
  if (size < 33 + 12) return false;
  static const unsigned char kEnd[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  unsigned char tail[12];
  in.seekg(size - 12);
  return bool(in.read(reinterpret_cast<char*>(tail), sizeof tail)) &&
         std::memcmp(tail, kEnd, 12) == 0;
}

std::optional<fs::path> find_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  const std::string p = path;
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = std::min(p.find(':', start), p.size());
    const fs::path candidate =
        fs::path(p.substr(start, end - start).empty() ? "." : p.substr(start, end - start)) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return std::nullopt;
}

int run_program(const std::vector<std::string>& args) {
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return 127;
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  return 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

namespace {

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

}  // namespace

bool video_extension_supported(const fs::path& file) {
  const std::string ext = lower_extension(file);
  return ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".webm" || ext == ".gif";
}

void assemble_video(const fs::path& frames_dir, int last_step, double fps, const fs::path& out) {
  if (!find_program("ffmpeg")) {
    throw IoError("cannot write video '" + out.string() +
                  "': ffmpeg is not installed (Debian package ffmpeg; tools/install.sh "
                  "--with-bench installs it)");
  }
  if (!video_extension_supported(out)) {
    throw IoError("cannot write video '" + out.string() + "': use .mp4, .mkv, .mov, .webm or .gif");
  }
  if (last_step < 1)
    throw IoError("cannot write video '" + out.string() + "': there are no frames");
  const std::string ext = lower_extension(out);
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path tmp =
      dir / ("." + out.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);

  char rate[32];
  std::snprintf(rate, sizeof rate, "%.6g", fps);
  std::vector<std::string> args = {"ffmpeg",
                                   "-nostdin",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   rate,
                                   "-start_number",
                                   "1",
                                   "-i",
                                   (frames_dir / "frame_%06d.png").string(),
                                   "-frames:v",
                                   std::to_string(last_step)};
  if (ext == ".gif") {
    args.insert(args.end(), {"-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse"});
  } else if (ext == ".webm") {
    args.insert(args.end(), {"-c:v", "libvpx-vp9", "-pix_fmt", "yuv420p"});
  } else {
    // H.264 in yuv420p wants even sizes
    args.insert(args.end(), {"-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-c:v", "libx264",
                             "-pix_fmt", "yuv420p"});
  }
  args.push_back(tmp.string());
  const int status = run_program(args);
  if (status != 0) {
    fs::remove(tmp, ec);
    throw IoError("ffmpeg failed (exit status " + std::to_string(status) + ") assembling '" +
                  out.string() + "' from '" + frames_dir.string() + "'");
  }
  fs::rename(tmp, out, ec);
  if (ec) throw IoError("cannot write video '" + out.string() + "': " + ec.message());
}

}  // namespace rampmerge::replay
