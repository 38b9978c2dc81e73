#include "core/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesReplacesAndLeavesNoTempFiles) {
  const fs::path dir = fs::temp_directory_path() / "rampmerge_atomic_test";
  fs::remove_all(dir);
  const fs::path file = dir / "sub" / "a.txt";
  write_file_atomic(file, "first");
  EXPECT_EQ(read_file(file), "first");
  write_file_atomic(file, std::string(100000, 'x'));
  EXPECT_EQ(read_file(file).size(), 100000u);
  int entries = 0;
  for (const auto& e : fs::directory_iterator(file.parent_path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, ReportsTheFileOnFailure) {
  try {
    (void)read_file("/nonexistent/rampmerge/file.txt");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("/nonexistent/rampmerge/file.txt"));
  }
  EXPECT_THROW(write_file_atomic("/proc/rampmerge_cannot_write/x", "y"), IoError);
}

// A process killed mid-write leaves its temp file; a resumed run removes such files, and only
// such files (issue 16: crash-resume at a checkpoint write).
TEST(AtomicFile, RemovesStaleTempFilesOnly) {
  const fs::path dir = fs::temp_directory_path() / "rampmerge_atomic_stale_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {".resume.ckpt.tmpAb12Cd", ".ckpt_0000000005.ckpt.tmpSfqPTx", "resume.ckpt",
                        ".hidden", "notes.tmp", "a.ckpt.tmpAb12Cd", ".tmpAb12Cd"}) {
    write_file_atomic(dir / f, "x");
  }
  EXPECT_EQ(remove_stale_temp_files(dir), 2);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_THAT(left, ::testing::UnorderedElementsAre("resume.ckpt", ".hidden", "notes.tmp",
                                                    "a.ckpt.tmpAb12Cd", ".tmpAb12Cd"));
  EXPECT_EQ(remove_stale_temp_files(dir / "missing"), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rampmerge
