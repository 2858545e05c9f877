// The mean of a sample, its standard deviation (with n − 1) and the standard error of the mean of
// independent values: one computation for the flow-rate blocks, the halves of their drift and the
// fluctuations. The flow-rate blocks are correlated: their standard error is flow_rate_error.h's.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace siloflow::measure {

struct SampleStatistics {
  double mean = 0;
  double std = 0;  // 0 for fewer than 2 values
  double sem = 0;  // std / √n
};

inline SampleStatistics sample_statistics(const double* first, const double* last) {
  SampleStatistics s;
  const std::size_t count = static_cast<std::size_t>(last - first);
  if (count == 0) return s;
  const double n = static_cast<double>(count);
  double sum = 0.0;
  for (const double* v = first; v != last; ++v) sum += *v;
  s.mean = sum / n;
  if (count > 1) {
    double ss = 0.0;
    for (const double* v = first; v != last; ++v) ss += (*v - s.mean) * (*v - s.mean);
    s.std = std::sqrt(ss / (n - 1.0));
  }
  s.sem = s.std / std::sqrt(n);
  return s;
}

inline SampleStatistics sample_statistics(const std::vector<double>& values) {
  return sample_statistics(values.data(), values.data() + values.size());
}

}  // namespace siloflow::measure
