"""A cell's directory: its files, its state, and the lock that makes one process its runner.

The lock is an flock(2) on CELL/lock. The process that runs the cell takes it exclusively before
it decides anything (skip, resume or start) and keeps it until the training has exited and the
markers are written; the training inherits the descriptor, so a ppos_train orphaned by a killed
sweep (for the moment until its parent-death SIGKILL lands) still holds it. "Running" means
"its lock is held": a prober takes LOCK_SH|LOCK_NB and lets go at once, which never disturbs
the runner, and a runner that meets a prober retries for a moment. running.json is information
for people (host, pid, Slurm job), never a decision.

On NFS, Linux emulates flock with POSIX record locks, which cross nodes but are not inherited by
a child and are dropped when the process closes any descriptor of the file: so this process
never probes a lock it holds itself (HELD below), and there the parent-death SIGKILL alone
stops an orphaned training.
"""

import fcntl
import json
import os
import time

from ppos.sweep.grid import GridError

LOG_TAIL_LINES = 25
# How long a runner retries LOCK_EX against probers (each holds LOCK_SH for microseconds).
LOCK_RETRY_SECONDS = 1.0
# States, in the order --status and the progress line count them.
STATES = ("done", "archived", "running", "failed", "interrupted", "pending")
FINISHED = ("done", "archived")


class CellFiles:
    """The paths of a cell's directory under the results directory."""

    def __init__(self, out, cell):
        self.dir = os.path.join(out, cell.name)
        self.bag = os.path.join(self.dir, "run.bag")
        self.checkpoint = os.path.join(self.dir, "run.ckpt")
        self.progress = os.path.join(self.dir, "progress.csv")
        self.log = os.path.join(self.dir, "log.txt")
        self.spec = os.path.join(self.dir, "cell.json")
        self.lock = os.path.join(self.dir, "lock")
        self.running = os.path.join(self.dir, "running.json")
        self.done = os.path.join(self.dir, "done.json")
        self.failed = os.path.join(self.dir, "failed.json")
        self.parts = os.path.join(self.dir, "parts")

    def bag_written(self):
        """run.bag, else the run.bag.active of a cut run (ppos_analyze reads both), else None."""
        for path in (self.bag, self.bag + ".active"):
            if os.path.isfile(path):
                return path
        return None


def read_json(path):
    """The JSON value of a file, None when it is missing or unreadable."""
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_json(path, value):
    """Written to a temporary file and renamed: a reader never sees half a file."""
    tmp = path + ".tmp.%d" % os.getpid()
    with open(tmp, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def remove(path):
    try:
        os.remove(path)
    except FileNotFoundError:
        pass


def log_tail(path, lines=LOG_TAIL_LINES):
    """The last `lines` lines of a log, "(no log)" when there is none."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 16384))
            text = f.read().decode("utf-8", "replace")
    except OSError:
        return "(no log)"
    return "\n".join(text.splitlines()[-lines:])


# ---------------------------------------------------------------------------------------------
# The lock
# ---------------------------------------------------------------------------------------------

# The locks this process holds, by path: never probed (see the module's docstring).
HELD = {}


class CellLock:
    """The exclusive lock of one cell directory, held by its runner."""

    def __init__(self, path):
        self.path = path
        self.fd = None

    def acquire(self, wait=LOCK_RETRY_SECONDS):
        """True when this process now holds the lock; False when another one kept it for `wait`
        seconds. The file is created if need be and never removed: a process that opened a
        removed lock file would lock a file nobody else sees."""
        if self.fd is not None:
            return True
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        deadline = time.monotonic() + wait
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    os.close(fd)
                    return False
                time.sleep(0.02)
            except OSError as e:
                os.close(fd)
                raise GridError("cannot lock %s: %s" % (self.path, e.strerror))
        self.fd = fd
        HELD[self.path] = self
        return True

    def release(self):
        """Closing the descriptor lets go of the lock (once the training, which shares it, has
        exited too)."""
        if self.fd is None:
            return
        HELD.pop(self.path, None)
        os.close(self.fd)
        self.fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()


def lock_held(path):
    """Whether some process holds the cell's lock (this one included), without disturbing it."""
    if path in HELD:
        return True
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except FileNotFoundError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    except OSError as e:
        raise GridError("cannot probe the lock %s: %s" % (path, e.strerror))
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------------------------
# State
# ---------------------------------------------------------------------------------------------

def check_directory(files, cell):
    """A directory that holds another cell (the grid changed under the same name) is not
    overwritten."""
    stored = read_json(files.spec)
    if stored is not None and stored.get("cell") != cell.spec():
        raise GridError("%s holds another cell than %s (cell.json differs: the grid changed); "
                        "use another --out or remove the directory" % (files.dir, cell.name))


def cell_state(out, cell, archive=None):
    """done, archived (done only in the archive), running (its lock is held), failed,
    interrupted (cut short, with a checkpoint to resume) or pending."""
    files = CellFiles(out, cell)
    if os.path.isfile(files.done):
        return "done"
    if archive is not None and archive.holds(cell):
        return "archived"
    if lock_held(files.lock):
        return "running"
    if os.path.isfile(files.failed):
        return "failed"
    if os.path.isfile(files.checkpoint):
        return "interrupted"
    return "pending"


def decision(files, cell, archive=None):
    """What running a cell means now: skip (done, here or in the archive), resume (a checkpoint
    of an earlier attempt is there) or start (from nothing). Decided under the cell's lock by
    its runner; without it (next_action) it is only a forecast."""
    if os.path.isfile(files.done) or (archive is not None and archive.holds(cell)):
        return "skip"
    if os.path.isfile(files.checkpoint):
        return "resume"
    return "start"


def next_action(out, cell, archive=None):
    """skip, busy (another process holds its lock), resume or start, seen from outside the
    lock: what --slurm submits and what the queue expects."""
    files = CellFiles(out, cell)
    action = decision(files, cell, archive)
    if action != "skip" and lock_held(files.lock):
        return "busy"
    return action
