#include "app/common.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace rampmerge::app {

int usage_error(const CLI::App& app, const std::string& reason) {
  std::string command = "rampmerge";
  for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
  std::string line = reason;
  // CLI11 asks for the missing subcommand before it names the arguments it could not place
  std::string extra;
  for (const std::string& r : app.remaining()) extra += (extra.empty() ? "" : " ") + r;
  if (!extra.empty() && line.find(extra) == std::string::npos)
    line += " (unexpected: " + extra + ")";
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  std::cerr << command << ": " << line << "\nRun '" << command << " --help' for usage.\n";
  return 2;
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        return end != s.c_str() && !std::isfinite(v) ? "'" + s + "' is not a finite number"
                                                     : std::string();
      },
      "", "FINITE");
}

int host_cores() {
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? int(n) : 1;
}

config::Config load(const std::string& file, std::optional<uint64_t> seed) {
  config::Config c = config::load_config(file);
  if (seed) c.seed = *seed;
  return c;
}

Progress::Progress(std::string what, int64_t total, double interval_s, int64_t before)
    : what_(std::move(what)),
      total_(total),
      before_(before),
      interval_s_(interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      tty_(::isatty(2) != 0) {}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(int64_t done, const std::string& status) {
  const auto now = std::chrono::steady_clock::now();
  if (interval_s_ <= 0.0 || std::chrono::duration<double>(now - last_).count() < interval_s_)
    return;
  last_ = now;
  const double t = elapsed_s();
  const double rate = t > 0 ? double(done - before_) / t : 0.0;
  const double eta = rate > 0 ? double(total_ - done) / rate : 0.0;
  char per_s[32];  // slow items (a standard test each) would read 0/s without decimals
  std::snprintf(per_s, sizeof per_s, rate >= 10.0 ? "%.0f" : "%.2f", rate);
  std::fprintf(stderr, "%s%s %lld/%lld (%.1f%%) %s/s ETA %.0fs %s%s", tty_ ? "\r\033[K" : "",
               what_.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
               total_ > 0 ? 100.0 * double(done) / double(total_) : 0.0, per_s, eta, status.c_str(),
               tty_ ? "" : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void Progress::finish() {
  if (printed_ && tty_) std::fprintf(stderr, "\n");
  printed_ = false;
}

}  // namespace rampmerge::app
