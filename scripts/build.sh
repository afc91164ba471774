#!/usr/bin/env bash
# Configures and builds ppos with plain CMake from the repository root into build/ (or
# $PPOS_BUILD_DIR), its devel space into devel/ (scripts/paths.sh). Afterwards
# `source devel/setup.bash` gives rosrun, roslaunch and rostest the package.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"

mkdir -p "$build"
# A pyenv python3 ahead of /usr/bin/python3 on PATH breaks catkin's Python steps: pin Debian's.
cmake -S "$root" -B "$build" \
  -DCMAKE_BUILD_TYPE="${PPOS_BUILD_TYPE:-Release}" \
  -DCATKIN_ENABLE_TESTING=ON -DCATKIN_DEVEL_PREFIX="$devel" \
  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
  "$@" >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"${PPOS_JOBS:-2}"
