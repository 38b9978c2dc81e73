// Where a geometry does not change the longitudinal problem, it changes no result: the ideal
// tables and the constant-ego standard test of the 1-lane taper equal those of the parallel-type
// ramp, the curved ramp, the taper beside a two-lane highway and a generated geometry, cell for
// cell, and so do the environment's episodes, step count and final state included.
//
// Why they may be equal: x is arc length along each vehicle's route, junction lanes included;
// the bridge's vehicles run under speed mode 0, so speed limits bind SUMO-driven traffic only;
// that traffic never enters the bridge's lanes; curvature, join angle and lane width move no x.
// What does change the problem, and is tested below for why:
//  - a ramp path shorter than the largest L (refused: geometry_refusal_test);
//  - lane lengths that are not exact binary fractions upstream of the ego, as netconvert's
//    junction lanes (3.44 m, 3.90 m) are: SUMO's positions then carry 1e-14 m of rounding, and a
//    vehicle that should reach the goal line exactly at the end of a step (every grid cell at
//    25 m/s: L is a multiple of 2.5 m) stops short by 3e-14 m and merges one step later. In the
//    standard test that changes random-traffic cells. tools/make_network pins junction lanes to
//    multiples of 0.25 m (--junction-grid) so its geometries reproduce the taper exactly.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>

#include "env/runner.hpp"
#include "geometry/geometry_sumo_world.hpp"
#include "policy/policy.hpp"
#include "run_command.hpp"

