"""ppos.sweep without the real binaries: grids, names and budgets; the cell lock and the
decisions taken under it; a fake ppos_train (fake_train.py) for the starts, resumes, failures,
signals, corrupt checkpoints and the archive; the sbatch scripts."""

import gzip
import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from ppos.sweep import binaries, cells as cells_mod
from ppos.sweep.analysis import run_analysis
from ppos.sweep.archive import Archive
from ppos.sweep.cells import CellFiles, CellLock, cell_state, lock_held, next_action, read_json, \
    write_json
from ppos.sweep.cli import default_out, main, parse_args
from ppos.sweep.grid import GridError, load_grid, ordered_cells, parse_only, parse_order, \
    prepare_out, preset_grid_path, selected_cells
from ppos.sweep.progress import grid_progress, progress_line
from ppos.sweep.run import CellRun, run_local, run_one_cell, train_command
from ppos.sweep.slurm import sbatch_scripts
from sweep_support import FAKE_TRAIN, SWEEP, fake_env, read_bag, sweep_command, \
    wait_for, write_grid


@pytest.fixture(autouse=True)
def fresh_binary_answers():
    """The fake trainer answers --help by its environment, which the tests change: what this
    process remembers of a binary is forgotten before each test."""
    binaries._help_text.cache_clear()


# ---------------------------------------------------------------------------------------------
# Grids
# ---------------------------------------------------------------------------------------------

def test_paper_grid_is_five_tasks_three_methods_ten_seeds_on_the_paper_preset():
    grid = load_grid(preset_grid_path("paper"))
    assert len(grid.cells) == 5 * 3 * 10
    assert {c.preset for c in grid.cells} == {"paper"}
    assert {c.task for c in grid.cells} == {"Humanoid", "Ant", "HalfCheetah", "Swimmer", "Reacher"}
    assert sorted({c.seed for c in grid.cells}) == list(range(10))
    budgets = {c.task: c.budget for c in grid.cells}
    assert budgets["Humanoid"] == 1000000
    assert budgets["HalfCheetah"] == 250000


def test_recommended_and_alpha_and_smoke_grids():
    grid = load_grid(preset_grid_path("recommended"))
    assert len(grid.cells) == 150
    assert {c.budget for c in grid.cells if c.task != "Humanoid"} == {250000}
    assert {c.budget for c in grid.cells if c.task == "Humanoid"} == {1000000}
    alpha = load_grid(preset_grid_path("alpha"))
    ppos_alphas = sorted({c.alpha for c in alpha.cells if c.method == "ppos"})
    assert "auto" in ppos_alphas and "0.2" in ppos_alphas
    assert {c.alpha for c in alpha.cells if c.method == "ppo"} == {"default"}
    assert len(alpha.cells) == 10 * (1 + len(ppos_alphas))
    smoke = load_grid(preset_grid_path("smoke"))
    assert len(smoke.cells) == 4
    assert all(c.budget <= 20000 for c in smoke.cells)


def test_an_unknown_preset_is_named_with_the_known_ones():
    with pytest.raises(GridError, match="papper.*smoke"):
        preset_grid_path("papper")
    with pytest.raises(GridError, match="not a name"):
        preset_grid_path("../smoke")


