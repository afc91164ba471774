"""The sweep here with the real ppos_train and ppos_analyze: a sweep SIGKILLed with its
trainings and finished by a rerun; two sweeps on one results directory; a SIGTERM that leaves a
checkpoint to resume; a checkpoint ppos_train cannot read (exit status 3) moved aside; an
archive that makes the cells done in an empty results directory and is analysed."""

import json
import os
import signal
import subprocess
import time

import pytest

from ppos.sweep.binaries import analyzer_reads_progress, trainer_writes_progress
from ppos.sweep.cells import CellFiles, cell_state, lock_held, read_json
from ppos.sweep.grid import load_grid, preset_grid_path
from sweep_support import ANALYZE, TRAIN, check_each_cell_ran_once, check_whole_bag, \
    require_binaries, run_sweep, sweep_command, wait_for, write_grid

# The smoke grid with cells long enough (10 updates, about a second) to be caught running.
LONGER_SMOKE = """\
    name: smoke10
    tasks: [InvertedPendulum]
    methods: [ppo, ppos]
    seeds: [0, 1]
    budget: 20480
    num_envs: 8
    threads: 1
    epochs: 2
    test_episodes: 2
    checkpoint_every: 1
    """


@pytest.fixture(autouse=True)
def binaries_built():
    require_binaries()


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


