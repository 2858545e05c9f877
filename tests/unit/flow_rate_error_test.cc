// The flow rate's standard error from overlapping batch means (core/measure/flow_rate_error.h),
// against the spread of many series' means measured directly.
#include "core/measure/flow_rate_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/measure/sample_statistics.h"

namespace siloflow::measure {
namespace {

double sem_of(const std::vector<double>& v, std::size_t batch) {
  return batch_means_sem(v.data(), v.data() + v.size(), batch);
}

TEST(BatchMeansSem, BatchesOfOneGiveTheStandardErrorOfIndependentValues) {
  const std::vector<double> v{7000, 6800, 7300, 6900, 7100, 7250};
  EXPECT_NEAR(sem_of(v, 1), sample_statistics(v).sem, 1e-12 * 7000);
}

TEST(BatchMeansSem, AShortSeriesTakesBatchesOfAQuarterOfItsLength) {
  const std::vector<double> v{7000, 6800, 7300, 6900, 7100, 7250, 6950, 7050, 7150};
  EXPECT_EQ(sem_of(v, 8), sem_of(v, 2));
  EXPECT_NE(sem_of(v, 8), sem_of(v, 1));
  EXPECT_EQ(sem_of({7000}, 8), 0.0);
  EXPECT_EQ(sem_of({}, 8), 0.0);
  EXPECT_EQ(flow_rate_sem(v), sem_of(v, kFlowRateBatchBlocks));
}

// Blocks whose neighbours alternate about the mean are anticorrelated: batches of 2 average
// each pair to the mean, and the mean is known better than std/√n says.
TEST(BatchMeansSem, AlternatingBlocksHaveAMeanTheirSpreadOverstates) {
  const std::vector<double> v{6650, 7350, 6650, 7350, 6650, 7350, 6650, 7350};
  EXPECT_GT(sample_statistics(v).sem, 100.0);
  EXPECT_NEAR(sem_of(v, 2), 0.0, 1e-9);
}

// The standard error found for each of `series` series of n values against the spread of their
// means: the root mean square of the first over the second.
struct Calibration {
  double batch_means, independent;  // batches of 8; std/√n
};

Calibration calibrate(double rho, int series, std::size_t n) {
  std::mt19937_64 rng(20261218);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<double> means;
  double batch2 = 0, independent2 = 0;
  for (int s = 0; s < series; ++s) {
    // A first-order autoregressive series of unit variance: lag-k correlation rho^k.
    std::vector<double> v;
    double x = unit(rng);
    for (std::size_t k = 0; k < n; ++k) {
      v.push_back(7000 + 100 * x);
      x = rho * x + std::sqrt(1 - rho * rho) * unit(rng);
    }
    const SampleStatistics st = sample_statistics(v);
    means.push_back(st.mean);
    batch2 += std::pow(sem_of(v, 8), 2), independent2 += st.sem * st.sem;
  }
  const double spread = sample_statistics(means).std;
  return {std::sqrt(batch2 / series) / spread, std::sqrt(independent2 / series) / spread};
}

// 400 series of 64 blocks: the spread of their means is itself known to 1/√800 = 3.5 %, so 10 %
// is three of its standard errors.
TEST(BatchMeansSem, IndependentBlocksKeepTheirStandardError) {
  const Calibration c = calibrate(0.0, 400, 64);
  EXPECT_NEAR(c.batch_means, 1.0, 0.10);
  EXPECT_NEAR(c.independent, 1.0, 0.10);
}

// A lag-one correlation of 0.5 makes the mean's variance about (1 + ρ)/(1 − ρ) = 3 times the
// independent values': std/√n falls short by 1 − 1/√3 = 42 %. Batches of 8 blocks leave a bias of
// some −10 % at this ρ (a batch's own correlation with the next), so [0.8, 1.1].
TEST(BatchMeansSem, CorrelatedBlocksGetTheSpreadOfTheirMeans) {
  const Calibration c = calibrate(0.5, 400, 64);
  EXPECT_GT(c.batch_means, 0.8);
  EXPECT_LT(c.batch_means, 1.1);
  EXPECT_LT(c.independent, 0.7);
}

}  // namespace
}  // namespace siloflow::measure
