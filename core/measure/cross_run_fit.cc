#include "core/measure/cross_run_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/dem/material.h"

namespace siloflow::measure {

double flow_rate_law_beads_per_s(double radius, double gamma, double phi_inf, double a, double b,
                                 double d) {
  const double bead_area = std::numbers::pi * d * d / 4.0;
  return std::sqrt(2.0) * std::beta(0.5, 1.0 + a + b) * std::sqrt(gamma * dem::kGravity_cm_s2) *
         phi_inf * std::pow(radius, 1.5) / bead_area;
}

CrossRunFit fit_across_runs(const std::vector<RunSummary>& runs, double d) {
  if (runs.empty()) throw FitError("cross-run fits: no run to fit");
  std::vector<double> r, phi, vc2, q, d_cm;
  for (const auto& run : runs) {
    r.push_back(run.orifice_radius_cm);
    phi.push_back(run.phi_c);
    vc2.push_back(run.v_c_cm_s);
    q.push_back(run.flow_rate_beads_per_s);
    d_cm.push_back(2.0 * run.orifice_radius_cm);
  }
  CrossRunFit out;
  const double g = dem::kGravity_cm_s2;

  auto attempt = [&](auto fit) {
    try {
      fit();
    } catch (const FitError& e) {
      out.errors.push_back(e.what());
    }
  };
  // v_c = sqrt(2 γ g R): linear in sqrt(R), but fitted as the model says for its error.
  attempt([&] {
    Eigen::VectorXd g0(1);
    g0 << 1.0;
    out.gamma = fit_curve(
                    "v_c(R) = sqrt(2 gamma g R)",
                    [g](double x, const Eigen::VectorXd& p) {
                      return std::sqrt(2.0 * std::max(p[0], 0.0) * g * x);
                    },
                    r, vc2, g0)
                    .parameters[0];
  });
  attempt([&] {
    Eigen::VectorXd p0(3);
    p0 << *std::max_element(phi.begin(), phi.end()), 0.5, *std::min_element(r.begin(), r.end());
    const auto f = fit_curve(
        "phi_c(R) = phi_inf (1 - alpha1 exp(-R/alpha2))",
        [](double x, const Eigen::VectorXd& p) {
          return p[0] * (1.0 - p[1] * std::exp(-x / p[2]));
        },
        r, phi, p0);
    out.phi_inf = f.parameters[0];
    out.alpha1 = f.parameters[1];
    out.alpha2_cm = f.parameters[2];
  });
  attempt([&] {
    Eigen::VectorXd b0(2);
    b0 << q.back() / std::pow(d_cm.back(), 1.5), 1.5;
    const auto f = fit_curve(
        "Beverloo Q = C (D - k d)^(3/2)",
        [d](double x, const Eigen::VectorXd& p) {
          return p[0] * std::pow(std::max(x - p[1] * d, 0.0), 1.5);
        },
        d_cm, q, b0);
    out.beverloo_c = f.parameters[0];
    out.beverloo_k = f.parameters[1];
  });

  for (const auto& run : runs) out.mean_a += run.a / runs.size(), out.mean_b += run.b / runs.size();
  if (!out.gamma || !out.phi_inf) return out;
  double mp = 0, mq = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const double pred = flow_rate_law_beads_per_s(r[i], out.gamma->value, out.phi_inf->value,
                                                  out.mean_a, out.mean_b, d);
    out.predicted_beads_per_s.push_back(pred);
    out.ratio.push_back(q[i] / pred);
    mp += pred / runs.size(), mq += q[i] / runs.size();
  }
  double spq = 0, spp = 0, sqq = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const double dp = out.predicted_beads_per_s[i] - mp, dq = q[i] - mq;
    spq += dp * dq, spp += dp * dp, sqq += dq * dq;
  }
  out.pearson_r = spp > 0 && sqq > 0 ? spq / std::sqrt(spp * sqq) : 0.0;
  return out;
}

}  // namespace siloflow::measure
