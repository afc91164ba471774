#!/usr/bin/env bash
# Builds the ROS-free gtest suites with sanitizers, each kind in a build directory of its own, and
# runs them; their JUnit files go to DIR/test_results, where count_test_results.py counts them:
#   BUILD-asan  -fsanitize=address,undefined: test_core (but its long learning runs),
#               test_envs, test_training (the stream driver, the settings, TrainingRun) and
#               test_taskfile
#   BUILD-tsan  -fsanitize=thread: test_concurrency (that tree's own suite, of the test files
#               that run threads: ThreadTeam and the update threads, EnvPool's workers, the
#               driver's reads from any thread and its background evaluations) and
#               test_immediate_callback_queue
# (BUILD is $PPOS_BUILD_DIR, default build/). A sanitizer report aborts the binary; when that
# leaves no failed case in the XML, a failed case naming the binary and the report's first line
# is written instead, so that the count shows it. The full output is in DIR/test_results/*.log.
# Exits 0; the count decides. PPOS_SANITIZER_STAGE=build only builds (scripts/run_tests.sh runs
# that at nice 19 beside the Release suites), =test only runs the suites of those builds; the
# default, all, does both.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PPOS_BUILD_DIR:-$root/build}"
jobs="${PPOS_JOBS:-2}"
stage="${PPOS_SANITIZER_STAGE:-all}"
case "$stage" in
  all | build | test) ;;
  *) echo "sanitizer_tests: PPOS_SANITIZER_STAGE=$stage is not all, build or test" >&2; exit 2 ;;
esac

# -O1 keeps the sanitized tests quick; Debug keeps Eigen's and the standard library's asserts;
# PPOS_SANITIZE adds -g1 (line tables, for the reports' stacks).
configure_and_build() {  # DIR SANITIZERS TARGET...
  [ "$stage" != test ] || return 0
  local dir="$1" sanitize="$2"
  shift 2
  mkdir -p "$dir"
  cmake -S "$root" -B "$dir" \
    -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1" -DCMAKE_C_FLAGS_DEBUG="-O1" \
    -DPPOS_SANITIZE="$sanitize" -DCATKIN_ENABLE_TESTING=ON \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    "${PPOS_SANITIZER_CMAKE_ARGS[@]}" >"$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; exit 1; }
  cmake --build "$dir" --target "$@" -j"$jobs"
}

# Writes a JUnit file with one failed case: the binary ended without reporting its failure.
write_crash_result() {  # XML NAME STATUS LOG
  /usr/bin/python3 - "$@" <<'EOF'
import sys, xml.sax.saxutils as x
xml, name, status, log = sys.argv[1:]
lines = open(log, errors="replace").read().splitlines()
report = next((l for l in lines if "Sanitizer" in l or "runtime error" in l), lines[-1] if lines else "")
running = [l.split("]", 1)[1].strip() for l in lines if l.startswith("[ RUN")]
where = f" in {running[-1]}" if running else ""
message = x.quoteattr(f"exited with status {status}{where}: {report.strip()} (see {log})")
with open(xml, "w") as f:
    f.write(f'<?xml version="1.0"?>\n<testsuites tests="1" errors="0" failures="1"><testsuite name="{name}" tests="1" failures="1">'
            f'<testcase classname="{name}" name="ran_to_the_end"><failure message={message}/>'
            f'</testcase></testsuite></testsuites>\n')
EOF
}

run_suite() {  # DIR NAME [GTEST_FILTER]
  [ "$stage" != build ] || return 0
  local dir="$1" name="$2" filter="${3:-*}" results="$1/test_results/ppos"
  local tag
  tag="$(basename "$dir")"
  mkdir -p "$results"
  local xml="$results/gtest-${name}.xml" log="$results/${name}.log" status=0
  rm -f "$xml"
  echo "sanitizer_tests: $tag $name (filter $filter)"
  "$dir/devel/lib/ppos/$name" --gtest_filter="$filter" --gtest_output="xml:$xml" >"$log" 2>&1 ||
    status=$?
  if [ "$status" -ne 0 ]; then
    tail -n 30 "$log"
    if [ ! -s "$xml" ] || ! grep -q '<failure' "$xml"; then
      write_crash_result "$xml" "${tag}.${name}" "$status" "$log"
    fi
  fi
}

PPOS_SANITIZER_CMAKE_ARGS=("$@")
asan="${build}-asan"
tsan="${build}-tsan"

# Also the portable build: no -march flag (an ARM robot computer's build takes none), so that
# the core's tests pass without the x86-64-v3 instructions of the default build.
PPOS_SANITIZER_CMAKE_ARGS=(-DPPOS_MARCH= "${PPOS_SANITIZER_CMAKE_ARGS[@]}")
configure_and_build "$asan" address,undefined test_core test_envs test_training test_taskfile
echo "sanitizer_tests: ASan build done at $SECONDS s"
PPOS_SANITIZER_CMAKE_ARGS=("${PPOS_SANITIZER_CMAKE_ARGS[@]:1}")
# halt_on_error: the first report ends the binary (the crash case above then names it).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Not the LQR learning runs (200,000 steps each) nor InvertedPendulum learnt from two blocks
# (60,000 steps, 103 s here): the update code that Determinism and the other MultiBlock cases
# already run, about 16 times slower here (minutes each) than in the Release build.
run_suite "$asan" test_core '-*LqrLearning*:MultiBlock.LearnsInvertedPendulum*'
run_suite "$asan" test_envs
run_suite "$asan" test_training
run_suite "$asan" test_taskfile
echo "sanitizer_tests: ASan tests done at $SECONDS s"

configure_and_build "$tsan" thread test_concurrency test_immediate_callback_queue
echo "sanitizer_tests: TSan build done at $SECONDS s"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
run_suite "$tsan" test_concurrency \
  'EnvPool*:ThreadAffinity*:ThreadTeam*:UpdateThreads*:SpinUntil*:StreamDriver.*AnyThread*:StreamDriver.Background*:*StreamDriverEvaluations*'
run_suite "$tsan" test_immediate_callback_queue
