#include "core/measure/flow_rate_drift.h"

#include <cmath>
#include <cstddef>

#include "core/measure/flow_rate_error.h"
#include "core/measure/sample_statistics.h"

namespace siloflow::measure {
std::optional<FlowRateDrift> flow_rate_drift(const std::vector<double>& rates) {
  const std::size_t half = rates.size() / 2;
  if (half < kDriftBlocksPerHalf) return std::nullopt;
  const double* all = rates.data();
  const double* late_first = all + rates.size() - half;
  const double early_beads_per_s = sample_statistics(all, all + half).mean,
               late_beads_per_s = sample_statistics(late_first, all + rates.size()).mean;
  if (!(early_beads_per_s > 0) || !std::isfinite(early_beads_per_s) ||
      !std::isfinite(late_beads_per_s)) {
    return std::nullopt;
  }
  const double early_sem = flow_rate_sem(all, all + half),
               late_sem = flow_rate_sem(late_first, all + rates.size());
  const double ratio = late_beads_per_s / early_beads_per_s;
  const double error =
      std::hypot(late_sem / early_beads_per_s, ratio * early_sem / early_beads_per_s);
  if (!std::isfinite(error)) return std::nullopt;
  return FlowRateDrift{early_beads_per_s, late_beads_per_s, ratio - 1, error};
}

bool is_steady(const FlowRateDrift& d) {
  const double magnitude = std::abs(d.relative);
  return magnitude <= kSteadyDriftLimit || magnitude <= 2 * d.relative_error;
}

}  // namespace siloflow::measure
