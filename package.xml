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
  <!-- the robot's topics: ppos_sim's robot mode and ppos_policy's controller mode -->
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>std_srvs</depend>
  <depend>eigen</depend>
  <!-- mujoco, libegl-dev, libegl-mesa0, slurm-wlm and munge: keys of rosdep/ppos.yaml -->
  <depend>mujoco</depend>
  <!-- ppos_analyze: Student t and noncentral t distributions (Boost.Math, header-only) -->
  <build_depend>libboost-math-dev</build_depend>
  <!-- task files (ppos_taskfile) and config files (ppos_train) -->
  <depend>yaml-cpp</depend>
  <!-- the command-line tools' flags (header-only) -->
  <build_depend>cli11</build_depend>
  <!-- Debian's MuJoCo CMake configuration needs the reentrant qhull library's headers -->
  <build_depend>libqhull</build_depend>
  <!-- boost::make_shared for roscpp's message and callback pointers (header only) -->
  <build_depend>libboost-dev</build_depend>
  <!-- ppos_render: MuJoCo's offscreen renderer on OpenGL (EGL, Mesa's surfaceless platform) -->
  <depend>opengl</depend>
  <build_depend>libegl-dev</build_depend>
  <exec_depend>libegl-mesa0</exec_depend>
  <!-- ppos_bench_core and ppos_bench_envs are built when Google Benchmark is found -->
  <build_depend>benchmark</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <!-- rosrun, roslaunch, rosservice and rostopic as the documentation uses them -->
  <exec_depend>rosbash</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rviz</exec_depend>
  <!-- ppos_analyze draws its figures with gnuplot; ppos_render encodes MP4 and GIF with FFmpeg -->
  <exec_depend>gnuplot</exec_depend>
  <exec_depend>ffmpeg</exec_depend>
  <!-- ppos_sweep: grid files, the progress bar on a terminal -->
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- test/analysis/reference_values.py: the statistics tests' reference values (SciPy) -->
  <test_depend>python3-scipy</test_depend>
  <!-- the format check (clang-format over the files git lists) -->
  <test_depend>clang-format</test_depend>
  <test_depend>git</test_depend>
  <!-- the network tests: ss and ps, network namespaces (ip, nsenter) -->
  <test_depend>iproute2</test_depend>
  <test_depend>procps</test_depend>
  <test_depend>util-linux</test_depend>
  <!-- rviz_view.test: RViz under Xvfb, its screenshot taken with ImageMagick's import -->
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <!-- the Slurm test: a private single-node cluster -->
  <test_depend>slurm-wlm</test_depend>
  <test_depend>munge</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
