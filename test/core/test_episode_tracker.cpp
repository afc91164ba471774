// EpisodeTracker: per-environment sums of the episode in progress, reported and restarted at
// its end, dropped by clear().

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "ppos/core/episode_tracker.hpp"

namespace ppos::core {
namespace {

TEST(EpisodeTracker, SumsEachEnvironmentApartAndRestartsAtTheEnd) {
  EpisodeTracker tracker(3, 2);
  const double terms[3][2] = {{1.0, -0.5}, {2.0, -0.25}, {4.0, 0.0}};
  for (int t = 0; t < 4; ++t) {
    for (int i = 0; i < 3; ++i) tracker.add(i, terms[i][0] + terms[i][1], terms[i], 0.1 * (t + 1));
  }
  EXPECT_EQ(tracker.length(1), 4);
  EXPECT_DOUBLE_EQ(tracker.episode_return(1), 4 * 1.75);

  const EpisodeTotals e = tracker.end(1);
  EXPECT_DOUBLE_EQ(e.episode_return, 7.0);
  EXPECT_EQ(e.length, 4);
  EXPECT_EQ(e.reward_terms, (std::vector<double>{8.0, -1.0}));
  EXPECT_DOUBLE_EQ(e.mean_entropy, (0.1 + 0.2 + 0.3 + 0.4) / 4);
  // The others go on; env 1 starts a new episode from nothing.
  EXPECT_EQ(tracker.length(0), 4);
  EXPECT_DOUBLE_EQ(tracker.episode_return(2), 16.0);
  EXPECT_EQ(tracker.length(1), 0);
  tracker.add(1, 5.0, terms[1], 1.0);
  const EpisodeTotals next = tracker.end(1);
  EXPECT_DOUBLE_EQ(next.episode_return, 5.0);
  EXPECT_EQ(next.length, 1);
  EXPECT_EQ(next.reward_terms, (std::vector<double>{2.0, -0.25}));
  EXPECT_DOUBLE_EQ(next.mean_entropy, 1.0);
}

TEST(EpisodeTracker, StepsWithoutTermsOrEntropyAndAnEmptyEpisode) {
  EpisodeTracker tracker(1, 2);
  tracker.add(0, 1.5);
  tracker.add(0, -0.5);
  const EpisodeTotals e = tracker.end(0);
  EXPECT_DOUBLE_EQ(e.episode_return, 1.0);
  EXPECT_EQ(e.length, 2);
  EXPECT_EQ(e.reward_terms, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(e.mean_entropy, 0.0);
  const EpisodeTotals empty = tracker.end(0);  // no step: no division by zero
  EXPECT_EQ(empty.length, 0);
  EXPECT_EQ(empty.mean_entropy, 0.0);
  EXPECT_TRUE(EpisodeTracker(2).end(1).reward_terms.empty());
}

TEST(EpisodeTracker, ClearDropsEveryEpisodeInProgress) {
  EpisodeTracker tracker(2, 1);
  const std::vector<double> term{3.0};
  tracker.add(0, 3.0, term.data(), 0.5);
  tracker.add(1, 3.0, term.data(), 0.5);
  tracker.clear();
  EXPECT_EQ(tracker.length(0), 0);
  EXPECT_EQ(tracker.episode_return(1), 0.0);
  tracker.add(0, 1.0, term.data(), 2.0);
  const EpisodeTotals e = tracker.end(0);
  EXPECT_EQ(e.length, 1);
  EXPECT_DOUBLE_EQ(e.episode_return, 1.0);
  EXPECT_EQ(e.reward_terms, std::vector<double>{3.0});
  EXPECT_DOUBLE_EQ(e.mean_entropy, 2.0);
}

TEST(EpisodeTracker, RefusesNegativeSizes) {
  EXPECT_THROW(EpisodeTracker(-1, 0), std::invalid_argument);
  EXPECT_THROW(EpisodeTracker(1, -2), std::invalid_argument);
  EXPECT_THROW(EpisodeTracker(1).length(1), std::out_of_range);
}

}  // namespace
}  // namespace ppos::core
