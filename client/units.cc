#include "client/units.h"

#include <charconv>
#include <cmath>
#include <utility>

#include "client/units_table.h"

namespace siloflow::cli {
namespace {

struct Split {
  double number;
  std::string_view unit;
};

Split split_number(std::string_view text, std::string_view option, std::string_view expected) {
  auto fail = [&]() -> UsageError {
    return UsageError(std::string(option) + ": '" + std::string(text) + "' is not " +
                      std::string(expected));
  };
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  double v = 0.0;
  const char* first = text.data();
  if (!text.empty() && text.front() == '+') ++first;
  const auto [end, ec] = std::from_chars(first, text.data() + text.size(), v);
  if (ec != std::errc() || end == first) throw fail();
  if (!std::isfinite(v)) throw fail();
  std::string_view unit(end, static_cast<std::size_t>(text.data() + text.size() - end));
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  return {v, unit};
}

template <std::size_t N>
double scaled(std::string_view text, std::string_view option, std::string_view expected,
              const std::pair<std::string_view, double> (&units)[N]) {
  const Split s = split_number(text, option, expected);
  for (const auto& [name, factor] : units) {
    if (s.unit == name) return s.number * factor;
  }
  throw UsageError(std::string(option) + ": unknown unit '" + std::string(s.unit) + "' in '" +
                   std::string(text) + "' (expected " + std::string(expected) + ")");
}

}  // namespace

double parse_number(std::string_view text, std::string_view option) {
  const Split s = split_number(text, option, "a number");
  if (!s.unit.empty()) {
    throw UsageError(std::string(option) + ": '" + std::string(text) +
                     "' is not a plain number (this option takes no unit)");
  }
  return s.number;
}

Length parse_length(std::string_view text, std::string_view option) {
  constexpr std::string_view expected =
      "a length such as 1cm, 10mm, 0.01m or 1.10d (bead diameters)";
  const Split s = split_number(text, option, expected);
  if (s.unit == units_table::kLengthInDiameters) return {s.number, true};
  return {scaled(text, option, expected, units_table::kLengthCm), false};
}

double parse_time_s(std::string_view text, std::string_view option) {
  return scaled(text, option, "a time such as 0.5s, 20ms or 2us", units_table::kTimeS);
}

double parse_angle_deg(std::string_view text, std::string_view option) {
  return scaled(text, option, "an angle in degrees such as 30 or 30deg", units_table::kAngleDeg);
}

double parse_beta_deg(const std::string& text, const char* option) {
  return parse_angle_deg(text, option);
}
double parse_radius_cm(const std::string& text, const char* option, double diameter_cm) {
  return parse_length(text, option).cm(diameter_cm);
}
double parse_gap_over_d(const std::string& text, const char* option, double diameter_cm) {
  return parse_length(text, option).diameters(diameter_cm);
}
double parse_friction(const std::string& text, const char* option) {
  return parse_number(text, option);
}

}  // namespace siloflow::cli
