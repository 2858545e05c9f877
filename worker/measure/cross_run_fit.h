// Fits across runs that share β, ε and μ_w and differ in R (model.md, "Cross-run fits"):
//   φ_c(R) = φ_∞ (1 − α₁ e^{−R/α₂}),   v_c(R) = sqrt(2 γ g R),
//   Q(R) = √2 B(1/2, 1 + a + b) sqrt(γ g) φ_∞ R^{3/2} / (π d²/4)   (beads/s, ε cancels),
// and the 2-D Beverloo law Q = C (D − k d)^{3/2}.
#pragma once

#include <vector>

#include "worker/measure/least_squares.h"

namespace siloflow::measure {

struct RunSummary {
  double orifice_radius_cm;
  double flow_rate_beads_per_s;  // measured Q
  double phi_c, v_c_cm_s, a, b;  // the run's profile fits
};

struct CrossRunFit {
  FitValue phi_inf, alpha1, alpha2_cm;        // φ_c(R)
  FitValue gamma;                             // v_c(R)
  FitValue beverloo_c, beverloo_k;            // Q = C (D − k d)^{3/2}, C in beads/(s·cm^{3/2})
  double mean_a = 0, mean_b = 0;              // the exponents the law uses (mean over the runs)
  std::vector<double> predicted_beads_per_s;  // the law, per run
  std::vector<double> ratio;                  // measured / predicted, per run
  double pearson_r = 0;                       // measured vs predicted
};

// Needs at least 4 runs with distinct R for the three-parameter φ_c(R); throws FitError otherwise.
CrossRunFit fit_across_runs(const std::vector<RunSummary>& runs, double bead_diameter_cm);

}  // namespace siloflow::measure
