"""What the sweep's tests share: the ppos_sweep module (a script without .py, loaded from its
file) and the paths of the binaries under test, given by CMakeLists.txt in the environment."""

import importlib.machinery
import importlib.util
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SWEEP = os.environ.get("PPOS_SWEEP", os.path.join(ROOT, "scripts", "ppos_sweep"))
BIN_DIR = os.environ.get("PPOS_BIN_DIR", os.path.join(ROOT, "build", "devel", "lib", "ppos"))
TRAIN = os.path.join(BIN_DIR, "ppos_train")
ANALYZE = os.path.join(BIN_DIR, "ppos_analyze")


def load_sweep():
    loader = importlib.machinery.SourceFileLoader("ppos_sweep", SWEEP)
    spec = importlib.util.spec_from_loader("ppos_sweep", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def missing_binaries():
    """Why the end-to-end tests cannot run the real binaries, or None."""
    for path in (TRAIN, ANALYZE):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            return "%s is missing: build the package (cmake --build build) first" % path
    return None


def sweep_command(*args):
    return ["/usr/bin/python3", SWEEP, "--train-binary", TRAIN, "--analyze-binary", ANALYZE] + list(args)


def run_sweep(*args, env=None, timeout=300):
    return subprocess.run(sweep_command(*args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, env=env, timeout=timeout)
