#include "client/units.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

namespace siloflow::cli {
namespace {

TEST(Units, LengthsInCentimetresMillimetresMetresAndDiameters) {
  EXPECT_DOUBLE_EQ(parse_length("1cm", "--radius").cm(0.1), 1.0);
  EXPECT_DOUBLE_EQ(parse_length("10mm", "--radius").cm(0.1), 1.0);
  EXPECT_DOUBLE_EQ(parse_length("0.4m", "--width").cm(0.1), 40.0);
  EXPECT_DOUBLE_EQ(parse_length("2.5", "--radius").cm(0.1), 2.5);  // plain numbers are CGS
  const Length gap = parse_length("1.10d", "--gap");
  EXPECT_TRUE(gap.in_diameters);
  EXPECT_DOUBLE_EQ(gap.diameters(0.1), 1.10);
  EXPECT_DOUBLE_EQ(parse_length("0.11", "--gap").diameters(0.1), 1.1);
}

TEST(Units, TimesAndAngles) {
  EXPECT_DOUBLE_EQ(parse_time_s("2us", "--dt"), 2e-6);
  EXPECT_DOUBLE_EQ(parse_time_s("20ms", "--max-time"), 0.02);
  EXPECT_DOUBLE_EQ(parse_time_s("1e-6", "--dt"), 1e-6);
  EXPECT_DOUBLE_EQ(parse_angle_deg("30deg", "--beta"), 30.0);
  EXPECT_DOUBLE_EQ(parse_angle_deg("60", "--beta"), 60.0);
}

TEST(Units, MalformedInputNamesTheOptionAndTheText) {
  try {
    parse_length("1xx", "--radius");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(),
                 "--radius: unknown unit 'xx' in '1xx' (expected a length such as 1cm, 10mm, "
                 "0.01m or 1.10d (bead diameters))");
  }
  EXPECT_THROW(parse_length("cm", "--radius"), UsageError);
  EXPECT_THROW(parse_length("nan", "--radius"), UsageError);
  EXPECT_THROW(parse_length("inf", "--width"), UsageError);
  EXPECT_THROW(parse_number("0.2cm", "--wall-friction"), UsageError);
  EXPECT_THROW(parse_time_s("3parsecs", "--dt"), UsageError);
}

// The cases the Python client's parser passes too (tests/unit/units_cases_test.py runs them there):
// one grammar, units/units.json, two parsers that cannot drift.
TEST(Units, TheSharedCases) {
  std::ifstream in(SILOFLOW_UNITS_CASES);
  ASSERT_TRUE(in) << SILOFLOW_UNITS_CASES;
  const auto cases = nlohmann::json::parse(in)["cases"];
  ASSERT_GT(cases.size(), 20u);
  for (const auto& c : cases) {
    const std::string kind = c["kind"], text = c["text"];
    SCOPED_TRACE(kind + " '" + text + "'");
    auto parse = [&]() -> std::pair<double, bool> {
      if (kind == "length") {
        const Length l = parse_length(text, "x");
        return {l.value, l.in_diameters};
      }
      if (kind == "time") return {parse_time_s(text, "x"), false};
      if (kind == "angle") return {parse_angle_deg(text, "x"), false};
      return {parse_number(text, "x"), false};
    };
    if (c.value("error", false)) {
      EXPECT_THROW(parse(), UsageError);
      continue;
    }
    const auto [value, in_diameters] = parse();
    const double want = c["value"];
    // The same decimal text through from_chars and Python's float(): equal to 1 ulp or so.
    EXPECT_NEAR(value, want, 1e-12 * std::max(1.0, std::abs(want)));
    EXPECT_EQ(in_diameters, c.value("in_diameters", false));
  }
}

}  // namespace
}  // namespace siloflow::cli