namespace rampmerge::sumo {
namespace {

namespace fs = std::filesystem;
using config::TrafficPolicy;

// The geometries compared with the taper, by folder.
std::vector<std::pair<std::string, fs::path>> others() {
  return {{"parallel", testing::geometry_dir("parallel")},
          {"curved", testing::geometry_dir("curved")},
          {"taper_2lane", testing::geometry_dir("taper_2lane")},
          {"generated", testing::geometry_dir("generated")}};
}

// Runs `fn` in a child process (libsumo holds one simulation per process, so each geometry gets
// its own) and returns what it returned. A child that fails or aborts fails the test.
std::string in_child(const std::function<std::string()>& fn) {
  static int counter = 0;
  const fs::path out =
      fs::temp_directory_path() /
      ("rampmerge_geo_child_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 0;
    std::string text;
    try {
      text = fn();
    } catch (const std::exception& e) {
      text = std::string("ERROR ") + e.what();
      code = 3;
    }
    std::ofstream(out) << text;
    std::_Exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string text = testing::read_text(out);
  fs::remove(out);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "child failed (status " << status << "): " << text;
  return text;
}

// One line per episode of the constant-ego test grid on `network`: cell, policy, episode,
// outcome, steps, the sum of every vehicle's x and speed over all steps, and the final state.
std::string episodes(const fs::path& network, config::SceneKind kind,
                     const config::TestConfig& grid) {
  auto c = testing::config_on(network, kind);
  c.test = grid;
  testing::GeometryWorld w(c);
  const Limits& lim = c.scene.limits;
  auto ego = policy::make_fixed_ego_policy("constant", lim);
  auto constant = policy::make_traffic_policy(TrafficPolicy::kConstant, lim);
  auto random = policy::make_traffic_policy(TrafficPolicy::kRandom, lim);
  env::Controllers ctl;
  ctl.merge = ego.get();
  ctl.traffic = {constant.get(), random.get(), nullptr};
  struct Sum : env::StepObserver {
    double sum = 0.0;
    void on_step(const env::MergeEnv& e, std::span<const double>) override {
      for (const auto& v : e.snapshot().vehicles) sum += v.x_m + v.speed_mps;
    }
  } sum;
  env::EpisodeRunner runner;
  std::ostringstream out;
  char buf[64];
  const auto cells = scenario::test_grid(c.test);
  for (size_t i = 0; i < cells.size(); ++i) {
    for (TrafficPolicy p : c.test.traffic_policies) {
      const int n = p == TrafficPolicy::kRandom ? c.test.random_episodes : 1;
      for (int e = 0; e < n; ++e) {
        sum.sum = 0.0;
        const auto sc = scenario::test_scenario(c, cells[i], p);
        const auto st = runner.run(
            *w.env, sc, derive_seed(c.seed, "geometry", uint64_t(i * 100 + size_t(e))), ctl, &sum);
        out << i << ' ' << config::to_string(p) << ' ' << e << ' ' << reward::to_string(st.outcome)
            << ' ' << st.steps;
        std::snprintf(buf, sizeof buf, " %.17g", sum.sum);
        out << buf;
        for (const auto& v : w.env->snapshot().vehicles) {
          std::snprintf(buf, sizeof buf, " %d:%d:%.17g:%.17g", v.slot, int(v.lane), v.x_m,
                        v.speed_mps);
          out << buf;
        }
        out << '\n';
      }
    }
  }
  return out.str();
}

// Whether two episode lines agree: the same words, numbers within `tol` (colon-separated fields).
bool same_episode(const std::string& a, const std::string& b, double tol) {
  auto split = [](const std::string& s) {
    std::vector<std::string> f;
    std::string cur;
    for (char ch : s) {
      if (ch == ' ' || ch == ':') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    f.push_back(cur);
    return f;
  };
  const auto fa = split(a), fb = split(b);
  if (fa.size() != fb.size()) return false;
  for (size_t i = 0; i < fa.size(); ++i) {
    if (fa[i] == fb[i]) continue;
    char* ea = nullptr;
    char* eb = nullptr;
    const double da = std::strtod(fa[i].c_str(), &ea), db = std::strtod(fb[i].c_str(), &eb);
    if (*ea != '\0' || *eb != '\0' || !(std::abs(da - db) <= tol * std::max(1.0, std::abs(da))))
      return false;
  }
  return true;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void expect_same_episodes(const std::string& reference, const std::string& other,
                          const std::string& name) {
  const auto ref = lines(reference), got = lines(other);
  ASSERT_GT(ref.size(), 10u) << reference;
  ASSERT_EQ(got.size(), ref.size()) << name << ": " << other.substr(0, 500);
  int differ = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    if (!same_episode(ref[i], got[i], 1e-9)) {
      if (++differ <= 5)
        ADD_FAILURE() << name << " differs from the taper:\n  taper: " << ref[i] << "\n  " << name
                      << ": " << got[i];
    }
  }
  EXPECT_EQ(differ, 0) << name << ": " << differ << " of " << ref.size() << " episodes differ";
}

TEST(GeometryEquivalence, ThreeVehicleEpisodesEqualTheTapersStepCountAndFinalStateIncluded) {
  config::TestConfig grid;  // the standard grid: 648 cells
  grid.random_episodes = 1;
  grid.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  const std::string taper = in_child([&] {
    return episodes(testing::geometry_dir("taper"), config::SceneKind::kThreeVehicle, grid);
  });
  for (const auto& [name, dir] : others()) {
    SCOPED_TRACE(name);
    // (a lambda may not capture a structured binding before C++20's P1091 reached clang 16)
    const auto& net = dir;
    expect_same_episodes(
        taper, in_child([&] { return episodes(net, config::SceneKind::kThreeVehicle, grid); }),
        name);
  }
}

TEST(GeometryEquivalence, FullSceneStreamsEqualTheTapers) {
  // the stream crosses every junction of the traffic path and regenerates upstream
  config::TestConfig grid;
  grid.ramp_lengths_m = {10.0, 60.0, 150.0};
  grid.differentials_m = {-20.0, 0.0, 20.0};
  grid.gaps_m = {5.0, 25.0, 100.0};
  grid.random_episodes = 1;
  grid.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  const std::string taper = in_child([&] {
    return episodes(testing::geometry_dir("taper"), config::SceneKind::kFullScene, grid);
  });
  for (const auto& [name, dir] : others()) {
    SCOPED_TRACE(name);
    const auto& net = dir;  // (as above)
    expect_same_episodes(
        taper, in_child([&] { return episodes(net, config::SceneKind::kFullScene, grid); }), name);
  }
}

// `rampmerge <command> --config FILE --out DIR`, FILE the standard three-vehicle test on
// `network` with 2 random episodes per cell (reactive traffic needs a trained network). Returns
// DIR, or "" with the reason in `why`.
fs::path run_command(const std::string& command, const std::string& tag, const fs::path& network,
                     std::string& why) {
  const fs::path dir = testing::fresh_dir(command + "_" + tag);
  const fs::path cfg = dir / "config.toml";
  std::ofstream(cfg)
      << "seed = 1\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" << network.string()
      << "\"\n[test]\nrandom_episodes = 2\ntraffic_policies = [\"constant\", \"random\"]\n";
  const std::string args = command + " --config '" + cfg.string() + "' --out '" +
                           (dir / "out").string() + "'" +
                           (command == "test" ? " --ego constant --jobs 2" : "");
  const auto r = testing::run_rampmerge(args);
  if (r.exit_code != 0) {
    why = "rampmerge " + args + " failed (" + std::to_string(r.exit_code) + "): " + r.err;
    return {};
  }
  return dir / "out";
}

// Skips unless `rampmerge <command>` is built.
bool has_command(const std::string& command) {
  const auto r = testing::run_rampmerge("--help");
  return r.exit_code == 0 && r.out.find("\n  " + command + " ") != std::string::npos;
}

TEST(GeometryEquivalence, StandardTestOfTheConstantEgoEqualsTheTapersCellForCell) {
  if (!has_command("test"))
    GTEST_SKIP() << "rampmerge test is not built (rampmerge --help lists no 'test')";
  std::string why;
  const fs::path taper = run_command("test", "taper", testing::geometry_dir("taper"), why);
  ASSERT_FALSE(taper.empty()) << why;
  const std::string expected = testing::read_text(taper / "collisions.csv");
  ASSERT_GT(lines(expected).size(), 1000u);  // 648 cells x 2 policies
  for (const auto& [name, dir] : others()) {
    SCOPED_TRACE(name);
    const fs::path out = run_command("test", name, dir, why);
    ASSERT_FALSE(out.empty()) << why;
    EXPECT_EQ(testing::read_text(out / "collisions.csv"), expected);
  }
}

TEST(GeometryEquivalence, IdealTablesEqualTheTapersCellForCell) {
  if (!has_command("ideal"))
    GTEST_SKIP() << "rampmerge ideal is not built (rampmerge --help lists no 'ideal')";
  std::string why;
  const fs::path taper = run_command("ideal", "taper", testing::geometry_dir("taper"), why);
  ASSERT_FALSE(taper.empty()) << why;
  const std::string expected = testing::read_text(taper / "ideal.csv");
  ASSERT_GT(lines(expected).size(), 1000u);  // 648 cells x 2 tables
  for (const auto& [name, dir] : others()) {
    SCOPED_TRACE(name);
    const fs::path out = run_command("ideal", name, dir, why);
    ASSERT_FALSE(out.empty()) << why;
    EXPECT_EQ(testing::read_text(out / "ideal.csv"), expected);
  }
}

// The curved ramp again, with netconvert's own junction lengths (3.90 m, not pinned).
fs::path unpinned_curved() {
  const fs::path dir = testing::fresh_dir("unpinned_curved") / "curved";
  const auto r = testing::make_network(
      dir,
      "--ramp-length 200 --ramp-radius 150 --join-angle 30 --taper-length 120 "
      "--lane-width 3.5 --ramp-speed 22.22 --junction-grid 0");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir;
}

// Where the geometry changes the problem: lengths that are not exact binary fractions.
// Lane lengths that are not binary fractions (netconvert's own junction lanes) leave ~1e-14 m of
// rounding in SUMO's positions. A front due exactly on the goal line then ends a hair short of it;
// the merge rule's 1e-9 m tolerance (core/kinematics.hpp) still merges it in that step.
TEST(GeometryEquivalence, InexactJunctionLengthsStillMergeAnExactArrivalOnTime) {
  const fs::path unpinned = unpinned_curved();
  // the ego starts on the ramp edge, upstream of the junction lane, and at 25 m/s covers exactly
  // 2.5 m per step: 150 m in 60 steps
  auto arrival = [](const fs::path& dir) {
    return in_child([&] {
      testing::GeometryWorld w(testing::config_on(dir, config::SceneKind::kTwoVehicle));
      scenario::Scenario sc;
      sc.kind = config::SceneKind::kTwoVehicle;
      scenario::VehicleSpec ego, traffic;
      ego.role = scenario::Role::kEgo;
      ego.lane = scenario::LaneGroup::kRamp;
      ego.x_m = -150.0;
      traffic.x_m = -500.0;
      sc.vehicles = {ego, traffic};
      w.env->reset(sc, 1);
      const std::vector<double> a = {0.0, 0.0};
      char buf[128];
      std::string out;
      while (!w.env->done()) {
        w.env->step(a);
        const auto& v = *w.env->snapshot().find(0);
        if (w.env->steps() == 60) {
          std::snprintf(buf, sizeof buf, "x60=%.17g lane60=%d ", v.x_m, int(v.lane));
          out += buf;
        }
      }
      return out + "merged=" + std::to_string(w.env->steps());
    });
  };
  const std::string pinned = arrival(testing::geometry_dir("curved"));
  EXPECT_EQ(pinned, "x60=0 lane60=1 merged=60");  // on the goal line, in the traffic lane
  const std::string inexact = arrival(unpinned);
  double x60 = 1.0;
  int lane60 = -1, merged = -1;
  ASSERT_EQ(std::sscanf(inexact.c_str(), "x60=%lg lane60=%d merged=%d", &x60, &lane60, &merged), 3)
      << inexact;
  EXPECT_NE(x60, 0.0) << "the unpinned lengths should leave rounding in the position: " << inexact;
  EXPECT_LT(std::abs(x60), 1e-12) << inexact;
  EXPECT_EQ(lane60, 1) << "merged in the step the front reached the line: " << inexact;
  EXPECT_EQ(merged, 60) << inexact;
}

TEST(GeometryEquivalence, InexactJunctionLengthsGiveTheTapersStandardTest) {
  if (!has_command("test"))
    GTEST_SKIP() << "rampmerge test is not built (rampmerge --help lists no 'test')";
  std::string why;
  const fs::path taper = run_command("test", "taper", testing::geometry_dir("taper"), why);
  ASSERT_FALSE(taper.empty()) << why;
  const fs::path unpinned = run_command("test", "unpinned", unpinned_curved(), why);
  ASSERT_FALSE(unpinned.empty()) << why;
  EXPECT_EQ(testing::read_text(taper / "collisions.csv"),
            testing::read_text(unpinned / "collisions.csv"));
}

}  // namespace
}  // namespace rampmerge::sumo
