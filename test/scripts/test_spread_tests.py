"""scripts/spread_tests.py: the Pitman-Morgan test agrees with its textbook form (F and the
paired correlation), sees a spread that differs and not one that does not, Holm's adjustment is
step-down and monotone, and the table pairs the methods by seed."""

import csv
import math
import os
import random
import sys
import tempfile
import unittest

from scipy import stats

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import spread_tests  # noqa: E402


def textbook_pitman_morgan(x, y):
    """Two-sided p of t = (F - 1) sqrt(n - 2) / (2 sqrt(F (1 - r^2))), F = var x / var y,
    r = corr(x, y): Pitman's (1939) form, written independently of the sums and differences."""
    n = len(x)
    f = stats.tvar(x) / stats.tvar(y)
    r = stats.pearsonr(x, y)[0]
    t = (f - 1) * math.sqrt(n - 2) / (2 * math.sqrt(f * (1 - r * r)))
    return 2 * stats.t.sf(abs(t), n - 2)


class SpreadTests(unittest.TestCase):
    def test_the_paired_correlation_form_is_pitmans(self):
        rng = random.Random(3)
        for scale in (0.5, 1.0, 3.0):
            x = [rng.gauss(0, 1) for _ in range(10)]
            y = [0.8 * a + scale * rng.gauss(0, 1) for a in x]
            _, p = spread_tests.pitman_morgan(x, y)
            self.assertAlmostEqual(p, textbook_pitman_morgan(x, y), places=10)

    def test_a_tenfold_spread_is_seen_and_an_equal_one_is_not(self):
        rng = random.Random(7)
        base = [rng.gauss(0, 1) for _ in range(10)]
        wide = [10 * b + rng.gauss(0, 1) for b in base]
        r, p = spread_tests.pitman_morgan(base, wide)
        self.assertLess(p, 0.001)
        self.assertLess(r, 0)  # x spreads less than y: sums and differences anti-correlated
        same = [b + rng.gauss(0, 0.01) for b in base]
        self.assertGreater(spread_tests.pitman_morgan(base, same)[1], 0.05)

    def test_holm_is_step_down_and_monotone(self):
        self.assertEqual([round(p, 12) for p in spread_tests.holm([0.01, 0.04, 0.03])],
                         [0.03, 0.06, 0.06])
        self.assertEqual(spread_tests.holm([0.5, 0.9]), [1.0, 1.0])

    def test_the_table_pairs_methods_by_seed(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "run_scores.csv")
            with open(path, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["bag", "task", "method", "alpha", "seed", "score"])
                for seed in range(5):
                    w.writerow(["b", "Ant", "ppos", "", seed, float(seed)])
                    w.writerow(["b", "Ant", "ppo", "", seed, 3.0 * seed + (seed % 2)])
                w.writerow(["b", "Ant", "ppo", "", 9, 1000.0])  # no PPOS twin: left out
                w.writerow(["b", "Ant", "pporb", "", 0, 1.0])   # too few pairs: no test
            rows = spread_tests.spread_rows(spread_tests.read_scores(path))
        self.assertEqual(len(rows), 1)
        self.assertEqual((rows[0]["rival"], rows[0]["pairs"]), ("ppo", 5))
        ppo = [3.0 * s + (s % 2) for s in range(5)]
        self.assertAlmostEqual(rows[0]["sd_rival"], stats.tstd(ppo))
        self.assertLess(rows[0]["ratio"], 1.0)
        self.assertIn("| Ant | PPOS vs PPO | 5 |", spread_tests.markdown(rows))


if __name__ == "__main__":
    unittest.main()
