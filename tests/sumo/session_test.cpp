#include "sumo/session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <libsumo/libsumo.h>

#include "core/error.hpp"
#include "sumo/guard.hpp"
#include "sumo_world.hpp"

namespace rampmerge::sumo {
namespace {

SessionOptions taper() {
  SessionOptions o;
  o.net_file = testing::source_dir() / "sumo_networks" / "taper" / "taper.net.xml";
  return o;
}

TEST(SumoSession, UsesTheProjectOptions) {
  SumoSession s(taper());
  const auto& a = s.args();
  auto has = [&](const std::string& k, const std::string& v) {
    for (size_t i = 0; i + 1 < a.size(); ++i) {
      if (a[i] == k && a[i + 1] == v) return true;
    }
    return false;
  };
  EXPECT_TRUE(has("--step-length", "0.1"));  // the shortest text that reads back as 0.1
  EXPECT_TRUE(has("--step-method.ballistic", "true"));
  EXPECT_TRUE(has("--collision.action", "warn"));
  EXPECT_TRUE(has("--collision.mingap-factor", "0"));
  EXPECT_TRUE(has("--time-to-teleport", "-1"));
  EXPECT_DOUBLE_EQ(s.time_s(), 0.0);
  s.step();
  EXPECT_NEAR(s.time_s(), 0.1, 1e-12);
  EXPECT_THAT(SumoSession::version(), ::testing::HasSubstr("1.15")) << SumoSession::version();
}

TEST(SumoSession, SecondLiveSessionThrows) {
  SumoSession first(taper());
  EXPECT_THROW({ SumoSession second(taper()); }, SumoError);
  first.step();  // the first one is untouched
}

TEST(SumoSession, CanStartAgainAfterClosing) {
  { SumoSession a(taper()); }
  SumoSession b(taper());
  b.step();
  EXPECT_NEAR(b.time_s(), 0.1, 1e-12);
}

TEST(SumoSession, MissingNetworkIsReportedBeforeSumoStarts) {
  SessionOptions o = taper();
  o.net_file = "/nonexistent/taper.net.xml";
  try {
    SumoSession s(o);
    FAIL() << "expected SumoError";
  } catch (const SumoError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("/nonexistent/taper.net.xml"))
        << e.what();
  }
  SumoSession ok(taper());  // the failed attempt left no live session behind
}

TEST(SumoSession, LibsumoExceptionsBecomeSumoErrorWithCallVehicleAndTime) {
  SumoSession s(taper());
  s.step();
  try {
    detail::guarded("Vehicle::getSpeed", "ghost",
                    [] { return libsumo::Vehicle::getSpeed("ghost"); });
    FAIL() << "expected SumoError";
  } catch (const SumoError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, ::testing::HasSubstr("Vehicle::getSpeed")) << m;
    EXPECT_THAT(m, ::testing::HasSubstr("vehicle 'ghost'")) << m;
    EXPECT_THAT(m, ::testing::HasSubstr("t=0.10 s")) << m;
  }
}

}  // namespace
}  // namespace rampmerge::sumo
