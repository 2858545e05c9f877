#include "core/measure/fluctuations.h"

#include <algorithm>
#include <cmath>

#include "core/measure/sample_statistics.h"

namespace siloflow::measure {
namespace {

// Pearson r of δv_x and δv_z over the deviations but those in [skip_first, skip_last), in two
// passes (means, then the centred sums); 0 where either has no spread.
double pearson(const std::vector<VelocityDeviation>& deviations, std::size_t skip_first = 0,
               std::size_t skip_last = 0) {
  const auto kept = [&](std::size_t i) { return i < skip_first || i >= skip_last; };
  double mx = 0, mz = 0, n = 0;
  for (std::size_t i = 0; i < deviations.size(); ++i) {
    if (!kept(i)) continue;
    mx += deviations[i].dvx_cm_s, mz += deviations[i].dvz_cm_s, n += 1;
  }
  if (n == 0) return 0.0;
  mx /= n, mz /= n;
  double sxz = 0, sxx = 0, szz = 0;
  for (std::size_t i = 0; i < deviations.size(); ++i) {
    if (!kept(i)) continue;
    const double x = deviations[i].dvx_cm_s - mx, z = deviations[i].dvz_cm_s - mz;
    sxz += x * z, sxx += x * x, szz += z * z;
  }
  return sxx > 0 && szz > 0 ? sxz / std::sqrt(sxx * szz) : 0.0;
}

}  // namespace

std::vector<VelocityDeviation> velocity_deviations(const std::vector<dem::ExitCrossing>& crossings,
                                                   const std::vector<double>& vx_by_bin,
                                                   const ProfileFit& fit, double radius) {
  const std::size_t nb = vx_by_bin.size();
  std::vector<VelocityDeviation> out;
  if (nb == 0) return out;
  const double width = 2.0 * radius / static_cast<double>(nb);
  for (const auto& c : crossings) {
    const double u = 1.0 - (c.x_cm / radius) * (c.x_cm / radius);
    if (u <= 0.0) continue;
    const auto k = std::min(nb - 1, static_cast<std::size_t>((c.x_cm + radius) / width));
    // Downward speed minus the fitted profile, so δv_z > 0 is a bead faster than the mean.
    const double mean_speed = fit.centre.value * std::pow(u, fit.exponent.value);
    out.push_back({k, c.vx_cm_s - vx_by_bin[k], -c.vz_cm_s - mean_speed});
  }
  return out;
}

Fluctuations velocity_fluctuations(const ExitProfiles& p, const ProfileFit& fit, double radius) {
  const std::size_t nb = p.x_cm.size();
  std::vector<double> dvx, dvz;
  std::vector<std::vector<double>> dvz_bins(nb);
  const auto deviations = velocity_deviations(p.crossings, p.vx_cm_s, fit, radius);
  for (const auto& d : deviations) {
    dvz.push_back(d.dvz_cm_s);
    dvx.push_back(d.dvx_cm_s);
    dvz_bins[d.bin].push_back(d.dvz_cm_s);
  }
  if (dvz.size() < 3) {
    throw FitError("fluctuations: " + std::to_string(dvz.size()) +
                   " crossings inside the orifice, need at least 3");
  }
  Fluctuations f;
  f.samples = static_cast<int>(dvz.size());
  const SampleStatistics x = sample_statistics(dvx), z = sample_statistics(dvz);
  f.std_dvx_cm_s = x.std;
  f.std_dvz_cm_s = z.std;
  f.correlation = pearson(deviations);
  if (x.std > 0) f.normality_dvx = shapiro_wilk_subsampled(dvx);
  if (z.std > 0) f.normality_dvz = shapiro_wilk_subsampled(dvz);
  for (std::size_t k = 0; k < nb; ++k) {
    f.x_over_r.push_back(p.x_over_r[k]);
    f.std_dvz_by_x.push_back(sample_statistics(dvz_bins[k]).std);
  }
  return f;
}

NormalityWithinBins normality_within_bins(const std::vector<VelocityDeviation>& deviations,
                                          std::size_t bins, int min_samples, double significance) {
  std::vector<std::vector<double>> dvx(bins), dvz(bins);
  for (const auto& d : deviations) {
    if (d.bin >= bins) continue;
    dvx[d.bin].push_back(d.dvx_cm_s);
    dvz[d.bin].push_back(d.dvz_cm_s);
  }
  auto normal = [&](const std::vector<double>& v) {
    if (sample_statistics(v).std <= 0) return false;  // no spread: not a normal sample either
    return shapiro_wilk_subsampled(v).p_value > significance;
  };
  NormalityWithinBins out;
  for (std::size_t k = 0; k < bins; ++k) {
    if (static_cast<int>(dvz[k].size()) < std::max(3, min_samples)) continue;
    ++out.bins_tested;
    out.bins_normal_dvx += normal(dvx[k]) ? 1 : 0;
    out.bins_normal_dvz += normal(dvz[k]) ? 1 : 0;
  }
  return out;
}

std::optional<BlockCorrelation> correlation_over_blocks(
    const std::vector<VelocityDeviation>& deviations, int groups) {
  const std::size_t n = deviations.size();
  if (groups < 2 || n < 3 * static_cast<std::size_t>(groups)) return std::nullopt;
  const auto k = static_cast<std::size_t>(groups);
  // Group g is [g n / k, (g + 1) n / k): sizes differ by at most one.
  std::vector<double> left_out(k);
  for (std::size_t g = 0; g < k; ++g) left_out[g] = pearson(deviations, g * n / k, (g + 1) * n / k);
  const SampleStatistics s = sample_statistics(left_out);
  // The jackknife's variance, (k − 1)/k Σ (r_g − mean)², from the sample variance Σ/(k − 1).
  const double kd = static_cast<double>(k);
  return BlockCorrelation{pearson(deviations), s.std * (kd - 1.0) / std::sqrt(kd), groups};
}

}  // namespace siloflow::measure
