// The per-run and cross-run fits recover known parameters from noisy synthetic data.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/dem/rng.h"
#include "core/measure/cross_run_fit.h"
#include "core/measure/profile_fit.h"

namespace siloflow::measure {
namespace {

// Gaussian noise from the project's generator (Box–Muller), so the data are the same everywhere.
double gaussian(dem::Rng& rng) {
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::vector<double> profile(const std::vector<double>& x, double centre, double exponent,
                            double radius, double noise, dem::Rng& rng) {
  std::vector<double> y;
  for (double xi : x) {
    const double u = 1.0 - (xi / radius) * (xi / radius);
    y.push_back(centre * std::pow(u, exponent) + noise * centre * gaussian(rng));
  }
  return y;
}

std::vector<double> grid(int n, double radius) {
  std::vector<double> x;
  for (int k = 0; k < n; ++k) x.push_back(-radius + (k + 0.5) * 2.0 * radius / n);
  return x;
}

TEST(ProfileFit, RecoversTheVelocityProfile) {
  dem::Rng rng(5);
  const auto x = grid(40, 1.0);
  const auto y = profile(x, 60.0, 0.5, 1.0, 0.01, rng);  // 1 % noise
  const auto fit = fit_power_profile("v_z", x, y, 1.0);
  // Within 2 % (issue 3), and inside a few of the fit's own standard errors.
  EXPECT_NEAR(fit.centre.value, 60.0, 0.02 * 60.0);
  EXPECT_NEAR(fit.exponent.value, 0.5, 0.02 * 0.5);
  EXPECT_LT(std::fabs(fit.exponent.value - 0.5), 4.0 * fit.exponent.error);
  EXPECT_GT(fit.exponent.error, 0.0);
  EXPECT_NEAR(fit.residual_rms, 0.6, 0.2);  // the 1 % noise of 60 cm/s
}

TEST(ProfileFit, RecoversTheSolidFractionProfileAtFullResolution) {
  dem::Rng rng(6);
  const auto x = grid(2048, 1.5);
  const auto y = profile(x, 0.8, 0.1, 1.5, 0.02, rng);
  const auto fit = fit_power_profile("phi", x, y, 1.5);
  EXPECT_NEAR(fit.centre.value, 0.8, 0.02 * 0.8);
  EXPECT_NEAR(fit.exponent.value, 0.1, 0.02 * 0.1);
  const auto j =
      centre_flux(fit, fit_power_profile("v", x, profile(x, 60.0, 0.5, 1.5, 0.0, rng), 1.5));
  EXPECT_NEAR(j.value, 0.8 * 60.0, 0.02 * 48.0);
}

TEST(ProfileFit, SaysWhyItCannotFit) {
  try {
    fit_power_profile("v_z(x) fit", {0.1, 0.2}, {1.0, 2.0}, 1.0);
    FAIL() << "no error";
  } catch (const FitError& e) {
    EXPECT_STREQ(e.what(), "v_z(x) fit: 2 usable points inside the orifice, need at least 3");
  }
  try {
    fit_power_profile("phi(x) fit", grid(10, 1.0), std::vector<double>(10, 0.0), 1.0);
    FAIL() << "no error";
  } catch (const FitError& e) {
    EXPECT_STREQ(e.what(), "phi(x) fit: the profile is zero everywhere");
  }
  // Points on or beyond the edges do not count.
  EXPECT_THROW(fit_power_profile("v", {-1.0, 1.0, 2.0, 0.0}, {1, 1, 1, 1}, 1.0), FitError);
}

TEST(CrossRunFit, RecoversGammaPhiInfinityAndBeverloo) {
  const double d = 0.1, g = 981.0, gamma = 1.18, phi_inf = 0.77, a1 = 0.4, a2 = 0.5;
  const double a = 0.5, b = 0.15;
  std::vector<RunSummary> runs;
  for (double r : {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5}) {
    const double phi_c = phi_inf * (1.0 - a1 * std::exp(-r / a2));
    const double v_c = std::sqrt(2.0 * gamma * g * r);
    // Measured Q from a Beverloo law with C = 800 beads/(s cm^1.5), k = 1.5.
    const double q = 800.0 * std::pow(2.0 * r - 1.5 * d, 1.5);
    runs.push_back({r, q, phi_c, v_c, a, b});
  }
  const CrossRunFit fit = fit_across_runs(runs, d);
  EXPECT_NEAR(fit.gamma->value, gamma, 1e-6);
  EXPECT_NEAR(fit.phi_inf->value, phi_inf, 1e-6);
  EXPECT_NEAR(fit.alpha1->value, a1, 1e-5);
  EXPECT_NEAR(fit.alpha2_cm->value, a2, 1e-5);
  EXPECT_NEAR(fit.beverloo_c->value, 800.0, 1e-3);
  EXPECT_NEAR(fit.beverloo_k->value, 1.5, 1e-5);
  // The law's prediction, by hand for R = 1 cm: √2 B(1/2, 1+a+b) sqrt(γ g) φ_∞ R^1.5 / (π d²/4).
  const double expected = std::sqrt(2.0) * std::beta(0.5, 1.0 + a + b) * std::sqrt(gamma * g) *
                          phi_inf / (std::numbers::pi * d * d / 4.0);
  EXPECT_NEAR(fit.predicted_beads_per_s[2], expected, 1e-9 * expected);
  EXPECT_GT(fit.pearson_r, 0.99);  // both grow as R^1.5 near enough
}

TEST(CrossRunFit, FitsWhatTheDataSupportAndSaysWhyNotTheRest) {
  // Two runs fix γ (one parameter) but not φ_c(R) (three) nor Beverloo's C and k (two).
  const auto fit =
      fit_across_runs({{1.0, 7000, 0.7, 60, 0.5, 0.1}, {1.5, 12000, 0.75, 70, 0.5, 0.1}}, 0.1);
  EXPECT_TRUE(fit.gamma);
  EXPECT_FALSE(fit.phi_inf);
  EXPECT_FALSE(fit.beverloo_c);
  ASSERT_EQ(fit.errors.size(), 2u);
  EXPECT_EQ(fit.errors[0],
            "phi_c(R) = phi_inf (1 - alpha1 exp(-R/alpha2)): 2 points cannot fix 3 parameters");
  EXPECT_TRUE(fit.predicted_beads_per_s.empty());
  EXPECT_THROW(fit_across_runs({}, 0.1), FitError);
}

}  // namespace
}  // namespace siloflow::measure
