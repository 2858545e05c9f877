// The Shapiro–Wilk test of normality by Royston's algorithm (Applied Statistics AS R94, 1995),
// valid for 3 <= n <= 5000; the same algorithm as R's shapiro.test and scipy.stats.shapiro.
#pragma once

#include <cstdint>
#include <vector>

namespace siloflow::measure {

struct ShapiroWilk {
  double w;        // the W statistic
  double p_value;  // small p: not normal
  int n;           // sample size tested
};

// Throws std::invalid_argument for n < 3, n > 5000 or a sample with no spread.
ShapiroWilk shapiro_wilk(std::vector<double> sample);

// Above 5000 values, a reproducible random subsample of 5000 (seeded) is tested.
ShapiroWilk shapiro_wilk_subsampled(const std::vector<double>& sample, std::uint64_t seed = 1);

}  // namespace siloflow::measure