def test_product_order_names_and_per_task_budgets(tmp_path):
    (tmp_path / "wide.yaml").write_text("repeat: 4\n")
    grid = write_grid(str(tmp_path), """\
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
    assert len(grid.cells) == 2 * (1 + 3) * 2 * 2 * 2
    assert [c.index for c in grid.cells] == list(range(len(grid.cells)))
    names = [c.name for c in grid.cells]
    assert len(set(names)) == len(names)
    assert names[0] == "HalfCheetah_ppo_s2"
    assert "HalfCheetah_ppos_aauto_paper_wide_s3" in names
    assert "Humanoid_ppos_a0.1_s2" in names
    assert {c.budget for c in grid.cells if c.task == "Humanoid"} == {5000}
    assert {c.budget for c in grid.cells if c.task == "HalfCheetah"} == {1000}
    cell = next(c for c in grid.cells if c.name == "HalfCheetah_ppos_aauto_paper_wide_s3")
    assert cell.config == str(tmp_path / "wide.yaml")


@pytest.mark.parametrize("text, expected", [
    ("tasks: [Ant]\nmethods: [ppx]\n", "method 'ppx'"),
    ("tasks: [Ant]\nseeds: [0, 0]\n", "repeat a seed"),
    ("tasks: [Ant]\nalphas: [-0.1]\n", ">= 0"),
    ("tasks: [Ant]\nalphas: [fast]\n", "alpha 'fast'"),
    ("tasks: [Ant]\npresets: [efficient]\n", "preset 'efficient'"),
    ("tasks: [Ant]\nconfigs: [nothere.yaml]\n", "nothere.yaml"),
    ("tasks: [Ant]\nbudget: {Humanoid: 10}\n", "budget for 'Humanoid'"),
    ("tasks: [Ant]\nbudget: -5\n", "budget of Ant"),
    ("tasks: [Ant]\nthreds: 2\n", "unknown key(s) 'threds'"),
    ("methods: [ppo]\n", "'tasks' is missing"),
    # Names reach directories, job names and #SBATCH lines.
    ('name: "a\\nb"\ntasks: [Ant]\n', "name 'a\\nb' is not a name"),
    ("name: ../up\ntasks: [Ant]\n", "name '../up' is not a name"),
    ("name: a/b\ntasks: [Ant]\n", "name 'a/b' is not a name"),
    ("name: ..\ntasks: [Ant]\n", "name '..' is not a name"),
    ("name: \"x'; rm -rf ~\"\ntasks: [Ant]\n", "is not a name"),
    ('tasks: ["Ant\\n#SBATCH --uid=0"]\n', "task 'Ant\\n#SBATCH --uid=0' is not a name"),
    ("tasks: [../Ant]\n", "task '../Ant' is not a name"),
    ("tasks: [Ant/x]\n", "task 'Ant/x' is not a name"),
    ("tasks: [missing.yaml]\n", "task file 'missing.yaml' not found"),
    ("tasks: [3]\n", "3 is not a task name"),
])
def test_errors_name_the_file_and_the_field(tmp_path, text, expected):
    with pytest.raises(GridError) as e:
        write_grid(str(tmp_path), text, "bad.yaml")
    assert expected in str(e.value)
    assert "bad.yaml" in str(e.value)


def test_a_grid_without_a_name_is_named_by_its_file_which_must_be_a_name(tmp_path):
    assert write_grid(str(tmp_path), "tasks: [Ant]\n", "fine-1.yaml").name == "fine-1"
    with pytest.raises(GridError, match="no 'name'.*'bad grid' is not a name"):
        write_grid(str(tmp_path), "tasks: [Ant]\n", "bad grid.yaml")


def test_a_task_file_names_its_cells_by_its_stem_and_is_given_by_absolute_path(tmp_path):
    (tmp_path / "tasks").mkdir()
    (tmp_path / "tasks" / "my arm (v2).yaml").write_text("total_steps: 777\n")
    grid = write_grid(str(tmp_path), """\
        name: files
        tasks: ["tasks/my arm (v2).yaml", Ant]
        methods: [ppo]
        budget: {default: 100, my_arm__v2_: 50}
        """)
    arm, ant = grid.cells
    assert arm.name == "my_arm__v2__ppo_s0"
    assert arm.task == str(tmp_path / "tasks" / "my arm (v2).yaml")
    assert arm.budget == 50 and ant.budget == 100
    cmd = train_command(arm, CellFiles(str(tmp_path / "out"), arm), "t", resume=False)
    assert cmd[cmd.index("--task") + 1] == arm.task
    assert selected_cells(grid, parse_only(["task=my_arm__v2_"])) == [arm]
    # The stored grid holds the resolved path: it expands to the same cells from OUT.
    stored = prepare_out(grid, str(tmp_path / "out"))
    assert [c.spec() for c in load_grid(stored).cells] == [c.spec() for c in grid.cells]


def test_the_stored_grid_expands_to_the_same_cells_and_another_grid_is_refused(tmp_path):
    grid = write_grid(str(tmp_path), "tasks: [Ant, Reacher]\nseeds: 3\nalphas: [0.2, auto]\n")
    out = str(tmp_path / "out")
    stored = prepare_out(grid, out)
    again = load_grid(stored)
    assert [c.spec() for c in again.cells] == [c.spec() for c in grid.cells]
    prepare_out(again, out)   # the same grid: accepted
    other = write_grid(str(tmp_path), "tasks: [Ant]\nseeds: 3\n")
    with pytest.raises(GridError, match="another grid"):
        prepare_out(other, out)


def test_only_fields_match_together_and_bad_selections_are_errors():
    grid = load_grid(preset_grid_path("recommended"))
    cells = selected_cells(grid, parse_only(["task=HalfCheetah,Swimmer", "seed=0-2", "seed=7"]))
    assert len(cells) == 2 * 3 * 4
    assert {c.seed for c in cells} == {0, 1, 2, 7}
    assert [c.index for c in cells] == [c.index for c in grid.cells if c in cells]
    assert len(selected_cells(grid, parse_only(["method=ppos"]))) == 50
    for spec in ("task", "colour=red", "task=", "seed=3-1"):
        with pytest.raises(GridError):
            parse_only([spec])
    with pytest.raises(GridError, match="matches no cell"):
        selected_cells(grid, parse_only(["task=Halfcheetah"]))


def test_order_seed_takes_every_task_and_method_to_a_seed_before_the_next():
    grid = load_grid(preset_grid_path("paper"))
    cells = selected_cells(grid, parse_only(["task=HalfCheetah,Reacher", "seed=3-4"]))
    by_seed = ordered_cells(cells, parse_order("seed"))
    assert [c.name for c in by_seed] == [
        "%s_%s_paper_s%d" % (task, method, seed) for seed in (3, 4)
        for task in ("HalfCheetah", "Reacher") for method in ("ppo", "pporb", "ppos")]
    # Two fields: seeds first, then methods; the tasks of one seed and method keep the grid's
    # order (HalfCheetah before Reacher).
    assert [c.name for c in ordered_cells(cells, parse_order("seed,method"))][:3] == [
        "HalfCheetah_ppo_paper_s3", "Reacher_ppo_paper_s3", "HalfCheetah_pporb_paper_s3"]
    assert sorted(c.index for c in by_seed) == [c.index for c in cells]  # the same cells
    for spec in ("colour", "seed,seed", "seed,", ""):
        with pytest.raises(GridError, match="--order"):
            parse_order(spec)


def test_order_is_refused_for_a_slurm_array(capsys):
    with pytest.raises(SystemExit):
        parse_args(["--preset", "smoke", "--slurm", "--order", "seed"])
    assert "Slurm array starts its tasks by index" in capsys.readouterr().err


def test_the_default_results_directory_honours_ros_home(monkeypatch):
    grid = load_grid(preset_grid_path("smoke"))
    monkeypatch.setenv("ROS_HOME", "/data/ros")
    assert default_out(grid) == "/data/ros/ppos_sweep/smoke"
    monkeypatch.delenv("ROS_HOME")
    monkeypatch.setenv("HOME", "/home/u")
    assert default_out(grid) == "/home/u/.ros/ppos_sweep/smoke"


def test_the_script_runs_from_a_plain_checkout_with_no_package_on_the_path(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    result = subprocess.run(["/usr/bin/python3", SWEEP, "--preset", "smoke", "--list",
                             "--out", str(tmp_path)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, universal_newlines=True, env=env,
                            cwd=str(tmp_path))
    assert result.returncode == 0, result.stdout
    assert "0 pending      InvertedPendulum_ppo_s0" in result.stdout


# ---------------------------------------------------------------------------------------------
# The lock
# ---------------------------------------------------------------------------------------------

HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX)
print("locked", flush=True)
sys.stdin.readline()
"""


class Holder:
    """Another process that holds a lock until told to let go."""

    def __init__(self, path):
        self.process = subprocess.Popen([sys.executable, "-c", HOLDER, path],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        universal_newlines=True)
        assert self.process.stdout.readline().strip() == "locked"

    def release(self):
        if not self.process.stdin.closed:
            self.process.stdin.close()
        self.process.wait(timeout=10)


def test_a_held_lock_is_seen_by_a_probe_that_does_not_disturb_it(tmp_path):
    path = str(tmp_path / "lock")
    assert not lock_held(path)                    # no file yet: nobody runs the cell
    holder = Holder(path)
    try:
        for _ in range(50):
            assert lock_held(path)
        assert not CellLock(path).acquire(wait=0.2)  # still the holder's after the probes
    finally:
        holder.release()
    assert not lock_held(path)
    lock = CellLock(path)
    assert lock.acquire(wait=0)
    # This process's own lock is known without a probe (an NFS probe would drop it).
    assert lock_held(path) and path in cells_mod.HELD
    lock.release()
    assert not lock_held(path) and path not in cells_mod.HELD


def test_a_runner_waits_out_probers_and_two_runners_exclude_each_other(tmp_path):
    path = str(tmp_path / "lock")
    prober = subprocess.Popen([sys.executable, "-c", """
import fcntl, os, sys, time
end = time.time() + 1.0
while time.time() < end:
    fd = os.open(sys.argv[1], os.O_RDONLY | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        pass
    os.close(fd)
""", path])
    try:
        first = CellLock(path)
        assert first.acquire()
        assert not CellLock(path).acquire(wait=0.3)
        first.release()
    finally:
        prober.wait(timeout=10)


def test_the_training_inherits_the_lock_and_keeps_it_after_its_parent_let_go(tmp_path):
    path = str(tmp_path / "lock")
    lock = CellLock(path)
    assert lock.acquire()
    child = subprocess.Popen(["sleep", "30"], pass_fds=(lock.fd,))
    try:
        lock.release()
        assert not CellLock(path).acquire(wait=0.2)   # the orphaned child holds the cell
    finally:
        child.kill()
        child.wait()
    assert CellLock(path).acquire(wait=0.5)


# ---------------------------------------------------------------------------------------------
# Decisions, starts and resumes with the fake trainer
# ---------------------------------------------------------------------------------------------

@pytest.fixture
def two_cells(tmp_path, monkeypatch):
    """A grid of two cells (ppo and ppos) with its results directory, the fake trainer fast."""
    monkeypatch.setenv("FAKE_TRAIN_SECONDS", "0.1")
    grid = write_grid(str(tmp_path), """\
        name: decide
        tasks: [Swimmer]
        methods: [ppo, ppos]
        seeds: [0]
        budget: 500
        epochs: 2
        test_episodes: 3
        checkpoint_every: 1
        """)
    out = str(tmp_path / "out")
    prepare_out(grid, out)
    return grid, out


def cell_files(out, cell):
    files = CellFiles(out, cell)
    os.makedirs(files.dir, exist_ok=True)
    return files


def test_nothing_starts_a_checkpoint_resumes_a_done_marker_skips_a_lock_makes_busy(two_cells):
    grid, out = two_cells
    ppo = grid.cells[0]
    assert next_action(out, ppo) == "start"
    assert cell_state(out, ppo) == "pending"
    files = cell_files(out, ppo)
    open(files.checkpoint, "w").close()
    assert cell_state(out, ppo) == "interrupted"
    assert next_action(out, ppo) == "resume"
    write_json(files.failed, {"exit_status": 1})
    assert cell_state(out, ppo) == "failed"
    assert next_action(out, ppo) == "resume"
    holder = Holder(files.lock)
    try:
        assert cell_state(out, ppo) == "running"
        assert next_action(out, ppo) == "busy"
    finally:
        holder.release()
    # running.json is information only: a stale one (a dead process) changes nothing.
    write_json(files.running, {"host": "elsewhere", "pid": 1, "slurm_job": "5"})
    assert next_action(out, ppo) == "resume"
    write_json(files.done, {"seconds": 1.0})
    assert next_action(out, ppo) == "skip"


def test_a_done_or_locked_cell_is_never_started_again(two_cells):
    """Today's start() fell through to a fresh start for "skip" and "busy": the bag deleted."""
    grid, out = two_cells
    done, busy = (cell_files(out, c) for c in grid.cells)
    for files in (done, busy):
        with open(files.bag, "w") as f:
            f.write("a finished run's bag")
    write_json(done.done, {"seconds": 1.0})
    assert CellRun(out, grid.cells[0], FAKE_TRAIN).begin() == "skip"
    holder = Holder(busy.lock)
    try:
        assert CellRun(out, grid.cells[1], FAKE_TRAIN).begin() == "busy"
    finally:
        holder.release()
    for files in (done, busy):
        assert open(files.bag).read() == "a finished run's bag"
        assert not os.path.exists(files.log)


def test_the_command_has_every_setting_and_progress_and_resume_only_when_asked(two_cells):
    grid, out = two_cells
    files = CellFiles(out, grid.cells[1])
    cmd = train_command(grid.cells[1], files, "/x/ppos_train", resume=False)
    assert cmd[0] == "/x/ppos_train"
    text = " ".join(cmd)
    for part in ("--task Swimmer", "--method ppos", "--seed 0", "--preset default",
                 "--alpha default", "--total-steps 500", "--epochs 2", "--test-episodes 3",
                 "--checkpoint-every 1", "--threads 1", "--test-threads 1", "--bag " + files.bag,
                 "--checkpoint " + files.checkpoint):
        assert part in text
    assert "--resume" not in cmd and "--progress" not in cmd
    # A grid's own --test-threads is kept, not doubled.
    cell = grid.cells[1]
    cell.settings["train_args"] = ["--test-threads=2"]
    cmd = train_command(cell, files, "t", resume=False)
    assert "--test-threads" not in cmd and cmd[-1] == "--test-threads=2"
    cell.settings["train_args"] = []
    cmd = train_command(grid.cells[1], files, "t", resume=True, progress=True)
    assert cmd[-1] == "--resume"
    assert cmd[cmd.index("--progress") + 1] == files.progress


def test_progress_is_passed_only_to_a_trainer_whose_help_names_it(two_cells, monkeypatch):
    grid, out = two_cells
    monkeypatch.setenv("FAKE_TRAIN_OLD", "1")
    assert run_local(grid, out, FAKE_TRAIN, jobs=2, analyze_binary="unused", analyze=False) == 0
    for cell in grid.cells:
        files = CellFiles(out, cell)
        assert "--progress" not in read_json(files.spec)["command"]
        assert not os.path.exists(files.progress)
    monkeypatch.setenv("FAKE_TRAIN_OLD", "0")
    binaries._help_text.cache_clear()
    new_out = out + "-new"
    assert run_local(grid, new_out, FAKE_TRAIN, jobs=2, analyze_binary="unused",
                     analyze=False) == 0
    files = CellFiles(new_out, grid.cells[0])
    assert "--progress" in read_json(files.spec)["command"]
    assert open(files.progress).read().splitlines()[-1] == "update,5,,500"


def test_finished_cells_are_skipped_and_failures_reported_with_the_log(two_cells):
    grid, out = two_cells
    done = cell_files(out, grid.cells[0])
    write_json(done.done, {"seconds": 2.0})
    assert run_local(grid, out, "/bin/false", jobs=2, analyze_binary="unused",
                     analyze=False) == 1
    assert not os.path.exists(done.log)   # never started
    failed = CellFiles(out, grid.cells[1])
    assert json.load(open(failed.failed))["exit_status"] == 1
    assert not os.path.exists(failed.running)
    assert cell_state(out, grid.cells[1]) == "failed"
    assert "--method ppos" in open(failed.log).read()


def test_a_trainer_that_exits_0_without_a_bag_has_failed(two_cells):
    grid, out = two_cells
    assert run_local(grid, out, "/bin/true", jobs=2, analyze_binary="unused", analyze=False) == 1
    assert cell_state(out, grid.cells[0]) == "failed"
    assert "wrote no" in open(CellFiles(out, grid.cells[0]).log).read()


def started_until_checkpoint_300(out, cell, monkeypatch, seconds):
    """A first attempt of `cell` (the fake training's budget taking `seconds`), running, its
    checkpoint at step 300."""
    files = cell_files(out, cell)
    monkeypatch.setenv("FAKE_TRAIN_SECONDS", seconds)
    first = CellRun(out, cell, FAKE_TRAIN)
    assert first.begin() == "start"
    wait_for(lambda: (open(files.checkpoint).read() if os.path.isfile(files.checkpoint) else "")
             .startswith("fake-ckpt 300"), 30, "the checkpoint at 300", interval=0.01)
    return first


def test_a_resume_sets_the_bag_aside_and_joins_it_from_the_run_info(two_cells, monkeypatch):
    """Attempt 0 is stopped after step 300 with its checkpoint at 200 (as with checkpoints
    every few updates); attempt 1 resumes from 200: the joined bag has attempt 0's messages up
    to 200, attempt 1's after, one run_info. The resume point is attempt 1's run_info."""
    grid, out = two_cells
    cell = grid.cells[0]
    files = cell_files(out, cell)
    first = started_until_checkpoint_300(out, cell, monkeypatch, seconds="2.5")
    first.stop()
    wait_for(lambda: first.poll() is not None, 30, "the first attempt to stop")
    assert first.interrupted
    with open(files.checkpoint, "w") as f:
        f.write("fake-ckpt 200\n")
    monkeypatch.setenv("FAKE_TRAIN_SECONDS", "0.1")
    assert run_local(grid, out, FAKE_TRAIN, jobs=1, analyze_binary="unused", cells=[cell],
                     analyze=False) == 0
    assert os.path.isfile(os.path.join(files.parts, "attempt0.bag"))
    attempts = read_json(files.spec)["attempts"]
    assert [a["resume"] for a in attempts] == [False, True]
    infos, messages = read_bag(files.bag)
    assert infos == 1
    assert [s for _, s in messages] == [100, 200, 300, 400, 500]
    log = open(files.log).read()
    assert "attempt0.bag: 3 messages up to step 200" in log      # run_info, 100, 200


def test_an_attempt_killed_with_its_sweep_is_counted_to_its_last_write(two_cells, monkeypatch):
    """The sweep and its training SIGKILLed (a machine or session stopped): the attempt never
    recorded its end. The resume counts it up to the last write of its progress file or
    checkpoint, and the cell's seconds are both attempts'."""
    grid, out = two_cells
    cell = grid.cells[0]
    files = cell_files(out, cell)
    first = started_until_checkpoint_300(out, cell, monkeypatch, seconds="5")
    first.process.kill()  # no poll(): as if this sweep had died with it
    first.process.wait()
    first.lock.release()
    started = read_json(files.spec)["attempts"][0]["started"]
    assert "seconds" not in read_json(files.spec)["attempts"][0]
    os.utime(files.progress, (started + 40.0, started + 40.0))
    os.utime(files.checkpoint, (started + 42.5, started + 42.5))  # the last write
    if os.path.exists(files.bag + ".active"):
        os.utime(files.bag + ".active", (started + 10.0, started + 10.0))
    monkeypatch.setenv("FAKE_TRAIN_SECONDS", "0.1")
    assert run_local(grid, out, FAKE_TRAIN, jobs=1, analyze_binary="unused", cells=[cell],
                     analyze=False) == 0
    attempts = read_json(files.spec)["attempts"]
    assert [a["resume"] for a in attempts] == [False, True]
    assert attempts[0]["end_unrecorded"] is True
    assert attempts[0]["seconds"] == pytest.approx(42.5)
    assert "end_unrecorded" not in attempts[1]
    done = read_json(files.done)
    assert done["seconds"] == pytest.approx(42.5 + attempts[1]["seconds"])


def test_status_counts_and_time_left_from_the_finished_cells_rate(two_cells):
    grid, out = two_cells
    write_json(cell_files(out, grid.cells[0]).done, {"seconds": 30.0})
    counts, states, left = grid_progress(out, grid, parallel=1)
    assert counts["done"] == 1 and counts["pending"] == 1
    assert left == pytest.approx(30.0)     # the same budget at the same rate
    line = progress_line(counts, 2, left)
    assert "1/2 done" in line and "30s" in line


# ---------------------------------------------------------------------------------------------
# Signals
# ---------------------------------------------------------------------------------------------

def start_sweep(args, env, log_path):
    with open(log_path, "wb") as log:
        return subprocess.Popen(sweep_command(*args, train=FAKE_TRAIN), stdout=log,
                                stderr=subprocess.STDOUT, env=env)


def test_sigterm_stops_the_local_trainings_and_leaves_the_cells_to_resume(tmp_path):
    grid = write_grid(str(tmp_path), "name: slow\ntasks: [Ant]\nmethods: [ppo]\nseeds: 2\n"
                                     "budget: 100000\n")
    out = str(tmp_path / "out")
    files = [CellFiles(out, c) for c in grid.cells]
    sweep = start_sweep([str(tmp_path / "g.yaml"), "--out", out, "--jobs", "2", "--no-analyze"],
                        fake_env(seconds=100), str(tmp_path / "log"))
    wait_for(lambda: all(lock_held(f.lock) and os.path.isfile(f.checkpoint) for f in files),
             30, "both cells running with a checkpoint")
    sweep.terminate()
    assert sweep.wait(timeout=30) == 143
    output = open(str(tmp_path / "log")).read()
    assert "SIGTERM" in output
    for f in files:
        assert "fake_train: interrupted at" in open(f.log).read()
        assert not os.path.exists(f.running) and not os.path.exists(f.failed)
        assert read_json(f.spec)["attempts"][-1]["interrupted"] is True
    assert {cell_state(out, c) for c in grid.cells} == {"interrupted"}


def test_an_array_task_passes_sigterm_on_and_kills_a_deaf_training_after_its_grace(tmp_path):
    """Slurm's --signal=B:TERM@GRACE reaches the task (python); it passes the SIGTERM on,
    waits, and after the grace less a margin kills a training that did not stop."""
    grid = write_grid(str(tmp_path), "name: one\ntasks: [Ant]\nmethods: [ppo]\nbudget: 100000\n")
    out = str(tmp_path / "out")
    files = CellFiles(out, grid.cells[0])
    for deaf, grace in (("0", 120), ("1", 6)):
        task = start_sweep([str(tmp_path / "g.yaml"), "--out", out, "--cell", "0", "--grace",
                            str(grace)], fake_env(seconds=100, deaf=deaf), str(tmp_path / "log"))
        wait_for(lambda: os.path.isfile(files.running) and os.path.isfile(files.checkpoint),
                 30, "the cell running with a checkpoint")
        started = time.time()
        task.send_signal(signal.SIGTERM)
        assert task.wait(timeout=30) == 143
        waited = time.time() - started
        attempt = read_json(files.spec)["attempts"][-1]
        assert attempt["interrupted"] is True
        if deaf == "1":
            assert attempt["exit_status"] == -signal.SIGKILL
            assert 4.0 < waited < 9.0, waited    # grace 6 less a margin of 1.5
        else:
            assert attempt["exit_status"] == 143 and waited < 10
        assert "stopped, its checkpoint stays" in open(str(tmp_path / "log")).read()
        assert not lock_held(files.lock)
    # The next run of the task resumes and finishes the cell.
    result = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", out, "--cell", "0",
                                          train=FAKE_TRAIN), env=fake_env(seconds=1),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True, timeout=60)
    assert result.returncode == 0, result.stdout
    assert "resumed" in result.stdout
    assert cell_state(out, grid.cells[0]) == "done"


