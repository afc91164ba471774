#!/usr/bin/env bash
# Installs the dependencies, builds, runs every test and prints `N passed, N failed` from the
# JUnit results (catkin_make run_tests exits 0 even when tests fail, so the results files are the
# judge), with the failed cases named just before it. Exits non-zero when a test fails or none ran.
#   - clang-format --dry-run --Werror over the C++ files (scripts/check_format.sh): one case;
#   - gtest and rostest suites of the Release build ($PPOS_BUILD_DIR, default build/);
#   - no socket of a training listens beyond loopback (test/network/check_loopback.py);
#   - the ROS-free gtests under ASan+UBSan and TSan (scripts/sanitizer_tests.sh, in BUILD-asan
#     and BUILD-tsan; PPOS_SANITIZERS=0 skips them); the ASan build is also the portable one,
#     without -march (-DPPOS_MARCH=, as on a processor other than x86-64).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"

# Where the time goes (docs/testing.md quotes these lines of a CI run).
stage() { echo "run_tests: $1 at $SECONDS s"; }
bash "$root/scripts/install_deps.sh"
stage "dependencies installed"
bash "$root/scripts/build.sh"
stage "Release build done"

# roscpp resolves the host name; pin it so that nothing depends on DNS.
export ROS_HOSTNAME=localhost ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
rm -rf "$build/test_results"
bash "$root/scripts/check_format.sh" "$build/test_results"
cmake --build "$build" --target tests -j"${PPOS_JOBS:-2}"
stage "Release test targets built"
# The sanitizer builds compile at nice 19 while the Release suites run: those wait on nodes,
# timers and sockets much of the time, and they pass beside work at nice 19 (the grids' cells
# on this machine). The sanitized suites run after the network check.
sanitizers="${PPOS_SANITIZERS:-1}"
if [ "$sanitizers" != 0 ]; then
  rm -rf "$build-asan/test_results" "$build-tsan/test_results"
  # A session of its own, so that the whole build (cmake, make, the compilers) can be stopped
  # with this script (a CI timeout, ^C): no build is left running on its own.
  PPOS_SANITIZER_STAGE=build setsid nice -n 19 bash "$root/scripts/sanitizer_tests.sh" \
    >"$build/sanitizer_build.log" 2>&1 &
  sanitizer_build=$!
  trap 'kill -- -"$sanitizer_build" 2>/dev/null || true' EXIT
fi
# Run the tests one at a time: the machine has two cores and rostests start nodes.
cmake --build "$build" --target run_tests -j1 || true
stage "Release tests done"
/usr/bin/python3 "$root/test/network/check_loopback.py" "$build" "$devel"
stage "network check done"

results=("$build/test_results")

if [ "$sanitizers" != 0 ]; then
  if wait "$sanitizer_build"; then
    stage "sanitizer builds done (beside the Release tests)"
  else
    # Their suites then find no binary, and each counts as a failed case.
    tail -n 40 "$build/sanitizer_build.log"
    echo "run_tests: the sanitizer builds failed (the log: $build/sanitizer_build.log)"
  fi
  trap - EXIT
  PPOS_SANITIZER_STAGE=test bash "$root/scripts/sanitizer_tests.sh"
  stage "sanitizer tests done"
  results+=("$build-asan/test_results" "$build-tsan/test_results")
fi

# catkin_test_results for the familiar per-file view; the count comes from the XML itself.
for r in "${results[@]}"; do
  catkin_test_results "$r" --all 2>&1 | grep -v -e '^Skipping' -e '^Summary' || true
done
/usr/bin/python3 "$root/scripts/count_test_results.py" "${results[@]}"
