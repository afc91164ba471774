"""What the sweep's tests share: the paths of the binaries under test (PPOS_BIN_DIR, given by
CMakeLists.txt), the fake trainer, grids written by a test, and ppos_sweep run as a process."""

import os
import subprocess
import textwrap
import time

import pytest

from ppos.sweep.grid import load_grid

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.environ.get("PPOS_SWEEP", os.path.join(ROOT, "scripts", "ppos_sweep"))
BIN_DIR = os.environ.get("PPOS_BIN_DIR", os.path.join(ROOT, "devel", "lib", "ppos"))
TRAIN = os.path.join(BIN_DIR, "ppos_train")
ANALYZE = os.path.join(BIN_DIR, "ppos_analyze")
FAKE_TRAIN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fake_train.py")


def require_binaries():
    """Fails the test (never skips it) when the real binaries are not built."""
    for path in (TRAIN, ANALYZE):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            pytest.fail("%s is missing: build the package (scripts/build.sh) first" % path)


def write_grid(directory, text, name="g.yaml"):
    """A grid file of the test's; its loaded Grid."""
    path = os.path.join(directory, name)
    with open(path, "w") as f:
        f.write(textwrap.dedent(text))
    return load_grid(path)


def sweep_command(*args, train=TRAIN, analyze=ANALYZE):
    return ["/usr/bin/python3", SWEEP, "--train-binary", train, "--analyze-binary", analyze] \
        + list(args)


def run_sweep(*args, env=None, timeout=120, train=TRAIN):
    return subprocess.run(sweep_command(*args, train=train), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True, env=env,
                          timeout=timeout)


def fake_env(**values):
    """The environment with FAKE_TRAIN_* settings (see fake_train.py)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.update({"FAKE_TRAIN_" + k.upper(): str(v) for k, v in values.items()})
    return env


def wait_for(predicate, timeout, what, interval=0.02):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    pytest.fail("timed out after %.0f s waiting for %s" % (timeout, what))


def read_bag(path):
    """(run_info count, [(topic suffix, env_steps)]) of a bag, in order."""
    import rosbag
    infos, messages = 0, []
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages():
            if topic.endswith("/run_info"):
                infos += 1
            else:
                messages.append((topic.rsplit("/", 1)[-1], getattr(msg, "env_steps", None)))
    return infos, messages


def check_whole_bag(path, budget, epochs):
    """A cell's bag holds its run once, in order (a resumed cell's joined bag too): one run_info,
    each update once, the last at the budget, each evaluation once, the last the last epoch."""
    import rosbag
    updates, evaluations, infos = [], [], 0
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages():
            if topic == "/ppos_trainer/updates":
                updates.append((msg.update, msg.env_steps))
            elif topic == "/ppos_trainer/evaluations":
                evaluations.append(msg.epoch)
            elif topic == "/ppos_trainer/run_info":
                infos += 1
    assert infos == 1, path
    numbers = [u for u, _ in updates]
    assert numbers == sorted(set(numbers)), path
    assert [s for _, s in updates] == sorted(s for _, s in updates), path
    assert updates[-1][1] == budget, path
    assert evaluations == sorted(set(evaluations)) and evaluations[-1] == epochs, path


def check_each_cell_ran_once(out, grid):
    """Every cell of the grid was trained by one attempt, whose log is the only one in its
    log.txt, and its bag holds its whole run."""
    from ppos.sweep.cells import CellFiles, read_json
    for cell in grid.cells:
        files = CellFiles(out, cell)
        attempts = read_json(files.spec)["attempts"]
        assert len(attempts) == 1, (cell.name, attempts)
        assert open(files.log).read().count("=== ppos_sweep") == 1, cell.name
        check_whole_bag(files.bag, cell.budget, grid.settings["epochs"])
