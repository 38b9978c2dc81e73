// Full disks and unwritable folders (issue 16 item 5): with the output under RLIMIT_FSIZE, on a
// tiny filesystem or read-only, a checkpoint or metrics write fails with an error naming the
// file and exit 1; resume.ckpt from before stays intact and loadable; --resume works once there
// is room again, to the very bytes of an uninterrupted run; `test` and `ideal` never leave a
// half-written output file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "agent/checkpoint.hpp"
#include "fault_util.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::fault_path;
using testing::files_under;
using testing::read_bytes;
using testing::run_rampmerge;
using testing::run_rampmerge_under;
using testing::temp_files_under;

std::string train_args(const fs::path& config, const fs::path& out, int episodes,
                       bool resume = false) {
  return "train --config " + config.string() + " --out " + out.string() + " --episodes " +
         std::to_string(episodes) + " --checkpoint-every 3" + (resume ? " --resume" : "");
}

// An uninterrupted 6-episode run, and a run stopped after 3 to be resumed under a fault.
struct Runs {
  fs::path config, reference, run;
  std::string resume_before;
};

Runs prepare(const std::string& name, const fs::path& run_dir = {}) {
  Runs r;
  r.config = testing::quick_fault_config();
  r.reference = fault_path(name + "_reference");
  r.run = run_dir.empty() ? fault_path(name + "_run") : run_dir;
  EXPECT_EQ(run_rampmerge(train_args(r.config, r.reference, 6)).exit_code, 0);
  const auto first = run_rampmerge(train_args(r.config, r.run, 3));
  EXPECT_EQ(first.exit_code, 0) << first.err;
  r.resume_before = read_bytes(r.run / "resume.ckpt");
  EXPECT_FALSE(r.resume_before.empty());
  return r;
}

// After a failed write: exit 1, the file named, resume.ckpt as it was and loadable, no temps.
void expect_clean_failure(const Runs& r, const testing::CommandResult& failed,
                          const std::string& file_part, const std::string& why) {
  EXPECT_EQ(failed.exit_code, 1) << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr("'" + r.run.string())) << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr(file_part)) << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr(why)) << failed.err;
  EXPECT_THAT(failed.err, ::testing::Not(::testing::HasSubstr("internal error")));
  EXPECT_EQ(read_bytes(r.run / "resume.ckpt"), r.resume_before) << "resume.ckpt changed";
  EXPECT_NO_THROW((void)agent::CheckpointFile::read(r.run / "resume.ckpt"));
  EXPECT_THAT(temp_files_under(r.run), ::testing::IsEmpty());
}

// Once there is room: --resume ends with the bytes of the uninterrupted run.
void expect_resume_matches(const Runs& r) {
  const auto again = run_rampmerge(train_args(r.config, r.run, 6, true));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* f : {"metrics.csv", "resume.ckpt", "checkpoints/ckpt_0000000003.ckpt",
                        "checkpoints/ckpt_0000000006.ckpt"}) {
    EXPECT_EQ(read_bytes(r.run / f), read_bytes(r.reference / f)) << f;
  }
}

std::string fsize(size_t bytes) {
  return "prlimit --fsize=" + std::to_string(bytes) + ":" + std::to_string(bytes);
}

TEST(DiskFaults, CheckpointBeyondFileSizeLimit) {
  const Runs r = prepare("fsize_ckpt");
  const auto failed =
      run_rampmerge_under(fsize(r.resume_before.size() / 2), train_args(r.config, r.run, 6, true));
  expect_clean_failure(r, failed, ".ckpt'", "File too large");
  expect_resume_matches(r);
}

TEST(DiskFaults, MetricsBeyondFileSizeLimit) {
  const Runs r = prepare("fsize_metrics");
  const size_t metrics = fs::file_size(r.run / "metrics.csv");
  const auto failed =
      run_rampmerge_under(fsize(metrics + 20), train_args(r.config, r.run, 6, true));
  expect_clean_failure(r, failed, "metrics.csv'", "File too large");
  expect_resume_matches(r);
}

// A folder this process cannot write: read-only bind mount as root (root ignores modes), else
// mode 0555.
class Unwritable {
 public:
  explicit Unwritable(const fs::path& dir) : dir_(dir) {
    if (::geteuid() == 0) {
      ok_ = ::mount(dir.c_str(), dir.c_str(), nullptr, MS_BIND, nullptr) == 0;
      mounted_ = ok_;
      ok_ = ok_ &&
            ::mount(nullptr, dir.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) == 0;
    } else {
      fs::permissions(dir,
                      fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                      fs::perm_options::remove);
      ok_ = true;
    }
  }
  ~Unwritable() { release(); }
  void release() {
    if (mounted_) ::umount(dir_.c_str());
    mounted_ = false;
    if (::geteuid() != 0) fs::permissions(dir_, fs::perms::owner_write, fs::perm_options::add);
  }
  bool ok() const { return ok_; }

