// Velocity fluctuations at the exit line (docs/model.md): δv = v − (mean-field profile at x) for
// every crossing in the window. For v_z the mean field is the fitted v_c (1 − (x/R)²)^a; for v_x,
// which has no fitted law, it is the binned mean v_x(x).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "core/dem/bead_state.h"
#include "core/measure/exit_line_probe.h"
#include "core/measure/profile_fit.h"
#include "core/measure/shapiro_wilk.h"

namespace siloflow::measure {

struct Fluctuations {
  int samples = 0;
  double std_dvx_cm_s = 0, std_dvz_cm_s = 0;
  double correlation = 0;  // Pearson r of δv_x and δv_z
  ShapiroWilk normality_dvx{}, normality_dvz{};
  std::vector<double> x_over_r;      // bin centres
  std::vector<double> std_dvz_by_x;  // std of δv_z per bin (0 with fewer than 2 samples)
};

// One crossing's δv, and the bin of x (of the velocity profile's bins over |x| ≤ R) it falls in.
struct VelocityDeviation {
  std::size_t bin;
  double dvx_cm_s;
  double dvz_cm_s;  // > 0: faster downward than the fitted profile
};

// δv of each crossing strictly inside the orifice. `vx_by_bin_cm_s` is the binned mean v_x over
// |x| ≤ R, its size the number of bins.
std::vector<VelocityDeviation> velocity_deviations(const std::vector<dem::ExitCrossing>& crossings,
                                                   const std::vector<double>& vx_by_bin_cm_s,
                                                   const ProfileFit& velocity_fit,
                                                   double orifice_radius_cm);

// Throws FitError when fewer than 3 crossings fall inside the orifice.
Fluctuations velocity_fluctuations(const ExitProfiles& profiles, const ProfileFit& velocity_fit,
                                   double orifice_radius_cm);

// Shapiro–Wilk within each bin of x. The pooled test mixes bins of different spread (larger at
// the edges): a mixture of normals of different widths is not normal, so with thousands of
// crossings the pooled test rejects even when every bin is Gaussian. Within one bin the spread
// is nearly constant. Bins with fewer than `min_samples` crossings are not tested.
struct NormalityWithinBins {
  int bins_tested = 0;
  int bins_normal_dvx = 0;  // of those tested, the ones with p > significance
  int bins_normal_dvz = 0;
};
NormalityWithinBins normality_within_bins(const std::vector<VelocityDeviation>& deviations,
                                          std::size_t bins, int min_samples = 20,
                                          double significance = 0.05);

// Pearson r of δv_x and δv_z with its standard error from a delete-one-group jackknife over
// `groups` runs of consecutive deviations (crossing order; the flow-rate blocks of the window).
// A run's crossings come in clusters (at the fig6 point the blocks' own r spread some twice what
// independent crossings would give), so 1/√n understates the spread of r; a group keeps a
// block's cluster together. None for fewer than 2 groups or fewer than 3 deviations a group.
struct BlockCorrelation {
  double r = 0;
  double standard_error = 0;
  int groups = 0;
};
std::optional<BlockCorrelation> correlation_over_blocks(
    const std::vector<VelocityDeviation>& deviations, int groups);

}  // namespace siloflow::measure