def test_a_requeued_task_waits_for_its_own_earlier_run_and_resumes(tmp_path, monkeypatch):
    """The cell's lock is still held, by the same Slurm job (its first run, stopping): the
    requeued task waits for it instead of leaving the cell as busy; another job's lock makes a
    duplicate task leave the cell (exit status 0)."""
    grid = write_grid(str(tmp_path), "name: rq\ntasks: [Ant]\nmethods: [ppo]\nbudget: 500\n")
    out = str(tmp_path / "out")
    prepare_out(grid, out)
    files = cell_files(out, grid.cells[0])
    with open(files.checkpoint, "w") as f:
        f.write("fake-ckpt 300\n")
    monkeypatch.setenv("FAKE_TRAIN_SECONDS", "0.1")
    write_json(files.running, {"host": "node7", "pid": 99, "slurm_job": "41"})
    monkeypatch.setenv("SLURM_JOB_ID", "42")
    holder = Holder(files.lock)
    try:
        assert run_one_cell(grid, out, 0, FAKE_TRAIN, grace=5) == 0
        assert cell_state(out, grid.cells[0]) == "running"      # left to job 41
        # Job 41 requeued: its first run lets go 1.5 s after the requeued task began to wait.
        monkeypatch.setenv("SLURM_JOB_ID", "41")
        threading.Timer(1.5, holder.release).start()
        assert run_one_cell(grid, out, 0, FAKE_TRAIN, grace=5) == 0
    finally:
        holder.release()
    attempts = read_json(files.spec)["attempts"]
    assert [a["resume"] for a in attempts] == [True]
    assert attempts[0]["slurm_job"] == "41"
    assert cell_state(out, grid.cells[0]) == "done"


