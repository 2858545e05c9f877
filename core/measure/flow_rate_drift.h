// Whether a measured flow was steady (docs/model.md, "Steady flow"): the mean of the second half
// of its blocks against the first half's. Q is the paper's steady-state mean; a flow still speeding
// up (or, without reinjection, slowing as the silo empties) during its blocks gives a Q that is
// neither the start's nor the steady value, with a standard error that hides it, since the blocks'
// spread is then the trend as much as the noise.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace siloflow::measure {

struct FlowRateDrift {
  double early_beads_per_s;  // the mean of the first half of the blocks (the middle one left out)
  double late_beads_per_s;   // the mean of the second half
  double relative;           // late / early − 1
  double relative_error;     // its standard error, from the halves' (flow_rate_sem)
};

// Each half's standard error from fewer blocks than this is too rough for a 2σ test: from two
// blocks it has one degree of freedom, and a trendless flow would clear 2σ in about a fifth of
// its runs. A half takes its standard error from batches as Q does (flow_rate_sem: of one block
// in a half of 4 to 7, of 4 in one of 16, of 8 in one of 32).
constexpr std::size_t kDriftBlocksPerHalf = 4;

// nullopt with fewer than 2 kDriftBlocksPerHalf blocks, when the first half's mean is not
// positive, or when a mean or the error is not finite.
std::optional<FlowRateDrift> flow_rate_drift(const std::vector<double>& block_rates_beads_per_s);

// A drift between the halves of Δ leaves the mean some Δ/2 off the value the flow was heading
// for. 5 % keeps that within 2.5 %, about the smallest differences the validation's claims
// resolve: 2σ of a difference of two runs' Q, each with a standard error of 1 %. A drift within
// 2σ of zero is not resolved, and not called unsteady.
constexpr double kSteadyDriftLimit = 0.05;

// Steady unless the drift is larger than kSteadyDriftLimit and resolved at 2σ.
bool is_steady(const FlowRateDrift& drift);

}  // namespace siloflow::measure
