#include "evaluation/workers.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <sys/socket.h>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "dist/ranks.hpp"

extern char** environ;

namespace rampmerge::evaluation {

namespace {

struct Child {
  pid_t pid = -1;
  int fd = -1;  // read end of its stdout
  bool running = true;
  int status = 0;
};

// This process's environment without the MPI launcher's variables: a worker is a plain process,
// never one more rank of the job (it would try to join it). Built before fork.
class WorkerEnvironment {
 public:
  WorkerEnvironment() {
    for (char** e = environ; e && *e; ++e) {
      const std::string_view v(*e);
      if (!dist::Ranks::is_launcher_variable(v.substr(0, v.find('=')))) keep_.push_back(*e);
    }
    keep_.push_back(nullptr);
  }
  char** envp() { return keep_.data(); }

 private:
  std::vector<char*> keep_;
};

// Starts the running binary (/proc/self/exe) with `args` as a child that dies with this process
// and does not inherit the launcher's variables; `to_stdin`, `to_stdout`, `to_stderr` replace
// its standard descriptors (-1: inherited). Returns its pid, or -1 with errno if fork failed.
pid_t spawn_self(const std::vector<std::string>& args, int to_stdin, int to_stdout, int to_stderr) {
  // everything built before fork: the child only calls async-signal-safe functions
  char self[] = "/proc/self/exe";
  std::vector<char*> argv;
  argv.push_back(self);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  WorkerEnvironment env;
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(126);
  if (to_stdin >= 0) ::dup2(to_stdin, 0);
  if (to_stdout >= 0) ::dup2(to_stdout, 1);
  if (to_stderr >= 0) ::dup2(to_stderr, 2);
  ::execve(self, argv.data(), env.envp());
  ::_exit(127);
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  return "ended abnormally";
}

void stop_all(std::vector<Child>& children) {
  for (Child& c : children) {
    if (c.running && c.pid > 0) ::kill(c.pid, SIGTERM);
  }
  for (Child& c : children) {
    if (c.running && c.pid > 0) {
      ::waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
    if (c.fd >= 0) ::close(c.fd);
    c.fd = -1;
  }
}

}  // namespace

void run_workers(const std::vector<std::vector<std::string>>& args,
                 const std::function<void(int64_t)>& on_progress) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::vector<Child> children(args.size());
  for (size_t i = 0; i < args.size(); ++i) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      stop_all(children);
      throw Error(std::string("cannot create a pipe for worker processes: ") +
                  std::strerror(errno));
    }
    const pid_t pid = spawn_self(args[i], -1, fds[1], -1);  // stdout: the progress pipe
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      stop_all(children);
      throw Error(std::string("cannot start a worker process: ") + std::strerror(errno));
    }
    ::close(fds[1]);
    children[i].pid = pid;
    children[i].fd = fds[0];
  }

  // count progress bytes until every pipe closes; a child that fails stops the rest
  int64_t done = 0;
  std::vector<pollfd> polls;
  std::vector<size_t> owner;  // polls[k] watches children[owner[k]]
  char buf[256];
  for (;;) {
    polls.clear();
    owner.clear();
    for (size_t i = 0; i < children.size(); ++i) {
      if (children[i].fd < 0) continue;
      polls.push_back({children[i].fd, POLLIN, 0});
      owner.push_back(i);
    }
    if (polls.empty()) break;
    if (::poll(polls.data(), polls.size(), -1) < 0) {
      if (errno == EINTR) continue;
      stop_all(children);
      throw Error(std::string("waiting for worker processes: ") + std::strerror(errno));
    }
    for (size_t k = 0; k < polls.size(); ++k) {
      if (polls[k].revents == 0) continue;
      Child& c = children[owner[k]];
      const ssize_t n = ::read(c.fd, buf, sizeof buf);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n > 0) {
        done += n;
        if (on_progress) on_progress(done);
        continue;
      }
      // end of its output: it has exited or is about to
      ::close(c.fd);
      c.fd = -1;
      ::waitpid(c.pid, &c.status, 0);
      c.running = false;
      if (!(WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0)) {
        const int status = c.status;
        stop_all(children);
        throw Error("worker " + std::to_string(owner[k] + 1) + " of " +
                    std::to_string(children.size()) + " " + describe(status) +
                    " (its error is printed above)");
      }
    }
  }
}

