#include "core/measure/flow_rate_error.h"

#include <algorithm>
#include <cmath>

namespace siloflow::measure {

double batch_means_sem(const double* first, const double* last, std::size_t batch) {
  const std::size_t n = static_cast<std::size_t>(last - first);
  if (n < 2) return 0.0;
  const std::size_t b = std::clamp<std::size_t>(batch, 1, n / 2);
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
  const double nb = static_cast<double>(n), bb = static_cast<double>(b);
  return std::sqrt(bb * squares / ((nb - bb + 1.0) * (nb - bb)));
}

double flow_rate_sem(const double* first, const double* last) {
  return batch_means_sem(first, last, kCorrelatedBlocks);
}

}  // namespace siloflow::measure
