"""ppos_train and ppos_analyze: where they are, what they support, what they are (a hash)."""

import functools
import hashlib
import os
import shutil
import subprocess
import sys

from ppos.sweep.grid import source_root


def find_binary(name):
    """A ppos executable: next to the running script (devel or install lib/ppos, where catkin
    puts both), in $PPOS_BUILD_DIR or the source tree's devel/ (scripts/paths.sh), on CMAKE_PREFIX_PATH, then PATH."""
    dirs = [os.path.dirname(os.path.abspath(sys.argv[0])),
            os.path.dirname(os.path.realpath(sys.argv[0]))]
    build = os.environ.get("PPOS_BUILD_DIR")
    if build:
        dirs.append(os.path.join(build, "devel", "lib", "ppos"))
    dirs.append(os.path.join(source_root(), "devel", "lib", "ppos"))  # scripts/build.sh's
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            dirs.append(os.path.join(prefix, "lib", "ppos"))
    for d in dirs:
        path = os.path.join(d, name)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    return shutil.which(name) or name


def resolve(given, name):
    """--train-binary / --analyze-binary as given (a path made absolute, a bare name left to
    PATH), else the package's."""
    if not given:
        return find_binary(name)
    return os.path.abspath(given) if os.sep in given else given


def _identity(path):
    """What a cached answer about a binary is keyed by: a rebuilt binary is asked again."""
    try:
        st = os.stat(path)
        return path, st.st_mtime_ns, st.st_size
    except OSError:
        return path, None, None


@functools.lru_cache(maxsize=None)
def _help_text(identity):
    try:
        result = subprocess.run([identity[0], "--help"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                universal_newlines=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return result.stdout


def trainer_writes_progress(path):
    """Whether ppos_train takes --progress FILE (its --help names the flag): binaries from
    before the flag get no --progress, and --archive refuses them."""
    return "--progress" in _help_text(_identity(path))


def analyzer_reads_progress(path):
    """Whether ppos_analyze takes progress CSV files besides bags (its --help says so)."""
    return "progress" in _help_text(_identity(path))


@functools.lru_cache(maxsize=None)
def _sha256(identity):
    digest = hashlib.sha256()
    try:
        with open(identity[0], "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return None
    return digest.hexdigest()


def sha256_of(path):
    """The sha256 of a file as hex (None when it cannot be read); a bare name is looked up on
    PATH first."""
    found = path if os.sep in path else (shutil.which(path) or path)
    return _sha256(_identity(found))
