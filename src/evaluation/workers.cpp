#include "evaluation/workers.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.hpp"

namespace rampmerge::evaluation {

namespace {

struct Child {
  pid_t pid = -1;
  int fd = -1;  // read end of its stdout
  bool running = true;
  int status = 0;
};

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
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
  const pid_t parent = ::getpid();
  std::vector<Child> children(args.size());
  char self[] = "/proc/self/exe";
  for (size_t i = 0; i < args.size(); ++i) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      stop_all(children);
      throw Error(std::string("cannot create a pipe for worker processes: ") + std::strerror(errno));
    }
    // the argument vector, built before fork: the child only calls async-signal-safe functions
    std::vector<char*> argv;
    argv.push_back(self);
    for (const std::string& a : args[i]) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      stop_all(children);
      throw Error(std::string("cannot start a worker process: ") + std::strerror(errno));
    }
    if (pid == 0) {
      // child: stdout is the progress pipe; die with the parent
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(126);
      ::dup2(fds[1], 1);
      ::execv(self, argv.data());
      ::_exit(127);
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
        throw Error("worker " + std::to_string(owner[k] + 1) + " of " + std::to_string(children.size()) + " " +
                    describe(status) + " (its error is printed above)");
      }
    }
  }
}

}  // namespace rampmerge::evaluation