# ---------------------------------------------------------------------------------------------
# Corrupt checkpoints
# ---------------------------------------------------------------------------------------------

def test_a_checkpoint_the_trainer_cannot_read_is_moved_aside_and_the_cell_starts_afresh(two_cells):
    grid, out = two_cells
    cell = grid.cells[0]
    files = cell_files(out, cell)
    with open(files.checkpoint, "w") as f:
        f.write("garbage\n")
    with open(files.checkpoint + ".corrupt-1", "w") as f:
        f.write("an earlier one\n")
    with open(files.bag + ".active", "w") as f:
        f.write("the cut bag of the attempt that wrote the garbage")
    assert run_local(grid, out, FAKE_TRAIN, jobs=1, analyze_binary="unused", cells=[cell],
                     analyze=False) == 0
    assert open(files.checkpoint + ".corrupt-2").read() == "garbage\n"
    assert open(files.checkpoint + ".corrupt-1").read() == "an earlier one\n"
    attempts = read_json(files.spec)["attempts"]
    assert [(a["resume"], a["exit_status"]) for a in attempts] == [(True, 3), (False, 0)]
    assert attempts[0]["checkpoint_quarantined"] == files.checkpoint + ".corrupt-2"
    log = open(files.log).read()
    assert "could not read the checkpoint (exit status 3): moved to" in log
    # The fresh run's bag alone: the earlier part is not joined.
    infos, messages = read_bag(files.bag)
    assert infos == 1 and [s for _, s in messages] == list(range(100, 501, 100))
    assert "joined" not in log
    assert cell_state(out, cell) == "done"


