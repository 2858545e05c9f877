// Non-linear least squares by Eigen's Levenberg–Marquardt (MINPACK's lmdif), with the standard
// errors of the parameters from the Jacobian at the solution: cov = s² (JᵀJ)⁻¹, s² = RSS/(n − p).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace siloflow::measure {

// The data cannot be fitted (too few points, degenerate, no convergence). The message says why.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FitValue {
  double value = 0.0;
  double error = 0.0;  // one standard error
};

struct CurveFit {
  std::vector<FitValue> parameters;
  double residual_rms = 0.0;  // sqrt(RSS / n)
  int points = 0;
};

using Model = std::function<double(double x, const Eigen::VectorXd& p)>;

// Fits y ≈ model(x, p) from `initial`. Throws FitError with a message naming `what`.
CurveFit fit_curve(const std::string& what, const Model& model, const std::vector<double>& x,
                   const std::vector<double>& y, const Eigen::VectorXd& initial);

}  // namespace siloflow::measure
