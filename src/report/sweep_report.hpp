#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rampmerge::report {

// A sample's mean and the half-width of its two-sided 95 % confidence interval, Student t with
// n - 1 degrees of freedom (0 for n < 2).
struct MeanCi {
  double mean = 0.0;
  double half_width = 0.0;
  int n = 0;
};
MeanCi mean_ci95(std::span<const double> values);
// The 97.5 % quantile of Student's t with `dof` >= 1 degrees of freedom (exact to 3 decimals).
double student_t975(int dof);

// One job of a sweep: a variant's seed, trained and selected; its best controller's score on
// the full standard test.
struct SweepRow {
  std::string variant;  // "default", or the --set assignments that make it, joined by " "
  uint64_t seed = 0;
  int64_t episodes = 0;       // training episodes of the run
  std::string checkpoint;     // best.ckpt's source file
  int64_t best_episode = 0;   // the episodes behind it
  int64_t test_episodes = 0;  // of the standard test
  int64_t collisions = 0;
  int64_t stalls = 0;
  int64_t excess = 0;  // over the best achievable
  double wall_s = 0.0;
};

// sweep.csv: one row per job, in the order given.
std::string sweep_csv(const std::vector<SweepRow>& rows);
// sweep.md: per variant (in order of first appearance), the jobs' seeds and the mean and 95 % CI
// of collisions, stalls and excess.
std::string sweep_markdown(const std::vector<SweepRow>& rows);

}  // namespace rampmerge::report
