#include "ppos/analysis/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

namespace {

/// A uniform index in [0, n) from 32-bit words (Lemire 2019, "Fast random integer generation in
/// an interval"): the high half of word * n, redrawn while the low half falls in the biased part.
std::uint32_t uniform_index(std::mt19937& words, std::uint32_t n) {
  std::uint64_t m = static_cast<std::uint64_t>(words()) * n;
  auto low = static_cast<std::uint32_t>(m);
  if (low < n) {
    const std::uint32_t threshold = static_cast<std::uint32_t>(-n) % n;
    while (low < threshold) {
      m = static_cast<std::uint64_t>(words()) * n;
      low = static_cast<std::uint32_t>(m);
    }
  }
  return static_cast<std::uint32_t>(m >> 32);
}

}  // namespace

double linear_quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) throw std::invalid_argument("quantile of an empty sample");
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile: p must be in [0, 1]");
  const double position = p * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

BootstrapInterval bootstrap_mean_interval(const std::vector<double>& values, double confidence,
                                          std::size_t resamples, std::uint32_t seed) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("bootstrap: confidence level must be in (0, 1)");
  }
  if (resamples == 0) throw std::invalid_argument("bootstrap: needs at least 1 resample");
  if (values.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("bootstrap: more values than 32-bit indices reach");
  }
  BootstrapInterval interval;
  interval.n = values.size();
  interval.mean = mean(values);
  if (interval.n < 2) {
    interval.low = interval.high = std::numeric_limits<double>::quiet_NaN();
    return interval;
  }
  std::mt19937 words(seed);
  const auto n = static_cast<std::uint32_t>(values.size());
  std::vector<double> means(resamples);
  for (double& m : means) {
    double sum = 0.0;
    for (std::uint32_t k = 0; k < n; ++k) sum += values[uniform_index(words, n)];
    m = sum / n;
  }
  std::sort(means.begin(), means.end());
  interval.low = linear_quantile(means, 0.5 * (1.0 - confidence));
  interval.high = linear_quantile(means, 0.5 * (1.0 + confidence));
  return interval;
}

}  // namespace ppos::analysis
