#include "dist/ranks.hpp"

#include <gtest/gtest.h>

#include <cstring>

// Runs as a plain process (one rank, no MPI) and as 3 ranks under mpirun (CMakeLists.txt): the
// claims hold for any number of ranks.
namespace rampmerge::dist {
namespace {

// Values whose float sum depends on the order of addition.
float value(int rank, size_t i) {
  return (rank % 2 ? 1e8f : 1.0f) * float(i + 1) / float(rank + 3) + (rank == 2 ? -1e8f : 0.0f);
}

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

TEST(RanksCollectives, MeanInRankOrderIsTheSameBitsOnEveryRank) {
  const Ranks& r = ranks();
  std::vector<float> v(1000);
  for (size_t i = 0; i < v.size(); ++i) v[i] = value(r.rank(), i);
  r.mean_in_rank_order(v);
  // what it must be: every rank's values added in rank order, then scaled by 1/N
  for (size_t i = 0; i < v.size(); ++i) {
    float s = value(0, i);
    for (int k = 1; k < r.size(); ++k) s += value(k, i);
    const float expect = r.size() == 1 ? value(0, i) : s * (1.0f / float(r.size()));
    ASSERT_EQ(std::memcmp(&v[i], &expect, sizeof(float)), 0) << i;
  }
  // and every rank holds those bits
  const std::string mine(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
  const auto all = r.allgather(mine);
  ASSERT_EQ(int(all.size()), r.size());
  for (const auto& a : all) EXPECT_EQ(a, mine);
  std::vector<double> d{1.0 + r.rank(), -2.0};
  r.mean_in_rank_order(d);
  EXPECT_DOUBLE_EQ(d[0], 1.0 + (r.size() - 1) / 2.0);
  EXPECT_DOUBLE_EQ(d[1], -2.0);
}

TEST(RanksCollectives, BytesGoWhereTheySayInRankOrder) {
  const Ranks& r = ranks();
  const std::string mine = std::string(size_t(r.rank()) * 3, 'x') + std::to_string(r.rank());
  const auto all = r.allgather(mine);
  const auto at_root = r.gather(mine);
  ASSERT_EQ(int(all.size()), r.size());
  for (int k = 0; k < r.size(); ++k)
    EXPECT_EQ(all[size_t(k)], std::string(size_t(k) * 3, 'x') + std::to_string(k));
  if (r.root()) {
    EXPECT_EQ(at_root, all);
  } else {
    EXPECT_TRUE(at_root.empty());
  }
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
