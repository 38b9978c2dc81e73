// Name tables: one per enum, used for parsing and printing alike.
#include "core/names.hpp"

#include <gtest/gtest.h>

#include "config/config.hpp"
#include "reward/events.hpp"
#include "reward/reward.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge {
namespace {

enum class Colour { kRed, kBlue };
constexpr NameTable<Colour, 2> kColours{{{{Colour::kRed, "red"}, {Colour::kBlue, "blue"}}}};

TEST(NameTable, ParsesWhatItPrints) {
  EXPECT_EQ(kColours.name(Colour::kBlue), "blue");
  EXPECT_EQ(kColours.parse("red"), Colour::kRed);
  EXPECT_FALSE(kColours.parse("green").has_value());
  EXPECT_EQ(kColours.words(), "red, blue");
  static_assert(kColours.name(Colour::kRed) == "red");
}

// Every table of the project round-trips each of its values, and no word is used twice.
template <class E, size_t N>
void round_trips(const NameTable<E, N>& t) {
  for (const auto& [value, word] : t.entries) {
    EXPECT_EQ(t.parse(word), value) << word;
    EXPECT_EQ(t.name(value), word);
  }
}

TEST(NameTable, EveryProjectTableRoundTrips) {
  round_trips(config::kSceneKindNames);
  round_trips(config::kTrafficPolicyNames);
  round_trips(config::kAlgorithmNames);
  round_trips(scenario::kRoleNames);
  round_trips(scenario::kLaneGroupNames);
  round_trips(reward::kOutcomeNames);
  round_trips(reward::kCollisionKindNames);
  EXPECT_EQ(config::to_string(config::SceneKind::kFullScene), "full_scene");
  EXPECT_EQ(reward::to_string(reward::Outcome::kTrafficCollision), "traffic_collision");
}

}  // namespace
}  // namespace rampmerge
