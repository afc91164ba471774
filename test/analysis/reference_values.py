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


SECTIONS = {
    "t_tails": t_tails,
    "bootstrap": bootstrap,
}

if __name__ == "__main__":
    for name in sys.argv[1:] or SECTIONS:
        print("##", name)
        SECTIONS[name]()
