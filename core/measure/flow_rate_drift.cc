#include "core/measure/flow_rate_drift.h"

#include <cmath>
#include <cstddef>

namespace siloflow::measure {
namespace {

struct Mean {
  double value, error;
};

Mean mean_of(const std::vector<double>& v, std::size_t first, std::size_t last) {
  const double n = static_cast<double>(last - first);
  double sum = 0;
  for (std::size_t i = first; i < last; ++i) sum += v[i];
  const double mean = sum / n;
  double squares = 0;
  for (std::size_t i = first; i < last; ++i) squares += (v[i] - mean) * (v[i] - mean);
  return {mean, std::sqrt(squares / (n - 1) / n)};
}

}  // namespace

std::optional<FlowRateDrift> flow_rate_drift(const std::vector<double>& rates) {
  const std::size_t half = rates.size() / 2;
  if (half < kDriftBlocksPerHalf) return std::nullopt;
  const Mean early = mean_of(rates, 0, half),
             late = mean_of(rates, rates.size() - half, rates.size());
  if (!(early.value > 0) || !std::isfinite(early.value) || !std::isfinite(late.value)) {
    return std::nullopt;
  }
  const double ratio = late.value / early.value;
  const double error = std::hypot(late.error / early.value, ratio * early.error / early.value);
  if (!std::isfinite(error)) return std::nullopt;
  return FlowRateDrift{early.value, late.value, ratio - 1, error};
}

bool is_steady(const FlowRateDrift& d) {
  const double magnitude = std::abs(d.relative);
  return magnitude <= kSteadyDriftLimit || magnitude <= 2 * d.relative_error;
}

}  // namespace siloflow::measure
