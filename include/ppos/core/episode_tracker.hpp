#pragma once
/// @file
/// The sums of the episode in progress in each of N environments: what every consumer of a
/// stream of batched steps (the online trainer, the evaluator, the policy node, the LQR
/// trainer) keeps to report an episode when it ends.
///
/// Header-only and the standard library only, on purpose: ppos_core, ppos_evaluation and the
/// nodes use it through ppos_core's include directory, and ppos_envs (MuJoCo and std only)
/// could include it without linking the learning core or Eigen.

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace ppos::core {

/// One finished episode of one environment.
struct EpisodeTotals {
  double episode_return = 0.0;       ///< undiscounted sum of rewards
  long length = 0;                   ///< steps
  std::vector<double> reward_terms;  ///< per-term sums [num_terms]
  double mean_entropy = 0.0;         ///< mean of the entropies given with its steps (nats)
};

/// Per environment, the return, length, reward-term sums and entropy sum of the episode in
/// progress. add() counts a step; end() reports the episode and starts the next one; clear()
/// drops every episode in progress (a stream that restarts: they are cut, not reported).
class EpisodeTracker {
 public:
  /// Tracks `num_envs` environments whose steps carry `num_terms` reward terms each.
  explicit EpisodeTracker(int num_envs = 0, int num_terms = 0)
      : num_envs_(num_envs), num_terms_(num_terms) {
    if (num_envs < 0 || num_terms < 0) {
      throw std::invalid_argument("EpisodeTracker: " + std::to_string(num_envs) +
                                  " environments and " + std::to_string(num_terms) +
                                  " reward terms, expected >= 0");
    }
    returns_.assign(static_cast<std::size_t>(num_envs), 0.0);
    entropies_.assign(static_cast<std::size_t>(num_envs), 0.0);
    lengths_.assign(static_cast<std::size_t>(num_envs), 0);
    terms_.assign(static_cast<std::size_t>(num_envs) * static_cast<std::size_t>(num_terms), 0.0);
  }

  int num_envs() const { return num_envs_; }
  int num_terms() const { return num_terms_; }

  /// Counts one step of env `i` (0 <= i < num_envs(), not checked: the callers loop over
  /// their own batch): its reward, its reward terms [num_terms] (nullptr: none recorded) and
  /// the entropy of the policy that chose its action (nats; 0 when there is none).
  void add(int i, double reward, const double* terms = nullptr, double entropy = 0.0) {
    const auto k = static_cast<std::size_t>(i);
    returns_[k] += reward;
    entropies_[k] += entropy;
    ++lengths_[k];
    if (terms != nullptr) {
      double* sums = terms_.data() + k * static_cast<std::size_t>(num_terms_);
      for (int t = 0; t < num_terms_; ++t) sums[t] += terms[t];
    }
  }

  /// Ends env `i`'s episode: writes its totals into `out` and starts a new, empty one. `out`
  /// may be reused from episode to episode: its reward_terms keep their capacity, so a hot
  /// loop allocates nothing here.
  void end(int i, EpisodeTotals& out) {
    const auto k = static_cast<std::size_t>(i);
    out.episode_return = returns_[k];
    out.length = lengths_[k];
    const auto first = terms_.begin() + static_cast<std::ptrdiff_t>(k * num_terms_);
    out.reward_terms.assign(first, first + num_terms_);
    out.mean_entropy = out.length > 0 ? entropies_[k] / static_cast<double>(out.length) : 0.0;
    returns_[k] = 0.0;
    entropies_[k] = 0.0;
    lengths_[k] = 0;
    std::fill(first, first + num_terms_, 0.0);
  }
  /// As end(i, out), returning a new EpisodeTotals.
  EpisodeTotals end(int i) {
    EpisodeTotals e;
    end(i, e);
    return e;
  }

  /// Drops every episode in progress.
  void clear() {
    std::fill(returns_.begin(), returns_.end(), 0.0);
    std::fill(entropies_.begin(), entropies_.end(), 0.0);
    std::fill(lengths_.begin(), lengths_.end(), 0);
    std::fill(terms_.begin(), terms_.end(), 0.0);
  }

  /// Return and length of env `i`'s episode in progress.
  double episode_return(int i) const { return returns_.at(static_cast<std::size_t>(i)); }
  long length(int i) const { return lengths_.at(static_cast<std::size_t>(i)); }

 private:
  int num_envs_, num_terms_;
  std::vector<double> returns_, entropies_;  ///< [N]
  std::vector<long> lengths_;                ///< [N]
  std::vector<double> terms_;                ///< [N x num_terms], row-major
};

}  // namespace ppos::core
