#include "dist/ranks.hpp"

#include <gtest/gtest.h>

// Runs as a plain process (one rank, no MPI) and as 3 ranks under mpirun (CMakeLists.txt): the
// claims hold for any number of ranks.
namespace rampmerge::dist {
namespace {

// MPI is initialised once per process and finalised at its end: one Ranks for every test.
class RanksEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { ranks = new Ranks(); }
  void TearDown() override { delete ranks; }
  static inline Ranks* ranks = nullptr;
};
const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new RanksEnvironment);

const Ranks& ranks() { return *RanksEnvironment::ranks; }

TEST(Ranks, KnowsWhetherMpiStartedIt) {
  const Ranks& r = ranks();
  EXPECT_EQ(r.mpi(), Ranks::launched_by_mpi());
  EXPECT_GE(r.rank(), 0);
  EXPECT_LT(r.rank(), r.size());
  EXPECT_EQ(r.root(), r.rank() == 0);
  if (!r.mpi()) {
    EXPECT_EQ(r.size(), 1);
  }
  EXPECT_EQ(r.describe(), "rank " + std::to_string(r.rank()) + " of " + std::to_string(r.size()));
}

TEST(Ranks, LauncherVariablesAreRecognised) {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "OPAL_PREFIX"})
    EXPECT_TRUE(Ranks::is_launcher_variable(v)) << v;
  for (const char* v : {"PATH", "SUMO_HOME", "HOME", "OMP_NUM_THREADS"})
    EXPECT_FALSE(Ranks::is_launcher_variable(v)) << v;
}

TEST(RanksCollectives, BytesGoWhereTheySayInRankOrder) {
  const Ranks& r = ranks();
  const std::string mine = std::string(size_t(r.rank()) * 3, 'x') + std::to_string(r.rank());
  const auto at_root = r.gather(mine);
  if (r.root()) {
    ASSERT_EQ(int(at_root.size()), r.size());
    for (int k = 0; k < r.size(); ++k)
      EXPECT_EQ(at_root[size_t(k)], std::string(size_t(k) * 3, 'x') + std::to_string(k));
  } else {
    EXPECT_TRUE(at_root.empty());
  }
  const auto everywhere = r.all_gather(mine);
  ASSERT_EQ(int(everywhere.size()), r.size());
  for (int k = 0; k < r.size(); ++k)
    EXPECT_EQ(everywhere[size_t(k)], std::string(size_t(k) * 3, 'x') + std::to_string(k));
  EXPECT_EQ(r.broadcast(r.root() ? "from the root" : "ignored"), "from the root");
  std::vector<std::string> parts;
  if (r.root())
    for (int k = 0; k < r.size(); ++k) parts.push_back("part " + std::to_string(k));
  EXPECT_EQ(r.scatter(parts), "part " + std::to_string(r.rank()));
  EXPECT_EQ(r.sum(r.rank() + 1), int64_t(r.size()) * (r.size() + 1) / 2);
  r.barrier();
}

}  // namespace
}  // namespace rampmerge::dist
