<?xml version="1.0"?>
<package format="3">
  <name>ppos</name>
  <version>0.1.0</version>
  <description>
    Online PPO, PPO with rollback (PPORB) and Proximal Policy Optimization Smoothed (PPOS) for
    MuJoCo robots: a ROS-free C++ learning core and task suite, with ROS nodes that simulate,
    train online and serve the learned policy.
  </description>
  <maintainer email="ppos-maintainers@ppos-robotics.org">ppos maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>message_runtime</depend>
  <build_depend>message_generation</build_depend>

  <depend>eigen</depend>
  <depend>mujoco</depend>

  <test_depend>gtest</test_depend>
</package>
