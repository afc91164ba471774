#include "ppos/evaluation/policy_evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "ppos/core/episode_tracker.hpp"

namespace ppos::evaluation {

EvaluationResult summarize_episodes(std::vector<double> returns, std::vector<int> lengths) {
  if (returns.empty() || returns.size() != lengths.size()) {
    throw std::invalid_argument("summarize_episodes: " + std::to_string(returns.size()) +
                                " returns and " + std::to_string(lengths.size()) + " lengths");
  }
  EvaluationResult result;
  const double count = static_cast<double>(returns.size());
  result.mean_return = std::accumulate(returns.begin(), returns.end(), 0.0) / count;
  double var = 0.0;
  for (double r : returns) var += (r - result.mean_return) * (r - result.mean_return);
  result.std_return = std::sqrt(var / count);
  result.mean_length = std::accumulate(lengths.begin(), lengths.end(), 0.0) / count;
  result.returns = std::move(returns);
  result.lengths = std::move(lengths);
  return result;
}

std::string to_string(TestPolicy policy) {
  return policy == TestPolicy::kStochastic ? "stochastic" : "deterministic";
}

TestPolicy parse_test_policy(const std::string& text) {
  if (text == "deterministic") return TestPolicy::kDeterministic;
  if (text == "stochastic") return TestPolicy::kStochastic;
  throw std::invalid_argument("test policy '" + text + "' is not deterministic or stochastic");
}

PolicyEvaluator::PolicyEvaluator(const std::string& task, int episodes, int num_threads,
                                 std::uint64_t seed, const std::string& model_dir,
                                 const envs::TaskOptions& options, TestPolicy test_policy)
    : pool_(std::make_unique<envs::EnvPool>(task, episodes, num_threads, seed, model_dir, options)),
      test_policy_(test_policy),
      // Apart from the environments' streams (SplitMix64 of the seed and their index).
      rng_(seed ^ 0x7e57a5c7105e5eedULL) {}

EvaluationResult PolicyEvaluator::evaluate(core::DeterministicPolicy& policy,
                                           const StepObserver& observer,
                                           const std::function<bool()>& should_stop) {
  const int n = pool_->num_envs();
  const int d = pool_->obs_dim();
  const int a = pool_->act_dim();
  if (policy.obs_dim() != d || policy.act_dim() != a) {
    throw std::invalid_argument(
        "PolicyEvaluator: policy has obs " + std::to_string(policy.obs_dim()) + " / act " +
        std::to_string(policy.act_dim()) + ", task " + pool_->task(0).name() + " has " +
        std::to_string(d) + " / " + std::to_string(a));
  }
  obs_.resize(static_cast<std::size_t>(n * d));
  actions_.assign(static_cast<std::size_t>(n * a), 0.0);
  const bool stochastic = test_policy_ == TestPolicy::kStochastic;
  if (stochastic) {
    pool_->reset_continuing(obs_.data());
  } else {
    pool_->reset(obs_.data());
  }
  if (observer) observer(0, pool_->task(0), obs_.data(), nullptr, 0.0, false, false);

  // Each environment's first episode is the test; it then idles on zero actions, and its
  // next episodes are not counted.
  core::EpisodeTracker in_progress(n);
  std::vector<double> returns(static_cast<std::size_t>(n), 0.0);
  std::vector<int> lengths(static_cast<std::size_t>(n), 0);
  std::vector<bool> finished(static_cast<std::size_t>(n), false);
  int remaining = n;
  long steps = 0;
  for (; remaining > 0; ++steps) {
    // Every environment's action in one batch (one matrix product per layer); the finished
    // ones' rows are then set back to zeros.
    if (should_stop && should_stop()) {
      throw EvaluationInterrupted("evaluation abandoned after " + std::to_string(steps) +
                                  " steps (" + std::to_string(n - remaining) + " of " +
                                  std::to_string(n) + " episodes ended)");
    }
    if (stochastic) {
      policy.sample_batch(obs_.data(), n, rng_, actions_.data());
    } else {
      policy.act_batch(obs_.data(), n, actions_.data());
    }
    for (int i = 0; i < n; ++i) {
      if (finished[static_cast<std::size_t>(i)]) {
        std::fill(actions_.begin() + static_cast<std::ptrdiff_t>(i) * a,
                  actions_.begin() + static_cast<std::ptrdiff_t>(i + 1) * a, 0.0);
      }
    }
    pool_->step(actions_.data(), batch_);
    for (int i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (finished[k]) continue;
      in_progress.add(i, batch_.reward[k]);
      const bool done = batch_.terminated[k] || batch_.truncated[k];
      if (i == 0 && observer) {
        // The state just reached: the final observation if the episode ended.
        observer(static_cast<int>(in_progress.length(i)), pool_->task(0),
                 (done ? batch_.final_obs : batch_.obs).data(), actions_.data(), batch_.reward[k],
                 batch_.terminated[k] != 0, batch_.truncated[k] != 0);
      }
      if (done) {
        const core::EpisodeTotals e = in_progress.end(i);
        returns[k] = e.episode_return;
        lengths[k] = static_cast<int>(e.length);
        finished[k] = true;
        --remaining;
        std::fill(actions_.begin() + static_cast<std::ptrdiff_t>(i) * a,
                  actions_.begin() + static_cast<std::ptrdiff_t>(i + 1) * a, 0.0);
      }
    }
    obs_ = batch_.obs;
  }
  return summarize_episodes(std::move(returns), std::move(lengths));
}

}  // namespace ppos::evaluation