# ---------------------------------------------------------------------------------------------
# The archive
# ---------------------------------------------------------------------------------------------

def test_finished_cells_are_archived_and_an_archive_makes_them_done_on_an_empty_out(two_cells,
                                                                                  tmp_path,
                                                                                  monkeypatch):
    grid, out = two_cells
    archive_dir = str(tmp_path / "archive")
    log = str(tmp_path / "starts")
    monkeypatch.setenv("FAKE_TRAIN_LOG", log)
    assert run_local(grid, out, FAKE_TRAIN, jobs=2, analyze_binary="unused", analyze=False,
                     archive=Archive(archive_dir)) == 0
    assert len(open(log).readlines()) == 2
    sha = hashlib.sha256(open(FAKE_TRAIN, "rb").read()).hexdigest()
    for cell in grid.cells:
        entry = os.path.join(archive_dir, cell.name)
        with gzip.open(os.path.join(entry, "progress.csv.gz"), "rt") as f:
            assert f.read() == open(CellFiles(out, cell).progress).read()
        record = read_json(os.path.join(entry, "cell.json"))
        assert record["cell"] == cell.spec()
        assert len(record["source"]["commit"]) == 40 and record["source"]["dirty"] in (True, False)
        assert record["train_binary_sha256"] == sha
        assert record["attempts"] == 1 and record["seconds"] > 0
        assert record["host"] and record["cpu"] and record["finished"] > 0
    # Same bytes for the same progress: no time stamp in the gzip header.
    gz = open(os.path.join(archive_dir, grid.cells[0].name, "progress.csv.gz"), "rb").read()
    assert gz[4:8] == b"\0\0\0\0"

    empty = str(tmp_path / "elsewhere")
    result = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", empty, "--archive",
                                          archive_dir, "--no-analyze", train=FAKE_TRAIN),
                            env=fake_env(log=log), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    assert result.returncode == 0, result.stdout
    assert len(open(log).readlines()) == 2          # nothing trained again
    status = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", empty, "--archive",
                                          archive_dir, "--status"),
                            stdout=subprocess.PIPE, universal_newlines=True)
    assert status.returncode == 0, status.stdout
    assert "2/2 done (2 archived)" in status.stdout
    listing = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", empty, "--archive",
                                           archive_dir, "--list"),
                             stdout=subprocess.PIPE, universal_newlines=True).stdout
    assert "archived     Swimmer_ppo_s0" in listing


