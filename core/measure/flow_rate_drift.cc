#include "core/measure/flow_rate_drift.h"

#include <cmath>
#include <cstddef>

#include "core/measure/sample_statistics.h"

namespace siloflow::measure {
std::optional<FlowRateDrift> flow_rate_drift(const std::vector<double>& rates) {
  const std::size_t half = rates.size() / 2;
  if (half < kDriftBlocksPerHalf) return std::nullopt;
  const double* all = rates.data();
  const SampleStatistics early = sample_statistics(all, all + half),
                         late = sample_statistics(all + rates.size() - half, all + rates.size());
  if (!(early.mean > 0) || !std::isfinite(early.mean) || !std::isfinite(late.mean)) {
    return std::nullopt;
  }
  const double ratio = late.mean / early.mean;
  const double error = std::hypot(late.sem / early.mean, ratio * early.sem / early.mean);
  if (!std::isfinite(error)) return std::nullopt;
  return FlowRateDrift{early.mean, late.mean, ratio - 1, error};
}

bool is_steady(const FlowRateDrift& d) {
  const double magnitude = std::abs(d.relative);
  return magnitude <= kSteadyDriftLimit || magnitude <= 2 * d.relative_error;
}

}  // namespace siloflow::measure
