// PpoConfig's field table: keys, set(), to_text() and the documentation come from one list.

#include <gtest/gtest.h>

#include <limits>
#include <set>

#include "ppos/core/ppo_config.hpp"

using namespace ppos::core;

namespace {

// to_text() of the defaults as checkpoints and bags have stored it since format version 1:
// the key names, their order and the way values are written must not change.
const char* const kDefaultText =
    "method = ppos\n"
    "eps = 0.20000000000000001\n"
    "alpha = auto\n"
    "vf_coef = 0.25\n"
    "ent_coef = 0\n"
    "value_clip = false\n"
    "actor_hidden = 128\n"
    "critic_hidden = 128\n"
    "activation = relu\n"
    "initial_log_std = -0.5\n"
    "action_scaling = true\n"
    "learning_rate = 0.00029999999999999997\n"
    "lr_decay = true\n"
    "max_grad_norm = 0.5\n"
    "minibatch_size = 128\n"
    "repeat = 2\n"
    "norm_adv = true\n"
    "recompute_adv = true\n"
    "gamma = 0.98999999999999999\n"
    "gae_lambda = 0.94999999999999996\n"
    "num_envs = 8\n"
    "rollout_steps = 1250\n"
    "total_steps = 250000\n"
    "obs_norm = true\n"
    "obs_clip = 10\n"
    "reward_scale = true\n"
    "seed = 0\n"
    "budget_unit = env_steps\n"
    "rollout_episodes = 0\n"
    "weight_init = scaled\n"
    "mean_squash = false\n"
    "clip_actions = true\n"
    "rew_norm = false\n"
    "merge_last_minibatch = false\n"
    "bootstrap_truncated = true\n";

// A value other than the default for every field (valid together).
const std::vector<std::pair<std::string, std::string>> kOtherValues = {
    {"method", "pporb"},
    {"eps", "0.125"},
    {"alpha", "0.3"},
    {"vf_coef", "0.5"},
    {"ent_coef", "0.01"},
    {"value_clip", "true"},
    {"actor_hidden", "64,32"},
    {"critic_hidden", ""},
    {"activation", "tanh"},
    {"initial_log_std", "-1"},
    {"action_scaling", "false"},
    {"learning_rate", "0.001"},
    {"lr_decay", "false"},
    {"max_grad_norm", "0"},
    {"minibatch_size", "64"},
    {"repeat", "10"},
    {"norm_adv", "false"},
    {"recompute_adv", "false"},
    {"gamma", "0.875"},
    {"gae_lambda", "1"},
    {"num_envs", "3"},
    {"rollout_steps", "256"},
    {"total_steps", "1000000"},
    {"obs_norm", "false"},
    {"obs_clip", "5"},
    {"reward_scale", "false"},
    {"seed", "18446744073709551615"},
    {"budget_unit", "gradient_steps"},
    {"rollout_episodes", "10"},
    {"weight_init", "unit"},
    {"mean_squash", "true"},
    {"clip_actions", "false"},
    {"rew_norm", "true"},
    {"merge_last_minibatch", "true"},
    {"bootstrap_truncated", "false"},
};

std::string value_in(const std::string& text, const std::string& key) {
  const std::string prefix = key + " = ";
  const auto at = text.find("\n" + prefix);
  const auto begin = (text.compare(0, prefix.size(), prefix) == 0) ? 0 : at + 1;
  if (begin != 0 && at == std::string::npos) return "<missing>";
  const auto end = text.find('\n', begin);
  return text.substr(begin + prefix.size(), end - begin - prefix.size());
}

}  // namespace

TEST(PpoConfig, ToTextOfTheDefaultsIsTheStoredFormat) {
  EXPECT_EQ(PpoConfig().to_text(), kDefaultText);
}

TEST(PpoConfig, EveryFieldHasAKeyADefaultAndADocumentationLine) {
  const std::vector<std::string> keys = PpoConfig::keys();
  const std::vector<PpoConfigField> fields = PpoConfig::fields();
  ASSERT_EQ(keys.size(), 35u);
  ASSERT_EQ(fields.size(), keys.size());
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  const std::string text = PpoConfig().to_text();
  for (std::size_t k = 0; k < fields.size(); ++k) {
    EXPECT_EQ(fields[k].name, keys[k]);
    EXPECT_GE(fields[k].doc.size(), 10u) << fields[k].name;
    EXPECT_EQ(fields[k].doc.find('\n'), std::string::npos) << fields[k].name;
    EXPECT_EQ(fields[k].default_value, value_in(text, fields[k].name)) << fields[k].name;
  }
}