def test_an_archive_entry_of_another_cell_is_an_error_naming_both(two_cells, tmp_path):
    grid, out = two_cells
    archive = Archive(str(tmp_path / "archive"))
    os.makedirs(archive.entry(grid.cells[0]))
    other = dict(grid.cells[0].spec(), budget=999)
    write_json(os.path.join(archive.entry(grid.cells[0]), "cell.json"), {"cell": other})
    with pytest.raises(GridError) as e:
        cell_state(out, grid.cells[0], archive)
    text = str(e.value)
    assert os.path.join(archive.entry(grid.cells[0]), "cell.json") in text
    assert "Swimmer_ppo_s0" in text and "999" in text and "500" in text


def test_a_cell_done_before_the_archive_was_given_is_archived_without_training(two_cells,
                                                                               tmp_path,
                                                                               monkeypatch):
    grid, out = two_cells
    assert run_local(grid, out, FAKE_TRAIN, jobs=2, analyze_binary="unused", analyze=False) == 0
    log = str(tmp_path / "starts")
    monkeypatch.setenv("FAKE_TRAIN_LOG", log)
    archive = Archive(str(tmp_path / "archive"))
    assert run_local(grid, out, FAKE_TRAIN, jobs=2, analyze_binary="unused", analyze=False,
                     archive=archive) == 0
    assert not os.path.exists(log)
    assert all(archive.holds(c) for c in grid.cells)


