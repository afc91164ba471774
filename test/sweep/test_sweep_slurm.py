"""The sweep through a real Slurm: a private single-node cluster (slurm_cluster.py), configured
and started once for the module and stopped by its pid files whatever happens. The smoke grid as
a job array into a results directory whose path needs quoting; a local sweep beside an array and
a resubmission of it, every cell run once; an array task requeued (gracefully, and as after a
lost node) that resumes its cell. Without root or Slurm the tests fail and say why."""

import os
import signal
import subprocess
import time

import pytest

from ppos.sweep.cells import CellFiles, lock_held, read_json, write_json
from ppos.sweep.grid import load_grid, preset_grid_path
from slurm_cluster import SlurmCluster, missing_requirements
from sweep_support import FAKE_TRAIN, check_each_cell_ran_once, check_whole_bag, read_bag, \
    require_binaries, run_sweep, sweep_command, wait_for, write_grid


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    why = missing_requirements()
    if why:
        pytest.fail(why)
    require_binaries()
    cluster = SlurmCluster(str(tmp_path_factory.mktemp("cluster")))
    try:
        cluster.start()
        yield cluster
    finally:
        cluster.stop()


def wait_for_empty_queue(cluster, timeout, out=None):
    deadline = time.time() + timeout
    while cluster.queue() and time.time() < deadline:
        time.sleep(0.5)
    queue = cluster.queue()
    if queue:
        status = run_sweep("--preset", "smoke", "--out", out, "--status", env=cluster.env()) \
            if out else None
        pytest.fail("jobs still queued after %.0f s:\n%s\n%s\n%s" % (
            timeout, "\n".join(queue), status.stdout if status else "", cluster.logs()))


def test_smoke_grid_as_a_job_array_into_a_directory_whose_name_needs_quoting(cluster, tmp_path):
    grid = load_grid(preset_grid_path("smoke"))
    out = str(tmp_path / "shared" / "it's a \"#1\" %x dir" / "smoke")
    started = time.time()
    submit = run_sweep("--preset", "smoke", "--out", out, "--slurm", "--requeue",
                       env=cluster.env(), timeout=60)
    assert submit.returncode == 0, submit.stdout + cluster.logs()
    job = submit.stdout.strip().splitlines()[-1]
    assert job.isdigit(), submit.stdout
    script = open(os.path.join(out, "slurm", "cells.sbatch")).read()
    assert "#SBATCH --array=0-%d" % (len(grid.cells) - 1) in script
    assert "#SBATCH --signal=B:TERM@120" in script and "#SBATCH --requeue" in script
    # No accounting here (sacct has nothing): the queue and --status say when.
    wait_for_empty_queue(cluster, 110)
    print("smoke grid under Slurm: %.1f s from submission to the analysis" % (time.time() - started))
    status = run_sweep("--preset", "smoke", "--out", out, "--status", env=cluster.env())
    assert status.returncode == 0, status.stdout
    assert "%d/%d done" % (len(grid.cells), len(grid.cells)) in status.stdout
    assert "array job %s" % job in status.stdout
    for cell in grid.cells:
        f = CellFiles(out, cell)
        assert os.path.isfile(f.done), cell.name
        assert read_json(f.spec)["attempts"][-1]["slurm_job"] is not None, cell.name
        # The output files are where --output said, the path's quotes and '%' intact.
        assert os.path.isfile(os.path.join(out, "slurm", "cell-%d.out" % cell.index)), cell.name
        check_whole_bag(f.bag, cell.budget, grid.settings["epochs"])
    analysis_out = os.path.join(out, "slurm", "analysis.out")
    table = os.path.join(out, "analysis", "table1.md")
    assert os.path.isfile(table), open(analysis_out).read() if os.path.isfile(analysis_out) \
        else "no analysis output"
    assert "InvertedPendulum" in open(table).read()


