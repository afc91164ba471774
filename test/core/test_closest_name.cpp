// edit_distance and closest_name: the "did you mean" of configuration and parameter errors.

#include <gtest/gtest.h>

#include "ppos/core/closest_name.hpp"
#include "ppos/core/ppo_config.hpp"

namespace ppos::core {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "ab"), 2u);
  EXPECT_EQ(edit_distance("learnig_rate", "learning_rate"), 1u);  // one insertion
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);  // two substitutions, one insertion
  EXPECT_EQ(edit_distance("eps", "spe"), 2u);
  EXPECT_EQ(edit_distance("gamma", "gamma"), 0u);
}

TEST(ClosestName, FindsTheIntendedField) {
  const std::vector<std::string> known = PpoConfig::keys();
  EXPECT_EQ(closest_name("learnig_rate", known), "learning_rate");
  EXPECT_EQ(closest_name("rollout_step", known), "rollout_steps");
  EXPECT_EQ(closest_name("gae_lamda", known), "gae_lambda");
  EXPECT_EQ(closest_name("minibatchsize", known), "minibatch_size");
  EXPECT_EQ(closest_name("anything", {}), "");
}

TEST(ClosestName, TheFirstOfEquallyNearNamesWins) {
  EXPECT_EQ(closest_name("ab", {"aa", "bb"}), "aa");
  EXPECT_EQ(closest_name("ab", {"bb", "aa"}), "bb");
}

}  // namespace
}  // namespace ppos::core