def test_killed_sweep_is_finished_by_a_rerun_that_resumes_the_cut_cells(tmp_path):
    grid = write_grid(str(tmp_path), LONGER_SMOKE)
    grid_file = str(tmp_path / "g.yaml")
    out = str(tmp_path / "out")
    files = {c.name: CellFiles(out, c) for c in grid.cells}
    with open(str(tmp_path / "first.log"), "wb") as log:
        first = subprocess.Popen(sweep_command(grid_file, "--out", out, "--jobs", "2"),
                                 stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    # Kill once a cell has written a checkpoint and is still running.
    cut = wait_for(lambda: next((n for n, f in files.items() if os.path.isfile(f.checkpoint)
                                 and lock_held(f.lock) and not os.path.isfile(f.done)), None),
                   90, "a cell running with a checkpoint", interval=0.01)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    # No training outlives the sweep, and none keeps a lock.
    for name, f in files.items():
        running = read_json(f.running)
        if running:
            assert pid_gone(running["pid"], 10), "%s's ppos_train survived" % name
        wait_for(lambda: not lock_held(f.lock), 10, "%s's lock to go" % name)
    done_before = {n: os.path.getmtime(f.done) for n, f in files.items() if os.path.isfile(f.done)}
    interrupted = [n for n, f in files.items()
                   if not os.path.isfile(f.done) and os.path.isfile(f.checkpoint)]
    assert cut in interrupted
    assert len(done_before) < len(grid.cells)

    status = run_sweep(grid_file, "--out", out, "--status")
    assert status.returncode != 0
    assert "interrupted" in status.stdout

    second = run_sweep(grid_file, "--out", out, "--jobs", "2", timeout=110)
    assert second.returncode == 0, second.stdout
    for name in interrupted:
        assert "cell %s: resumed from its checkpoint" % name in second.stdout
        attempts = json.load(open(files[name].spec))["attempts"]
        assert attempts[-1]["resume"], name
        assert "--resume" in open(files[name].log).read()
        check_whole_bag(files[name].bag, grid.cells[0].budget, grid.settings["epochs"])
    for name, mtime in done_before.items():
        # Finished in the first run: not run again.
        assert os.path.getmtime(files[name].done) == mtime, name
        assert len(json.load(open(files[name].spec))["attempts"]) == 1, name
    for name, f in files.items():
        assert os.path.isfile(f.done), name
        assert os.path.getsize(f.bag) > 0, name
    table = open(os.path.join(out, "analysis", "table1.md")).read()
    assert "InvertedPendulum" in table and "n=2" in table
    status = run_sweep(grid_file, "--out", out, "--status")
    assert status.returncode == 0, status.stdout
    assert "4/4 done" in status.stdout


def test_two_sweeps_on_one_directory_run_every_cell_exactly_once(tmp_path):
    """Today each sweep builds its queue once and starts every cell it saw unfinished: both
    start cell 0 together, and a cell the other finished is started afresh (its bag deleted)."""
    grid = load_grid(preset_grid_path("smoke"))
    out = str(tmp_path / "out")
    logs = [str(tmp_path / ("sweep%d.log" % i)) for i in (1, 2)]
    sweeps = []
    for log in logs:
        with open(log, "wb") as f:
            sweeps.append(subprocess.Popen(
                sweep_command("--preset", "smoke", "--out", out, "--jobs", "1"),
                stdout=f, stderr=subprocess.STDOUT))
    for sweep, log in zip(sweeps, logs):
        assert sweep.wait(timeout=120) == 0, open(log).read()
    check_each_cell_ran_once(out, grid)
    assert "InvertedPendulum" in open(os.path.join(out, "analysis", "table1.md")).read()


def test_sigterm_during_a_cell_leaves_a_checkpoint_and_the_next_run_resumes(tmp_path):
    grid = write_grid(str(tmp_path), LONGER_SMOKE.replace("budget: 20480", "budget: 81920")
                      .replace("methods: [ppo, ppos]", "methods: [ppos]")
                      .replace("seeds: [0, 1]", "seeds: [0]"))
    grid_file = str(tmp_path / "g.yaml")
    out = str(tmp_path / "out")
    files = CellFiles(out, grid.cells[0])
    with open(str(tmp_path / "first.log"), "wb") as log:
        sweep = subprocess.Popen(sweep_command(grid_file, "--out", out, "--no-analyze"),
                                 stdout=log, stderr=subprocess.STDOUT)
    wait_for(lambda: os.path.isfile(files.checkpoint), 60, "the first checkpoint")
    sweep.send_signal(signal.SIGTERM)
    assert sweep.wait(timeout=60) == 143, open(str(tmp_path / "first.log")).read()
    assert cell_state(out, grid.cells[0]) == "interrupted"
    attempt = read_json(files.spec)["attempts"][-1]
    assert attempt["interrupted"] is True and attempt["exit_status"] == 143
    assert "interrupted (SIGTERM)" in open(files.log).read()
    second = run_sweep(grid_file, "--out", out, "--no-analyze", timeout=110)
    assert second.returncode == 0, second.stdout
    assert "resumed from its checkpoint" in second.stdout
    check_whole_bag(files.bag, grid.cells[0].budget, grid.settings["epochs"])


def test_a_corrupt_checkpoint_is_moved_aside_and_the_cell_trained_afresh(tmp_path):
    grid = write_grid(str(tmp_path), LONGER_SMOKE.replace("methods: [ppo, ppos]", "methods: [ppo]")
                      .replace("seeds: [0, 1]", "seeds: [0]"))
    out = str(tmp_path / "out")
    files = CellFiles(out, grid.cells[0])
    os.makedirs(files.dir)
    with open(files.checkpoint, "wb") as f:
        f.write(b"PPOSCKPT but cut short")
    result = run_sweep(str(tmp_path / "g.yaml"), "--out", out, "--no-analyze")
    assert result.returncode == 0, result.stdout
    assert "could not read the checkpoint (exit status 3)" in result.stdout
    assert open(files.checkpoint + ".corrupt-1", "rb").read() == b"PPOSCKPT but cut short"
    attempts = read_json(files.spec)["attempts"]
    assert [(a["resume"], a["exit_status"]) for a in attempts] == [(True, 3), (False, 0)]
    check_whole_bag(files.bag, grid.cells[0].budget, grid.settings["epochs"])


def test_an_archive_outlives_the_results_directory_and_is_analysed_like_the_bags(tmp_path):
    """The smoke grid with --archive, then a new, empty results directory with the same archive:
    nothing is trained again, --status says done, and --analyze reads the archived progress
    files (where ppos_analyze reads them; else it has no bag to analyse)."""
    archive = str(tmp_path / "archive")
    first = run_sweep("--preset", "smoke", "--out", str(tmp_path / "out1"), "--archive", archive)
    if not trainer_writes_progress(TRAIN):
        # A ppos_train from before --progress: refused, nothing archived.
        assert first.returncode == 2 and "has no --progress flag" in first.stdout, first.stdout
        assert not os.path.exists(archive)
        return
    assert first.returncode == 0, first.stdout
    again = str(tmp_path / "out2")
    rerun = run_sweep("--preset", "smoke", "--out", again, "--archive", archive, "--no-analyze")
    assert rerun.returncode == 0, rerun.stdout
    assert "4 already finished, 0 running elsewhere, 0 to run" in rerun.stdout
    assert not [d for d in os.listdir(again) if d.startswith("InvertedPendulum")]
    status = run_sweep("--preset", "smoke", "--out", again, "--archive", archive, "--status")
    assert status.returncode == 0 and "4/4 done (4 archived)" in status.stdout, status.stdout
    analysis = run_sweep("--preset", "smoke", "--out", again, "--archive", archive, "--analyze")
    if analyzer_reads_progress(ANALYZE):
        assert analysis.returncode == 0, analysis.stdout
        assert "0 bags, 4 archived progress files" in analysis.stdout
        row = [l for l in open(os.path.join(again, "analysis", "table1.md"))
               if l.startswith("| InvertedPendulum")]
        assert row and row == [l for l in open(str(tmp_path / "out1" / "analysis" / "table1.md"))
                               if l.startswith("| InvertedPendulum")]
    else:
        assert analysis.returncode == 1
        assert "4 cell(s) without a bag" in analysis.stdout
