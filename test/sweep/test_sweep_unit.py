"""ppos_sweep without training: grid expansion, cell names and budgets, the decisions to skip,
resume or start a cell, failures reported, and the sbatch scripts."""

import json
import os
import socket
import subprocess
import tempfile
import textwrap
import time
import unittest

from sweep_test_support import load_sweep

sweep = load_sweep()


def grid_from_text(directory, text, name="g.yaml"):
    path = os.path.join(directory, name)
    with open(path, "w") as f:
        f.write(textwrap.dedent(text))
    return sweep.load_grid(path)


class PresetGrids(unittest.TestCase):
    def test_paper_grid_is_five_tasks_three_methods_ten_seeds_on_the_paper_preset(self):
        grid = sweep.load_grid(sweep.preset_grid_path("paper"))
        self.assertEqual(len(grid.cells), 5 * 3 * 10)
        self.assertEqual({c.preset for c in grid.cells}, {"paper"})
        self.assertEqual({c.task for c in grid.cells},
                         {"Humanoid", "Ant", "HalfCheetah", "Swimmer", "Reacher"})
        self.assertEqual(sorted({c.seed for c in grid.cells}), list(range(10)))
        budgets = {c.task: c.budget for c in grid.cells}
        self.assertEqual(budgets["Humanoid"], 1000000)
        self.assertEqual(budgets["HalfCheetah"], 250000)

    def test_recommended_grid_uses_the_default_configs_at_250k_and_humanoid_1m(self):
        grid = sweep.load_grid(sweep.preset_grid_path("recommended"))
        self.assertEqual(len(grid.cells), 150)
        self.assertEqual({c.preset for c in grid.cells}, {"default"})
        self.assertEqual({c.budget for c in grid.cells if c.task != "Humanoid"}, {250000})
        self.assertEqual({c.budget for c in grid.cells if c.task == "Humanoid"}, {1000000})

    def test_alpha_grid_has_one_ppo_column_and_every_alpha_with_auto_for_ppos(self):
        grid = sweep.load_grid(sweep.preset_grid_path("alpha"))
        ppos_alphas = sorted({c.alpha for c in grid.cells if c.method == "ppos"})
        self.assertIn("auto", ppos_alphas)
        self.assertIn("0.2", ppos_alphas)      # the paper's choice for Ant
        self.assertEqual({c.alpha for c in grid.cells if c.method == "ppo"}, {"default"})
        self.assertEqual(len(grid.cells), 10 * (1 + len(ppos_alphas)))

    def test_smoke_grid_is_small(self):
        grid = sweep.load_grid(sweep.preset_grid_path("smoke"))
        self.assertEqual(len(grid.cells), 4)
        self.assertTrue(all(c.budget <= 20000 for c in grid.cells))

    def test_an_unknown_preset_is_named_with_the_known_ones(self):
        with self.assertRaises(sweep.GridError) as e:
            sweep.preset_grid_path("papper")
        self.assertIn("papper", str(e.exception))
        self.assertIn("smoke", str(e.exception))


