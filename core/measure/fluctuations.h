// Velocity fluctuations at the exit line (docs/model.md): δv = v − (mean-field profile at x) for
// every crossing in the window. For v_z the mean field is the fitted v_c (1 − (x/R)²)^a; for v_x,
// which has no fitted law, it is the binned mean v_x(x).
#pragma once

#include <vector>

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

// Throws FitError when fewer than 3 crossings fall inside the orifice.
Fluctuations velocity_fluctuations(const ExitProfiles& profiles, const ProfileFit& velocity_fit,
                                   double orifice_radius_cm);

}  // namespace siloflow::measure
