// The task files of three C++ tasks against the C++ tasks: for a seed, whole episodes of random
// actions (beyond the control range too, so that clipping runs), resets included, give the same
// observations, rewards, reward terms, terminations, truncations and mjData, bit for bit; in a
// task alone and in pools with automatic resets. A changed weight or noise breaks the equality
// (the comparison can fail).

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"
#include "task_file_support.hpp"
#include "test_support.hpp"

namespace ppos::taskfile {
namespace {

using envs::testing_support::random_action;
using testing_support::task_file;
using testing_support::write_task_file;

template <typename T>
bool bit_equal(const T* a, const T* b, std::size_t n) {
  return std::memcmp(a, b, n * sizeof(T)) == 0;
}

template <typename T>
bool bit_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && bit_equal(a.data(), b.data(), a.size());
}

/// The first step at which two tasks differ (0: the first reset), and what differs.
struct Difference {
  int step = -1;  ///< -1: none
  std::string what;
};

/// Steps `cpp` and `file` side by side with the same actions; counts the episodes ended.
Difference first_difference(envs::Task& cpp, envs::Task& file, int steps, std::uint64_t seed,
                            int* episodes, int* terminations) {
  EXPECT_EQ(cpp.obs_dim(), file.obs_dim());
  EXPECT_EQ(cpp.act_dim(), file.act_dim());
  EXPECT_EQ(cpp.reward_term_names(), file.reward_term_names());
  EXPECT_EQ(cpp.max_episode_steps(), file.max_episode_steps());
  EXPECT_EQ(cpp.action_low(), file.action_low());
  EXPECT_EQ(cpp.action_high(), file.action_high());
  EXPECT_EQ(cpp.dt(), file.dt());
  std::vector<double> obs_cpp(static_cast<std::size_t>(cpp.obs_dim()));
  std::vector<double> obs_file(obs_cpp.size());
  cpp.seed(seed);
  file.seed(seed);
  cpp.reset(obs_cpp.data());
  file.reset(obs_file.data());
  if (!bit_equal(obs_cpp, obs_file)) return {0, "first observation"};
  std::mt19937_64 gen(seed ^ 0x5eed);
  const mjModel* m = cpp.model();
  for (int t = 1; t <= steps; ++t) {
    const std::vector<double> a = random_action(cpp, gen, 1.3);
    const envs::StepOutcome rc = cpp.step(a.data(), cpp.act_dim(), obs_cpp.data());
    const envs::StepOutcome rf = file.step(a.data(), file.act_dim(), obs_file.data());
    const std::vector<std::pair<const char*, bool>> checks = {
        {"observation", bit_equal(obs_cpp, obs_file)},
        {"reward", bit_equal(&rc.reward, &rf.reward, 1)},
        {"reward terms", bit_equal(cpp.reward_terms(), file.reward_terms())},
        {"terminated", rc.terminated == rf.terminated},
        {"truncated", rc.truncated == rf.truncated},
        {"qpos", bit_equal(cpp.data()->qpos, file.data()->qpos, m->nq)},
        {"qvel", bit_equal(cpp.data()->qvel, file.data()->qvel, m->nv)},
        {"xpos", bit_equal(cpp.data()->xpos, file.data()->xpos, 3 * m->nbody)}};
    for (const auto& [what, same] : checks) {
      if (!same) return {t, what};
    }
    if (rc.terminated || rc.truncated) {
      ++*episodes;
      if (rc.terminated) ++*terminations;
      cpp.reset(obs_cpp.data());
      file.reset(obs_file.data());
      if (!bit_equal(obs_cpp, obs_file)) return {t, "first observation after a reset"};
    }
  }
  return {};
}

struct ParityCase {
  const char* name;
  int steps;
  int min_episodes;
  int min_terminations;
};

class TaskFileParity : public ::testing::TestWithParam<ParityCase> {};

TEST_P(TaskFileParity, EqualsTheCppTaskStepForStepOverWholeEpisodes) {
  const ParityCase& c = GetParam();
  for (std::uint64_t seed : {0ULL, 1ULL, 12345ULL}) {
    auto cpp = envs::make_task(c.name);
    auto file = envs::make_task(task_file(std::string(c.name) + ".yaml"));
    EXPECT_EQ(file->name(), c.name);
    int episodes = 0, terminations = 0;
    const Difference d = first_difference(*cpp, *file, c.steps, seed, &episodes, &terminations);
    EXPECT_EQ(d.step, -1) << c.name << " seed " << seed << ": " << d.what;
    EXPECT_GE(episodes, c.min_episodes) << c.name;
    EXPECT_GE(terminations, c.min_terminations) << c.name;
  }
}

TEST_P(TaskFileParity, EqualsTheCppTaskInAPoolWithAutomaticResets) {
  const ParityCase& c = GetParam();
  envs::EnvPool cpp(c.name, 3, 2, 99);
  envs::EnvPool file(task_file(std::string(c.name) + ".yaml"), 3, 2, 99);
  std::vector<double> obs_cpp(static_cast<std::size_t>(3 * cpp.obs_dim()));
  std::vector<double> obs_file(obs_cpp.size());
  cpp.reset(obs_cpp.data());
  file.reset(obs_file.data());
  ASSERT_TRUE(bit_equal(obs_cpp, obs_file));
  std::mt19937_64 gen(3);
  envs::StepBatch bc, bf;
  int dones = 0;
  for (int t = 0; t < c.steps / 2; ++t) {
    std::vector<double> actions;
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> a = random_action(cpp.task(i), gen, 1.3);
      actions.insert(actions.end(), a.begin(), a.end());
    }
    cpp.step(actions.data(), bc);
    file.step(actions.data(), bf);
    ASSERT_TRUE(bit_equal(bc.obs, bf.obs) && bit_equal(bc.final_obs, bf.final_obs) &&
                bit_equal(bc.reward, bf.reward) && bit_equal(bc.reward_terms, bf.reward_terms) &&
                bc.terminated == bf.terminated && bc.truncated == bf.truncated)
        << c.name << " step " << t;
    for (int i = 0; i < 3; ++i) dones += bc.terminated[i] | bc.truncated[i];
  }
  EXPECT_GE(dones, c.min_episodes) << c.name;
}

