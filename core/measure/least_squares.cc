#include "core/measure/least_squares.h"

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace siloflow::measure {
namespace {

struct Residuals {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const Model* model;
  const std::vector<double>* x;
  const std::vector<double>* y;
  int n_inputs;

  int inputs() const { return n_inputs; }
  int values() const { return static_cast<int>(x->size()); }
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    for (std::size_t i = 0; i < x->size(); ++i) {
      r[static_cast<Eigen::Index>(i)] = (*model)((*x)[i], p) - (*y)[i];
    }
    return 0;
  }
};

}  // namespace

CurveFit fit_curve(const std::string& what, const Model& model, const std::vector<double>& x,
                   const std::vector<double>& y, const Eigen::VectorXd& initial) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const Eigen::Index p = initial.size();
  if (x.size() != y.size()) throw FitError(what + ": x and y differ in length");
  if (n <= p) {
    throw FitError(what + ": " + std::to_string(n) + " points cannot fix " + std::to_string(p) +
                   " parameters");
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) throw FitError(what + ": data not finite");
  }
  Residuals f{&model, &x, &y, static_cast<int>(p)};
  Eigen::NumericalDiff<Residuals> df(f);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals>> lm(df);
  lm.parameters.maxfev = 2000;
  Eigen::VectorXd solution = initial;
  const auto status = lm.minimize(solution);
  if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters ||
      status == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation ||
      !solution.allFinite()) {
    throw FitError(what + ": no convergence (Levenberg-Marquardt status " +
                   std::to_string(static_cast<int>(status)) + ")");
  }
  Eigen::VectorXd r(n);
  f(solution, r);
  Eigen::MatrixXd jac(n, p);
  df.df(solution, jac);
  const double rss = r.squaredNorm();
  const Eigen::MatrixXd jtj = jac.transpose() * jac;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (!lu.isInvertible()) {
    throw FitError(what + ": the data do not determine the parameters (singular Jacobian)");
  }
  const Eigen::MatrixXd cov = lu.inverse() * (rss / static_cast<double>(n - p));
  CurveFit fit;
  fit.points = static_cast<int>(n);
  fit.residual_rms = std::sqrt(rss / static_cast<double>(n));
  for (Eigen::Index k = 0; k < p; ++k) {
    fit.parameters.push_back({solution[k], std::sqrt(std::max(0.0, cov(k, k)))});
  }
  return fit;
}

}  // namespace siloflow::measure
