#include "ppos/analysis/seed_statistics.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppos::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

double student_t_upper_tail(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("t tail: degrees of freedom must be > 0");
  // complement(): the upper tail computed as such, so that small p values keep their precision.
  return boost::math::cdf(boost::math::complement(boost::math::students_t(dof), t));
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

double population_std(const std::vector<double>& values) {
  const double m = mean(values);
  double squares = 0.0;
  for (double v : values) squares += (v - m) * (v - m);
  return std::sqrt(squares / static_cast<double>(values.size()));
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("t quantile: p must be in (0, 1)");
  if (!(dof > 0.0)) throw std::invalid_argument("t quantile: degrees of freedom must be > 0");
  return boost::math::quantile(boost::math::students_t(dof), p);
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
