#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace rampmerge {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path) {
  throw IoError(what + " '" + path.string() + "': " + std::strerror(errno));
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  std::error_code ec;
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create folder '" + dir.string() + "': " + ec.message());

  // temp file in the same folder, so the rename cannot cross file systems
  std::string tmpl = (dir / ("." + path.filename().string() + ".tmpXXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) fail("cannot create a temp file for", path);
  const std::filesystem::path tmp = tmpl;

  // write everything, then flush it to disk
  const char* p = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int write_err = errno;  // what the write said, not what the clean-up leaves
      ::close(fd);
      std::filesystem::remove(tmp, ec);
      errno = write_err;
      fail("cannot write", path);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  // (a full disk may only show at fsync or close)
  bool flushed = ::fchmod(fd, 0644) == 0 && ::fsync(fd) == 0;
  int err = errno;
  if (::close(fd) != 0 && flushed) {
    flushed = false;
    err = errno;
  }
  if (!flushed) {
    std::filesystem::remove(tmp, ec);
    errno = err;
    fail("cannot flush", path);
  }

  // publish, then make the rename itself durable
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    std::filesystem::remove(tmp, ec);
    errno = err;
    fail("cannot rename temp file onto", path);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

int remove_stale_temp_files(const std::filesystem::path& dir) {
  int removed = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    // the name write_file_atomic's mkstemp template gives: "." + name + ".tmp" + 6 characters
    const std::string name = e.path().filename().string();
    const size_t tmp = name.rfind(".tmp");
    if (name.size() < 12 || name[0] != '.' || tmp == std::string::npos || tmp < 2 ||
        tmp + 10 != name.size() || !e.is_regular_file(ec))
      continue;
    removed += std::filesystem::remove(e.path(), ec) ? 1 : 0;
  }
  return removed;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError("cannot read '" + path.string() + "'");
  return std::move(ss).str();
}

}  // namespace rampmerge
