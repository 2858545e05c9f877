// How uncertain a run's flow rate is (docs/model.md, "Flow rate"). The blocks' rates Q_i are not
// independent: a block that ran fast is followed two or three blocks later by blocks that run fast
// too (the flow's own slow fluctuations), so std/√n understates the standard error of their mean.
// Over the 36 runs of the quick validation at engine 0.1.3 the blocks' autocorrelation was +0.13
// ± 0.03 at a lag of two blocks and +0.11 ± 0.03 at three (about zero at one: neighbours share a
// crossing, whose jitter anticorrelates them), and the mean's variance from overlapping batches of
// 8 blocks came out 1.5 times std²/n (1.8 from separate batches).
#pragma once

#include <cstddef>
#include <vector>

namespace siloflow::measure {

// The batch the flow rate's standard error is taken over: 8 blocks (640 beads), past the
// correlation's reach, and still 4 separate batches' worth in the 32 blocks of a quick run. The
// price is the error's own uncertainty: some 1.5 (n/b − 1) degrees of freedom, 4.5 at 32 blocks
// and 10 at 64, where std/√n had n − 1 (docs/model.md, "Flow rate"); shorter series take batches
// of a quarter of their length, so that none of 8 blocks or more has fewer (under 8: of one).
inline constexpr std::size_t kFlowRateBatchBlocks = 8;

// The standard error of the mean of the series [first, last) whose neighbours are correlated, by
// overlapping batch means (Meketon and Schmeiser, 1984): with n values and batches of b (b = batch,
// but at most n/4 and at least 1), the means Ȳ_j of the n − b + 1 runs of b consecutive values
// give var(Ȳ) = b Σ_j (Ȳ_j − Ȳ)² / ((n − b + 1)(n − b)). With b = 1 that is std/√n. Overlapping
// batches, not separate ones: the same bias, from about 1.5 times as many degrees of freedom.
// 0 for fewer than 2 values.
double batch_means_sem(const double* first, const double* last, std::size_t batch);

// The standard error of Q from its blocks' rates: batch_means_sem over kFlowRateBatchBlocks.
double flow_rate_sem(const double* first_rate, const double* last_rate);
inline double flow_rate_sem(const std::vector<double>& block_rates_beads_per_s) {
  const std::vector<double>& q = block_rates_beads_per_s;
  return flow_rate_sem(q.data(), q.data() + q.size());
}

}  // namespace siloflow::measure
