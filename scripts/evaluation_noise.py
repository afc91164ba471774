#!/usr/bin/env python3
"""How much of a run's Table 1 score is evaluation noise, from a grid's archived progress files.

Usage: evaluation_noise.py docs/results/<grid>/cells

A run's score is the mean test return of the 50 evaluations around its best one. A deterministic
evaluation plays its episode i from the same initial state every time (test environment i is
re-seeded), so a run of two episodes per evaluation holds two runs of one: the series of its
episode 0, which is exactly what a one-episode run scores (ppos_analyze --test-episodes 1), and
that of its episode 1, from another initial state. Their scores differ by the evaluation noise
of one initial state, persistent over the window included: the noise of a one-episode score is
std(score_0 - score_1) / sqrt(2) over the runs of a task, that of the two-episode score half of
std(score_0 - score_1). Per task this prints both beside the std of the scores over the seeds
of each cell (median over methods), and their ratios. A seed gives every method the same test
initial states, so a second table does the same for the paired differences PPOS - rival, seed
by seed: the noise of a one-episode difference, std(d_0 - d_1) / sqrt(2), beside the spread of
the one-episode differences and of the two-episode ones over the seeds.
"""
import collections
import csv
import gzip
import math
import pathlib
import statistics
import sys

WIDTH = 50


def score(series):
    """Table 1's statistic: the mean of the WIDTH evaluations around the best one."""
    n = len(series)
    best = max(range(n), key=lambda i: series[i])
    lo = max(0, min(best - WIDTH // 2, n - WIDTH))
    window = series[lo:min(n, lo + WIDTH)]
    return sum(window) / len(window)


def run_scores(path):
    """(score of episode 0, of episode 1, of both) of one run, or None without two episodes."""
    rows = [r for r in csv.DictReader(l for l in gzip.open(path, "rt") if not l.startswith("#"))
            if r["kind"] == "evaluation"]
    returns = [[float(x) for x in r["test_returns"].split(";") if x] for r in rows]
    if any(len(r) < 2 for r in returns):
        return None
    return (score([r[0] for r in returns]), score([r[1] for r in returns]),
            score([float(r["test_return"]) for r in rows]))


def main(cells):
    by_task = collections.defaultdict(lambda: collections.defaultdict(list))
    by_seed = collections.defaultdict(dict)  # task -> (method, seed) -> scores
    for f in sorted(pathlib.Path(cells).glob("*/progress.csv.gz")):
        task, method, seed = f.parent.name.rsplit("_", 2)
        scores = run_scores(f)
        if scores is not None:
            by_task[task][method].append(scores)
            by_seed[task][(method, seed)] = scores
    print("| task | runs | score noise, 1 episode | score noise, 2 episodes "
          "| score std over seeds (median over methods) | noise / seeds' std, 1 episode "
          "| noise / seeds' std, 2 episodes |")
    print("|---|---|---|---|---|---|---|")
    for task in sorted(by_task):
        methods = by_task[task]
        runs = [r for m in methods.values() for r in m]
        one = statistics.stdev([r[0] - r[1] for r in runs]) / math.sqrt(2)
        two = one / math.sqrt(2)
        seeds = statistics.median(statistics.stdev([r[0] for r in m])
                                  for m in methods.values() if len(m) > 1)
        print(f"| {task} | {len(runs)} | {one:.4g} | {two:.4g} | {seeds:.4g} | "
              f"{100 * one / seeds:.0f}% | {100 * two / seeds:.0f}% |")
    print()
    print("| task | comparison | pairs | noise of d, 1 episode | sd of d over seeds, 1 episode "
          "| sd of d over seeds, 2 episodes | noise / sd of d, 1 episode |")
    print("|---|---|---|---|---|---|---|")
    for task in sorted(by_seed):
        runs = by_seed[task]
        for rival in ("ppo", "pporb"):
            seeds = sorted(s for m, s in runs if m == "ppos" and (rival, s) in runs)
            if len(seeds) < 3:
                continue
            d = [[runs[("ppos", s)][k] - runs[(rival, s)][k] for s in seeds] for k in range(3)]
            noise = statistics.stdev([a - b for a, b in zip(d[0], d[1])]) / math.sqrt(2)
            sd1, sd2 = statistics.stdev(d[0]), statistics.stdev(d[2])
            print(f"| {task} | PPOS - {rival.upper()} | {len(seeds)} | {noise:.4g} | {sd1:.4g} | "
                  f"{sd2:.4g} | {100 * noise / sd1:.0f}% |")


if __name__ == "__main__":
    main(sys.argv[1])
