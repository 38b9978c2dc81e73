// The one place numbers and lists become text (core/format.hpp).
#include "core/format.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "core/rng.hpp"

namespace rampmerge::format {
namespace {

TEST(Format, NumbersAreTheShortestTextThatReadsBackExactly) {
  EXPECT_EQ(number(0.1), "0.1");
  EXPECT_EQ(number(25.0), "25");
  EXPECT_EQ(number(-0.0), "0");
  EXPECT_EQ(number(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(number(-1.5e-7), "-1.5e-07");
  EXPECT_EQ(number(1e-4), "1e-04");  // fewer characters than 0.0001
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const double v = (uniform01(rng) - 0.5) * std::pow(10.0, uniform(rng, -12.0, 12.0));
    EXPECT_EQ(std::strtod(number(v).c_str(), nullptr), v) << number(v);
    EXPECT_EQ(std::strtod(hex(v).c_str(), nullptr), v) << hex(v);
  }
}

TEST(Format, TomlNumbersStayFloats) {
  EXPECT_EQ(toml_number(25.0), "25.0");
  EXPECT_EQ(toml_number(-1e6), "-1000000.0");
  EXPECT_EQ(toml_number(0.001), "0.001");
  EXPECT_EQ(toml_number(1e-6), "1e-06");
  EXPECT_EQ(toml_number(0.999995), "0.999995");
  EXPECT_EQ(toml_number(1e15), "1e+15");
  EXPECT_EQ(std::strtod(toml_number(0.1 + 0.2).c_str(), nullptr), 0.1 + 0.2);
}

TEST(Format, ForPeopleAndForTables) {
  EXPECT_EQ(brief(1.0 / 3.0), "0.333333");
  EXPECT_EQ(brief(1e6), "1e+06");
  EXPECT_EQ(fixed3(2.5), "2.500");
  EXPECT_EQ(percent(1, 3), "33.3");
  EXPECT_EQ(percent(0, 0), "-");
}

TEST(Format, JoinsAndCsvFields) {
  EXPECT_EQ(join(std::vector<int>{30, 30}, ", "), "30, 30");
  EXPECT_EQ(join(std::vector<int>{}, ","), "");
  EXPECT_EQ(join_numbers(std::vector<double>{5, 12.5, -0.0}, ","), "5,12.5,0");
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
}

}  // namespace
}  // namespace rampmerge::format
