#include "core/measure/fluctuations.h"

#include <algorithm>
#include <cmath>

namespace siloflow::measure {
namespace {

double standard_deviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

}  // namespace

Fluctuations velocity_fluctuations(const ExitProfiles& p, const ProfileFit& fit, double radius) {
  const std::size_t nb = p.x_cm.size();
  const double width = 2.0 * radius / static_cast<double>(nb);
  std::vector<double> dvx, dvz;
  std::vector<std::vector<double>> dvz_bins(nb);
  for (const auto& c : p.crossings) {
    const double u = 1.0 - (c.x_cm / radius) * (c.x_cm / radius);
    if (u <= 0.0) continue;
    const auto k = std::min(nb - 1, static_cast<std::size_t>((c.x_cm + radius) / width));
    // Downward speed minus the fitted profile, so δv_z > 0 is a bead faster than the mean.
    const double mean_speed = fit.centre.value * std::pow(u, fit.exponent.value);
    dvz.push_back(-c.vz_cm_s - mean_speed);
    dvx.push_back(c.vx_cm_s - p.vx_cm_s[k]);
    dvz_bins[k].push_back(dvz.back());
  }
  if (dvz.size() < 3) {
    throw FitError("fluctuations: " + std::to_string(dvz.size()) +
                   " crossings inside the orifice, need at least 3");
  }
  Fluctuations f;
  f.samples = static_cast<int>(dvz.size());
  f.std_dvx_cm_s = standard_deviation(dvx);
  f.std_dvz_cm_s = standard_deviation(dvz);
  double mx = 0, mz = 0;
  for (std::size_t i = 0; i < dvz.size(); ++i) mx += dvx[i], mz += dvz[i];
  mx /= static_cast<double>(dvz.size()), mz /= static_cast<double>(dvz.size());
  double sxz = 0, sxx = 0, szz = 0;
  for (std::size_t i = 0; i < dvz.size(); ++i) {
    sxz += (dvx[i] - mx) * (dvz[i] - mz);
    sxx += (dvx[i] - mx) * (dvx[i] - mx);
    szz += (dvz[i] - mz) * (dvz[i] - mz);
  }
  f.correlation = sxx > 0 && szz > 0 ? sxz / std::sqrt(sxx * szz) : 0.0;
  if (sxx > 0) f.normality_dvx = shapiro_wilk_subsampled(dvx);
  if (szz > 0) f.normality_dvz = shapiro_wilk_subsampled(dvz);
  for (std::size_t k = 0; k < nb; ++k) {
    f.x_over_r.push_back(p.x_over_r[k]);
    f.std_dvz_by_x.push_back(standard_deviation(dvz_bins[k]));
  }
  return f;
}

}  // namespace siloflow::measure
