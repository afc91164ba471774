"""--archive DIR: what each finished cell leaves outside the results directory, small enough to
commit to git, so that it outlives the machine (bags and out directories do not).

DIR/<cell>/progress.csv.gz is the cell's progress file (gzip without a time stamp or a name: the
same run gives the same bytes), DIR/<cell>/cell.json what the cell is and where it came from:
the cell's spec, the source commit, the sha256 of the ppos_train binary, the seconds over all
attempts, the attempts, the host, its CPU model, the finish time. cell.json is written last,
so an entry with one is whole. An entry with the cell's spec makes the cell done wherever the
sweep runs; an entry with another spec is an error, never overwritten.
"""

import functools
import gzip
import os
import shutil
import socket
import subprocess
import time

from ppos.sweep.binaries import sha256_of
from ppos.sweep.cells import read_json, write_json
from ppos.sweep.grid import GridError, source_root

PROGRESS = "progress.csv.gz"
RECORD = "cell.json"


@functools.lru_cache(maxsize=None)
def source_commit():
    """{"commit", "dirty"} of the package's source tree when it is a git checkout, else None."""
    root = source_root()
    try:
        head = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, universal_newlines=True, timeout=30)
        if head.returncode != 0:
            return None
        status = subprocess.run(["git", "-C", root, "status", "--porcelain",
                                 "--untracked-files=no"], stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, universal_newlines=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return {"commit": head.stdout.strip(),
            "dirty": status.returncode != 0 or bool(status.stdout.strip())}


@functools.lru_cache(maxsize=None)
def cpu_model():
    """The first 'model name' of /proc/cpuinfo, None where there is none."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, sep, value = line.partition(":")
                if sep and key.strip() == "model name":
                    return value.strip()
    except OSError:
        pass
    return None


def _file_identity(path):
    """A file the cell reads, as the archive compares it: by name and content, since the archive
    moves between machines where the same file has another absolute path."""
    return {"file": os.path.basename(path), "sha256": sha256_of(path)}


def portable_spec(cell):
    """The cell's spec with its config and task files named by content instead of path."""
    spec = cell.spec()
    if cell.config:
        spec["config"] = _file_identity(cell.config)
    if cell.task_is_file():
        spec["task"] = _file_identity(cell.task)
    return spec


class Archive:
    """The archive directory of --archive."""

    def __init__(self, directory):
        self.dir = os.path.abspath(directory)

    def entry(self, cell):
        return os.path.join(self.dir, cell.name)

    def holds(self, cell):
        """Whether the archive has this cell whole; an entry of another cell under its name is a
        GridError naming both."""
        record = read_json(os.path.join(self.entry(cell), RECORD))
        if record is None:
            return False
        spec = portable_spec(cell)
        if record.get("cell") != spec:
            raise GridError("%s holds another cell than %s of this grid: archived %s, the grid's "
                            "%s; use another --archive or remove the entry"
                            % (os.path.join(self.entry(cell), RECORD), cell.name,
                               record.get("cell"), spec))
        return os.path.isfile(os.path.join(self.entry(cell), PROGRESS))

    def store(self, cell, files):
        """The entry of a cell that has just finished (its done.json, cell.json and progress file
        in `files`); the entry's directory."""
        meta = read_json(files.spec) or {}
        attempts = meta.get("attempts", [])
        done = read_json(files.done) or {}
        last = attempts[-1] if attempts else {}
        entry = self.entry(cell)
        os.makedirs(entry, exist_ok=True)
        progress = os.path.join(entry, PROGRESS)
        tmp = progress + ".tmp.%d" % os.getpid()
        with open(files.progress, "rb") as src, open(tmp, "wb") as raw:
            with gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as gz:
                shutil.copyfileobj(src, gz)
        os.replace(tmp, progress)
        write_json(os.path.join(entry, RECORD), {
            "cell": portable_spec(cell),
            "source": last.get("source"),
            "train_binary_sha256": last.get("train_sha256"),
            "seconds": sum(a.get("seconds", 0.0) for a in attempts),
            "attempts": len(attempts),
            "host": last.get("host", socket.gethostname()),
            "cpu": cpu_model(),
            "finished": done.get("finished", time.time()),
            "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                          time.gmtime(done.get("finished", time.time()))),
        })
        return entry

    def seconds(self, cell):
        """The archived seconds of a cell, for the time estimate (None without an entry)."""
        record = read_json(os.path.join(self.entry(cell), RECORD)) or {}
        return record.get("seconds")

    def extract_progress(self, cell, directory):
        """The archived progress file of a cell decompressed into DIRECTORY/<cell>/progress.csv."""
        target_dir = os.path.join(directory, cell.name)
        os.makedirs(target_dir, exist_ok=True)
        target = os.path.join(target_dir, "progress.csv")
        with gzip.open(os.path.join(self.entry(cell), PROGRESS), "rb") as src, \
                open(target, "wb") as dst:
            shutil.copyfileobj(src, dst)
        return target