int run_jobs(const std::vector<std::vector<std::string>>& args,
             const std::vector<std::filesystem::path>& logs, int parallel,
             const std::function<void(size_t)>& on_start,
             const std::function<void(size_t, bool)>& on_done) {
  std::fflush(stdout);
  std::fflush(stderr);
  std::vector<std::pair<pid_t, size_t>> running;
  size_t next = 0;
  int failed = 0;
  auto reap = [&] {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) return;
      throw Error(std::string("waiting for jobs: ") + std::strerror(errno));
    }
    for (size_t k = 0; k < running.size(); ++k) {
      if (running[k].first != pid) continue;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      failed += ok ? 0 : 1;
      const size_t i = running[k].second;
      running.erase(running.begin() + long(k));
      if (on_done) on_done(i, ok);
      return;
    }
  };
  while (next < args.size() || !running.empty()) {
    if (next < args.size() && int(running.size()) < std::max(1, parallel)) {
      const int log = ::open(logs[next].c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (log < 0) {
        throw IoError("cannot open the job log '" + logs[next].string() +
                      "': " + std::strerror(errno));
      }
      const pid_t pid = spawn_self(args[next], -1, log, log);
      const int err = errno;
      ::close(log);
      if (pid < 0) throw Error(std::string("cannot start a job: ") + std::strerror(err));
      running.push_back({pid, next});
      if (on_start) on_start(next);
      ++next;
      continue;
    }
    reap();
  }
  return failed;
}

BackgroundWorker::BackgroundWorker(const std::vector<std::string>& args, std::string what)
    : what_(std::move(what)) {
  std::fflush(stdout);
  std::fflush(stderr);
  // a socket pair, so that a write to a child that has gone fails with EPIPE (MSG_NOSIGNAL)
  // instead of killing this process with SIGPIPE
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    throw Error("cannot create a socket for the " + what_ + ": " + std::strerror(errno));
  }
  const pid_t pid = spawn_self(args, fds[1], -1, -1);  // stdin: its end of the socket
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error("cannot start the " + what_ + ": " + std::strerror(errno));
  }
  ::close(fds[1]);
  pid_ = pid;
  fd_ = fds[0];
}

BackgroundWorker::~BackgroundWorker() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
}

void BackgroundWorker::failed(int status) {
  pid_ = -1;
  throw Error("the " + what_ + " " + describe(status) + " (its error is printed above)");
}

void BackgroundWorker::send(const std::string& line) {
  int status = 0;
  if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) failed(status);
  const std::string text = line + "\n";
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::send(fd_, text.data() + off, text.size() - off, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::waitpid(pid_, &status, 0);
      failed(status);
    }
    off += size_t(n);
  }
}

void BackgroundWorker::finish() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) failed(status);
  pid_ = -1;
}

std::vector<ShardResults> run_test_workers(const WorkerTest& t, int jobs,
                                           const std::function<void(int64_t)>& on_progress) {
  std::filesystem::create_directories(t.scratch_dir);
  std::vector<std::vector<std::string>> argv;
  std::vector<std::filesystem::path> files;
  for (int i = 0; i < jobs; ++i) {
    files.push_back(t.scratch_dir / (".shard-" + std::to_string(::getpid()) + "-" +
                                     std::to_string(i) + "-of-" + std::to_string(jobs) + ".txt"));
    std::vector<std::string> w{"test",
                               "--config",
                               t.config_file.string(),
                               "--ego",
                               t.ego,
                               "--out",
                               t.scratch_dir.string(),
                               "--shard",
                               std::to_string(i) + "/" + std::to_string(jobs),
                               "--shard-file",
                               files.back().string()};
    if (t.traffic_checkpoint)
      w.insert(w.end(), {"--traffic-checkpoint", t.traffic_checkpoint->string()});
    w.insert(w.end(), t.extra_args.begin(), t.extra_args.end());
    argv.push_back(w);
  }
  auto remove_files = [&] {
    std::error_code ec;
    for (const auto& f : files) std::filesystem::remove(f, ec);
  };
  std::vector<ShardResults> shards;
  try {
    run_workers(argv, on_progress);
    for (const auto& f : files) shards.push_back(parse_shard(read_file(f), f.string()));
  } catch (...) {
    remove_files();
    throw;
  }
  remove_files();
  return shards;
}

}  // namespace rampmerge::evaluation
