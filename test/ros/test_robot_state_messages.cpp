// ppos_sim's robot-mode messages (RobotStateMessages) read back by the controller's
// MeasuredObservation, without a roscore: the joint states carry every hinge and slide joint
// by name, and a floating base's odometry gives back its qpos and qvel to rounding.

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "ppos/envs/measured_observation.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/ros/robot_state_messages.hpp"
#include "test_support.hpp"

namespace ppos::nodes {
namespace {

TEST(RobotStateMessages, JointStatesCarryTheHingeAndSlideJointsByName) {
  auto task = envs::make_task("HalfCheetah");
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  task->reset(obs.data());
  const RobotStateMessages messages(task->model(), "world", "env0/");
  EXPECT_FALSE(messages.has_base());
  EXPECT_TRUE(messages.skipped().empty());
  sensor_msgs::JointState joints;
  messages.fill_joint_state(task->data(), ros::Time(12.5), joints);
  EXPECT_EQ(joints.header.stamp, ros::Time(12.5));
  ASSERT_EQ(joints.name.size(), 9u);
  EXPECT_EQ(joints.name[0], "rootx");
  EXPECT_EQ(joints.name[3], "bthigh");
  for (std::size_t i = 0; i < joints.name.size(); ++i) {
    EXPECT_EQ(joints.position[i], task->data()->qpos[i]);
    EXPECT_EQ(joints.velocity[i], task->data()->qvel[i]);
  }
  EXPECT_EQ(joints.effort.size(), 9u);
}

TEST(RobotStateMessages, AFloatingBasesOdometryGivesItsStateBack) {
  auto task = envs::make_task("Ant");
  envs::MeasuredObservation measured(envs::make_task("Ant"));
  const RobotStateMessages messages(task->model(), "world", "env0/");
  ASSERT_TRUE(messages.has_base());
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  task->reset(obs.data());
  std::mt19937_64 gen(1);
  sensor_msgs::JointState joints;
  nav_msgs::Odometry odom;
  for (int t = 0; t < 200; ++t) {
    const std::vector<double> action = envs::testing_support::random_action(*task, gen);
    const envs::StepOutcome out = task->step(action.data(), task->act_dim(), obs.data());
    messages.fill_joint_state(task->data(), ros::Time(t), joints);
    messages.fill_odometry(task->data(), ros::Time(t), odom);
    EXPECT_EQ(odom.header.frame_id, "world");
    EXPECT_EQ(odom.child_frame_id, "env0/torso");
    ASSERT_EQ(measured.set_joints(joints.name, joints.position, joints.velocity), "");
    const auto& p = odom.pose.pose;
    const auto& v = odom.twist.twist;
    const double position[3] = {p.position.x, p.position.y, p.position.z};
    const double orientation[4] = {p.orientation.w, p.orientation.x, p.orientation.y,
                                   p.orientation.z};
    const double linear[3] = {v.linear.x, v.linear.y, v.linear.z};
    const double angular[3] = {v.angular.x, v.angular.y, v.angular.z};
    measured.set_base(position, orientation, linear, angular);
    for (int i = 0; i < task->model()->nq; ++i) {
      ASSERT_EQ(measured.qpos()[i], task->data()->qpos[i]) << "step " << t << " qpos " << i;
    }
    for (int i = 0; i < task->model()->nv; ++i) {
      ASSERT_NEAR(measured.qvel()[i], task->data()->qvel[i], 1e-12) << "step " << t << " " << i;
    }
    if (out.terminated || out.truncated) task->reset(obs.data());
  }
}

}  // namespace
}  // namespace ppos::nodes

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
