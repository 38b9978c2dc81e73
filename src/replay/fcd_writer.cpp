#include "replay/fcd_writer.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "core/error.hpp"

extern char** environ;

namespace rampmerge::replay {

std::filesystem::path fcd_path_for(const std::filesystem::path& capture) {
  std::filesystem::path p = capture;
  p.replace_extension(".fcd.xml");
  return p;
}

FcdWriter::FcdWriter(std::filesystem::path rampmerge_bin) : bin_(std::move(rampmerge_bin)) {
  if (bin_.empty()) {
    std::error_code ec;
    bin_ = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
      throw IoError("cannot find this program's executable (/proc/self/exe): " + ec.message());
  }
}

FcdWriter::~FcdWriter() { finish(); }

void FcdWriter::start() {
  // a socket, not a pipe: send(MSG_NOSIGNAL) reports a dead helper as EPIPE instead of SIGPIPE
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
    throw IoError(std::string("cannot create the socket to the FCD helper: ") +
                  std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], 0);                     // stdin: the queue
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);  // stdout: quiet
  const std::string bin = bin_.string();
  std::vector<std::string> args = {bin, "replay", "-", "--fcd"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, bin.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(sv[1]);
  if (rc != 0) {
    ::close(sv[0]);
    pid_ = -1;
    throw IoError("cannot start the FCD helper '" + bin + " replay - --fcd': " + std::strerror(rc));
  }
  fd_ = sv[0];
  spdlog::debug("capture: FCD helper started (pid {})", pid_);
}

void FcdWriter::submit(const std::filesystem::path& capture) {
  if (status_ != 0) return;  // the helper is gone; its failure was reported once
  if (pid_ < 0) start();
  const std::string line = std::filesystem::absolute(capture).string() + "\n";
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::send(fd_, line.data() + done, line.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      spdlog::warn("capture: the FCD helper has stopped ({}); captures go on without FCD files",
                   std::strerror(errno));
      finish();
      if (status_ == 0) status_ = 1;
      return;
    }
    done += static_cast<size_t>(n);
  }
}

int FcdWriter::finish() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ > 0) {
    int st = 0;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    if (status_ == 4) {
      spdlog::warn(
          "capture: some captures do not replay to their captured positions (see the warnings "
          "above)");
    } else if (status_ != 0) {
      spdlog::warn("capture: the FCD helper failed (exit status {}); see the messages above",
                   status_);
    }
  }
  return status_;
}

}  // namespace rampmerge::replay
