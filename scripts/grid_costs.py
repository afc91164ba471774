#!/usr/bin/python3
"""What the cells of a grid cost, against the physics' limit: per task and preset, the seconds a
cell took (its cell.json, the progress file's time breakdown) beside the seconds MuJoCo alone
needs for the environment steps the cell simulated (training and test steps, at the raw
mj_step rate `ppos_bench_envs` measures: its "raw steps/s" column).

    ppos_bench_envs 1 > /tmp/bench_envs.txt
    scripts/grid_costs.py --bench /tmp/bench_envs.txt docs/results/*/cells > costs.md

Cells of one task and preset are summarised together (median seconds and range). A resumed
cell's breakdown is summed over its attempts (the progress file's times restart with each);
where that sum exceeds the seconds cell.json recorded (an attempt that died with its sweep
recorded none before ppos_sweep counted it at the resume), the sum is the cell's time, which
the table says ("timed by their breakdown").
"""

import argparse
import csv
import gzip
import io
import json
import os
import re
import statistics
import sys


def raw_rates(path):
    """{task: raw mj_step-based env steps per second} from ppos_bench_envs' first table."""
    rates = {}
    for line in open(path):
        m = re.match(r"^(\w+)\s+\d+\s+\d+\s+\d+\s+(\d+)\s+(\d+)\s", line)
        if m:
            rates.setdefault(m.group(1), float(m.group(3)))
    return rates


PARTS = ("simulator", "acting", "updating", "evaluating")


def attempt_breakdowns(updates):
    """The time breakdown ({part: seconds}) of each attempt of a run, from its update rows: the
    breakdown is cumulative within an attempt and starts again with a resumed one, so a total
    that falls marks the next attempt; each attempt's is its last row's (to its checkpoint)."""
    ends, previous = [], None
    for row in updates:
        parts = {k: float(row[k + "_seconds"]) for k in PARTS}
        if previous is not None and sum(parts.values()) < sum(previous.values()):
            ends.append(previous)
        previous = parts
    return ends + [previous] if previous is not None else ends


def read_cell(directory):
    spec = json.load(open(os.path.join(directory, "cell.json")))
    with gzip.open(os.path.join(directory, "progress.csv.gz"), "rt") as f:
        lines = [l for l in f if not l.startswith("#")]
    rows = list(csv.DictReader(io.StringIO("".join(lines))))
    updates = [r for r in rows if r["kind"] == "update"]
    evaluations = [r for r in rows if r["kind"] == "evaluation"]
    last = updates[-1]
    test_steps = sum(float(e["test_episodes"]) * float(e["test_length"]) for e in evaluations)
    attempts = attempt_breakdowns(updates)
    parts = {k: sum(a[k] for a in attempts) for k in PARTS}
    # An attempt that died with its sweep (a machine or session stopped) recorded no seconds
    # in cell.json (ppos_sweep before 2026-12-25, 08:00 UTC): where the breakdown, summed over
    # the attempts, is longer than the recorded time, it is the better count.
    recorded = float(spec["seconds"])
    from_breakdown = sum(parts.values()) > recorded
    return {"task": spec["cell"]["task"], "preset": spec["cell"]["preset"],
            "seconds": max(recorded, sum(parts.values())), "from_breakdown": from_breakdown,
            "attempts": spec.get("attempts", 1), "env_steps": float(last["env_steps"]),
            "test_steps": test_steps, "parts": parts, "host": spec.get("cpu", "?")}


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--bench", required=True, help="output of ppos_bench_envs")
    p.add_argument("cells", nargs="+", help="archive directories (DIR/<cell>/cell.json)")
    args = p.parse_args(argv)
    rates = raw_rates(args.bench)
    cells = []
    for root in args.cells:
        for name in sorted(os.listdir(root)):
            d = os.path.join(root, name)
            if os.path.isfile(os.path.join(d, "cell.json")):
                cells.append(read_cell(d))
    groups = {}
    for c in cells:
        groups.setdefault((c["preset"], c["task"]), []).append(c)
    print("| preset | task | cells | seconds per cell, median [min, max] | env steps (training + test) | "
          "the physics alone | cell / physics | evaluations' share |")
    print("|---|---|---|---|---|---|---|---|")
    for (preset, task), group in sorted(groups.items()):
        seconds = [c["seconds"] for c in group]
        steps = statistics.median(c["env_steps"] + c["test_steps"] for c in group)
        limit = steps / rates[task] if task in rates else float("nan")
        share = statistics.median(c["parts"]["evaluating"] / max(1e-9, sum(c["parts"].values()))
                                  for c in group)
        resumed = sum(1 for c in group if c["attempts"] > 1)
        counted = sum(1 for c in group if c["from_breakdown"])
        note = ""
        if resumed:
            note = " (%d resumed%s)" % (
                resumed, ", %d timed by their breakdown" % counted if counted else "")
        print("| %s | %s | %d%s | %.0f [%.0f, %.0f] | %.3gM + %.3gM | %.0f s | %.1fx | %.0f%% |" % (
            preset, task, len(group), note,
            statistics.median(seconds), min(seconds), max(seconds),
            statistics.median(c["env_steps"] for c in group) / 1e6,
            statistics.median(c["test_steps"] for c in group) / 1e6, limit,
            statistics.median(seconds) / limit, 100 * share))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
