#include "report/sweep_report.hpp"

#include <cmath>

#include "core/format.hpp"

namespace rampmerge::report {

namespace {

// two-sided 97.5 % quantiles of Student's t, 1..30 degrees of freedom
constexpr double kT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                            2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                            2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};

std::string fixed1(double v) { return fmt::format("{:.1f}", v); }

}  // namespace

double student_t975(int dof) {
  if (dof < 1) return 0.0;
  if (dof <= 30) return kT975[dof - 1];
  if (dof <= 40) return 2.021;
  if (dof <= 60) return 2.000;
  if (dof <= 120) return 1.980;
  return 1.960;
}

MeanCi mean_ci95(std::span<const double> v) {
  MeanCi m;
  m.n = int(v.size());
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= double(v.size());
  if (v.size() < 2) return m;
  double ss = 0.0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  const double sd = std::sqrt(ss / double(v.size() - 1));
  m.half_width = student_t975(m.n - 1) * sd / std::sqrt(double(v.size()));
  return m;
}

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  std::string s =
      "variant,seed,episodes,checkpoint,best_episode,test_episodes,collisions,stalls,excess,"
      "wall_s\n";
  for (const auto& r : rows) {
    s += format::csv_field(r.variant) + "," + std::to_string(r.seed) + "," +
         std::to_string(r.episodes) + "," + format::csv_field(r.checkpoint) + "," +
         std::to_string(r.best_episode) + "," + std::to_string(r.test_episodes) + "," +
         std::to_string(r.collisions) + "," + std::to_string(r.stalls) + "," +
         std::to_string(r.excess) + "," + fmt::format("{:.1f}", r.wall_s) + "\n";
  }
  return s;
}

std::string sweep_markdown(const std::vector<SweepRow>& rows) {
  std::vector<std::string> variants;
  for (const auto& r : rows) {
    bool seen = false;
    for (const auto& v : variants) seen |= v == r.variant;
    if (!seen) variants.push_back(r.variant);
  }
  std::string s =
      "# Sweep\n\nEach job: training, then the stall-aware pick of its checkpoints on the full "
      "standard test (best.csv). Mean and 95 % confidence interval over seeds (Student t).\n\n"
      "| variant | seeds | collisions | stalls | excess over best achievable |\n"
      "|---|---|---:|---:|---:|\n";
  auto cell = [](const MeanCi& m) {
    return m.n < 2 ? fixed1(m.mean)
                   : fixed1(m.mean) + " ± " + fixed1(m.half_width) + " [" +
                         fixed1(m.mean - m.half_width) + ", " + fixed1(m.mean + m.half_width) + "]";
  };
  for (const auto& v : variants) {
    std::vector<double> c, st, ex;
    std::vector<std::string> seeds;
    for (const auto& r : rows) {
      if (r.variant != v) continue;
      c.push_back(double(r.collisions));
      st.push_back(double(r.stalls));
      ex.push_back(double(r.excess));
      seeds.push_back(std::to_string(r.seed));
    }
    s += "| " + v + " | " + format::join(seeds, ", ") + " | " + cell(mean_ci95(c)) + " | " +
         cell(mean_ci95(st)) + " | " + cell(mean_ci95(ex)) + " |\n";
  }
  s += "\n## Jobs\n\n| variant | seed | episodes | best checkpoint | collisions | stalls | excess |"
       " wall s |\n|---|---:|---:|---|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    s += "| " + r.variant + " | " + std::to_string(r.seed) + " | " + std::to_string(r.episodes) +
         " | " + r.checkpoint + " | " + std::to_string(r.collisions) + " | " +
         std::to_string(r.stalls) + " | " + std::to_string(r.excess) + " | " +
         fmt::format("{:.0f}", r.wall_s) + " |\n";
  }
  return s;
}

}  // namespace rampmerge::report
