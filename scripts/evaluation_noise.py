#!/usr/bin/env python3
"""How much of a run's Table 1 score is evaluation noise, from a grid's archived progress files.

Usage: evaluation_noise.py docs/results/<grid>/cells

A run's score is the mean test return of the 50 evaluations around its best one, each of
`test_episodes` episodes. The episodes of one evaluation share the policy, so their spread is
the noise of one episode's return at a fixed policy (deterministic actions, other initial
states). Per task, this prints the median over runs of that spread (the sample std of the
episodes of an evaluation, pooled over the window), the standard error it gives the score if
the window's episodes were independent (pooled std / sqrt(episodes in the window)), and the
std of the scores over the seeds of each cell, for comparison.
"""
import collections
import csv
import gzip
import math
import pathlib
import statistics
import sys


def window(n, best, width=50):
    lo = max(0, min(best - width // 2, n - width))
    return range(lo, min(n, lo + width))


def run_noise(path):
    rows = [r for r in csv.DictReader(l for l in gzip.open(path, "rt") if not l.startswith("#"))
            if r["kind"] == "evaluation"]
    means = [float(r["test_return"]) for r in rows]
    best = max(range(len(means)), key=lambda i: means[i])
    pooled, episodes, scores = [], 0, []
    for i in window(len(rows), best):
        returns = [float(x) for x in rows[i]["test_returns"].split(";") if x]
        episodes += len(returns)
        scores.append(means[i])
        if len(returns) > 1:
            pooled.append(statistics.variance(returns))
    sd = math.sqrt(statistics.mean(pooled)) if pooled else float("nan")
    return sd, sd / math.sqrt(episodes), statistics.mean(scores)


def main(cells):
    by_task = collections.defaultdict(lambda: collections.defaultdict(list))
    for f in sorted(pathlib.Path(cells).glob("*/progress.csv.gz")):
        task, method, _ = f.parent.name.rsplit("_", 2)
        by_task[task][method].append(run_noise(f))
    print("| task | runs | episode std at a fixed policy (median) | score's SE from it (median) "
          "| score std over seeds (median over methods) |")
    print("|---|---|---|---|---|")
    for task, methods in by_task.items():
        runs = [r for m in methods.values() for r in m]
        seeds_std = statistics.median(statistics.stdev([r[2] for r in m])
                                      for m in methods.values() if len(m) > 1)
        print(f"| {task} | {len(runs)} | {statistics.median(r[0] for r in runs):.4g} | "
              f"{statistics.median(r[1] for r in runs):.4g} | {seeds_std:.4g} |")


if __name__ == "__main__":
    main(sys.argv[1])