INSTANTIATE_TEST_SUITE_P(CppTasks, TaskFileParity,
                         ::testing::Values(ParityCase{"HalfCheetah", 3000, 3, 0},
                                           ParityCase{"Reacher", 1500, 30, 0},
                                           ParityCase{"InvertedPendulum", 1500, 20, 20}),
                         [](const ::testing::TestParamInfo<ParityCase>& info) {
                           return std::string(info.param.name);
                         });

// The comparison sees a difference of one weight's last digits, and of the noise's law.
TEST(TaskFileParity, AChangedWeightOrNoiseIsSeen) {
  const std::string original = task_file("HalfCheetah.yaml");
  std::ifstream in(original);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string changed = text;
    const auto at = changed.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    changed.replace(at, from.size(), to);
    changed.replace(changed.find("../models/"), 10, "MODELS/");
    return write_task_file("ppos_variant.yaml", changed);
  };
  int episodes = 0, terminations = 0;
  {
    auto cpp = envs::make_task("HalfCheetah");
    auto file = envs::make_task(variant("weight: -0.1}", "weight: -0.10000000000000002}"));
    const Difference d = first_difference(*cpp, *file, 100, 0, &episodes, &terminations);
    EXPECT_EQ(d.step, 1);
    EXPECT_EQ(d.what, "reward");
  }
  {
    auto cpp = envs::make_task("HalfCheetah");
    auto file = envs::make_task(variant("qvel: {normal: 0.1}", "qvel: {uniform: 0.1}"));
    EXPECT_EQ(first_difference(*cpp, *file, 100, 0, &episodes, &terminations).step, 0);
  }
}

}  // namespace
}  // namespace ppos::taskfile