TEST(PpoConfig, EveryFieldIsSetAndWrittenAndReadBackExactly) {
  ASSERT_EQ(kOtherValues.size(), PpoConfig::keys().size());
  PpoConfig changed;
  for (const auto& [key, value] : kOtherValues) {
    const std::string before = changed.to_text();
    changed.set(key, value);
    const std::string after = changed.to_text();
    EXPECT_NE(after, before) << key << " did not change";
    EXPECT_EQ(value_in(after, key), value) << key;
  }
  EXPECT_EQ(changed.method, ClipMethod::kPporb);
  EXPECT_EQ(changed.actor_hidden, (std::vector<int>{64, 32}));
  EXPECT_TRUE(changed.critic_hidden.empty());
  EXPECT_EQ(changed.activation, Activation::kTanh);
  EXPECT_EQ(changed.total_steps, 1000000);
  EXPECT_EQ(changed.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(PpoConfig::from_text(changed.to_text()).to_text(), changed.to_text());
}

TEST(PpoConfig, BadValuesNameTheFieldAndTheValue) {
  PpoConfig c;
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"eps", "abc"},
                                                        {"repeat", "2.5"},
                                                        {"value_clip", "yes"},
                                                        {"alpha", "much"},
                                                        {"method", "trpo"},
                                                        {"activation", "gelu"},
                                                        {"seed", "x"},
                                                        {"actor_hidden", "64,a"},
                                                        {"budget_unit", "episodes"},
                                                        {"rollout_episodes", "ten"}}) {
    try {
      c.set(key, value);
      ADD_FAILURE() << key << " = " << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(c.to_text(), kDefaultText);
}

TEST(PpoConfig, TotalUpdatesCountsTheBudgetInItsUnit) {
  PpoConfig c;
  c.num_envs = 8;
  c.rollout_steps = 1250;  // 10,000 samples: 79 minibatches of 128, x 2 passes = 158 per update
  c.minibatch_size = 128;
  c.repeat = 2;
  c.total_steps = 250000;
  EXPECT_EQ(c.total_updates(), 25);  // 250,000 / 10,000 environment steps
  c.budget_unit = BudgetUnit::kGradientSteps;
  EXPECT_EQ(c.total_updates(), 1583);  // ceil(250,000 / 158)
  c.total_steps = 158 * 3;
  EXPECT_EQ(c.total_updates(), 3);
  c.rollout_episodes = 10;  // updates of whole episodes differ in size: not known in advance
  EXPECT_EQ(c.total_updates(), 0);
  c.rollout_episodes = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(PpoConfig, MergingTheLastMinibatchCountsOneGradientStepLess) {
  PpoConfig c;
  c.minibatch_size = 128;
  EXPECT_EQ(c.minibatches_per_pass(800), 7);  // 6 x 128 + 32
  EXPECT_EQ(c.minibatches_per_pass(768), 6);
  EXPECT_EQ(c.minibatches_per_pass(100), 1);
  c.merge_last_minibatch = true;
  EXPECT_EQ(c.minibatches_per_pass(800), 6);  // the last one has 160 samples
  EXPECT_EQ(c.minibatches_per_pass(768), 6);
  EXPECT_EQ(c.minibatches_per_pass(100), 1);  // nothing to merge into
}

TEST(PpoConfig, SizesBeyondTheBoundsAreRefusedNamingTheField) {
  const auto refused = [](const std::string& key, const std::string& value,
                          const std::string& named) {
    PpoConfig c;
    c.set(key, value);
    try {
      c.validate();
      ADD_FAILURE() << key << " = " << value << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
    }
  };
  refused("actor_hidden", "1000000", "actor_hidden");
  std::string many_layers = "8";
  for (int k = 1; k < 65; ++k) many_layers += ",8";
  refused("critic_hidden", many_layers, "critic_hidden (layers)");
  refused("num_envs", "100000", "num_envs");
  refused("rollout_steps", "100000000", "rollout_steps x num_envs");
  refused("repeat", "1000000", "repeat");
  refused("mean_squash", "true", "mean_squash");  // with action_scaling true
}

// A text without budget_unit (every checkpoint and bag written before the field existed) means
// environment steps.
TEST(PpoConfig, AnOlderTextWithoutBudgetUnitCountsEnvironmentSteps) {
  std::string old_text = kDefaultText;
  old_text.erase(old_text.find("budget_unit"));
  const PpoConfig old = PpoConfig::from_text(old_text);
  EXPECT_EQ(old.budget_unit, BudgetUnit::kEnvSteps);
  EXPECT_EQ(old.rollout_episodes, 0);  // and fixed-length rollouts
}

TEST(PpoConfig, ClosestKeyFindsTheIntendedField) {
  EXPECT_EQ(PpoConfig::closest_key("learnig_rate"), "learning_rate");
  EXPECT_EQ(PpoConfig::closest_key("learning_rate"), "learning_rate");
  EXPECT_EQ(PpoConfig::closest_key("gama"), "gamma");
  EXPECT_EQ(PpoConfig::closest_key("seeds"), "seed");
  EXPECT_EQ(PpoConfig::closest_key("minibatch"), "minibatch_size");
  EXPECT_EQ(PpoConfig::closest_key("num_env"), "num_envs");
  EXPECT_EQ(PpoConfig::closest_key("rollout_step"), "rollout_steps");
  EXPECT_EQ(PpoConfig::closest_key("Activation"), "activation");
  EXPECT_EQ(PpoConfig::closest_key("vfcoef"), "vf_coef");
  for (const std::string& key : PpoConfig::keys()) EXPECT_EQ(PpoConfig::closest_key(key), key);
}

TEST(PpoConfig, AnUnknownKeyIsAnErrorNamingItAndTheClosestKnownOne) {
  PpoConfig c;
  try {
    c.set("learnig_rate", "1e-3");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown config field 'learnig_rate' (did you mean 'learning_rate'?)");
  }
  EXPECT_EQ(c.learning_rate, 3e-4);
  try {
    PpoConfig::from_text("gamma = 0.9\nlr_decy = false\n");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'lr_decy' (did you mean 'lr_decay'?)"), std::string::npos)
        << e.what();
  }
}
