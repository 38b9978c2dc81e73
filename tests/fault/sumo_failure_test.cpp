// SUMO failures mid-run (issue 16 item 6): a vehicle removed from SUMO behind the bridge's back
// (the bridge's test hook, Bridge::kVanishHookVariable), and a network whose lanes do not connect
// as its geometry.toml claims. train, test and simulate stop with exit 1 and a message naming
// the call, the vehicle and the episode (train: its index; test: its cell and seed; simulate:
// both), never abort; train leaves a checkpoint of the last complete episode that --resume
// continues from, to the bytes of a run without the fault.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "agent/checkpoint.hpp"
#include "fault_util.hpp"
#include "sumo/bridge.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::fault_path;
using testing::read_bytes;
using testing::run_rampmerge;
using testing::run_rampmerge_under;

// Vehicle slot 1 (the rear traffic vehicle) vanishes after step 3 of the bridge's episode `e`.
std::string vanish(int episode) {
  return std::string("env ") + sumo::Bridge::kVanishHookVariable + "=" + std::to_string(episode) +
         ":3:1";
}

void expect_sumo_failure(const testing::CommandResult& r, int episode) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string vehicle = "vehicle 'e" + std::to_string(episode) + ".1'";
  EXPECT_THAT(r.err, ::testing::HasSubstr(vehicle)) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("bridge refused Simulation::step")) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("SUMO removed the vehicle at x = ")) << r.err;
  for (const char* crash : {"internal error", "terminate", "Aborted", "Sanitizer"})
    EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr(crash))) << r.err;
}

TEST(SumoFailure, TrainStopsNamingEpisodeCallAndVehicleThenResumes) {
  const fs::path config = testing::quick_fault_config();
  const fs::path reference = fault_path("reference"), run = fault_path("run");
  const std::string args = " --config " + config.string() + " --episodes 8 --checkpoint-every 2";
  ASSERT_EQ(run_rampmerge("train --out " + reference.string() + args).exit_code, 0);

  const auto failed = run_rampmerge_under(vanish(5), "train --out " + run.string() + args);
  expect_sumo_failure(failed, 5);
  EXPECT_THAT(failed.err, ::testing::HasSubstr("training episode 5:")) << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr("after episode 4")) << failed.err;
  // the checkpoint of episode 4 is whole, and --resume continues from it
  EXPECT_NO_THROW((void)agent::CheckpointFile::read(run / "resume.ckpt"));
  EXPECT_EQ(read_bytes(run / "resume.ckpt"),
            read_bytes(reference / "checkpoints/ckpt_0000000004.ckpt"));
  const auto resumed = run_rampmerge("train --resume --out " + run.string() + args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  for (const char* f : {"metrics.csv", "resume.ckpt", "checkpoints/ckpt_0000000008.ckpt"})
    EXPECT_EQ(read_bytes(run / f), read_bytes(reference / f)) << f;
}

// Between periodic checkpoints: resume.ckpt holds the last complete episode, not the last
// periodic checkpoint. A replay of 64 transitions wraps within an episode, so the dropped episode
// overwrote transitions that the checkpoint must hold again.
TEST(SumoFailure, TrainWritesTheLastCompleteEpisodeBetweenCheckpoints) {
  const fs::path config = testing::quick_fault_config("[learner]\nreplay_capacity = 64\n");
  const fs::path reference = fault_path("reference"), upto5 = fault_path("upto5"),
                 run = fault_path("run");
  const std::string args = " --config " + config.string() + " --checkpoint-every 4";
  ASSERT_EQ(run_rampmerge("train --episodes 8 --out " + reference.string() + args).exit_code, 0);
  ASSERT_EQ(run_rampmerge("train --episodes 5 --out " + upto5.string() + args).exit_code, 0);

  const auto failed =
      run_rampmerge_under(vanish(6), "train --episodes 8 --out " + run.string() + args);
  expect_sumo_failure(failed, 6);
  EXPECT_THAT(failed.err, ::testing::HasSubstr("training episode 6:")) << failed.err;
  EXPECT_THAT(failed.err, ::testing::HasSubstr("resume.ckpt holds the run after episode 5"))
      << failed.err;
  // the state after episode 5, as a run of 5 episodes leaves it, and its 5 metrics rows
  EXPECT_EQ(read_bytes(run / "resume.ckpt"), read_bytes(upto5 / "resume.ckpt"));
  EXPECT_EQ(read_bytes(run / "metrics.csv"), read_bytes(upto5 / "metrics.csv"));
  const auto resumed = run_rampmerge("train --resume --episodes 8 --out " + run.string() + args);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  for (const char* f : {"metrics.csv", "resume.ckpt", "checkpoints/ckpt_0000000008.ckpt"})
    EXPECT_EQ(read_bytes(run / f), read_bytes(reference / f)) << f;
}

TEST(SumoFailure, TestStopsNamingCallAndVehicleAndWritesNoReport) {
  const fs::path out = fault_path("test_out");
  const auto r =
      run_rampmerge_under(vanish(1), "test --config " + testing::quick_fault_config().string() +
                                         " --ego constant --out " + out.string());
  expect_sumo_failure(r, 1);
  // the one cell of the quick config, and the episode's seed
  EXPECT_THAT(r.err, ::testing::HasSubstr("episode of cell ramp 50 m, differential 0 m, gap 25 m, "
                                          "seed "))
      << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "collisions.csv"));
}

TEST(SumoFailure, SimulateStopsNamingCallAndVehicle) {
  const auto r = run_rampmerge_under(
      vanish(2), "simulate --config " + testing::quick_fault_config().string() + " --episodes 3");
  expect_sumo_failure(r, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("simulate episode 2 of 3: episode of cell ramp "))
      << r.err;
  EXPECT_EQ(r.out, "") << "no tally for a run that failed";
}

// A copy of the taper network whose geometry.toml lists the traffic lanes out of driving order.
TEST(SumoFailure, LanesThatDoNotConnectAsGeometryClaimsAreRefused) {
  const fs::path net = fault_path("net");
  fs::copy(RAMPMERGE_SOURCE_DIR "/sumo_networks/taper", net);
  std::string geometry = read_bytes(net / "geometry.toml");
  const std::string order = "[\"hw_in_0\", \"acc_1\", \"hw_out_0\"]";
  ASSERT_NE(geometry.find(order), std::string::npos);
  geometry.replace(geometry.find(order), order.size(), "[\"acc_1\", \"hw_in_0\", \"hw_out_0\"]");
  testing::write_bytes(net / "geometry.toml", geometry);
  const fs::path config = fault_path("bad_net.toml");
  std::ofstream(config) << "[scene]\nkind = \"three_vehicle\"\nnetwork = \"" << net.string()
                        << "\"\n[train]\neval_grid_fraction = 0.0\nfinalists = 0\n";
  for (const std::string& cmd :
       {"simulate --config " + config.string() + " --episodes 1",
        "train --config " + config.string() + " --episodes 1 --out " + fault_path("o").string(),
        "test --config " + config.string() + " --ego constant --out " + fault_path("t").string()}) {
    SCOPED_TRACE(cmd);
    const auto r = run_rampmerge(cmd);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr((net / "geometry.toml").string())) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("the lanes don't connect")) << r.err;
    EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("internal error"))) << r.err;
  }
}

}  // namespace
}  // namespace rampmerge
