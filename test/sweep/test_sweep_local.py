"""The smoke grid end to end on this machine with the real ppos_train and ppos_analyze: the
sweep is SIGKILLed (with its trainings) while cells run, and a second run finishes only the
cells that were missing, the cut ones resumed from their checkpoints, then analyses every bag."""

import json
import os
import signal
import subprocess
import tempfile
import time
import unittest

from sweep_test_support import load_sweep, missing_binaries, run_sweep, sweep_command

sweep = load_sweep()


def pid_gone(pid, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            with open("/proc/%d/stat" % pid) as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.1)
    return False


class LocalSmokeSweep(unittest.TestCase):
    def check_joined_bag(self, path, grid):
        """A resumed cell's bag holds its run once, in order: what followed the checkpoint was
        trained again, so the interrupted attempt's messages after it are left out (what a
        SIGKILL kept of that attempt's bag is its messages but the last unwritten chunk)."""
        import rosbag
        updates, epochs, infos = [], [], 0
        with rosbag.Bag(path) as bag:
            for topic, msg, _ in bag.read_messages():
                if topic == "/ppos_trainer/updates":
                    updates.append((msg.update, msg.env_steps))
                elif topic == "/ppos_trainer/evaluations":
                    epochs.append(msg.epoch)
                elif topic == "/ppos_trainer/run_info":
                    infos += 1
        self.assertEqual(infos, 1, path)
        numbers = [u for u, _ in updates]
        self.assertEqual(numbers, sorted(set(numbers)), path)        # none twice, in order
        self.assertEqual([s for _, s in updates], sorted(s for _, s in updates), path)
        self.assertEqual(updates[-1][1], grid.cells[0].budget, path)
        self.assertEqual(epochs, sorted(set(epochs)), path)
        self.assertEqual(epochs[-1], grid.settings["epochs"], path)

    def test_killed_sweep_is_finished_by_a_rerun_that_resumes_the_cut_cells(self):
        why = missing_binaries()
        if why:
            self.fail(why)
        grid = sweep.load_grid(sweep.preset_grid_path("smoke"))
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            files = {c.name: sweep.CellFiles(out, c) for c in grid.cells}
            with open(os.path.join(tmp, "first.log"), "wb") as log:
                first = subprocess.Popen(
                    sweep_command("--preset", "smoke", "--out", out, "--jobs", "2"),
                    stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
            # Kill once a cell has written a checkpoint and is still running.
            cut = None
            deadline = time.time() + 90
            while cut is None and time.time() < deadline and first.poll() is None:
                for name, f in files.items():
                    running = sweep.read_json(f.running)
                    if running and os.path.isfile(f.checkpoint) and not os.path.isfile(f.done):
                        cut = (name, running["pid"])
                        break
                time.sleep(0.02)
            first_log = open(os.path.join(tmp, "first.log")).read()
            self.assertIsNotNone(cut, "no cell was caught running with a checkpoint; first run:\n"
                                 + first_log)
            os.killpg(first.pid, signal.SIGKILL)
            first.wait()
            # No training outlives the sweep.
            for name, f in files.items():
                running = sweep.read_json(f.running)
                if running:
                    self.assertTrue(pid_gone(running["pid"], 10), "%s's ppos_train survived" % name)
            done_before = {n: os.path.getmtime(f.done) for n, f in files.items()
                           if os.path.isfile(f.done)}
            interrupted = [n for n, f in files.items()
                           if not os.path.isfile(f.done) and os.path.isfile(f.checkpoint)]
            self.assertIn(cut[0], interrupted)
            self.assertLess(len(done_before), len(grid.cells))

            status = run_sweep("--preset", "smoke", "--out", out, "--status")
            self.assertNotEqual(status.returncode, 0)
            self.assertIn("interrupted", status.stdout)

            second = run_sweep("--preset", "smoke", "--out", out, "--jobs", "2", timeout=110)
            self.assertEqual(second.returncode, 0, second.stdout)
            for name in interrupted:
                self.assertIn("cell %s: resumed from its checkpoint" % name, second.stdout)
                attempts = json.load(open(files[name].spec))["attempts"]
                self.assertTrue(attempts[-1]["resume"], name)
                self.assertIn("--resume", open(files[name].log).read())
                self.check_joined_bag(files[name].bag, grid)
            for name, mtime in done_before.items():
                # Finished in the first run: not run again.
                self.assertEqual(os.path.getmtime(files[name].done), mtime, name)
                self.assertEqual(len(json.load(open(files[name].spec))["attempts"]), 1, name)
            for name, f in files.items():
                self.assertTrue(os.path.isfile(f.done), name)
                self.assertGreater(os.path.getsize(f.bag), 0, name)
            table = os.path.join(out, "analysis", "table1.md")
            self.assertTrue(os.path.isfile(table), second.stdout)
            text = open(table).read()
            self.assertIn("InvertedPendulum", text)
            self.assertIn("n=2", text)

            status = run_sweep("--preset", "smoke", "--out", out, "--status")
            self.assertEqual(status.returncode, 0, status.stdout)
            self.assertIn("4/4 done", status.stdout)


if __name__ == "__main__":
    unittest.main()
