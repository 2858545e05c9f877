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
  const double early = sample_statistics(all, all + half).mean,
               late = sample_statistics(late_first, all + rates.size()).mean;
  if (!(early > 0) || !std::isfinite(early) || !std::isfinite(late)) return std::nullopt;
  const double early_sem = flow_rate_sem(all, all + half),
               late_sem = flow_rate_sem(late_first, all + rates.size());
  const double ratio = late / early;
  const double error = std::hypot(late_sem / early, ratio * early_sem / early);
  if (!std::isfinite(error)) return std::nullopt;
  return FlowRateDrift{early, late, ratio - 1, error};
}

bool is_steady(const FlowRateDrift& d) {
  const double magnitude = std::abs(d.relative);
  return magnitude <= kSteadyDriftLimit || magnitude <= 2 * d.relative_error;
}

}  // namespace siloflow::measure
