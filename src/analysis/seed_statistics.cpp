#include "ppos/analysis/seed_statistics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppos::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Continued fraction of the incomplete beta function (modified Lentz method).
double incomplete_beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kTolerance = 1e-15;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double fraction = d;
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    // Even step.
    double numerator = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + numerator * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + numerator / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    fraction *= d * c;
    // Odd step.
    numerator = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + numerator * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + numerator / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    fraction *= step;
    if (std::fabs(step - 1.0) < kTolerance) break;
  }
  return fraction;
}

/// Regularized incomplete beta function I_x(a, b), 0 <= x <= 1.
double regularized_incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  // The fraction converges fast only below the mean of the distribution; use the symmetry
  // I_x(a, b) = 1 - I_{1-x}(b, a) above it.
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return std::exp(log_front) * incomplete_beta_fraction(a, b, x) / a;
  }
  return 1.0 - std::exp(log_front) * incomplete_beta_fraction(b, a, 1.0 - x) / b;
}

/// P(T <= t) for Student's t with `dof` degrees of freedom, t >= 0.
double student_t_cdf_upper_half(double t, double dof) {
  return 1.0 - student_t_upper_tail(t, dof);
}

}  // namespace

double student_t_upper_tail(double t, double dof) {
  return 0.5 * regularized_incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
}

double mean(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("mean of an empty sample");
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double sample_std(const std::vector<double>& values) {
  if (values.size() < 2) return kNaN;
  const double m = mean(values);
  double squares = 0.0;
  for (double v : values) squares += (v - m) * (v - m);
  return std::sqrt(squares / static_cast<double>(values.size() - 1));
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("t quantile: p must be in (0, 1)");
  if (!(dof > 0.0)) throw std::invalid_argument("t quantile: degrees of freedom must be > 0");
  if (p < 0.5) return -student_t_quantile(1.0 - p, dof);
  if (p == 0.5) return 0.0;
  // Bisection on the CDF, which is increasing; bracket first.
  double low = 0.0, high = 1.0;
  while (student_t_cdf_upper_half(high, dof) < p) {
    low = high;
    high *= 2.0;
  }
  for (int i = 0; i < 200 && high - low > 1e-14 * high; ++i) {
    const double mid = 0.5 * (low + high);
    (student_t_cdf_upper_half(mid, dof) < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

SeedSummary summarize_seeds(const std::vector<double>& values, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("confidence level must be in (0, 1)");
  }
  SeedSummary s;
  s.n = values.size();
  s.mean = mean(values);
  s.std = sample_std(values);
  if (s.n < 2) {
    s.low = s.high = kNaN;
    return s;
  }
  const double n = static_cast<double>(s.n);
  const double half_width =
      student_t_quantile(0.5 * (1.0 + confidence), n - 1.0) * s.std / std::sqrt(n);
  s.low = s.mean - half_width;
  s.high = s.mean + half_width;
  return s;
}

}  // namespace ppos::analysis
