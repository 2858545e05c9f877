#include "core/measure/shapiro_wilk.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/dem/rng.h"

namespace siloflow::measure {
namespace {

// c[0] + c[1] x + ... + c[n-1] x^(n-1)
double poly(const double* c, int n, double x) {
  double r = c[n - 1];
  for (int j = n - 2; j >= 0; --j) r = r * x + c[j];
  return r;
}

// Royston's approximations of the coefficients and of the null distribution of ln(1 − W).
constexpr double kG[2] = {-2.273, 0.459};
constexpr double kC1[6] = {0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056};
constexpr double kC2[6] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
constexpr double kC3[4] = {0.544, -0.39978, 0.025054, -6.714e-4};
constexpr double kC4[4] = {1.3822, -0.77857, 0.062767, -0.0020322};
constexpr double kC5[4] = {-1.5861, -0.31082, -0.083751, 0.0038915};
constexpr double kC6[3] = {-0.4803, -0.082676, 0.0030302};

}  // namespace

ShapiroWilk shapiro_wilk(std::vector<double> x) {
  const int n = static_cast<int>(x.size());
  if (n < 3 || n > 5000) {
    throw std::invalid_argument("Shapiro-Wilk needs 3 to 5000 values, got " + std::to_string(n));
  }
  std::sort(x.begin(), x.end());
  if (!(x.back() - x.front() > 0.0)) {
    throw std::invalid_argument("Shapiro-Wilk: all values are equal");
  }
  const double an = n;
  const int half = n / 2;
  // Coefficients a[1..half] of the lower half (the upper half mirrors them with opposite sign).
  std::vector<double> a(static_cast<std::size_t>(half) + 1, 0.0);
  if (n == 3) {
    a[1] = std::sqrt(0.5);
  } else {
    const boost::math::normal standard;
    double summ2 = 0.0;
    for (int i = 1; i <= half; ++i) {
      a[static_cast<std::size_t>(i)] = boost::math::quantile(standard, (i - 0.375) / (an + 0.25));
      summ2 += a[static_cast<std::size_t>(i)] * a[static_cast<std::size_t>(i)];
    }
    summ2 *= 2.0;
    const double ssumm2 = std::sqrt(summ2), rsn = 1.0 / std::sqrt(an);
    const double a1 = poly(kC1, 6, rsn) - a[1] / ssumm2;
    int first;
    double fac;
    if (n > 5) {
      first = 3;
      const double a2 = -a[2] / ssumm2 + poly(kC2, 6, rsn);
      fac = std::sqrt((summ2 - 2.0 * a[1] * a[1] - 2.0 * a[2] * a[2]) /
                      (1.0 - 2.0 * a1 * a1 - 2.0 * a2 * a2));
      a[2] = a2;
    } else {
      first = 2;
      fac = std::sqrt((summ2 - 2.0 * a[1] * a[1]) / (1.0 - 2.0 * a1 * a1));
    }
    a[1] = a1;
    for (int i = first; i <= half; ++i) a[static_cast<std::size_t>(i)] /= -fac;
  }
  // W is the squared correlation of the ordered sample with the coefficients.
  std::vector<double> coef(static_cast<std::size_t>(n), 0.0);
  for (int i = 1; i <= half; ++i) {
    coef[static_cast<std::size_t>(i - 1)] = -a[static_cast<std::size_t>(i)];
    coef[static_cast<std::size_t>(n - i)] = a[static_cast<std::size_t>(i)];
  }
  const double mean_x = std::accumulate(x.begin(), x.end(), 0.0) / an;
  const double mean_c = std::accumulate(coef.begin(), coef.end(), 0.0) / an;
  double sxx = 0, scc = 0, sxc = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = x[static_cast<std::size_t>(i)] - mean_x;
    const double dc = coef[static_cast<std::size_t>(i)] - mean_c;
    sxx += dx * dx, scc += dc * dc, sxc += dx * dc;
  }
  const double w = std::min(1.0, sxc * sxc / (sxx * scc));
  const double w1 = 1.0 - w;

  double p;
  if (n == 3) {
    constexpr double pi6 = 1.90985931710274, stqr = 1.04719755119660;
    p = std::max(0.0, pi6 * (std::asin(std::sqrt(w)) - stqr));
  } else if (w1 <= 0.0) {
    p = 1.0;
  } else {
    double y = std::log(w1), m, s;
    if (n <= 11) {
      const double gamma = poly(kG, 2, an);
      if (y >= gamma) return {w, 1e-99, n};
      y = -std::log(gamma - y);
      m = poly(kC3, 4, an);
      s = std::exp(poly(kC4, 4, an));
    } else {
      const double lx = std::log(an);
      m = poly(kC5, 4, lx);
      s = std::exp(poly(kC6, 3, lx));
    }
    p = 0.5 * std::erfc((y - m) / (s * std::sqrt(2.0)));  // upper tail of N(m, s)
  }
  return {w, p, n};
}

ShapiroWilk shapiro_wilk_subsampled(const std::vector<double>& sample, std::uint64_t seed) {
  if (sample.size() <= 5000) return shapiro_wilk(sample);
  // A partial Fisher–Yates shuffle with the project's own generator: the same subsample anywhere.
  std::vector<double> pool = sample;
  dem::Rng rng(seed);
  for (std::size_t i = 0; i < 5000; ++i) {
    const auto j =
        i + static_cast<std::size_t>(rng.uniform() * static_cast<double>(pool.size() - i));
    std::swap(pool[i], pool[std::min(j, pool.size() - 1)]);
  }
  pool.resize(5000);
  return shapiro_wilk(pool);
}

}  // namespace siloflow::measure
