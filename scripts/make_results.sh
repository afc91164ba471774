#!/usr/bin/env bash
# Regenerates the analysed products of the grids from their archived cells (docs/results/<grid>/
# cells/<cell>/progress.csv.gz, committed as the sweeps finish them) and refreshes the generated
# tables of docs/RESULTS.md (each between <!-- BEGIN grid/file --> and <!-- END grid/file -->).
#   bash scripts/make_results.sh            # every grid with cells
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/paths.sh"
analyze="$devel/lib/ppos/ppos_analyze"
[ -x "$analyze" ] || { echo "make_results: build first (bash scripts/build.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The test episodes per evaluation TASK's preset plays now (config[/paper]/TASK.yaml, else its
# base.yaml). Each task's cells are scored by their first that many (ppos_analyze
# --test-episodes): deterministic evaluations re-seed every test environment, so that is what a
# run of the preset scores, whatever the archived cell played (the recommended cells archived
# by 2026-12-24 played 2); the paper's 100 stochastic episodes are all its cells have.
preset_test_episodes() {  # PRESET_DIR TASK
  local n=""
  [ -f "$1/$2.yaml" ] && n=$(sed -n 's/^test_episodes: *\([0-9][0-9]*\).*/\1/p' "$1/$2.yaml")
  [ -n "$n" ] || n=$(sed -n 's/^test_episodes: *\([0-9][0-9]*\).*/\1/p' "$1/base.yaml")
  echo "$n"
}
for grid_dir in "$root"/docs/results/*/; do
  grid=$(basename "$grid_dir")
  [ -d "$grid_dir/cells" ] || continue
  mkdir -p "$tmp/$grid"
  n=0
  preset_dir="$root/config"
  [ "$grid" = paper ] && preset_dir="$root/config/paper"
  declare -A episodes=()
  for cell in "$grid_dir"/cells/*/; do
    [ -f "$cell/progress.csv.gz" ] || continue
    gunzip -c "$cell/progress.csv.gz" > "$tmp/$grid/$(basename "$cell").csv"
    task=$(basename "$cell"); task=${task%%_*}
    episodes[$task]=$(preset_test_episodes "$preset_dir" "$task")
    n=$((n + 1))
  done
  rescore=()
  for task in "${!episodes[@]}"; do
    [ -n "${episodes[$task]}" ] && rescore+=(--test-episodes "$task=${episodes[$task]}")
  done
  unset episodes
  [ "$n" -gt 0 ] || continue
  out="$grid_dir/analysis"
  rm -rf "$out"
  echo "== $grid: $n cells -> docs/results/$grid/analysis"
  echo "   test episodes per evaluation: ${rescore[*]:-as recorded}"
  "$analyze" --out "$out" "${rescore[@]}" "$tmp/$grid"/*.csv > "$tmp/$grid.log" 2>&1 || { cat "$tmp/$grid.log"; exit 1; }
  # The per-run CSVs are the progress files again, cell by cell: not committed twice.
  rm -rf "$out/runs"
  # Runs named by their cell, not by this script's temporary directory: reruns diff clean.
  sed -i "s#$tmp/$grid/##g" "$out/run_scores.csv"
  # The spread claim, paired by seed (ppos_analyze's run scores).
  /usr/bin/python3 "$root/scripts/spread_tests.py" "$out/run_scores.csv" > "$out/spread_tests.md"
  # How many seeds each paired comparison would need (ppos_analyze's paired tests).
  if [ -f "$out/paired_tests.csv" ]; then
    /usr/bin/python3 "$root/scripts/seeds_needed.py" "$out" > "$out/seeds_needed.md"
  fi
done
# The generated tables of RESULTS.md.
/usr/bin/python3 - "$root/docs/RESULTS.md" "$root/docs/results" <<'PY'
import os, re, sys
page, results = sys.argv[1], sys.argv[2]
text = open(page).read()
def fill(match):
    grid, name = match.group(1), match.group(2)
    path = os.path.join(results, grid, "analysis", name)
    body = open(path).read().strip() if os.path.isfile(path) else "(no cells yet)"
    return "<!-- BEGIN %s/%s -->\n%s\n<!-- END %s/%s -->" % (grid, name, body, grid, name)
text = re.sub(r"<!-- BEGIN ([\w-]+)/([\w.]+) -->.*?<!-- END \1/\2 -->", fill, text, flags=re.S)
open(page, "w").write(text)
PY
echo "make_results: docs/RESULTS.md refreshed"
