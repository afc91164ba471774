"""scripts/seeds_needed.py: the paired t-test's power agrees with a simulation of the test, the
counts are the textbook ones and the fewest that reach the power, the std's upper bound covers
as often as it says, and the table reads ppos_analyze's files (the paper's gap PPOS - rival)."""

import csv
import os
import sys
import tempfile
import unittest

import numpy as np
from scipy import stats

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import seeds_needed  # noqa: E402


def simulated_power(pairs, effect, alpha, repeats, rng):
    """The fraction of simulated experiments (d ~ N(effect, 1), `pairs` of them) in which
    SciPy's paired t-test, ttest_1samp of d against 0, rejects at `alpha`."""
    d = rng.standard_normal((repeats, pairs)) + effect
    return float(np.mean(stats.ttest_1samp(d, 0.0, axis=1).pvalue < alpha))


class SeedsNeeded(unittest.TestCase):
    def test_the_power_is_that_of_a_simulated_paired_t_test(self):
        rng = np.random.default_rng(11)
        for pairs, effect, alpha in ((3, 1.5, 0.05), (4, 3.0, 0.05 / 6), (10, 0.5, 0.05),
                                     (30, -0.3, 0.05)):
            simulated = simulated_power(pairs, effect, alpha, 40000, rng)
            # Binomial standard error at most 0.0025: 0.012 is about 5 of them.
            self.assertAlmostEqual(seeds_needed.paired_t_power(pairs, effect, alpha), simulated,
                                   delta=0.012, msg=(pairs, effect, alpha))

    def test_the_counts_are_the_textbook_ones(self):
        # Cohen's (1988) table for the one-sample / paired t-test, two-sided alpha 0.05, power
        # 0.8, as G*Power gives it: d = 0.2, 0.5, 0.8, 1.0 need 199, 34, 15 and 10.
        self.assertEqual([seeds_needed.pairs_needed(e, 0.05) for e in (0.2, 0.5, 0.8, 1.0)],
                         [199, 34, 15, 10])
        self.assertEqual(seeds_needed.pairs_needed(-0.5, 0.05), 34)  # two-sided: the sign
        self.assertGreater(seeds_needed.pairs_needed(0.5, 0.005), 34)  # a stricter level

    def test_a_count_is_the_fewest_pairs_that_reach_the_power(self):
        for effect in (0.15, 0.7, 2.5):
            n = seeds_needed.pairs_needed(effect, 0.01)
            self.assertGreaterEqual(seeds_needed.paired_t_power(n, effect, 0.01), 0.8)
            if n > 2:
                self.assertLess(seeds_needed.paired_t_power(n - 1, effect, 0.01), 0.8)
        self.assertEqual(seeds_needed.pairs_needed(30.0, 0.05), 2)  # a huge effect: 2 pairs
        self.assertIsNone(seeds_needed.pairs_needed(0.0, 0.05))    # never
        self.assertIsNone(seeds_needed.pairs_needed(0.001, 0.05))  # beyond MAX_PAIRS

    def test_the_std_upper_bound_covers_four_times_in_five(self):
        rng = np.random.default_rng(5)
        samples = rng.standard_normal((40000, 5))  # sigma = 1
        sd = np.std(samples, axis=1, ddof=1)
        bounds = np.array([seeds_needed.sd_upper_bound(s, 5) for s in sd])
        self.assertAlmostEqual(float(np.mean(bounds >= 1.0)), 0.8, delta=0.01)

    def test_the_table_reads_the_analysis_files(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "comparison.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["task", "method", "seeds", "mean", "paper_mean", "paper_std"])
                w.writerow(["Ant", "ppo", 5, 1000, 2481, 380.6])
                w.writerow(["Ant", "pporb", 5, 1100, 2582, 404.9])
                w.writerow(["Ant", "ppos", 5, 1060, 2964, 189.3])
                w.writerow(["Ant", "ppos", 5, 1060, 2964, 189.3])  # ppos_analyze repeats it
            with open(os.path.join(d, "paired_tests.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["task", "method", "alpha", "vs_method", "vs_alpha", "pairs",
                            "mean_difference", "std_difference"])
                w.writerow(["Ant", "ppos", 0.2, "ppo", "", 5, 50.0, 100.0])
                w.writerow(["Ant", "ppos", 0.2, "pporb", 0.3, 5, -40.0, 150.0])
                w.writerow(["Swimmer", "ppos", 0.3, "ppo", "", 2, 1.0, 1.0])  # too few pairs
            rows = seeds_needed.rows_of(d)
        self.assertEqual([(r["task"], r["rival"]) for r in rows], [("Ant", "ppo"),
                                                                    ("Ant", "pporb")])
        self.assertAlmostEqual(rows[0]["paper_gap"], 2964 - 2481)
        self.assertAlmostEqual(rows[1]["paper_gap"], 2964 - 2582)
        # The paper's gap over d's std, at alpha 0.05 and Holm's strictest level over the 3
        # tests of the table (the one of 2 pairs too: it has its place in Holm's family).
        self.assertEqual(rows[0]["paper_alpha"][0], seeds_needed.pairs_needed(4.83, 0.05))
        self.assertEqual(rows[0]["paper_holm"][0], seeds_needed.pairs_needed(4.83, 0.05 / 3))
        self.assertEqual(rows[0]["observed_alpha"][0], seeds_needed.pairs_needed(0.5, 0.05))
        self.assertEqual(rows[0]["observed_holm"][0], seeds_needed.pairs_needed(0.5, 0.05 / 3))
        self.assertGreater(rows[0]["observed_holm"][0], rows[0]["observed_alpha"][0])
        # With sd at its upper bound, more pairs.
        self.assertGreater(rows[0]["observed_alpha"][1], rows[0]["observed_alpha"][0])
        table = seeds_needed.markdown(rows)
        self.assertIn("| Ant | PPOS − PPO | 5 | 100 | 483 | ", table)
        self.assertIn("0.05 / 3", table)

    def test_an_alpha_sweeps_rows_are_named_by_their_alpha(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "comparison.csv"), "w", newline="") as f:
                csv.writer(f).writerow(["task", "method", "paper_mean"])
            with open(os.path.join(d, "paired_tests.csv"), "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["task", "method", "alpha", "vs_method", "pairs", "mean_difference",
                            "std_difference"])
                w.writerow(["Ant", "ppos", 0.1, "ppo", 5, 20.0, 100.0])
                w.writerow(["Ant", "ppos", 0.3, "ppo", 5, 90.0, 100.0])
            rows = seeds_needed.rows_of(d)
        self.assertEqual([r["label"] for r in rows], ["PPOS alpha=0.1", "PPOS alpha=0.3"])
        self.assertIsNone(rows[0]["paper_alpha"])  # no paper means: no gap
        self.assertIn("| Ant | PPOS alpha=0.3 − PPO | 5 | 100 | — | — | — | 90 |",
                      seeds_needed.markdown(rows))


if __name__ == "__main__":
    unittest.main()
