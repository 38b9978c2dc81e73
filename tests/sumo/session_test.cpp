#include "sumo/session.hpp"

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
  EXPECT_NE(SumoSession::version().find("1.15"), std::string::npos) << SumoSession::version();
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
    EXPECT_NE(std::string(e.what()).find("/nonexistent/taper.net.xml"), std::string::npos) << e.what();
  }
  SumoSession ok(taper());  // the failed attempt left no live session behind
}

TEST(SumoSession, LibsumoExceptionsBecomeSumoErrorWithCallVehicleAndTime) {
  SumoSession s(taper());
  s.step();
  try {
    detail::guarded("Vehicle::getSpeed", "ghost", [] { return libsumo::Vehicle::getSpeed("ghost"); });
    FAIL() << "expected SumoError";
  } catch (const SumoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Vehicle::getSpeed"), std::string::npos) << m;
    EXPECT_NE(m.find("vehicle 'ghost'"), std::string::npos) << m;
    EXPECT_NE(m.find("t=0.10 s"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace rampmerge::sumo
