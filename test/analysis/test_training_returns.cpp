// The training return of each update: the episodes that ended since the previous update, as the
// trainer's progress file counts them, derived from a bag's episodes.

#include <gtest/gtest.h>

#include <cmath>

#include "ppos/analysis/run_record.hpp"
#include "ppos/analysis/training_returns.hpp"

namespace ppos::analysis {
namespace {

ppos::Episode episode(std::uint64_t env_steps, double episode_return, std::uint32_t length) {
  ppos::Episode e;
  e.env_steps = env_steps;
  e.episode_return = episode_return;
  e.length = length;
  return e;
}

ppos::UpdateStats update(std::uint64_t index, std::uint64_t env_steps) {
  ppos::UpdateStats u;
  u.update = index;
  u.env_steps = env_steps;
  u.gradient_steps = 10 * index;
  return u;
}

TEST(TrainingReturns, EachUpdateGetsTheEpisodesThatEndedSinceThePreviousOne) {
  // Updates at 100, 200, 300. Episodes at 40 and 100 (the step that completed the rollout
  // counts before its update), none in (100, 200], one at 250, and one at 310 after the last.
  const std::vector<ppos::Episode> episodes = {episode(40, 1.0, 40), episode(100, 3.0, 60),
                                               episode(250, -5.0, 150), episode(310, 9.0, 10)};
  const std::vector<ppos::UpdateStats> updates = {update(1, 100), update(2, 200), update(3, 300)};
  const std::vector<TrainingReturn> r = training_returns_from_episodes(episodes, updates);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].update, 1u);
  EXPECT_EQ(r[0].env_steps, 100u);
  EXPECT_EQ(r[0].gradient_steps, 10u);
  EXPECT_EQ(r[0].episodes, 2u);
  EXPECT_EQ(r[0].mean_return, 2.0);
  EXPECT_EQ(r[0].mean_length, 50.0);
  EXPECT_EQ(r[1].episodes, 0u);
  EXPECT_TRUE(std::isnan(r[1].mean_return));
  EXPECT_TRUE(std::isnan(r[1].mean_length));
  EXPECT_EQ(r[2].episodes, 1u);
  EXPECT_EQ(r[2].mean_return, -5.0);
  EXPECT_TRUE(training_returns_from_episodes(episodes, {}).empty());

  // The series Table 1's training readings use leaves out the update without episodes.
  RunRecord run;
  run.training_returns = r;
  EXPECT_EQ(update_training_returns(run), (std::vector<double>{2.0, -5.0}));
}

}  // namespace
}  // namespace ppos::analysis
