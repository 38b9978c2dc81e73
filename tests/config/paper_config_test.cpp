// configs/paper/<scene>.toml hold the paper's exact settings (docs/model.md §7): every key whose
// default departs from the paper is set back to the paper's value there, and nothing else differs
// from the scene's config. A departure is global (a key's default, config::paper_departures) or
// one scene's (a key its configs/<scene>.toml sets, the table below).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <vector>

#include "config/config.hpp"
#include "config/schema.hpp"

namespace rampmerge::config {
namespace {

const std::filesystem::path kSource = RAMPMERGE_SOURCE_DIR;

// key -> value text of every key of a resolved config (its TOML lines)
std::map<std::string, std::string> keys_of(const Config& c) {
  std::map<std::string, std::string> out;
  std::istringstream in(to_toml(c));
  std::string line, table;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      table = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    std::string value = line.substr(eq + 3);
    value = value.substr(0, value.find("  #"));
    out[(table.empty() ? "" : table + ".") + line.substr(0, eq)] = value;
  }
  return out;
}

// The departures of one scene only, measured on that scene (docs/results.md): its config sets the
// key, and the key's default stays the paper's value.
const std::map<std::string, std::vector<PaperValue>>& scene_departures() {
  static const std::map<std::string, std::vector<PaperValue>> table = {
      {"two_vehicle", {}},
      {"three_vehicle", {}},
      {"full_scene", {{"learner.sigma_decay", "0.999995"}}},
  };
  return table;
}

std::vector<PaperValue> departures_of(const std::string& scene) {
  std::vector<PaperValue> out = paper_departures();
  const auto& own = scene_departures().at(scene);
  out.insert(out.end(), own.begin(), own.end());
  return out;
}

TEST(PaperConfigs, SetEveryDepartureBackAndNothingElse) {
  ASSERT_FALSE(paper_departures().empty());
  const Config defaults;
  const auto d0 = keys_of(defaults);
  for (const char* scene : {"two_vehicle", "three_vehicle", "full_scene"}) {
    const Config paper =
        load_config(kSource / "configs" / "paper" / (std::string(scene) + ".toml"));
    const Config ours = load_config(kSource / "configs" / (std::string(scene) + ".toml"));
    EXPECT_EQ(paper.scene.kind, ours.scene.kind);
    const auto p = keys_of(paper), o = keys_of(ours);
    const auto departures = departures_of(scene);
    for (const PaperValue& d : departures) {
      ASSERT_TRUE(p.count(std::string(d.key))) << d.key;
      EXPECT_EQ(p.at(std::string(d.key)), d.value) << scene << ": " << d.key;
      EXPECT_NE(o.at(std::string(d.key)), d.value)
          << scene << ": the default of " << d.key << " is the paper's";
    }
    for (const PaperValue& d : scene_departures().at(scene)) {
      EXPECT_EQ(d0.at(std::string(d.key)), d.value)
          << d.key << ": a scene's departure keeps the paper's value as the key's default";
    }
    for (const auto& [key, value] : o) {
      bool departs = key == "scene.network";  // (written resolved, from another folder)
      for (const PaperValue& d : departures) departs |= key == d.key;
      if (!departs) {
        EXPECT_EQ(p.at(key), value) << scene << ": " << key << " differs from the paper's setting";
      }
    }
  }
}

// The paper's values as the SPEC states them, written out here too, so that a change of the
// departure table cannot silently change what the paper configs mean.
TEST(PaperConfigs, HoldThePapersValues) {
  const Config c = load_config(kSource / "configs" / "paper" / "three_vehicle.toml");
  EXPECT_EQ(c.learner.algorithm, Algorithm::kDdpg);
  EXPECT_EQ(c.learner.hidden, (std::vector<int>{30, 30}));
  EXPECT_EQ(c.learner.actor_lr, 1e-3);
  EXPECT_EQ(c.learner.critic_lr, 1e-3);
  EXPECT_EQ(c.learner.gamma, 0.9);
  EXPECT_EQ(c.learner.replay_capacity, 10000);
  EXPECT_EQ(c.learner.batch_size, 32);
  EXPECT_EQ(c.learner.sigma_decay, 0.999995);
  EXPECT_EQ(c.learner.n_step, 1);
  EXPECT_EQ(c.learner.actor_saturation_penalty, 0.0);
  EXPECT_EQ(c.train.checkpoint_every, 25000);
  EXPECT_EQ(c.scene.limits.dt_s, 0.1);
  EXPECT_EQ(c.scene.limits.a_min_mps2, -5.0);
  EXPECT_EQ(c.scene.limits.a_max_mps2, 4.0);
  EXPECT_EQ(c.reward.success, 1e3);
  EXPECT_EQ(c.reward.collision_at_fault, -1e5);
  EXPECT_EQ(c.reward.collision_not_at_fault, -1e6);
  EXPECT_EQ(c.test.tiv_threshold_s, 0.8);
  EXPECT_EQ(load_config(kSource / "configs" / "paper" / "full_scene.toml").learner.sigma_decay,
            0.999995);
  // the key table marks each departure with the paper's value
  const std::string md = schema_markdown();
  EXPECT_THAT(md, ::testing::HasSubstr("| [default; paper: 10000] | replay buffer capacity |"));
  EXPECT_THAT(md, ::testing::HasSubstr("| [default; paper: 25000] | checkpoint period |"));
}

}  // namespace
}  // namespace rampmerge::config
