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

// The four axes of the run store, as filters and sweeps take them. A length in d converts with
// the paper's bead (0.1 cm): filters and sweeps name runs, not beads.
inline constexpr double kQueryDiameterCm = 0.1;
double parse_beta_deg(const std::string& text, const char* option);
double parse_radius_cm(const std::string& text, const char* option);
double parse_gap_over_d(const std::string& text, const char* option);
double parse_friction(const std::string& text, const char* option);

}  // namespace siloflow::cli
