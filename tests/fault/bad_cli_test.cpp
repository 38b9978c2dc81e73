// Bad command lines (issue 16 item 8): every subcommand run with missing, duplicated, unknown and
// garbage arguments exits 2 with a one-line reason and a usage hint, never a crash or a trace.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "run_command.hpp"

namespace rampmerge {
namespace {

using testing::run_rampmerge;

struct BadLine {
  std::string kind;  // missing, duplicated, unknown, garbage
  std::string args;  // after `rampmerge`
  std::string says;  // the reason line names this
};

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < s.size()) {
    const size_t nl = s.find('\n', at);
    out.push_back(s.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return out;
}

// Runs every row and checks the exit status and the shape of stderr.
void expect_refused(const std::string& command, const std::vector<BadLine>& rows) {
  for (const BadLine& row : rows) {
    SCOPED_TRACE(row.kind + ": rampmerge " + row.args);
    const auto r = run_rampmerge(row.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.out, "") << "a refused command line prints nothing on stdout";
    const auto lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 2u) << "want one reason line and one usage line:\n" << r.err;
    EXPECT_THAT(lines[0], ::testing::StartsWith(command + ": ")) << r.err;
    EXPECT_THAT(lines[0], ::testing::HasSubstr(row.says)) << r.err;
    EXPECT_GT(lines[0].size(), command.size() + 8) << "the reason is empty: " << r.err;
    EXPECT_EQ(lines[1], "Run '" + command + " --help' for usage.") << r.err;
    for (const char* crash : {"terminate", "Aborted", "internal error", "what()", "Segmentation",
                              "critical", "#0 ", "AddressSanitizer", "runtime error"}) {
      EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr(crash))) << r.err;
    }
  }
}

const std::string kCfg = "--config configs/three_vehicle.toml";

TEST(BadCommandLine, TopLevel) {
  expect_refused("rampmerge", {
                                  {"missing", "", "subcommand"},
                                  {"unknown", "no-such-command", "no-such-command"},
                                  {"unknown", "--bogus", "--bogus"},
                                  {"garbage", "-v -v -x", "-x"},
                              });
}

TEST(BadCommandLine, Simulate) {
  expect_refused(
      "rampmerge simulate",
      {
          {"missing", "simulate", "--config"},
          {"missing", "simulate --config", "--config"},
          {"duplicated", "simulate " + kCfg + " " + kCfg, "--config"},
          {"duplicated", "simulate " + kCfg + " --episodes 1 --episodes 2", "--episodes"},
          {"unknown", "simulate " + kCfg + " --bogus 3", "--bogus"},
          {"unknown", "simulate " + kCfg + " stray", "stray"},
          {"garbage", "simulate " + kCfg + " --episodes abc", "abc"},
          {"garbage", "simulate " + kCfg + " --episodes 0", "--episodes"},
          {"garbage", "simulate " + kCfg + " --episodes -5", "--episodes"},
          {"garbage", "simulate " + kCfg + " --episodes 99999999999999999999999", "--episodes"},
          {"garbage", "simulate " + kCfg + " --seed -1x", "--seed"},
          {"garbage", "simulate " + kCfg + " --ego-policy fly", "fly"},
          {"garbage", "simulate " + kCfg + " --traffic-policy ''", "--traffic-policy"},
          {"garbage", "simulate --config /no/such/file.toml", "/no/such/file.toml"},
      });
}

TEST(BadCommandLine, Train) {
  expect_refused(
      "rampmerge train",
      {
          {"missing", "train " + kCfg, "--out"},
          {"duplicated", "train " + kCfg + " --out a --out b", "--out"},
          {"unknown", "train " + kCfg + " --out a --bogus", "--bogus"},
          {"garbage", "train " + kCfg + " --out a --episodes 1.5", "1.5"},
          {"garbage", "train " + kCfg + " --out a --checkpoint-every 0", "--checkpoint-every"},
          {"garbage", "train " + kCfg + " --out a --round-steps many", "many"},
          {"garbage", "train " + kCfg + " --out a --seed ' '", "--seed"},
          {"garbage", "train " + kCfg + " --out a --minutes 0", "--minutes"},
          {"garbage", "train " + kCfg + " --out a --minutes soon", "soon"},
      });
}

