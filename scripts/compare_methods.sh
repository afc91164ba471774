#!/usr/bin/env bash
# Trains several methods for several seeds on one task, one run after another, each recorded
# to its own bag, then analyses all bags together (Table 1 statistic, CSV curves, figures).
#
#   bash scripts/compare_methods.sh [task] [total_steps] [methods] [seeds]
#   bash scripts/compare_methods.sh HalfCheetah 250000 "ppo ppos" "0 1"
# Results in runs/compare_<task>/ (override with PPOS_RUN_DIR). Extra roslaunch arguments
# (e.g. preset:=paper, or config:=FILE) can be given in PPOS_LAUNCH_ARGS. Needs a build
# (scripts/build.sh).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
task="${1:-HalfCheetah}"
steps="${2:-250000}"
methods="${3:-ppo ppos}"
seeds="${4:-0 1}"
out="${PPOS_RUN_DIR:-$root/runs/compare_$task}"
set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
export ROS_HOME="${ROS_HOME:-$out/ros_home}"
mkdir -p "$out" "$ROS_HOME"
bags=()
for method in $methods; do
  for seed in $seeds; do
    name="${task}_${method}_${seed}"
    echo "== $name"
    # shellcheck disable=SC2086
    roslaunch ppos train.launch task:="$task" method:="$method" seed:="$seed" total_steps:="$steps" \
      bag:="$out/$name.bag" checkpoint:="$out/$name.ckpt" ${PPOS_LAUNCH_ARGS:-} >"$out/$name.log" 2>&1
    grep -a -E 'ppos_trainer: (epoch [0-9]+0/|done)' "$out/$name.log" | sed -e 's/\x1b\[[0-9;]*m//g' -e 's/^.*ppos_trainer: /  /' || true
    bags+=("$out/$name.bag")
  done
done
"$devel/lib/ppos/ppos_analyze" --out "$out/analysis" "${bags[@]}"
