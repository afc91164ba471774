#!/usr/bin/env bash
# Installs the dependencies, builds, runs every test (gtest and rostest) and prints
# `N passed, N failed` from the JUnit results (catkin_make run_tests exits 0 even when tests
# fail, so the results files are the judge). Exits non-zero when a test fails or none ran.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PPOS_BUILD_DIR:-$root/build}"

bash "$root/scripts/install_deps.sh"
bash "$root/scripts/build.sh"

# roscpp resolves the host name; pin it so that nothing depends on DNS.
export ROS_HOSTNAME=localhost ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
rm -rf "$build/test_results"
cmake --build "$build" --target tests -j"${PPOS_JOBS:-2}"
# Run the tests one at a time: the machine has two cores and rostests start nodes.
cmake --build "$build" --target run_tests -j1 || true

# catkin_test_results for the familiar per-file view; the count comes from the XML itself.
catkin_test_results "$build/test_results" --all 2>&1 | grep -v -e '^Skipping' -e '^Summary' || true
/usr/bin/python3 "$root/scripts/count_test_results.py" "$build/test_results"