TEST(BadCommandLine, Config) {
  expect_refused("rampmerge config",
                 {
                     {"missing", "config", "--keys or --check"},
                     {"missing", "config --check", "--check"},
                     {"duplicated", "config --check a.toml --check b.toml", "--check"},
                     {"unknown", "config --bogus", "--bogus"},
                     {"garbage", "config --keys=maybe", "--keys"},
                 });
}

TEST(BadCommandLine, Ideal) {
  expect_refused("rampmerge ideal",
                 {
                     {"missing", "ideal " + kCfg, "--out"},
                     {"missing", "ideal --out d", "--config"},
                     {"duplicated", "ideal " + kCfg + " --out a --out b", "--out"},
                     {"unknown", "ideal " + kCfg + " --out a --jobs 2", "--jobs"},
                     {"garbage", "ideal --config '' --out a", "--config"},
                 });
}

TEST(BadCommandLine, Test) {
  const std::string base = "test " + kCfg + " --out d";
  expect_refused(
      "rampmerge test",
      {
          {"missing", "test " + kCfg + " --out d", "--ego"},
          {"missing", "test " + kCfg + " --ego constant", "--out"},
          {"duplicated", base + " --ego constant --ego brake", "--ego"},
          {"duplicated", base + " --ego constant --jobs 1 --jobs 2", "--jobs"},
          {"unknown", base + " --ego constant --bogus", "--bogus"},
          {"garbage", base + " --ego fly", "fly"},
          {"garbage", base + " --ego checkpoint:", "checkpoint:"},
          {"garbage", base + " --ego constant --jobs 0", "--jobs"},
          {"garbage", base + " --ego constant --jobs many", "many"},
          {"garbage", base + " --ego constant --baselines brake,fly", "fly"},
          {"garbage", base + " --ego constant --baselines checkpoint:x.ckpt", "baseline"},
          {"garbage", base + " --ego constant --shard 3/2", "3/2"},
      });
}

TEST(BadCommandLine, Select) {
  expect_refused("rampmerge select", {
                                         {"missing", "select", "run_dir"},
                                         {"duplicated", "select a b", "b"},
                                         {"duplicated", "select a --jobs 1 --jobs 2", "--jobs"},
                                         {"unknown", "select a --bogus", "--bogus"},
                                         {"garbage", "select a --fraction 2", "--fraction"},
                                         {"garbage", "select a --fraction nan", "--fraction"},
                                         {"garbage", "select a --finalists -1", "--finalists"},
                                     });
}

TEST(BadCommandLine, Replay) {
  expect_refused("rampmerge replay",
                 {
                     {"missing", "replay", "FILE"},
                     {"missing", "replay x.capture --frames", "--frames"},
                     {"duplicated", "replay x.capture --delay 1 --delay 2", "--delay"},
                     {"unknown", "replay x.capture --bogus", "--bogus"},
                     {"garbage", "replay x.capture --frame-size huge", "huge"},
                     {"garbage", "replay x.capture --delay -1", "--delay"},
                     {"garbage", "replay x.capture --zoom 0", "--zoom"},
                     {"garbage", "replay x.capture --zoom inf", "inf"},
                     {"garbage", "replay x.capture --hold nan", "nan"},
                     {"garbage", "replay x.capture --network /no/such/dir", "/no/such/dir"},
                     {"garbage", "replay a.capture b.capture --gui", "one capture file"},
                     {"garbage", "replay a.capture --gui --fcd", "--fcd"},
                     {"garbage", "replay a.capture --frames f --video v.avi", "v.avi"},
                 });
}

TEST(BadCommandLine, Sweep) {
  const std::string base = "sweep " + kCfg + " --out d";
  expect_refused("rampmerge sweep", {
                                        {"missing", "sweep " + kCfg, "--out"},
                                        {"missing", "sweep --out d", "--config"},
                                        {"duplicated", base + " --out e", "--out"},
                                        {"unknown", base + " --bogus", "--bogus"},
                                        {"garbage", base + " --seeds abc", "abc"},
                                        {"garbage", base + " --seeds 5-1", "5-1"},
                                        {"garbage", base + " --set noequals", "noequals"},
                                        {"garbage", base + " --jobs 0", "--jobs"},
                                        {"garbage", base + " --episodes x", "x"},
                                        {"garbage", base + " --minutes -3", "--minutes"},
                                    });
}

}  // namespace
}  // namespace rampmerge