def test_the_archive_needs_a_trainer_with_progress(two_cells, tmp_path):
    grid, out = two_cells
    result = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", out, "--archive",
                                          str(tmp_path / "a"), train=FAKE_TRAIN),
                            env=fake_env(old=1), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, universal_newlines=True)
    assert result.returncode == 2
    assert "has no --progress flag" in result.stdout and FAKE_TRAIN in result.stdout


def write_analyzer(path, reads_progress):
    """A fake ppos_analyze that records its arguments, one a line."""
    with open(path, "w") as f:
        f.write("#!/bin/sh\nif [ \"$1\" = --help ]; then echo 'Usage: BAG...%s'; exit 0; fi\n"
                "printf '%%s\\n' \"$@\" > \"$0.args\"\n" % (" or progress CSV" if reads_progress
                                                           else ""))
    os.chmod(path, 0o755)


def test_the_analysis_reads_bags_here_and_archived_progress_files_of_the_others(two_cells,
                                                                                tmp_path):
    grid, out = two_cells
    archive = Archive(str(tmp_path / "archive"))
    assert run_local(grid, out, FAKE_TRAIN, jobs=2, analyze_binary="unused", analyze=False,
                     archive=archive) == 0
    os.remove(CellFiles(out, grid.cells[1]).bag)        # that machine's bag is gone
    for reads, expected in ((True, 0), (False, 1)):
        analyzer = str(tmp_path / ("analyze_%s" % reads))
        write_analyzer(analyzer, reads)
        assert run_analysis(grid, out, analyzer, archive) == expected
        args = open(analyzer + ".args").read().splitlines()
        assert CellFiles(out, grid.cells[0]).bag in args
        progress = [a for a in args if a.endswith("/Swimmer_ppos_s0/progress.csv")]
        assert len(progress) == (1 if reads else 0)


