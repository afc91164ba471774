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
  <!-- setup.py of the Python package ppos (ppos.sweep), for catkin_python_setup() -->
  <buildtool_depend>python3-setuptools</buildtool_depend>
  <build_depend>message_generation</build_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosbag</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>eigen</depend>
  <depend>mujoco</depend>
  <!-- ppos_analyze: Student t and noncentral t distributions (Boost.Math, header-only) -->
  <build_depend>libboost-math-dev</build_depend>
  <!-- task files (ppos_taskfile) -->
  <depend>yaml-cpp</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- ppos_sweep: grid files, the progress bar on a terminal -->
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <build_export_depend>message_runtime</build_export_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- test/analysis/reference_values.py: the statistics tests' reference values (SciPy) -->
  <test_depend>python3-scipy</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
