#!/usr/bin/python3
"""Reference values of the analysis tests, computed independently of ppos with SciPy.

Run: /usr/bin/python3 test/analysis/reference_values.py [SECTION...]
(python3-scipy, python3-numpy). Each test that uses a value names its section; the values are
pasted there as this script prints them.
"""
import sys

import numpy as np
from scipy import stats


def t_tails():
    print("sf(12, 3) =", repr(stats.t.sf(12.0, 3)))
    print("sf(40, 5) =", repr(stats.t.sf(40.0, 5)))


class Lemire:
    """bootstrap.cpp's index draws: std::mt19937 words, multiply-shift with rejection."""

    def __init__(self, seed):
        self.words = np.random.MT19937()
        self.words._legacy_seeding(seed)  # init_genrand(seed): std::mt19937(seed)
        self.block, self.next = [], 0

    def word(self):
        if self.next == len(self.block):
            self.block, self.next = [int(w) for w in self.words.random_raw(65536)], 0
        self.next += 1
        return self.block[self.next - 1]

    def index(self, n):
        m = self.word() * n
        low = m & 0xFFFFFFFF
        if low < n:
            threshold = (2**32 - n) % n
            while low < threshold:
                m = self.word() * n
                low = m & 0xFFFFFFFF
        return m >> 32


def bootstrap_interval(values, confidence=0.95, resamples=10000, seed=20220519):
    draws = Lemire(seed)
    n = len(values)
    means = []
    for _ in range(resamples):
        total = 0.0
        for _ in range(n):
            total += values[draws.index(n)]
        means.append(total / n)
    return (float(np.quantile(means, (1 - confidence) / 2)),
            float(np.quantile(means, (1 + confidence) / 2)))


BOOTSTRAP_VALUES = [2684.0, 2401.5, 2950.25, 2533.0, 2811.75]


def bootstrap():
    print("draw for draw:", bootstrap_interval(BOOTSTRAP_VALUES))
    print("60%:", bootstrap_interval(BOOTSTRAP_VALUES, 0.6))
    print("seed 7, 999 resamples:", bootstrap_interval(BOOTSTRAP_VALUES, 0.95, 999, 7))
    # The same procedure with SciPy's own generator: equal up to the Monte Carlo error.
    r = stats.bootstrap((np.array(BOOTSTRAP_VALUES),), np.mean, n_resamples=10000,
                        method="percentile", random_state=1)
    print("scipy.stats.bootstrap percentile:", r.confidence_interval)


PAIRED_PPOS = [2684.0, 2401.5, 2950.25, 2533.0, 2811.75]
PAIRED_PPO = [2500.0, 2450.0, 2700.5, 2390.0, 2600.25]


def nct_cdf(t, df, nc):
    """P(T <= t) for T = (Z + nc) / sqrt(V / df), V ~ chi2(df): E_V[Phi(t sqrt(V/df) - nc)] by
    quadrature (SciPy's own nct calls Boost.Math, which ppos uses: this is independent of it)."""
    from scipy import integrate
    f = lambda v: stats.norm.cdf(t * np.sqrt(v / df) - nc) * stats.chi2.pdf(v, df)
    return integrate.quad(f, 0, np.inf, epsabs=1e-13, epsrel=1e-12, limit=400)[0]


def hedges_g_paired(d):
    """Hedges' g_z with its exact correction, and the noncentral-t interval of delta_z."""
    from scipy import optimize, special
    n = len(d)
    df = n - 1
    d_z = np.mean(d) / np.std(d, ddof=1)
    j = special.gamma(df / 2) / (np.sqrt(df / 2) * special.gamma((df - 1) / 2))
    t = d_z * np.sqrt(n)
    ncp = lambda target: optimize.brentq(lambda nc: nct_cdf(t, df, nc) - target,
                                         t - 10 - abs(t), t + 10 + abs(t), xtol=1e-13)
    return j, j * d_z, ncp(0.975) / np.sqrt(n), ncp(0.025) / np.sqrt(n)


def holm(p):
    """Holm's step-down adjustment, from its definition."""
    order = sorted(range(len(p)), key=lambda k: p[k])
    m, running, adjusted = len(p), 0.0, [0.0] * len(p)
    for i, k in enumerate(order):
        running = max(running, min(1.0, (m - i) * p[k]))
        adjusted[k] = running
    return adjusted


def paired():
    d = np.array(PAIRED_PPOS) - np.array(PAIRED_PPO)
    r = stats.ttest_rel(PAIRED_PPOS, PAIRED_PPO)
    ci = r.confidence_interval(0.95)
    print("d =", list(d), "mean", repr(float(np.mean(d))), "sd", repr(float(np.std(d, ddof=1))))
    print("t", repr(float(r.statistic)), "p", repr(float(r.pvalue)), "ci", ci.low, ci.high)
    print("J, g, g_low, g_high =", hedges_g_paired(d))
    print("J(2), J(10):", hedges_g_paired([1.0, 2.5, 4.0])[0],
          hedges_g_paired(list(range(10)) + [3.5])[0])
    print("holm([0.01, 0.04, 0.03, nan dropped, 0.005]) =", holm([0.01, 0.04, 0.03, 0.005]))
    # Three pairs, a large effect: the interval's ends far from zero.
    d3 = [10.0, 12.0, 11.0]
    print("g of", d3, hedges_g_paired(d3), "t", stats.ttest_1samp(d3, 0).statistic)


def paired_table():
    """test_paired_tests.cpp's table: PPOS seeds 0-4 (PAIRED_PPOS), PPO seeds 0-4 (PAIRED_PPO),
    PPORB seeds 1, 2, 3, 9 scoring 2300, 2800, 2600, 1000: pairs on seeds 1-3."""
    rb = [2300.0, 2800.0, 2600.0]
    r_ppo = stats.ttest_rel(PAIRED_PPOS, PAIRED_PPO)
    r_rb = stats.ttest_rel(PAIRED_PPOS[1:4], rb)
    d = np.array(PAIRED_PPOS[1:4]) - np.array(rb)
    ci = r_rb.confidence_interval(0.95)
    print("vs pporb: mean", repr(float(np.mean(d))), "t", repr(float(r_rb.statistic)),
          "p", repr(float(r_rb.pvalue)), "ci", ci.low, ci.high)
    print("  g:", hedges_g_paired(d))
    print("holm:", holm([r_ppo.pvalue, r_rb.pvalue]))


SECTIONS = {
    "t_tails": t_tails,
    "bootstrap": bootstrap,
    "paired": paired,
    "paired_table": paired_table,
}

if __name__ == "__main__":
    for name in sys.argv[1:] or SECTIONS:
        print("##", name)
        SECTIONS[name]()