# ---------------------------------------------------------------------------------------------
# Slurm scripts
# ---------------------------------------------------------------------------------------------

def test_one_array_task_per_cell_an_analysis_after_and_the_signal_and_requeue_lines(tmp_path):
    grid = write_grid(str(tmp_path), "name: arr\ntasks: [Ant]\nmethods: [ppo, ppos]\nseeds: 3\n"
                                     "threads: 2\n")
    out = str(tmp_path / "results")
    cells, analysis = sbatch_scripts(
        grid, out, os.path.join(out, "grid.yaml"), "/b/ppos_train", "/b/ppos_analyze",
        list(range(6)), partition="short", time_limit="01:00:00", max_parallel=4,
        extra=["--account=lab"], grace=300, requeue=True, archive_dir="/arch")
    lines = cells.splitlines()
    assert lines[0] == "#!/bin/bash"
    for expected in ('#SBATCH --array=0-5%4', '#SBATCH --cpus-per-task=2',
                     '#SBATCH --partition="short"', '#SBATCH --time="01:00:00"',
                     '#SBATCH "--account=lab"', '#SBATCH --output="%s/slurm/cell-%%a.out"' % out,
                     '#SBATCH --job-name=ppos_arr', '#SBATCH --signal=B:TERM@300',
                     '#SBATCH --requeue'):
        assert expected in lines
    run = lines[-1]
    assert run.startswith("exec /usr/bin/python3 -m ppos.sweep --cell \"$SLURM_ARRAY_TASK_ID\"")
    assert "--grace 300" in run and "--archive /arch" in run
    assert run.endswith(os.path.join(out, "grid.yaml"))
    assert "--analyze" in analysis and "--analyze-binary /b/ppos_analyze" in analysis
    assert "--archive /arch" in analysis
    cells, _ = sbatch_scripts(grid, out, "g", "t", "a", [1, 2, 5])
    assert "#SBATCH --array=1,2,5" in cells.splitlines()
    assert "#SBATCH --requeue" not in cells and "#SBATCH --signal=B:TERM@120" in cells


def test_odd_paths_and_options_are_quoted_and_line_breaks_refused(tmp_path):
    """The script is run with python3 replaced by printf: every argument arrives as given."""
    grid = write_grid(str(tmp_path), "name: q\ntasks: [Ant]\nmethods: [ppo]\n")
    out = str(tmp_path / "it's a \"dir\" #1 $HOME %a")
    train = str(tmp_path / "bin dir" / "ppos_train;rm -rf")
    cells, _ = sbatch_scripts(grid, out, os.path.join(out, "grid.yaml"), train, "a", [0],
                              partition="p q", extra=["--mem 4G", "--comment='a b'"])
    lines = cells.splitlines()
    assert "#SBATCH \"--mem\" \"4G\"" in lines and "#SBATCH \"--comment=a b\"" in lines
    assert any(l.startswith("#SBATCH --output=") and "%%a/slurm/cell-%a.out" in l
               for l in lines)
    os.makedirs(out)
    script = cells.replace("exec /usr/bin/python3", "exec printf '[%s]\\n'")
    result = subprocess.run(["bash", "-c", script], env=dict(os.environ, SLURM_ARRAY_TASK_ID="0"),
                            stdout=subprocess.PIPE, universal_newlines=True)
    args = [l[1:-1] for l in result.stdout.splitlines()]
    assert args == ["-m", "ppos.sweep", "--cell", "0", "--out", out, "--train-binary", train,
                    "--grace", "120", os.path.join(out, "grid.yaml")]
    for field, kwargs in (("--partition", {"partition": "p\n#SBATCH --uid=0"}),
                          ("--time", {"time_limit": "1:00\n"}),
                          ("--sbatch-option", {"extra": ["--x=1\n--y"]})):
        with pytest.raises(GridError, match=field + ".*line break"):
            sbatch_scripts(grid, out, "g", "t", "a", [0], **kwargs)
    with pytest.raises(GridError, match="--out.*line break"):
        sbatch_scripts(grid, str(tmp_path / "a\nb"), "g", "t", "a", [0])


def test_cell_mode_refuses_an_index_outside_the_grid(tmp_path):
    grid = write_grid(str(tmp_path), "tasks: [Ant]\nmethods: [ppo]\nseeds: 2\n")
    with pytest.raises(GridError, match="out of range"):
        run_one_cell(grid, str(tmp_path / "o"), 2, "/bin/false")
    assert main([str(tmp_path / "g.yaml"), "--out", str(tmp_path / "o"), "--cell", "5"]) == 2