 private:
  fs::path dir_;
  bool ok_ = false;
  bool mounted_ = false;
};

TEST(DiskFaults, UnwritableRunFolder) {
  const Runs r = prepare("readonly");
  {
    Unwritable ro(r.run);
    if (!ro.ok()) GTEST_SKIP() << "cannot make " << r.run << " read-only here (no mount rights)";
    const auto failed = run_rampmerge(train_args(r.config, r.run, 6, true));
    expect_clean_failure(r, failed, "metrics.csv'",
                         ::geteuid() == 0 ? "Read-only file system" : "Permission denied");
  }
  expect_resume_matches(r);
}

// A tmpfs of `kib` KiB at `dir`, for a full disk; needs mount rights.
class TinyFs {
 public:
  TinyFs(const fs::path& dir, size_t kib) : dir_(dir) {
    fs::create_directories(dir);
    const std::string opts = "size=" + std::to_string(kib) + "k";
    ok_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~TinyFs() {
    if (ok_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool grow(size_t kib) {
    const std::string opts = "size=" + std::to_string(kib) + "k";
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, opts.c_str()) == 0;
  }
  bool ok() const { return ok_; }

 private:
  fs::path dir_;
  bool ok_ = false;
};

TEST(DiskFaults, FullFilesystem) {
  const fs::path mount = fault_path("tinyfs");
  // room for the first run and a little more, not for the checkpoints of the second
  TinyFs tiny(mount, 64 * 1024);
  if (!tiny.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (no mount rights)";
  const Runs r = prepare("tinyfs", mount / "run");
  size_t pages = 0;  // tmpfs counts whole pages
  for (const auto& f : files_under(r.run)) pages += (fs::file_size(r.run / f) + 4095) / 4096;
  ASSERT_TRUE(tiny.grow(pages * 4 + r.resume_before.size() / 2048 + 16));
  const auto failed = run_rampmerge(train_args(r.config, r.run, 6, true));
  expect_clean_failure(r, failed, "'", "No space left on device");
  ASSERT_TRUE(tiny.grow(64 * 1024));
  expect_resume_matches(r);
}

// Every file of `dir` is whole: equal to the reference run's (run.json, which holds the wall
// time, only ends as a JSON object does).
void expect_whole_files(const fs::path& dir, const fs::path& reference) {
  for (const auto& f : files_under(dir)) {
    if (f == "run.json") {
      EXPECT_THAT(read_bytes(dir / f), ::testing::EndsWith("}\n")) << f;
    } else {
      EXPECT_EQ(read_bytes(dir / f), read_bytes(reference / f)) << f << " is half-written";
    }
  }
  EXPECT_THAT(temp_files_under(dir), ::testing::IsEmpty());
}

// `command` (with --out DIR appended) under file-size limits from 0 to above its largest file.
void sweep_file_size_limits(const std::string& command, const std::string& name) {
  const fs::path reference = fault_path(name + "_reference");
  const auto ok = run_rampmerge(command + " --out " + reference.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  size_t largest = 0;
  for (const auto& f : files_under(reference))
    largest = std::max<size_t>(largest, fs::file_size(reference / f));
  int failed = 0, passed = 0;
  for (size_t limit :
       {size_t{0}, size_t{1}, size_t{100}, largest / 4, largest / 2, largest - 1, largest}) {
    SCOPED_TRACE(command + " under RLIMIT_FSIZE " + std::to_string(limit));
    const fs::path out = fault_path(name + "_" + std::to_string(limit));
    const auto r = run_rampmerge_under(fsize(limit), command + " --out " + out.string());
    if (r.exit_code == 0) {
      ++passed;
    } else {
      ++failed;
      EXPECT_EQ(r.exit_code, 1) << r.err;
      EXPECT_THAT(r.err, ::testing::HasSubstr("'" + out.string() + "/")) << r.err;
      EXPECT_THAT(r.err, ::testing::HasSubstr("File too large")) << r.err;
    }
    expect_whole_files(out, reference);
  }
  EXPECT_GT(failed, 0);
  EXPECT_EQ(passed, 1) << "only the limit that holds the largest file passes";
}

TEST(DiskFaults, IdealLeavesNoHalfWrittenFile) {
  sweep_file_size_limits("ideal --config " + testing::quick_fault_config().string(), "ideal");
}

TEST(DiskFaults, TestLeavesNoHalfWrittenFile) {
  sweep_file_size_limits(
      "test --config " + testing::quick_fault_config().string() + " --ego constant", "test");
}

}  // namespace
}  // namespace rampmerge
