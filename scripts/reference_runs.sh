#!/usr/bin/env bash
# Records short reference runs with the built binaries, or compares a new recording with an
# older one (scripts/compare_runs.py: bit for bit, wall-clock fields aside), so that a change
# can show that every seed's numbers stay what they were.
#
#   bash scripts/reference_runs.sh record DIR     # runs into DIR (about 10 minutes on 2 cores)
#   bash scripts/reference_runs.sh compare REF NEW
#
# The runs: ppos_train on HalfCheetah (fixed-length rollouts) and under the paper preset (whole
# episodes, a gradient-step budget), a run resumed from its checkpoint, and InvertedPendulum
# through the nodes (roslaunch train.launch, its bag and its episode bag). The nodes run on a
# master of their own, on a free port.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
compare="/usr/bin/python3 $root/scripts/compare_runs.py"

record() {
  local out="$1"
  mkdir -p "$out"
  local train="$devel/lib/ppos/ppos_train"
  nice "$train" --task HalfCheetah --seed 0 --total-steps 40960 --epochs 4 --test-episodes 2 \
    --checkpoint "$out/cheetah.ckpt" --bag "$out/cheetah.bag" --overwrite >"$out/cheetah.log" 2>&1
  nice "$train" --preset paper --total-steps 2000 --epochs 2 --test-episodes 4 \
    --checkpoint "$out/paper.ckpt" --bag "$out/paper.bag" --overwrite >"$out/paper.log" 2>&1
  nice "$train" --task InvertedPendulum --method pporb --seed 1 --total-steps 8192 --epochs 4 \
    --checkpoint "$out/resumed.ckpt" --bag "$out/first_half.bag" --overwrite \
    >"$out/first_half.log" 2>&1
  nice "$train" --task InvertedPendulum --method pporb --seed 1 --total-steps 16384 --epochs 4 \
    --checkpoint "$out/resumed.ckpt" --bag "$out/resumed.bag" --resume >"$out/resumed.log" 2>&1
  (
    set +u
    # shellcheck disable=SC1091
    source "$devel/setup.bash"
    set -u
    export ROS_HOSTNAME=localhost ROS_HOME="$out/ros_home"
    port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    export ROS_MASTER_URI="http://localhost:$port"
    mkdir -p "$ROS_HOME"
    nice timeout -s INT -k 30 1200 roslaunch --no-summary -p "$port" ppos train.launch \
      task:=InvertedPendulum total_steps:=20480 bag:="$out/nodes.bag" record_episodes:=true \
      checkpoint:="$out/nodes.ckpt" overwrite:=true >"$out/nodes.log" 2>&1 || true
  )
  ls -l "$out"
}

compare_dirs() {
  local ref="$1" new="$2" status=0
  for run in cheetah paper resumed; do
    $compare "$ref/$run.bag" "$new/$run.bag" --checkpoints "$ref/$run.ckpt" "$new/$run.ckpt" \
      --progress "$ref/$run.progress.csv" "$new/$run.progress.csv" || status=1
  done
  $compare "$ref/nodes.bag" "$new/nodes.bag" --checkpoints "$ref/nodes.ckpt" "$new/nodes.ckpt" \
    --progress "$ref/nodes.progress.csv" "$new/nodes.progress.csv" || status=1
  $compare --allow-new-fields "$ref/nodes_episodes.bag" "$new/nodes_episodes.bag" || status=1
  return $status
}

case "${1:-}" in
  record) record "$2" ;;
  compare) compare_dirs "$2" "$3" ;;
  *) echo "usage: $0 record DIR | compare REF NEW" >&2; exit 2 ;;
esac
