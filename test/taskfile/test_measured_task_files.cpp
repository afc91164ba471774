// The package's task files measured as a robot's controller measures them
// (envs::MeasuredObservation): the joints they need by name, and an episode's observations
// equal to the steps' own, bit for bit (their observations read joint positions and
// velocities only).

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "ppos/envs/measured_observation.hpp"
#include "ppos/envs/task_registry.hpp"
#include "task_file_support.hpp"
#include "test_support.hpp"

namespace ppos::taskfile {
namespace {

using testing_support::task_file;

TEST(MeasuredTaskFiles, EpisodesObservationsEqualTheStepsBitForBit) {
  envs::TaskOptions nominal;
  nominal.randomise = false;  // as the controller builds them
  for (const char* file : {"CartPoleSwingUp.yaml", "InvertedPendulum.yaml", "HalfCheetah.yaml"}) {
    auto task = envs::make_task(task_file(file), "", nominal);
    envs::MeasuredObservation measured(envs::make_task(task_file(file), "", nominal));
    const mjModel* m = task->model();
    std::vector<double> obs(static_cast<std::size_t>(task->obs_dim())), mine(obs.size());
    std::mt19937_64 gen(3);
    task->seed(9);
    task->reset(obs.data());
    for (int t = 0; t < 400; ++t) {
      const std::vector<double> action = envs::testing_support::random_action(*task, gen);
      const envs::StepOutcome out = task->step(action.data(), task->act_dim(), obs.data());
      std::vector<std::string> names;
      std::vector<double> position, velocity;
      for (const envs::ObservedJoint& j : measured.joints()) {
        names.push_back(j.name);
        position.push_back(task->data()->qpos[m->jnt_qposadr[j.id]]);
        velocity.push_back(task->data()->qvel[m->jnt_dofadr[j.id]]);
      }
      std::reverse(names.begin(), names.end());  // by name, in any order
      std::reverse(position.begin(), position.end());
      std::reverse(velocity.begin(), velocity.end());
      ASSERT_EQ(measured.set_joints(names, position, velocity), "") << file;
      measured.observe(action.data(), mine.data());
      ASSERT_EQ(mine, obs) << file << " step " << t;
      if (out.terminated || out.truncated) task->reset(obs.data());
    }
  }
}

TEST(MeasuredTaskFiles, TheCartPoleNeedsItsTwoJointsAndHalfCheetahNotItsRootPosition) {
  envs::TaskOptions nominal;
  nominal.randomise = false;
  envs::MeasuredObservation cartpole(
      envs::make_task(task_file("CartPoleSwingUp.yaml"), "", nominal));
  ASSERT_EQ(cartpole.joints().size(), 2u);
  EXPECT_EQ(cartpole.joints()[0].name, "slider");
  EXPECT_EQ(cartpole.joints()[1].name, "hinge");
  EXPECT_EQ(cartpole.base(), nullptr);
  envs::MeasuredObservation cheetah(envs::make_task(task_file("HalfCheetah.yaml"), "", nominal));
  ASSERT_EQ(cheetah.joints().size(), 9u);
  EXPECT_EQ(cheetah.joints()[0].name, "rootx");
  EXPECT_FALSE(cheetah.joints()[0].position);  // excluded from the observation, as Gym's
  EXPECT_TRUE(cheetah.joints()[0].velocity);
  EXPECT_EQ(cheetah.set_joints({"rootx"}, {}, {1.0}), "joint 'rootz' is missing");
}

}  // namespace
}  // namespace ppos::taskfile
