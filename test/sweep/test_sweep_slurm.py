"""The smoke grid through a real Slurm: a private single-node cluster (slurm_cluster.py) is
configured and started, `ppos_sweep --slurm` submits the grid as a job array with the analysis
after it, and every cell's bag and the analysis are checked. The daemons are stopped by their
pid files whatever happens. Without root or Slurm the test fails and says why."""

import os
import tempfile
import time
import unittest

from slurm_cluster import SlurmCluster, missing_requirements
from sweep_test_support import load_sweep, missing_binaries, run_sweep

sweep = load_sweep()


class SlurmSmokeSweep(unittest.TestCase):
    def test_smoke_grid_as_a_job_array_on_a_private_cluster(self):
        why = missing_requirements() or missing_binaries()
        if why:
            self.fail(why)
        grid = sweep.load_grid(sweep.preset_grid_path("smoke"))
        with tempfile.TemporaryDirectory() as tmp:
            cluster = SlurmCluster(os.path.join(tmp, "cluster"))
            out = os.path.join(tmp, "shared", "smoke")
            try:
                cluster.start()
                started = time.time()
                submit = run_sweep("--preset", "smoke", "--out", out, "--slurm",
                                   env=cluster.env(), timeout=60)
                self.assertEqual(submit.returncode, 0, submit.stdout + cluster.logs())
                job = submit.stdout.strip().splitlines()[-1]
                self.assertTrue(job.isdigit(), submit.stdout)
                script = open(os.path.join(out, "slurm", "cells.sbatch")).read()
                self.assertIn("#SBATCH --array=0-%d" % (len(grid.cells) - 1), script)

                # No accounting here (sacct has nothing): the queue and --status say when.
                deadline = time.time() + 110
                while cluster.queue() and time.time() < deadline:
                    time.sleep(1)
                elapsed = time.time() - started
                queue = cluster.queue()
                status = run_sweep("--preset", "smoke", "--out", out, "--status",
                                   env=cluster.env())
                self.assertEqual(queue, [], "jobs still queued after %.0f s:\n%s\n%s"
                                 % (elapsed, status.stdout, cluster.logs()))
                print("smoke grid under Slurm: %.1f s from submission to the analysis" % elapsed)
                self.assertEqual(status.returncode, 0, status.stdout)
                self.assertIn("%d/%d done" % (len(grid.cells), len(grid.cells)), status.stdout)
                self.assertIn("array job %s" % job, status.stdout)
                for cell in grid.cells:
                    f = sweep.CellFiles(out, cell)
                    self.assertTrue(os.path.isfile(f.done), cell.name)
                    self.assertGreater(os.path.getsize(f.bag), 0, cell.name)
                    self.assertEqual(sweep.read_json(f.spec)["attempts"][-1]["slurm_job"] is None,
                                     False, cell.name)
                    self.assertTrue(os.path.isfile(os.path.join(out, "slurm", "cell-%d.out"
                                                                % cell.index)), cell.name)
                table = os.path.join(out, "analysis", "table1.md")
                self.assertTrue(os.path.isfile(table),
                                open(os.path.join(out, "slurm", "analysis.out")).read()
                                if os.path.isfile(os.path.join(out, "slurm", "analysis.out"))
                                else "no analysis output")
                self.assertIn("InvertedPendulum", open(table).read())
            finally:
                cluster.stop()


if __name__ == "__main__":
    unittest.main()
