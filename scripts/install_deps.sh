#!/usr/bin/env bash
# Installs every Debian 12 package that ppos needs to build, run and test (ROS 1, MuJoCo 2.2.2,
# Eigen, GoogleTest, Google Benchmark, plotting). Safe to run again: it installs only what is
# missing. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  # CI: the format check, the network checks (ss, ps; ip netns and nsenter for the two-host test)
  git clang-format iproute2 procps util-linux
  # ROS 1 as packaged by Debian
  catkin ros-core-dev ros-message-generation libroscpp-dev librosbag-dev libtf2-ros-dev
  librostest-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev libros-rosgraph-msgs-dev libstd-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev
  python3-rostest python3-rosbag python3-roslaunch python3-rosservice python3-rosnode
  python3-rostopic ros-std-msgs
  # Node health on /diagnostics (diagnostic_updater, diagnostic_msgs; Python: rostopic echo)
  libdiagnostic-updater-dev libdiagnostic-msgs-dev python3-diagnostic-msgs
  # A robot's topics (ppos_sim's robot mode, ppos_policy's controller mode): joint states,
  # odometry, the enable service (std_srvs/SetBool)
  libsensor-msgs-dev libnav-msgs-dev libstd-srvs-dev python3-sensor-msgs python3-nav-msgs
  python3-std-srvs
  # MuJoCo, and what Debian's MuJoCo CMake config needs (libqhull_r headers, OpenGL)
  libmujoco-dev libqhull-dev libgl-dev libopengl-dev libglx-dev
  # Task files (ppos_taskfile) and config files (ppos_train): YAML parsing with line numbers;
  # the command-line tools' flags (CLI11, header-only)
  libyaml-cpp-dev libcli11-dev
  # Maths, tests, benchmarks, figures
  libeigen3-dev libgtest-dev libbenchmark-dev gnuplot-nox libbz2-dev
  # ppos_analyze's distributions (Boost.Math) and the reference values of its tests (SciPy)
  libboost-math-dev python3-scipy
  # Watching the robot: RViz markers and RViz itself (watch.launch), MuJoCo rendering headless
  # on Mesa's EGL (ppos_render), FFmpeg with libx264 for its MP4 and GIF, and Xvfb and
  # ImageMagick's import for the RViz screenshot test
  libvisualization-msgs-dev rviz
  libegl-dev libegl1 libegl-mesa0 libgl1-mesa-dri ffmpeg
  xvfb imagemagick
  # Sweeps (scripts/ppos_sweep, the Python package ppos.sweep set up by setup.py): its grid
  # files, the progress bar, its tests (pytest), and Slurm with munge for the cluster test
  python3-yaml python3-numpy python3-tqdm python3-setuptools python3-pytest slurm-wlm munge
  # rosrun (rosrun ppos ppos_sweep)
  rosbash
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install_deps: done"
