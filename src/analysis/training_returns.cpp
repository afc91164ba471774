#include "ppos/analysis/training_returns.hpp"

namespace ppos::analysis {

std::vector<TrainingReturn> training_returns_from_episodes(
    const std::vector<ppos::Episode>& episodes, const std::vector<ppos::UpdateStats>& updates) {
  std::vector<TrainingReturn> series;
  series.reserve(updates.size());
  std::size_t next = 0;
  for (const ppos::UpdateStats& u : updates) {
    TrainingReturn r;
    r.update = u.update;
    r.env_steps = u.env_steps;
    r.gradient_steps = u.gradient_steps;
    double returns = 0.0, lengths = 0.0;
    for (; next < episodes.size() && episodes[next].env_steps <= u.env_steps; ++next) {
      ++r.episodes;
      returns += episodes[next].episode_return;
      lengths += episodes[next].length;
    }
    if (r.episodes > 0) {
      r.mean_return = returns / r.episodes;
      r.mean_length = lengths / r.episodes;
    }
    series.push_back(r);
  }
  return series;
}

}  // namespace ppos::analysis