class GridExpansion(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_product_order_names_and_per_task_budgets(self):
        with open(os.path.join(self.dir, "wide.yaml"), "w") as f:
            f.write("repeat: 4\n")
        grid = grid_from_text(self.dir, """\
            name: mine
            tasks: [HalfCheetah, Humanoid]
            methods: [ppo, ppos]
            seeds: 2-3
            alphas: [default, auto, 0.10]
            presets: [default, paper]
            configs: [null, wide.yaml]
            budget: {default: 1000, Humanoid: 5000}
            threads: 2
            """)
        # ppo: 1 alpha; ppos: 3 alphas; x 2 presets x 2 configs x 2 seeds, x 2 tasks
        self.assertEqual(len(grid.cells), 2 * (1 + 3) * 2 * 2 * 2)
        self.assertEqual([c.index for c in grid.cells], list(range(len(grid.cells))))
        names = [c.name for c in grid.cells]
        self.assertEqual(len(set(names)), len(names))
        self.assertEqual(names[0], "HalfCheetah_ppo_s2")
        self.assertIn("HalfCheetah_ppos_aauto_paper_wide_s3", names)
        self.assertIn("Humanoid_ppos_a0.1_s2", names)
        self.assertEqual({c.budget for c in grid.cells if c.task == "Humanoid"}, {5000})
        self.assertEqual({c.budget for c in grid.cells if c.task == "HalfCheetah"}, {1000})
        self.assertEqual(grid.settings["threads"], 2)
        cell = next(c for c in grid.cells if c.name == "HalfCheetah_ppos_aauto_paper_wide_s3")
        self.assertEqual(cell.config, os.path.join(self.dir, "wide.yaml"))

    def test_errors_name_the_file_and_the_field(self):
        cases = {
            "tasks: [Ant]\nmethods: [ppx]\n": "method 'ppx'",
            "tasks: [Ant]\nseeds: [0, 0]\n": "repeat a seed",
            "tasks: [Ant]\nalphas: [-0.1]\n": ">= 0",
            "tasks: [Ant]\nalphas: [fast]\n": "alpha 'fast'",
            "tasks: [Ant]\npresets: [efficient]\n": "preset 'efficient'",
            "tasks: [Ant]\nconfigs: [nothere.yaml]\n": "nothere.yaml",
            "tasks: [Ant]\nbudget: {Humanoid: 10}\n": "budget for 'Humanoid'",
            "tasks: [Ant]\nbudget: -5\n": "budget of Ant",
            "tasks: [Ant]\nthreds: 2\n": "unknown key(s) threds",
            "methods: [ppo]\n": "'tasks' is missing",
        }
        for text, expected in cases.items():
            with self.subTest(text=text):
                with self.assertRaises(sweep.GridError) as e:
                    grid_from_text(self.dir, text, "bad.yaml")
                self.assertIn(expected, str(e.exception))
                self.assertIn("bad.yaml", str(e.exception))

    def test_the_stored_grid_expands_to_the_same_cells(self):
        grid = grid_from_text(self.dir, "tasks: [Ant, Reacher]\nseeds: 3\nalphas: [0.2, auto]\n")
        out = os.path.join(self.dir, "out")
        stored = sweep.prepare_out(grid, out)
        again = sweep.load_grid(stored)
        self.assertEqual([c.spec() for c in again.cells], [c.spec() for c in grid.cells])
        sweep.prepare_out(again, out)   # the same grid: accepted
        other = grid_from_text(self.dir, "tasks: [Ant]\nseeds: 3\n")
        with self.assertRaises(sweep.GridError) as e:
            sweep.prepare_out(other, out)
        self.assertIn("another grid", str(e.exception))


class CellDecisions(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "out")
        self.grid = grid_from_text(self.tmp.name, """\
            name: decide
            tasks: [Swimmer]
            methods: [ppo, ppos]
            seeds: [0]
            budget: 3000
            epochs: 2
            test_episodes: 3
            checkpoint_every: 1
            """)
        sweep.prepare_out(self.grid, self.out)
        self.ppo, self.ppos = self.grid.cells

    def tearDown(self):
        self.tmp.cleanup()

    def files(self, cell):
        files = sweep.CellFiles(self.out, cell)
        os.makedirs(files.dir, exist_ok=True)
        return files

    def test_nothing_there_starts_a_checkpoint_resumes_a_done_marker_skips(self):
        self.assertEqual(sweep.next_action(self.out, self.ppo), "start")
        self.assertEqual(sweep.cell_state(self.out, self.ppo), "pending")
        files = self.files(self.ppo)
        open(files.checkpoint, "w").close()
        self.assertEqual(sweep.cell_state(self.out, self.ppo), "interrupted")
        self.assertEqual(sweep.next_action(self.out, self.ppo), "resume")
        sweep.write_json(files.failed, {"exit_status": 1})
        self.assertEqual(sweep.cell_state(self.out, self.ppo), "failed")
        self.assertEqual(sweep.next_action(self.out, self.ppo), "resume")
        sweep.write_json(files.done, {"seconds": 1.0})
        self.assertEqual(sweep.next_action(self.out, self.ppo), "skip")

    def test_a_live_process_makes_the_cell_busy_a_dead_one_does_not(self):
        files = self.files(self.ppo)
        sleeper = subprocess.Popen(["sleep", "30"])
        try:
            sweep.write_json(files.running, {"host": socket.gethostname(), "pid": sleeper.pid,
                                             "start_ticks": sweep.process_start_ticks(sleeper.pid)})
            self.assertEqual(sweep.next_action(self.out, self.ppo), "busy")
        finally:
            sleeper.kill()
            sleeper.wait()
        self.assertEqual(sweep.next_action(self.out, self.ppo), "start")

    def test_the_command_has_every_setting_and_resume_only_when_resuming(self):
        files = sweep.CellFiles(self.out, self.ppos)
        cmd = sweep.train_command(self.ppos, files, "/x/ppos_train", resume=False)
        self.assertEqual(cmd[0], "/x/ppos_train")
        text = " ".join(cmd)
        for part in ("--task Swimmer", "--method ppos", "--seed 0", "--preset default",
                     "--alpha default", "--total-steps 3000", "--epochs 2", "--test-episodes 3",
                     "--checkpoint-every 1", "--threads 1", "--bag " + files.bag,
                     "--checkpoint " + files.checkpoint):
            self.assertIn(part, text)
        self.assertNotIn("--resume", cmd)
        self.assertEqual(sweep.train_command(self.ppos, files, "t", resume=True)[-1], "--resume")

    def run_local(self, binary):
        return sweep.run_local(self.grid, self.out, binary, jobs=2, analyze_binary="unused",
                               analyze=False)

    def test_finished_cells_are_skipped_and_failures_reported_with_the_log(self):
        done = self.files(self.ppo)
        sweep.write_json(done.done, {"seconds": 2.0})
        # /bin/false as the trainer: the one unfinished cell fails, the sweep says so.
        self.assertEqual(self.run_local("/bin/false"), 1)
        self.assertFalse(os.path.exists(os.path.join(done.dir, "log.txt")))   # never started
        failed = sweep.CellFiles(self.out, self.ppos)
        self.assertEqual(json.load(open(failed.failed))["exit_status"], 1)
        self.assertFalse(os.path.exists(failed.running))
        self.assertEqual(sweep.cell_state(self.out, self.ppos), "failed")
        self.assertIn("--method ppos", open(failed.log).read())

    def test_a_start_removes_a_stale_bag_a_resume_keeps_a_copy_and_passes_resume(self):
        script = os.path.join(self.tmp.name, "record_args.sh")
        with open(script, "w") as f:
            # Records its arguments and writes the bag, as a training would.
            f.write('#!/bin/sh\necho "$@" > args.txt\necho bag > run.bag\n')
        os.chmod(script, 0o755)
        stale = self.files(self.ppo)
        with open(stale.bag + ".active", "w") as f:
            f.write("old run")
        cut = self.files(self.ppos)
        open(cut.checkpoint, "w").close()
        with open(cut.bag + ".active", "w") as f:
            f.write("first part")
        self.assertEqual(self.run_local(script), 0)
        self.assertFalse(os.path.exists(stale.bag + ".active"))
        self.assertNotIn("--resume", open(os.path.join(stale.dir, "args.txt")).read())
        self.assertIn("--resume", open(os.path.join(cut.dir, "args.txt")).read())
        self.assertEqual(open(os.path.join(cut.dir, "parts", "attempt0.bag.active")).read(),
                         "first part")
        spec = json.load(open(cut.spec))
        self.assertTrue(spec["attempts"][-1]["resume"])
        self.assertEqual(sweep.cell_state(self.out, self.ppos), "done")
        # Everything finished: a second run starts nothing.
        self.assertEqual(self.run_local("/bin/false"), 0)

    def test_a_trainer_that_exits_0_without_a_bag_has_failed(self):
        self.assertEqual(self.run_local("/bin/true"), 1)
        self.assertEqual(sweep.cell_state(self.out, self.ppo), "failed")
        self.assertIn("wrote no", open(sweep.CellFiles(self.out, self.ppo).log).read())

    def test_status_counts_and_time_left_from_the_finished_cells_rate(self):
        sweep.write_json(self.files(self.ppo).done, {"seconds": 30.0})
        counts, states, left = sweep.grid_progress(self.out, self.grid, parallel=1)
        self.assertEqual(counts["done"], 1)
        self.assertEqual(counts["pending"], 1)
        self.assertAlmostEqual(left, 30.0)     # the same budget at the same rate
        line = sweep.progress_line(counts, 2, left)
        self.assertIn("1/2 done", line)
        self.assertIn("30s", line)


class Interruption(unittest.TestCase):
    def test_sigterm_stops_the_trainings_and_leaves_the_cells_to_resume(self):
        with tempfile.TemporaryDirectory() as d:
            trainer = os.path.join(d, "slow.sh")
            with open(trainer, "w") as f:
                # A checkpoint, then a long training that records its SIGTERM.
                f.write("#!/bin/sh\ntouch run.ckpt\ntrap 'echo term > got_term; exit 0' TERM\n"
                        "sleep 60 & wait\n")
            os.chmod(trainer, 0o755)
            grid_from_text(d, "name: slow\ntasks: [Ant]\nmethods: [ppo]\nseeds: 2\n")
            out = os.path.join(d, "out")
            env = dict(os.environ, PYTHONUNBUFFERED="1")
            sweep_run = subprocess.Popen(
                ["/usr/bin/python3", sweep.__file__, os.path.join(d, "g.yaml"), "--out", out,
                 "--jobs", "2", "--train-binary", trainer, "--no-analyze"],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                universal_newlines=True)
            grid = sweep.load_grid(os.path.join(d, "g.yaml"))
            files = [sweep.CellFiles(out, c) for c in grid.cells]
            deadline = time.time() + 20
            while time.time() < deadline and not all(
                    os.path.isfile(f.running) and os.path.isfile(f.checkpoint) for f in files):
                time.sleep(0.05)
            sweep_run.terminate()
            output = sweep_run.communicate(timeout=40)[0]
            self.assertEqual(sweep_run.returncode, 130, output)
            self.assertIn("SIGTERM", output)
            for f in files:
                self.assertTrue(os.path.isfile(os.path.join(f.dir, "got_term")), output)
                self.assertFalse(os.path.exists(f.running))
                self.assertFalse(os.path.exists(f.failed))
            self.assertEqual({sweep.cell_state(out, c) for c in grid.cells}, {"interrupted"})


class CellSelection(unittest.TestCase):
    """--only: a grid run in parts (some tasks or seeds now, the rest later, same results)."""

    def test_fields_match_together_and_seeds_take_ranges(self):
        grid = sweep.load_grid(sweep.preset_grid_path("recommended"))
        only = sweep.parse_only(["task=HalfCheetah,Swimmer", "seed=0-2", "seed=7"])
        cells = sweep.selected_cells(grid, only)
        self.assertEqual(len(cells), 2 * 3 * 4)
        self.assertEqual({c.task for c in cells}, {"HalfCheetah", "Swimmer"})
        self.assertEqual({c.seed for c in cells}, {0, 1, 2, 7})
        # Indices stay the grid's (array tasks and results are those of the whole grid).
        self.assertEqual([c.index for c in cells],
                         [c.index for c in grid.cells if c in cells])
        self.assertEqual(len(sweep.selected_cells(grid, sweep.parse_only(["method=ppos"]))), 50)
        self.assertEqual(len(sweep.selected_cells(grid, {})), 150)

    def test_bad_or_empty_selections_are_errors(self):
        grid = sweep.load_grid(sweep.preset_grid_path("recommended"))
        for spec in ("task", "colour=red", "task=", "seed=3-1"):
            with self.assertRaises(sweep.GridError, msg=spec):
                sweep.parse_only([spec])
        with self.assertRaisesRegex(sweep.GridError, "matches no cell"):
            sweep.selected_cells(grid, sweep.parse_only(["task=Halfcheetah"]))


class SbatchScripts(unittest.TestCase):
    def test_one_array_task_per_cell_and_an_analysis_after_the_array(self):
        with tempfile.TemporaryDirectory() as d:
            grid = grid_from_text(d, "name: arr\ntasks: [Ant]\nmethods: [ppo, ppos]\nseeds: 3\nthreads: 2\n")
            out = os.path.join(d, "results")
            cells, analysis = sweep.sbatch_scripts(
                grid, out, os.path.join(out, "grid.yaml"), "/b/ppos_train", "/b/ppos_analyze",
                list(range(6)), partition="short", time_limit="01:00:00", max_parallel=4,
                extra=["--account=lab"])
            lines = cells.splitlines()
            self.assertEqual(lines[0], "#!/bin/bash")
            for expected in ("#SBATCH --array=0-5%4", "#SBATCH --cpus-per-task=2",
                             "#SBATCH --partition=short", "#SBATCH --time=01:00:00",
                             "#SBATCH --account=lab", "#SBATCH --output=%s/slurm/cell-%%a.out" % out,
                             "#SBATCH --job-name=ppos_arr"):
                self.assertIn(expected, lines)
            run = lines[-1]
            self.assertIn('--cell "$SLURM_ARRAY_TASK_ID"', run)
            self.assertIn("--out %s" % out, run)
            self.assertIn("--train-binary /b/ppos_train", run)
            self.assertTrue(run.endswith(os.path.join(out, "grid.yaml")))
            self.assertIn("--analyze", analysis)
            self.assertIn("--analyze-binary /b/ppos_analyze", analysis)
            # Only the cells left to run: a list when they are not one range.
            cells, _ = sweep.sbatch_scripts(grid, out, "g", "t", "a", [1, 2, 5])
            self.assertIn("#SBATCH --array=1,2,5", cells.splitlines())

    def test_cell_mode_refuses_an_index_outside_the_grid(self):
        with tempfile.TemporaryDirectory() as d:
            grid = grid_from_text(d, "tasks: [Ant]\nmethods: [ppo]\nseeds: 2\n")
            with self.assertRaises(sweep.GridError) as e:
                sweep.run_one_cell(grid, os.path.join(d, "o"), 2, "/bin/false")
            self.assertIn("out of range", str(e.exception))


if __name__ == "__main__":
    unittest.main()
