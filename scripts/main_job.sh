#!/usr/bin/env bash
# The main job: installs the dependencies, builds, then runs a short real training of the
# default task through the ROS nodes (PPOS on HalfCheetah, the paper's 250,000-step budget,
# the default settings: config/base.yaml + config/HalfCheetah.yaml; the simulator and the
# trainer in one nodelet manager, train.launch nodelet:=true) while recording a bag,
# analyses the bag into the paper's table and figures, and queries the trained policy through
# the get_action service.
#
#   bash scripts/main_job.sh [task] [method] [total_steps]
# Results go to runs/main_job/ (override with PPOS_RUN_DIR). The job's master runs on a free
# port unless ROS_MASTER_URI is set: two main jobs on one host must not share 11311, where each
# would kill the other's nodes (same names). PPOS_MAIN_JOB_DRY_RUN=1 prints the master's URI
# and stops there.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
# A free port for the master (python3 comes with the dependencies: on a bare machine this runs
# after install_deps.sh).
choose_master() {
  if [ -z "${ROS_MASTER_URI:-}" ]; then
    local port
    port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    export ROS_MASTER_URI="http://localhost:$port"
  fi
}
if [ "${PPOS_MAIN_JOB_DRY_RUN:-0}" = 1 ]; then
  choose_master
  echo "ROS_MASTER_URI=$ROS_MASTER_URI"
  exit 0
fi
task="${1:-HalfCheetah}"
method="${2:-ppos}"
steps="${3:-250000}"
seed=0
out="${PPOS_RUN_DIR:-$root/runs/main_job}"

bash "$root/scripts/install_deps.sh"
bash "$root/scripts/build.sh"
choose_master
# setup.bash reads unset variables; relax -u while sourcing it.
set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost ROS_HOME="${ROS_HOME:-$out/ros_home}"
mkdir -p "$out" "$ROS_HOME"
bag="$out/${task}_${method}_${seed}.bag"
checkpoint="$out/${task}_${method}_${seed}.ckpt"
rm -f "$bag" "$checkpoint"

echo "== 1/3 training: $method on $task, seed $seed, $steps steps (roslaunch ppos train.launch nodelet:=true)"
start=$(date +%s)
# One nodelet manager: the lockstep's 31,250 round trips (8 environments x 250,000 / 8 steps)
# go through roscpp's intra-process delivery instead of loopback TCP, the same numbers bit for
# bit (train_parity.test) in about 1.5 s less on this 2-core machine (docs/benchmarks.md).
roslaunch ppos train.launch task:="$task" method:="$method" seed:=$seed total_steps:="$steps" \
  bag:="$bag" checkpoint:="$checkpoint" nodelet:=true 2>&1 | grep --line-buffered -E 'ppos_(trainer|sim)|ERROR|FATAL' \
  | sed -u -e 's/\x1b\[[0-9;]*m//g' -e 's/^\[ *\([A-Z]*\)\] \[[0-9.]*\]: /[\1] /'
echo "training took $(( $(date +%s) - start )) s; bag: $bag"
[ -s "$bag" ] || { echo "main_job: no bag was written" >&2; exit 1; }
[ -s "$checkpoint" ] || { echo "main_job: no checkpoint was written" >&2; exit 1; }

echo "== 2/3 analysis: table and figures from the bag (ppos_analyze)"
if [ -x "$devel/lib/ppos/ppos_analyze" ]; then
  "$devel/lib/ppos/ppos_analyze" --out "$out/analysis" "$bag"
  ls "$out/analysis"
else
  echo "ppos_analyze is not built yet; bag contents:"
  rosbag info "$bag"
fi

echo "== 3/3 policy query: serve the checkpoint and call get_action (rosservice)"
roslaunch ppos serve.launch checkpoint:="$checkpoint" >"$out/serve.log" 2>&1 &
serve=$!
trap 'kill -INT $serve 2>/dev/null || true; wait $serve 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do rosservice list 2>/dev/null | grep -q /ppos_policy/get_action && break; sleep 0.2; done
dim=$(rosservice call /ppos_policy/env_info | sed -n 's/^obs_dim: //p')
obs="[$(python3 -c "print(', '.join(['0.0'] * int('$dim')))")]"
echo "rosservice call /ppos_policy/get_action \"observation: $obs\""
rosservice call /ppos_policy/get_action "observation: $obs"
echo "== next steps (docs/training.md, docs/sweeps.md, docs/RESULTS.md)"
echo "the paper's protocol (config/paper/: 250,000 gradient steps of 10-episode rollouts, about"
echo "16M environment steps for HalfCheetah): roslaunch ppos train.launch task:=$task preset:=paper"
echo "  or, without a roscore: rosrun ppos ppos_train --task $task --preset paper --bag /tmp/paper.bag"
echo "the sweeps behind docs/RESULTS.md (resumable; --jobs K cells at a time, --slurm on a cluster):"
echo "  rosrun ppos ppos_sweep --preset recommended   # Table 1 on these settings, 150 runs"
echo "  rosrun ppos ppos_sweep --preset paper         # the paper's protocol"
echo "  rosrun ppos ppos_sweep --preset alpha         # the alpha sweep"
