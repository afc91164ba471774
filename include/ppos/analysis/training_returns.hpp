#pragma once
/// @file
/// The training return of every update: the mean return of the training episodes that ended
/// since the previous update, the series a progress file writes in its update rows
/// (train_episodes, train_return, train_length) and Tianshou's trainer logged per collect. A
/// bag's is derived from its episodes, so a bag and the progress file of one run give the same.

#include <cstdint>
#include <limits>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/UpdateStats.h"

namespace ppos::analysis {

/// The training episodes one update learnt after: those that ended after the previous update
/// (at more environment steps) and no later than this one.
struct TrainingReturn {
  std::uint64_t update = 0;          ///< UpdateStats::update
  std::uint64_t env_steps = 0;       ///< of the update
  std::uint64_t gradient_steps = 0;  ///< of the update
  std::uint32_t episodes = 0;        ///< episodes that ended in that span
  double mean_return = std::numeric_limits<double>::quiet_NaN();  ///< NaN when none ended
  double mean_length = std::numeric_limits<double>::quiet_NaN();  ///< NaN when none ended
};

/// One TrainingReturn per update of `updates` (sorted by update), from `episodes` (sorted by
/// env_steps): an episode that ended at environment step s belongs to the first update at s or
/// later, as the trainer counts it (an episode that ends on the step that completes a rollout is
/// counted before that rollout's update). Episodes after the last update belong to none.
std::vector<TrainingReturn> training_returns_from_episodes(
    const std::vector<ppos::Episode>& episodes, const std::vector<ppos::UpdateStats>& updates);

}  // namespace ppos::analysis
