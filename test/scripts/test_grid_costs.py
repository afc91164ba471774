"""scripts/grid_costs.py: a resumed cell's time breakdown is summed over its attempts, and an
attempt that recorded no seconds in cell.json (it died with its sweep) is counted by it."""

import gzip
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import grid_costs  # noqa: E402

HEADER = ("kind,update,env_steps,simulator_seconds,acting_seconds,updating_seconds,"
          "evaluating_seconds,test_episodes,test_length\n")


def update(n, seconds):
    """An update row whose four cumulative parts sum to `seconds` (a quarter each)."""
    q = seconds / 4.0
    return "update,%d,%d,%g,%g,%g,%g,,\n" % (n, 1000 * n, q, q, q, q)


def write_cell(directory, recorded, attempts, rows):
    os.makedirs(directory)
    with open(os.path.join(directory, "cell.json"), "w") as f:
        json.dump({"cell": {"task": "Swimmer", "preset": "paper"}, "seconds": recorded,
                   "attempts": attempts}, f)
    with gzip.open(os.path.join(directory, "progress.csv.gz"), "wt") as f:
        f.write("# ppos progress 1\n" + HEADER + "".join(rows) +
                "evaluation,,4000,,,,,10,1000\n")


class GridCosts(unittest.TestCase):
    def test_each_attempt_ends_where_the_cumulative_breakdown_falls(self):
        rows = [dict(zip(["simulator_seconds", "acting_seconds", "updating_seconds",
                          "evaluating_seconds"], [s / 4.0] * 4)) for s in (10, 20, 5, 15, 30)]
        totals = [sum(a.values()) for a in grid_costs.attempt_breakdowns(rows)]
        self.assertEqual(totals, [20, 30])
        self.assertEqual(grid_costs.attempt_breakdowns([]), [])

    def test_an_attempt_killed_with_its_sweep_is_counted_by_its_breakdown(self):
        with tempfile.TemporaryDirectory() as d:
            # Attempt 0 died at 2,000 s with no seconds recorded; attempt 1 ran 900 s.
            killed = os.path.join(d, "killed")
            write_cell(killed, 905.0, 2, [update(1, 1000), update(2, 2000), update(3, 450),
                                          update(4, 900)])
            # Both attempts recorded (stopped by SIGTERM, then resumed): cell.json counts all,
            # the start-ups too.
            recorded = os.path.join(d, "recorded")
            write_cell(recorded, 2950.0, 2, [update(1, 1000), update(2, 2000), update(3, 450),
                                             update(4, 900)])
            a, b = grid_costs.read_cell(killed), grid_costs.read_cell(recorded)
        self.assertTrue(a["from_breakdown"])
        self.assertEqual(a["seconds"], 2900.0)
        self.assertEqual(a["parts"]["evaluating"], 725.0)  # a quarter of both attempts
        self.assertFalse(b["from_breakdown"])
        self.assertEqual(b["seconds"], 2950.0)
        self.assertEqual(a["test_steps"], 10000.0)


if __name__ == "__main__":
    unittest.main()
