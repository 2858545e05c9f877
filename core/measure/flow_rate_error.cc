#include "core/measure/flow_rate_error.h"

#include <algorithm>
#include <cmath>

namespace siloflow::measure {

double batch_means_sem(const double* first, const double* last, std::size_t batch) {
  const std::size_t n = static_cast<std::size_t>(last - first);
  if (n < 2) return 0.0;
  // At most a quarter of the series: an error from 8 values or more keeps some 4.5 degrees of
  // freedom.
  const std::size_t b = std::clamp<std::size_t>(batch, 1, std::max<std::size_t>(1, n / 4));
  double sum = 0.0;
  for (const double* v = first; v != last; ++v) sum += *v;
  const double mean = sum / static_cast<double>(n);
  double squares = 0.0;
  for (const double* batch_first = first; batch_first + b <= last; ++batch_first) {
    double batch_sum = 0.0;
    for (std::size_t k = 0; k < b; ++k) batch_sum += batch_first[k];
    const double deviation = batch_sum / static_cast<double>(b) - mean;
    squares += deviation * deviation;
  }
  const double values = static_cast<double>(n), length = static_cast<double>(b);
  return std::sqrt(length * squares / ((values - length + 1.0) * (values - length)));
}

double flow_rate_sem(const double* first_rate, const double* last_rate) {
  return batch_means_sem(first_rate, last_rate, kFlowRateBatchBlocks);
}

}  // namespace siloflow::measure
