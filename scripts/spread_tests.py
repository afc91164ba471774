#!/usr/bin/python3
"""Does PPOS spread less over seeds than PPO and PPORB? The paper's claim (2), tested per task.

Usage: spread_tests.py docs/results/<grid>/analysis/run_scores.csv > spread_tests.md

A seed gives every method the same initial networks and environment streams, so the scores of
two methods are paired by seed and correlated; an F test of two variances assumes independent
samples and is wrong here. The Pitman-Morgan test is the paired one: with x and y the two
methods' scores over the same seeds, var(x) = var(y) exactly when x + y and x - y are
uncorrelated, so it tests Pearson's correlation of the sums and the differences (t with n - 2
degrees of freedom, SciPy's pearsonr). Each row gives the two sample standard deviations
(n - 1), their ratio, the correlation, its two-sided p, and Holm's step-down adjustment over
every test of the table (all tasks, both rivals). Fewer than 4 common seeds: no test.
"""
import collections
import csv
import math
import sys

from scipy import stats

RIVALS = ("ppo", "pporb")
NAMES = {"ppo": "PPO", "pporb": "PPORB", "ppos": "PPOS"}


def read_scores(path):
    """{task: {method: {seed: score}}} of the run_scores.csv that ppos_analyze writes."""
    scores = collections.defaultdict(lambda: collections.defaultdict(dict))
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            scores[row["task"]][row["method"]][int(row["seed"])] = float(row["score"])
    return scores


def pitman_morgan(x, y):
    """(r, p): Pearson's r of x + y against x - y and its two-sided p (equal variances)."""
    sums = [a + b for a, b in zip(x, y)]
    diffs = [a - b for a, b in zip(x, y)]
    result = stats.pearsonr(sums, diffs)
    return float(result[0]), float(result[1])


def holm(pvalues):
    """Holm's step-down adjusted p values, in the order given."""
    order = sorted(range(len(pvalues)), key=lambda i: pvalues[i])
    adjusted = [0.0] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(pvalues) - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def spread_rows(scores):
    """One dict per (task, rival) with at least 4 seeds in common, Holm-adjusted."""
    rows = []
    for task, methods in scores.items():
        if "ppos" not in methods:
            continue
        for rival in RIVALS:
            if rival not in methods:
                continue
            seeds = sorted(set(methods["ppos"]) & set(methods[rival]))
            if len(seeds) < 4:
                continue
            x = [methods["ppos"][s] for s in seeds]
            y = [methods[rival][s] for s in seeds]
            sx, sy = stats.tstd(x), stats.tstd(y)
            r, p = pitman_morgan(x, y)
            rows.append({"task": task, "rival": rival, "pairs": len(seeds), "sd_ppos": sx,
                         "sd_rival": sy, "ratio": sx / sy if sy > 0 else math.nan, "r": r,
                         "p": p})
    for row, adjusted in zip(rows, holm([row["p"] for row in rows])):
        row["p_holm"] = adjusted
    return rows


def markdown(rows):
    g = lambda v: "%.4g" % v
    out = ["Spread over seeds, PPOS against each rival on the seeds both ran (the paper's claim "
           "(2): PPOS is more stable). sd: sample standard deviation of the Table 1 scores "
           "(n - 1); ratio = sd(PPOS) / sd(rival), below 1 when PPOS spreads less; r: Pearson's "
           "correlation of the paired sums and differences (Pitman-Morgan test of equal "
           "variances for paired samples, t with pairs - 2 dof), negative when PPOS spreads "
           "less; p two-sided; p (Holm) over the %d tests of this table." % len(rows), "",
           "| task | comparison | pairs | sd PPOS | sd rival | ratio | r | p | p (Holm) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        out.append("| %s | PPOS vs %s | %d | %s | %s | %s | %s | %s | %s |" % (
            row["task"], NAMES[row["rival"]], row["pairs"], g(row["sd_ppos"]),
            g(row["sd_rival"]), g(row["ratio"]), "%.3f" % row["r"], "%.4f" % row["p"],
            "%.4f" % row["p_holm"]))
    if not rows:
        out.append("| (no task with 4 or more seeds of PPOS and a rival) | | | | | | | | |")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) != 1:
        sys.stderr.write(__doc__)
        return 2
    sys.stdout.write(markdown(spread_rows(read_scores(argv[0]))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
