// Fits across runs that share β, ε and μ_w and differ in R (docs/model.md, "Cross-run fits"):
//   φ_c(R) = φ_∞ (1 − α₁ e^{−R/α₂}),   v_c(R) = sqrt(2 γ g R),
//   Q(R) = √2 B(1/2, 1 + a + b) sqrt(γ g) φ_∞ R^{3/2} / (π d²/4)   (beads/s, ε cancels),
// and the 2-D Beverloo law Q = C (D − k d)^{3/2}.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/measure/least_squares.h"

namespace siloflow::measure {

struct RunSummary {
  double orifice_radius_cm;
  double flow_rate_beads_per_s;  // measured Q
  double phi_c, v_c_cm_s, a, b;  // the run's profile fits
};

// Each of the three fits stands alone: one that the data cannot support is left empty and says
// why in `errors`; the law's prediction needs γ and φ_∞.
struct CrossRunFit {
  std::optional<FitValue> phi_inf, alpha1, alpha2_cm;  // φ_c(R)
  std::optional<FitValue> gamma;                       // v_c(R)
  std::optional<FitValue> beverloo_c, beverloo_k;  // Q = C (D − k d)^{3/2}, C in beads/(s·cm^{3/2})
  std::vector<std::string> errors;
  double mean_a = 0, mean_b = 0;              // the exponents the law uses (mean over the runs)
  std::vector<double> predicted_beads_per_s;  // the law, per run (empty without γ and φ_∞)
  std::vector<double> ratio;                  // measured / predicted, per run
  double pearson_r = 0;                       // measured vs predicted
};

// The flow-rate law (docs/model.md, Eq. 6) in beads/s: the curve the fits predict, and the one
// `siloflow plot flow-rate` draws.
double flow_rate_law_beads_per_s(double orifice_radius_cm, double gamma, double phi_inf, double a,
                                 double b, double bead_diameter_cm);

// Throws FitError only when no run has what the fits need.
CrossRunFit fit_across_runs(const std::vector<RunSummary>& runs, double bead_diameter_cm);

}  // namespace siloflow::measure
