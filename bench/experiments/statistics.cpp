#include "statistics.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace irl::experiments {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// The regularised incomplete beta function I_x(a, b) by the continued fraction of its series
/// (modified Lentz), using the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where it converges faster.
double IncompleteBeta(double a, double b, double x) {
  if (!(x > 0.0)) return 0.0;
  if (!(x < 1.0)) return 1.0;
  if (x > (a + 1.0) / (a + b + 2.0)) return 1.0 - IncompleteBeta(b, a, 1.0 - x);
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                           b * std::log1p(-x);
  constexpr double kTiny = 1e-300;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  d = std::fabs(d) < kTiny ? kTiny : d;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 500; ++m) {
    const double dm = static_cast<double>(m);
    // Even step: d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m)).
    double coefficient = dm * (b - dm) * x / ((a + 2.0 * dm - 1.0) * (a + 2.0 * dm));
    d = 1.0 + coefficient * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1.0 + coefficient / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1.0 / d;
    f *= d * c;
    // Odd step: d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    coefficient = -(a + dm) * (a + b + dm) * x / ((a + 2.0 * dm) * (a + 2.0 * dm + 1.0));
    d = 1.0 + coefficient * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1.0 + coefficient / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1.0 / d;
    const double delta = d * c;
    f *= delta;
    if (std::fabs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(log_front) * f / a;
}

void MeanAndVariance(const std::vector<double>& v, double* mean, double* variance) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  *mean = sum / static_cast<double>(v.size());
  double squares = 0.0;
  for (const double x : v) squares += (x - *mean) * (x - *mean);
  *variance = squares / static_cast<double>(v.size() - 1);
}

TTestResult TTestFrom(double difference, double standard_error, double nu) {
  TTestResult r;
  r.degrees_of_freedom = nu;
  if (!(standard_error > 0.0)) {
    r.t = difference == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), difference);
    r.p = difference == 0.0 ? 1.0 : 0.0;
    return r;
  }
  r.t = difference / standard_error;
  r.p = StudentTTwoTailed(r.t, nu);
  return r;
}

}  // namespace

double StudentTTwoTailed(double t, double nu) {
  if (std::isnan(t) || !(nu > 0.0)) return kNan;
  if (std::isinf(t)) return 0.0;
  return IncompleteBeta(0.5 * nu, 0.5, nu / (nu + t * t));
}

TTestResult WelchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) return TTestResult{kNan, kNan, kNan};
  double ma = 0.0, va = 0.0, mb = 0.0, vb = 0.0;
  MeanAndVariance(a, &ma, &va);
  MeanAndVariance(b, &mb, &vb);
  const double na = static_cast<double>(a.size());
  const double nb = static_cast<double>(b.size());
  const double sa = va / na;
  const double sb = vb / nb;
  const double nu = (sa + sb) > 0.0 ? (sa + sb) * (sa + sb) / (sa * sa / (na - 1.0) + sb * sb / (nb - 1.0))
                                    : na + nb - 2.0;
  return TTestFrom(ma - mb, std::sqrt(sa + sb), nu);
}

TTestResult PairedTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2) return TTestResult{kNan, kNan, kNan};
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
  double m = 0.0, v = 0.0;
  MeanAndVariance(d, &m, &v);
  const double n = static_cast<double>(d.size());
  return TTestFrom(m, std::sqrt(v / n), n - 1.0);
}

}  // namespace irl::experiments
