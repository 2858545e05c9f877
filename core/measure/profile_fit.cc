#include "core/measure/profile_fit.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace siloflow::measure {

ProfileFit fit_power_profile(const char* what, const std::vector<double>& x_cm,
                             const std::vector<double>& y, double radius) {
  std::vector<double> xs, ys;
  double largest = 0.0;
  for (std::size_t i = 0; i < x_cm.size() && i < y.size(); ++i) {
    const double u = 1.0 - (x_cm[i] / radius) * (x_cm[i] / radius);
    if (u <= 0.0 || !std::isfinite(y[i])) continue;
    xs.push_back(x_cm[i]);
    ys.push_back(y[i]);
    largest = std::max(largest, std::fabs(y[i]));
  }
  if (xs.size() < 3) {
    throw FitError(std::string(what) + ": " + std::to_string(xs.size()) +
                   " usable points inside the orifice, need at least 3");
  }
  if (largest == 0.0) throw FitError(std::string(what) + ": the profile is zero everywhere");
  // Start from the log-linear fit ln y = ln c + e ln u over the positive points.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double u = 1.0 - (xs[i] / radius) * (xs[i] / radius);
    if (ys[i] <= 0.0 || u >= 1.0) continue;
    const double lu = std::log(u), ly = std::log(ys[i]);
    sx += lu, sy += ly, sxx += lu * lu, sxy += lu * ly, ++n;
  }
  double e0 = 0.5, c0 = largest;
  if (n >= 2 && n * sxx - sx * sx > 0) {
    e0 = std::clamp((n * sxy - sx * sy) / (n * sxx - sx * sx), 0.01, 5.0);
    c0 = std::exp((sy - e0 * sx) / n);
  }
  const Model model = [radius](double x, const Eigen::VectorXd& p) {
    const double u = 1.0 - (x / radius) * (x / radius);
    return p[0] * std::pow(u, p[1]);
  };
  Eigen::VectorXd initial(2);
  initial << c0, e0;
  const CurveFit fit = fit_curve(what, model, xs, ys, initial);
  return {fit.parameters[0], fit.parameters[1], fit.residual_rms, fit.points};
}

FitValue centre_flux(const ProfileFit& phi, const ProfileFit& v) {
  const double j = phi.centre.value * v.centre.value;
  const double rel_phi = phi.centre.error / phi.centre.value,
               rel_v = v.centre.error / v.centre.value;
  return {j, std::fabs(j) * std::sqrt(rel_phi * rel_phi + rel_v * rel_v)};
}

}  // namespace siloflow::measure
