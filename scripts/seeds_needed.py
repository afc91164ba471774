#!/usr/bin/python3
"""How many seeds would decide each paired comparison of Table 1?

Usage: seeds_needed.py docs/results/<grid>/analysis > seeds_needed.md

Reads the analysis directory that ppos_analyze writes: paired_tests.csv (per task, PPOS against
each rival on the seeds both ran: the pairs, the mean and the sample std of d = PPOS - rival)
and comparison.csv (the paper's Table 1 means). For each comparison it gives the pairs a
two-sided paired t-test needs for a power of 80% against two differences: the paper's own gap
(PPOS - rival in its Table 1) and the mean d measured here; each at alpha 0.05 and at the
strictest level Holm's adjustment applies in a table of m such tests, 0.05 / m.

Power of the paired t-test with n pairs against a mean difference delta, d's std sigma:
P(|T| > t_{1 - alpha/2, n - 1}) for T noncentral t with n - 1 degrees of freedom and
noncentrality sqrt(n) delta / sigma (SciPy's nct). sigma is the sample std of d over the pairs
run, itself uncertain with few pairs: each count is followed, in brackets, by the count for
sigma at its one-sided 80% upper confidence bound, s sqrt((n - 1) / chi2_{0.2, n - 1}).
"""
import csv
import math
import os
import sys
import warnings

from scipy import stats

NAMES = {"ppo": "PPO", "pporb": "PPORB", "ppos": "PPOS"}
POWER = 0.8
ALPHA = 0.05
MAX_PAIRS = 10000  # beyond this a count is shown as "> 10000"


def paired_t_power(pairs, effect, alpha):
    """Power of the two-sided paired t-test with `pairs` pairs, effect = delta / sigma."""
    dof = pairs - 1
    critical = stats.t.ppf(1 - alpha / 2, dof)
    noncentrality = math.sqrt(pairs) * effect
    # SciPy 1.10's nct (Boost.Math) warns of a division by zero for 1-3 dof while its values
    # are right (test_seeds_needed.py checks them against a simulation).
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(stats.nct.sf(critical, dof, noncentrality) +
                     stats.nct.cdf(-critical, dof, noncentrality))


def pairs_needed(effect, alpha, power=POWER):
    """The fewest pairs (at least 2) whose paired t-test reaches `power`; None beyond
    MAX_PAIRS (an effect of 0 never does). Power grows with the pairs."""
    effect = abs(effect)
    if effect == 0:
        return None
    # Doubling, then bisection: the noncentrality stays near the one that reaches the power
    # (the distribution's series lose accuracy far beyond it).
    low, high = 1, 2  # power(low) < power <= power(high); power(1) is undefined
    while paired_t_power(high, effect, alpha) < power:
        if high >= MAX_PAIRS:
            return None
        low, high = high, min(2 * high, MAX_PAIRS)
    while high - low > 1:
        middle = (low + high) // 2
        if paired_t_power(middle, effect, alpha) >= power:
            high = middle
        else:
            low = middle
    return high


def sd_upper_bound(sd, pairs, confidence=0.8):
    """One-sided upper confidence bound of a normal population's std from its sample std."""
    dof = pairs - 1
    return sd * math.sqrt(dof / stats.chi2.ppf(1 - confidence, dof))


def read_paper_means(path):
    """{(task, method): the paper's Table 1 mean} of comparison.csv."""
    means = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row.get("paper_mean"):
                means.setdefault((row["task"], row["method"]), float(row["paper_mean"]))
    return means


def rows_of(analysis):
    """One dict per paired comparison of paired_tests.csv with 3 or more pairs; Holm's family
    is every test of that table, as in its own p (Holm) column."""
    paper = read_paper_means(os.path.join(analysis, "comparison.csv"))
    with open(os.path.join(analysis, "paired_tests.csv"), newline="") as f:
        tests = list(csv.DictReader(f))
    alphas = {}  # (task, method) -> the alphas compared (several in an alpha sweep)
    for row in tests:
        alphas.setdefault((row["task"], row["method"]), set()).add(row["alpha"])
    rows = []
    for row in tests:
        pairs = int(row["pairs"])
        sd = float(row["std_difference"])
        if pairs < 3 or not sd > 0:
            continue
        key = (row["task"], row["method"])
        rival = (row["task"], row["vs_method"])
        gap = paper[key] - paper[rival] if key in paper and rival in paper else math.nan
        label = NAMES[row["method"]]
        if len(alphas[key]) > 1:
            label += " alpha=" + row["alpha"]
        rows.append({"task": row["task"], "method": row["method"], "label": label,
                     "rival": row["vs_method"], "pairs": pairs,
                     "mean": float(row["mean_difference"]), "sd": sd,
                     "sd_upper": sd_upper_bound(sd, pairs), "paper_gap": gap,
                     "tests": len(tests)})
    for row in rows:
        for name, difference in (("paper", row["paper_gap"]), ("observed", row["mean"])):
            for level, alpha in (("alpha", ALPHA), ("holm", ALPHA / row["tests"])):
                row["%s_%s" % (name, level)] = None if math.isnan(difference) else (
                    pairs_needed(difference / row["sd"], alpha),
                    pairs_needed(difference / row["sd_upper"], alpha))
    return rows


def markdown(rows):
    g = lambda v: "—" if math.isnan(v) else "%.4g" % v
    count = lambda n: "> %d" % MAX_PAIRS if n is None else "%d" % n
    cell = lambda both: "—" if both is None else "%s [%s]" % (count(both[0]), count(both[1]))
    tests = rows[0]["tests"] if rows else 0
    out = ["Seeds needed: for each paired comparison of Table 1 (d = PPOS − rival, seed by seed), "
           "the pairs a two-sided paired t-test needs for 80%% power against the paper's gap "
           "(PPOS − rival in its Table 1) and against the mean d measured here, at alpha 0.05 and "
           "at 0.05 / %d (the strictest level of Holm's adjustment over the %d tests of this "
           "table), with sd of d as measured; in brackets, with sd at its 80%% upper confidence "
           "bound (chi-square, pairs − 1 dof). A count below the pairs run means that difference "
           "would already have been found with 80%% probability, were it the true one." %
           (tests, tests), "",
           "| task | comparison | pairs | sd of d | paper's gap | pairs for it, alpha 0.05 "
           "| pairs for it, Holm | mean d here | pairs for it, alpha 0.05 | pairs for it, Holm |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        out.append("| %s | %s − %s | %d | %s | %s | %s | %s | %s | %s | %s |" % (
            row["task"], row["label"], NAMES[row["rival"]], row["pairs"], g(row["sd"]),
            g(row["paper_gap"]), cell(row["paper_alpha"]), cell(row["paper_holm"]),
            g(row["mean"]), cell(row["observed_alpha"]), cell(row["observed_holm"])))
    if not rows:
        out.append("| (no comparison with 3 or more pairs) | | | | | | | | | |")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) != 1:
        sys.stderr.write(__doc__)
        return 2
    sys.stdout.write(markdown(rows_of(argv[0])))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
