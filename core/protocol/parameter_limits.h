// The range of every parameter of a run: physical, finite, and small enough that no validation
// step, loop or allocation depends on an unbounded value (a width of 1e300 cm once spun the
// server's spec check forever). protocol::validate checks these first, before any rule that
// relates parameters (R < W/2, dt <= t_c/10, enough beads to cover the orifice); the proto's
// comments and `siloflow run --help` state them. docs/model.md gives the reasons.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/protocol/discharge_spec.h"

namespace siloflow::protocol {

struct ParameterLimit {
  const char* field;  // the canonical name, as in JobSpec and ParameterError
  double lo, hi;
  bool lo_open, hi_open;
  const char* unit;
  double (*value)(const DischargeSpec&);
  // 0 is allowed and means the default: dt derived, a fill by count, no speed check.
  bool zero_means_default = false;
  const char* why = "";  // said with a refusal, when the range needs a reason
};

const std::vector<ParameterLimit>& parameter_limits();
// Throws std::out_of_range for a field that has no limit.
const ParameterLimit& parameter_limit(std::string_view field);
// "(0, 1000] cm", "(0, 1]": the range of a value given (0 for "derive it" is the core's own).
std::string range_text(const ParameterLimit& limit);

// The most beads one run may hold, by count or by fill height.
inline constexpr std::int64_t kMaxBeads = 10'000'000;

// An upper bound of the beads a spec fills the silo with: its count, or for a fill height the
// lattice sites of a W × H rectangle. For cost limits; assumes the limits above hold.
std::int64_t bead_count_bound(const DischargeSpec& spec);

// Whether a value is in the limit's range (0 passes where it means the default).
bool in_range(const ParameterLimit& limit, double value);

// The limits that fail, as errors (empty: every parameter in range).
std::vector<dem::ParameterError> check_limits(const DischargeSpec& spec);

}  // namespace siloflow::protocol
