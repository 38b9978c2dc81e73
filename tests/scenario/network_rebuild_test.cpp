// The checked-in taper network is exactly what its plain XML builds (SUMO's netconvert in the
// loop).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
const fs::path kNetworks = fs::path(RAMPMERGE_SOURCE_DIR) / "sumo_networks";

// The file without netconvert's leading comment (date, options, output path).
std::string body(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const auto end = s.find("-->");
  return end == std::string::npos ? s : s.substr(end + 3);
}

TEST(NetworkRebuild, CheckedInTaperMatchesARebuildFromPlainXml) {
  const fs::path out = fs::temp_directory_path() / "rampmerge_taper_rebuild.net.xml";
  fs::remove(out);
  const std::string cmd = "bash '" + (kNetworks / "build_net.sh").string() + "' '" +
                          (kNetworks / "taper").string() + "' '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string rebuilt = body(out);
  ASSERT_GT(rebuilt.size(), 1000u);
  EXPECT_EQ(rebuilt, body(kNetworks / "taper" / "taper.net.xml"))
      << "sumo_networks/taper/taper.net.xml is stale: run sumo_networks/build_net.sh "
         "sumo_networks/taper";
}

}  // namespace
