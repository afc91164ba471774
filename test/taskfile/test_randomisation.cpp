// Domain randomisation of task files: reproducible for a seed, drawn per episode and per
// environment within the ranges, applied to each environment's own model copy, recorded as
// episode parameters; off (nominal, shared model) with TaskOptions::randomise false; fixed
// values for sweeps; observation noise, action noise and action delay.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ppos/envs/described_task.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/task_registry.hpp"
#include "task_file_support.hpp"
#include "test_support.hpp"

namespace ppos::taskfile {
namespace {

using envs::testing_support::random_action;
using testing_support::task_file;
using testing_support::write_task_file;

/// The cart-pole with every kind of randomisation (the shipped file's block may change).
std::string randomised_cart_pole() {
  std::ifstream in(task_file("CartPoleSwingUp.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = text.substr(0, text.find("\nrandomisation:"));
  text.replace(text.find("../models/"), 10, "MODELS/");
  text +=
      "\nrandomisation:\n"
      "  - {body_mass: [pole], scale: [0.5, 2.0]}\n"
      "  - {body_mass: [cart], scale: [0.7, 1.5]}\n"
      "  - {joint_damping: [hinge], scale: [0.5, 2.0]}\n"
      "  - {actuator_gain: [push], scale: [0.8, 1.2]}\n"
      "  - {observation_noise: [0.0, 0.01]}\n"
      "  - {action_delay: [0, 1]}\n"
      "  - {geom_friction: all, scale: [0.5, 1.5], shared: true}\n"
      "  - {joint_armature: [slider], offset: [0.0, 0.01]}\n"
      "  - {gravity: [z], offset: [-0.5, 0.5]}\n"
      "  - {action_noise: [0.0, 0.02]}\n";
  return write_task_file("ppos_cartpole_randomised.yaml", text);
}

const std::string kCartPole = randomised_cart_pole();

double parameter(const envs::Task& task, const std::string& name) {
  for (const envs::EpisodeParameter& p : task.episode_parameters()) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return std::nan("");
}

/// Everything a pool gives over `steps` random steps with automatic resets.
std::vector<double> run_pool(const std::string& task, std::uint64_t seed, int steps,
                             const envs::TaskOptions& options = {}) {
  envs::EnvPool pool(task, 4, 2, seed, "", options);
  std::vector<double> out(static_cast<std::size_t>(4 * pool.obs_dim()));
  pool.reset(out.data());
  std::mt19937_64 gen(seed + 1);
  envs::StepBatch batch;
  for (int t = 0; t < steps; ++t) {
    std::vector<double> actions;
    for (int i = 0; i < 4; ++i) {
      const std::vector<double> a = random_action(pool.task(i), gen);
      actions.insert(actions.end(), a.begin(), a.end());
    }
    pool.step(actions.data(), batch);
    for (const auto* v :
         {&batch.obs, &batch.reward, &batch.reward_terms, &batch.episode_parameters})
      out.insert(out.end(), v->begin(), v->end());
  }
  return out;
}

bool bit_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(Randomisation, ARandomisedRunReproducesForASeed) {
  envs::TaskOptions short_episodes;
  short_episodes.max_episode_steps = 40;  // ten episodes per environment
  const std::vector<double> a = run_pool(kCartPole, 5, 400, short_episodes);
  const std::vector<double> b = run_pool(kCartPole, 5, 400, short_episodes);
  EXPECT_TRUE(bit_equal(a, b));
  const std::vector<double> c = run_pool(kCartPole, 6, 400, short_episodes);
  EXPECT_FALSE(bit_equal(a, c));  // another seed, other draws
}

TEST(Randomisation, EachEpisodeAndEachEnvironmentDrawsWithinTheRanges) {
  envs::EnvPool pool(kCartPole, 3, 1, 11);
  const envs::LoadedModel nominal = envs::load_model(envs::find_task(kCartPole).model_path);
  const mjModel* base = nominal.model.get();
  const std::vector<std::string> expected = {
      "body_mass/pole",     "body_mass/cart",        "joint_damping/hinge",
      "actuator_gain/push", "observation_noise/std", "action_delay/steps",
      "geom_friction/all",  "joint_armature/slider", "gravity/z",
      "action_noise/std"};
  ASSERT_EQ(pool.num_episode_parameters(), 10);
  for (int p = 0; p < 10; ++p) {
    EXPECT_EQ(pool.task(0).episode_parameters()[static_cast<std::size_t>(p)].name, expected[p]);
  }
  std::vector<double> obs(static_cast<std::size_t>(3 * pool.obs_dim()));
  std::set<double> pole_masses;
  std::set<double> delays;
  const mjModel* shared_free = nullptr;
  for (int episode = 0; episode < 30; ++episode) {
    pool.reset_continuing(obs.data());
    for (int i = 0; i < 3; ++i) {
      const envs::Task& t = pool.task(i);
      const double pole = parameter(t, "body_mass/pole");
      EXPECT_GE(pole, 0.5);
      EXPECT_LT(pole, 2.0);
      EXPECT_GE(parameter(t, "body_mass/cart"), 0.7);
      EXPECT_LE(parameter(t, "body_mass/cart"), 1.5);
      const double noise = parameter(t, "observation_noise/std");
      EXPECT_TRUE(noise >= 0.0 && noise <= 0.01) << noise;
      const double delay = parameter(t, "action_delay/steps");
      EXPECT_TRUE(delay == 0.0 || delay == 1.0) << delay;
      delays.insert(delay);
      pole_masses.insert(pole);
      // Applied to this environment's own model: nominal pole mass 0.2 kg times the draw, the
      // inertia alike; gravity offset; one friction factor for every geom.
      const mjModel* m = t.model();
      const int body = mj_name2id(m, mjOBJ_BODY, "pole");
      EXPECT_DOUBLE_EQ(m->body_mass[body], 0.2 * pole);
      EXPECT_DOUBLE_EQ(m->body_inertia[3 * body], pole * base->body_inertia[3 * body]);
      EXPECT_DOUBLE_EQ(m->opt.gravity[2], -9.81 + parameter(t, "gravity/z"));
      const double friction = parameter(t, "geom_friction/all");
      for (int g = 0; g < m->ngeom; ++g)
        EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], friction * base->geom_friction[3 * g]);
      EXPECT_DOUBLE_EQ(m->dof_armature[0], parameter(t, "joint_armature/slider"));
      // mj_setConst followed the masses: the subtree mass of the cart holds both.
      EXPECT_DOUBLE_EQ(m->body_subtreemass[1], m->body_mass[1] + m->body_mass[body]);
      EXPECT_NE(t.model(), shared_free);
      shared_free = t.model();
    }
    EXPECT_NE(pool.task(0).model(), pool.task(1).model());  // a model per environment
  }
  EXPECT_EQ(pole_masses.size(), 90u);  // every draw its own
  EXPECT_EQ(delays.size(), 2u);
}

TEST(Randomisation, OffGivesTheNominalModelSharedAndTheFileWithoutTheBlock) {
  envs::TaskOptions off;
  off.randomise = false;
  envs::EnvPool pool(kCartPole, 2, 1, 3, "", off);
  EXPECT_EQ(pool.task(0).model(), pool.task(1).model());  // shared: nothing to randomise
  for (const envs::EpisodeParameter& p : pool.task(0).episode_parameters()) {
    const bool scale = p.name.rfind("body_mass", 0) == 0 || p.name == "joint_damping/hinge" ||
                       p.name == "actuator_gain/push" || p.name == "geom_friction/all";
    EXPECT_EQ(p.value, scale ? 1.0 : 0.0) << p.name;
  }
  // The same file without its randomisation block runs the same numbers.
  std::ifstream in(kCartPole);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = text.substr(0, text.find("\nrandomisation:"));
  const std::string plain = write_task_file("ppos_cartpole_plain.yaml", text);
  const std::vector<double> with_block = run_pool(kCartPole, 8, 300, off);
  const std::vector<double> without = run_pool(plain, 8, 300);
  // The plain file has no episode parameters: compare the observations and rewards only.
  EXPECT_EQ(with_block.size() - without.size(), 300u * 4u * 10u);
  envs::EnvPool a(kCartPole, 1, 1, 8, "", off), b(plain, 1, 1, 8);
  std::vector<double> oa(static_cast<std::size_t>(a.obs_dim())), ob(oa.size());
  a.reset(oa.data());
  b.reset(ob.data());
  envs::StepBatch ba, bb;
  std::mt19937_64 gen(2);
  for (int t = 0; t < 600; ++t) {
    const std::vector<double> act = random_action(a.task(0), gen);
    a.step(act.data(), ba);
    b.step(act.data(), bb);
    ASSERT_TRUE(bit_equal(ba.obs, bb.obs) && bit_equal(ba.reward, bb.reward)) << t;
  }
}

TEST(Randomisation, FixedParametersHoldEveryEpisodeAndUnknownOnesAreNamed) {
  envs::TaskOptions sweep;
  sweep.randomise = false;
  sweep.fixed_parameters = {{"body_mass/pole", 1.5}, {"action_delay/steps", 1}};
  envs::EnvPool pool(kCartPole, 2, 1, 3, "", sweep);
  std::vector<double> obs(static_cast<std::size_t>(2 * pool.obs_dim()));
  for (int episode = 0; episode < 3; ++episode) {
    pool.reset_continuing(obs.data());
    const envs::Task& t = pool.task(1);
    EXPECT_EQ(parameter(t, "body_mass/pole"), 1.5);
    EXPECT_EQ(parameter(t, "body_mass/cart"), 1.0);
    EXPECT_EQ(parameter(t, "action_delay/steps"), 1.0);
    EXPECT_DOUBLE_EQ(t.model()->body_mass[mj_name2id(t.model(), mjOBJ_BODY, "pole")], 0.3);
  }
  envs::TaskOptions bad;
  bad.fixed_parameters = {{"body_mass/pol", 1.5}};
  try {
    envs::make_task(kCartPole, "", bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'body_mass/pol' is not randomised by the task "
                                         "(closest: 'body_mass/pole')"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(envs::make_task("InvertedPendulum", "", sweep), std::invalid_argument);
  // The options' text form carries both switches, and the defaults read as before them.
  const envs::TaskOptions back = envs::parse_task_options(envs::to_text(sweep));
  EXPECT_FALSE(back.randomise);
  EXPECT_EQ(back.fixed_parameters, sweep.fixed_parameters);
  EXPECT_EQ(envs::to_text(envs::TaskOptions{}).find("randomise"), std::string::npos);
}

TEST(Randomisation, ActionDelayAndNoiseActOnTheControlsOnly) {
  envs::TaskOptions delayed;
  delayed.randomise = false;
  delayed.fixed_parameters = {{"action_delay/steps", 1}};
  auto task = envs::make_task(kCartPole, "", delayed);
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  task->reset(obs.data());
  const double a = 0.7, b = -0.4;
  task->step(&a, 1, obs.data());
  EXPECT_EQ(task->data()->ctrl[0], 0.0);  // the first step applies the delay line's zeros
  EXPECT_EQ(task->reward_terms()[2], -0.05 * a * a);  // the cost is of the agent's action
  task->step(&b, 1, obs.data());
  EXPECT_EQ(task->data()->ctrl[0], a);  // then each action one step late
  task->reset(obs.data());
  task->step(&b, 1, obs.data());
  EXPECT_EQ(task->data()->ctrl[0], 0.0);  // a reset empties the line

  envs::TaskOptions shaky;
  shaky.randomise = false;
  shaky.fixed_parameters = {{"action_noise/std", 0.1}};
  auto first = envs::make_task(kCartPole, "", shaky);
  auto second = envs::make_task(kCartPole, "", shaky);
  first->seed(9);
  second->seed(9);
  first->reset(obs.data());
  second->reset(obs.data());
  for (int t = 0; t < 5; ++t) {
    first->step(&b, 1, obs.data());
    second->step(&b, 1, obs.data());
    EXPECT_NE(first->data()->ctrl[0], b);                        // the noise is applied
    EXPECT_EQ(first->data()->ctrl[0], second->data()->ctrl[0]);  // reproducibly
    EXPECT_LE(std::abs(first->data()->ctrl[0]), 1.0);            // within the control range
    EXPECT_EQ(first->reward_terms()[2], -0.05 * b * b);          // the cost: the agent's action
  }

  envs::TaskOptions noisy;
  noisy.randomise = false;
  noisy.fixed_parameters = {{"observation_noise/std", 0.05}};
  envs::TaskOptions off;
  off.randomise = false;
  auto clean = envs::make_task(kCartPole, "", off);
  auto with_noise = envs::make_task(kCartPole, "", noisy);
  std::vector<double> o1(obs.size()), o2(obs.size()), o3(obs.size());
  clean->seed(4);
  with_noise->seed(4);
  clean->reset(o1.data());
  with_noise->reset(o2.data());
  with_noise->observation(o3.data());
  EXPECT_TRUE(bit_equal(o2, o3));  // re-reading gives the same noisy values
  double max_diff = 0;
  for (std::size_t i = 0; i < o1.size(); ++i)
    max_diff = std::max(max_diff, std::abs(o1[i] - o2[i]));
  EXPECT_GT(max_diff, 0.0);
  EXPECT_LT(max_diff, 0.5);
}

TEST(Randomisation, InvalidEntriesAreNamedWithTheirPosition) {
  const std::string base =
      "model: MODELS/cartpole_swingup.xml\nobservation:\n  - qpos: all\nreward:\n"
      "  - {alive: true}\nrandomisation:\n";
  const auto error_of = [&](const std::string& entry) -> std::string {
    try {
      envs::make_task(write_task_file("ppos_dr_error.yaml", base + entry));
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of("  - {body_mass: [pole], scale: [0.5, 2]}\n"), "");
  EXPECT_NE(error_of("  - {body_mass: [pol], scale: [0.5, 2]}\n").find(":7:17: no body 'pol'"),
            std::string::npos);
  EXPECT_NE(error_of("  - {body_mass: [pole], scale: [0, 2]}\n").find("must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("  - {body_mass: [pole], scale: [2, 1]}\n").find("low exceeds high"),
            std::string::npos);
  EXPECT_NE(error_of("  - {body_mas: [pole], scale: [1, 2]}\n").find("did you mean 'body_mass'"),
            std::string::npos);
  EXPECT_NE(error_of("  - {body_mass: [pole], scale: [1, 2]}\n  - {body_mass: [pole], scale: 1}\n")
                .find("'body_mass/pole' is randomised twice"),
            std::string::npos);
  EXPECT_NE(error_of("  - {action_delay: [0, 1.5]}\n").find("whole steps"), std::string::npos);
  EXPECT_NE(error_of("  - {gravity: [w], offset: [-1, 1]}\n").find("no axis 'w'"),
            std::string::npos);
  EXPECT_NE(error_of("  - {actuator_gain: all, offset: [0, 1]}\n").find("takes a scale"),
            std::string::npos);
}

}  // namespace
}  // namespace ppos::taskfile
