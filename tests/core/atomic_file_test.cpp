#include "core/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace rampmerge
