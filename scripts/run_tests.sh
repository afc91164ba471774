#!/usr/bin/env bash
# Installs the dependencies, builds, runs every test and prints `N passed, N failed` from the
# JUnit results (catkin_make run_tests exits 0 even when tests fail, so the results files are the
# judge), with the failed cases named just before it. Exits non-zero when a test fails or none ran.
#   - clang-format --dry-run --Werror over the C++ files (scripts/check_format.sh): one case;
#   - gtest and rostest suites of the Release build ($PPOS_BUILD_DIR, default build/);
#   - the ROS-free gtests under ASan+UBSan and TSan (scripts/sanitizer_tests.sh, in BUILD-asan
#     and BUILD-tsan; PPOS_SANITIZERS=0 skips them);
#   - no socket of a training listens beyond loopback (test/network/check_loopback.py);
#   - the ROS-free gtests (test_core, test_envs, test_training) of a portable build: Release
#     without -march (-DPPOS_MARCH=, as on a processor other than x86-64), in BUILD-portable
#     (PPOS_PORTABLE=0 skips it).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"

bash "$root/scripts/install_deps.sh"
bash "$root/scripts/build.sh"

# roscpp resolves the host name; pin it so that nothing depends on DNS.
export ROS_HOSTNAME=localhost ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
rm -rf "$build/test_results"
bash "$root/scripts/check_format.sh" "$build/test_results"
cmake --build "$build" --target tests -j"${PPOS_JOBS:-2}"
# Run the tests one at a time: the machine has two cores and rostests start nodes.
cmake --build "$build" --target run_tests -j1 || true
/usr/bin/python3 "$root/test/network/check_loopback.py" "$build" "$devel"

results=("$build/test_results")

# The portable build: the code without x86-64-v3's AVX2 and FMA, built as on an ARM robot
# computer, and the suites that need no roscore. A binary that ends without reporting its failure
# in its JUnit file (a crash) gets a failed case naming it, so that the count shows it.
if [ "${PPOS_PORTABLE:-1}" != 0 ]; then
  portable="$build-portable"
  portable_results="$portable/test_results/ppos"
  mkdir -p "$portable"
  rm -rf "$portable/test_results"
  mkdir -p "$portable_results"
  cmake -S "$root" -B "$portable" -DCMAKE_BUILD_TYPE=Release -DPPOS_MARCH= \
    -DCATKIN_ENABLE_TESTING=ON -DCATKIN_DEVEL_PREFIX="$portable/devel" \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    >"$portable/configure.log" 2>&1 || { cat "$portable/configure.log"; exit 1; }
  portable_tests=(test_core test_envs test_training)
  cmake --build "$portable" --target "${portable_tests[@]}" -j"${PPOS_JOBS:-2}"
  for t in "${portable_tests[@]}"; do
    xml="$portable_results/gtest-$t.xml" log="$portable_results/$t.log" status=0
    echo "run_tests: portable $t"
    "$portable/devel/lib/ppos/$t" --gtest_output="xml:$xml" >"$log" 2>&1 || status=$?
    if [ "$status" -ne 0 ] && { [ ! -s "$xml" ] || ! grep -q '<failure' "$xml"; }; then
      tail -n 20 "$log"
      /usr/bin/python3 - "$xml" "portable.$t" "$status" "$log" <<'EOF'
import sys, xml.sax.saxutils as x
xml, name, status, log = sys.argv[1:]
message = x.quoteattr(f"exited with status {status} without reporting a failure (see {log})")
with open(xml, "w") as f:
    f.write(f'<?xml version="1.0"?>\n<testsuites tests="1" failures="1"><testsuite name="{name}" '
            f'tests="1" failures="1"><testcase classname="{name}" name="ran_to_the_end">'
            f'<failure message={message}/></testcase></testsuite></testsuites>\n')
EOF
    fi
  done
  results+=("$portable/test_results")
fi

if [ "${PPOS_SANITIZERS:-1}" != 0 ]; then
  rm -rf "$build-asan/test_results" "$build-tsan/test_results"
  bash "$root/scripts/sanitizer_tests.sh"
  results+=("$build-asan/test_results" "$build-tsan/test_results")
fi

# catkin_test_results for the familiar per-file view; the count comes from the XML itself.
for r in "${results[@]}"; do
  catkin_test_results "$r" --all 2>&1 | grep -v -e '^Skipping' -e '^Summary' || true
done
/usr/bin/python3 "$root/scripts/count_test_results.py" "${results[@]}"
