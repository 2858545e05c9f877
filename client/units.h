// Numbers with units on the command line: `1cm`, `10mm`, `1.10d`, `2e-6s`, `30deg`.
// A plain number is CGS (cm, s, g), as in the paper.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace siloflow::cli {

// A command-line mistake: printed as one line, exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command that could not be done (a server's refusal, an unreachable server): printed as one
// line after the command's name, with its exit status.
class CommandError : public std::runtime_error {
 public:
  CommandError(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code(exit_code) {}
  int exit_code;
};

// A length in cm, or in bead diameters when written with the suffix `d`.
struct Length {
  double value;
  bool in_diameters;
  double cm(double diameter_cm) const { return in_diameters ? value * diameter_cm : value; }
  double diameters(double diameter_cm) const { return in_diameters ? value : value / diameter_cm; }
};

// Each throws UsageError naming `option`, what it expected and what it got.
double parse_number(std::string_view text, std::string_view option);     // finite, no unit
Length parse_length(std::string_view text, std::string_view option);     // cm, mm, m, um, d
double parse_time_s(std::string_view text, std::string_view option);     // s, ms, us
double parse_angle_deg(std::string_view text, std::string_view option);  // deg

// The four axes of the run store, as filters and sweeps take them. A radius in d is in diameters
// of the bead given (a sweep: its base run's; a filter: its --diameter, the paper's by default).
inline constexpr double kPaperDiameterCm = 0.1;
double parse_beta_deg(const std::string& text, const char* option);
double parse_radius_cm(const std::string& text, const char* option, double diameter_cm);
double parse_gap_over_d(const std::string& text, const char* option, double diameter_cm);
double parse_friction(const std::string& text, const char* option);

}  // namespace siloflow::cli