def test_a_sweep_beside_an_array_and_its_resubmission_run_every_cell_once(cluster, tmp_path):
    """Today the local sweep's queue is built once and a cell the array finished meanwhile is
    started afresh; the resubmitted array's tasks run what the first array runs."""
    grid = load_grid(preset_grid_path("smoke"))
    out = str(tmp_path / "out")
    for _ in range(2):
        submit = run_sweep("--preset", "smoke", "--out", out, "--slurm", env=cluster.env(),
                           timeout=60)
        assert submit.returncode == 0, submit.stdout + cluster.logs()
    local = run_sweep("--preset", "smoke", "--out", out, "--jobs", "1", env=cluster.env(),
                      timeout=150)
    assert local.returncode == 0, local.stdout
    wait_for_empty_queue(cluster, 110, out)
    check_each_cell_ran_once(out, grid)
    outputs = "".join(open(os.path.join(out, "slurm", "cell-%d.out" % c.index)).read()
                      for c in grid.cells if os.path.isfile(os.path.join(out, "slurm",
                                                                         "cell-%d.out" % c.index)))
    # Every task of the second array (and those that came after the local sweep) left its cell.
    assert outputs.count("already finished") + outputs.count("left to it") >= len(grid.cells), \
        outputs
    assert "Traceback" not in outputs and "failed" not in outputs, outputs


def requeue(cluster, job):
    """scontrol requeue, then the begin time Slurm sets (two minutes on) moved to now."""
    subprocess.run(["scontrol", "requeue", job], env=cluster.env(), check=True)

    def pending_and_released():
        state = subprocess.run(["squeue", "-h", "-o", "%T", "-j", job], env=cluster.env(),
                               stdout=subprocess.PIPE, universal_newlines=True).stdout.strip()
        if state == "PENDING":
            subprocess.run(["scontrol", "update", "JobId=" + job, "StartTime=now"],
                           env=cluster.env(), stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        return state == "RUNNING"
    wait_for(pending_and_released, 60, "job %s to run again" % job, interval=0.5)


def test_a_requeued_array_task_resumes_its_cell(cluster, tmp_path):
    """Requeued twice: while it runs (Slurm's SIGTERM: the checkpoint is written, the task
    stops) and as after a lost node (the task and its training SIGKILLed, running.json naming
    the node it ran on). Each time the task, under the same SLURM_JOB_ID, resumes the cell;
    today's task took the second for a cell running elsewhere and exited."""
    grid = write_grid(str(tmp_path), "name: rq\ntasks: [Ant]\nmethods: [ppo]\nbudget: 3000\n")
    out = str(tmp_path / "out")
    files = CellFiles(out, grid.cells[0])
    env = dict(cluster.env(), FAKE_TRAIN_SECONDS="12")
    submit = subprocess.run(sweep_command(str(tmp_path / "g.yaml"), "--out", out, "--slurm",
                                          "--requeue", "--grace", "20", train=FAKE_TRAIN),
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True, timeout=60)
    assert submit.returncode == 0, submit.stdout + cluster.logs()

    def checkpoint_after(step):
        text = open(files.checkpoint).read() if os.path.isfile(files.checkpoint) else ""
        return text.startswith("fake-ckpt") and int(text.split()[1]) > step

    wait_for(lambda: checkpoint_after(0) and read_json(files.running), 60,
             "the cell running with a checkpoint", interval=0.1)
    job = read_json(files.running)["slurm_job"]
    requeue(cluster, job)
    wait_for(lambda: len((read_json(files.spec) or {}).get("attempts", [])) == 2, 30,
             "the second attempt")
    first = read_json(files.spec)["attempts"][0]
    assert first["interrupted"] is True and first["exit_status"] == 143

    # The node is lost: the task and its training die at once, running.json stays behind.
    step = int(open(files.checkpoint).read().split()[1])
    wait_for(lambda: checkpoint_after(step) and read_json(files.running), 30,
             "a checkpoint of the resumed attempt", interval=0.1)
    record = read_json(files.running)
    os.kill(record["sweep_pid"], signal.SIGKILL)
    wait_for(lambda: not lock_held(files.lock), 30, "the lock to go with the killed task")
    write_json(files.running, dict(record, host="node-that-died"))
    requeue(cluster, job)
    wait_for_empty_queue(cluster, 90)
    attempts = read_json(files.spec)["attempts"]
    assert [a["resume"] for a in attempts] == [False, True, True], attempts
    assert {a["slurm_job"] for a in attempts} == {job}
    assert attempts[-1]["exit_status"] == 0
    assert os.path.isfile(files.done)
    output = open(os.path.join(out, "slurm", "cell-0.out")).read()
    assert output.count("resumed") == 2 and "running in another process" not in output, output
    infos, messages = read_bag(files.bag)
    steps = [s for _, s in messages]
    assert infos == 1 and steps == sorted(set(steps)) and steps[-1] == 3000, steps
