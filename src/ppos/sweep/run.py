"""Running cells: one attempt's process and markers (CellRun), a grid here K cells at a time
(run_local), one cell as a Slurm array task runs it (run_one_cell), and SIGINT/SIGTERM as a
request to stop that is passed on to the trainings."""

import ctypes
import os
import shlex
import signal
import socket
import subprocess
import time

from ppos.sweep.analysis import run_analysis
from ppos.sweep.archive import source_commit
from ppos.sweep.binaries import sha256_of, trainer_writes_progress
from ppos.sweep.cells import (
    CellFiles, CellLock, LOCK_RETRY_SECONDS, cell_state, check_directory, decision, lock_held,
    log_tail, next_action, read_json, remove, write_json)
from ppos.sweep.grid import GridError
from ppos.sweep.join import join_resumed, set_aside
from ppos.sweep.progress import ProgressBar, grid_progress, progress_line

# ppos_train's exit status when the checkpoint given to --resume cannot be read (corrupt,
# truncated, another task's): the checkpoint is moved aside and the cell starts again.
CHECKPOINT_UNREADABLE = 3
# Seconds from the SIGTERM to a training until its SIGKILL. Slurm's KillWait (30 s by default)
# is the time from the time limit's SIGTERM to its SIGKILL; --grace is also what the array
# script asks with --signal=B:TERM@GRACE, so that the warning comes that long before the limit.
DEFAULT_GRACE = 120
# What is kept of the grace for the markers after the training's SIGKILL.
GRACE_MARGIN = 10
# A training stopped by SIGINT or SIGTERM: ppos_train's exit statuses after them (its checkpoint
# written), or killed by one before its handlers were in place.
STOPPED_BY_SIGNAL = (128 + signal.SIGINT, 128 + signal.SIGTERM, -signal.SIGINT, -signal.SIGTERM)


def kill_wait(grace):
    """How long a stopped training gets before its SIGKILL: the grace less a margin for
    writing the markers (a quarter of a short grace)."""
    return max(0.0, grace - min(GRACE_MARGIN, grace / 4.0))


class StopSignals:
    """SIGINT and SIGTERM as a request to stop: the first one is recorded and the run loops pass
    it on to the trainings (a handler that raised could fire between a Popen and its
    bookkeeping); later ones change nothing (Slurm's time limit sends its own SIGTERM after the
    --signal warning)."""

    def __init__(self):
        self.signum = None

    def install(self):
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self._record)
        return self

    def _record(self, signum, frame):
        if self.signum is None:
            self.signum = signum

    @property
    def name(self):
        return signal.Signals(self.signum).name if self.signum else None

    def exit_status(self):
        """128 + the signal, as ppos_train's (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum


def train_command(cell, files, binary, resume, progress=False):
    """The ppos_train command line of a cell; `progress`: the binary takes --progress."""
    cmd = [binary, "--task", cell.task, "--method", cell.method, "--seed", str(cell.seed),
           "--preset", cell.preset, "--alpha", cell.alpha,
           "--bag", files.bag, "--checkpoint", files.checkpoint]
    if progress:
        cmd += ["--progress", files.progress]
    if cell.config:
        cmd += ["--config", cell.config]
    if cell.budget is not None:
        cmd += ["--total-steps", str(cell.budget)]
    flags = {"threads": "--threads", "num_envs": "--num-envs", "epochs": "--epochs",
             "test_episodes": "--test-episodes", "checkpoint_every": "--checkpoint-every"}
    for key, flag in flags.items():
        if cell.settings.get(key) is not None:
            cmd += [flag, str(cell.settings[key])]
    train_args = list(cell.settings.get("train_args", []))
    if cell.settings.get("threads") is not None and not any(
            a.split("=")[0] == "--test-threads" for a in train_args):
        # The test episodes on as many threads as the rest: cells run side by side, one per
        # core, and a second test thread's pool worker would spin on the other cell's core
        # (two HalfCheetah cells at once: 62 s a pair with 2 test threads, 26 s with 1). The
        # count changes no number (EnvPool's results do not depend on it).
        cmd += ["--test-threads", str(cell.settings["threads"])]
    cmd += train_args
    if resume:
        cmd.append("--resume")
    return cmd


def die_with_parent():
    """In the child before exec: SIGKILL it when the sweep dies, so that a killed sweep leaves
    no training running on its own (Linux prctl PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def quarantine(path):
    """Moves a file aside as PATH.corrupt-N (the first free N); the new path."""
    n = 1
    while os.path.exists("%s.corrupt-%d" % (path, n)):
        n += 1
    target = "%s.corrupt-%d" % (path, n)
    os.replace(path, target)
    return target


def unrecorded_end(files, attempt):
    """The seconds of an attempt that died with its sweep (SIGKILL, a machine or a session
    stopped) and so never recorded its end: up to the last write of the cell's files by its
    training (progress rows, checkpoint, bag), at most an update short of its death. The
    work after its checkpoint is done again by the next attempt, which counts it there."""
    writes = [os.path.getmtime(path) for path in
              (files.progress, files.checkpoint, files.bag + ".active")
              if os.path.isfile(path)]
    started = attempt.get("started")
    if started is None or not writes:
        return {"seconds": 0.0, "end_unrecorded": True}
    return {"seconds": max(0.0, max(writes) - started), "end_unrecorded": True}


class CellRun:
    """A cell run by this process: its lock, its attempts' processes, and how it ended.

    begin() takes the lock and decides; poll() is None while the training runs, then its exit
    status, once the markers are written and the lock let go."""

    def __init__(self, out, cell, binary, archive=None, grace=DEFAULT_GRACE,
                 lock_wait=LOCK_RETRY_SECONDS):
        self.cell = cell
        self.files = CellFiles(out, cell)
        self.binary = binary
        self.archive = archive
        self.grace = grace
        self.lock_wait = lock_wait
        self.lock = CellLock(self.files.lock)
        self.process = None
        self.started = None
        self.resumed = False
        self.returncode = None
        self.stopping = None        # monotonic time of the SIGKILL once stop() was called
        self.interrupted = False
        self.problem = None         # why a skipped cell still makes the sweep fail
        self.notes = []             # what happened besides the exit status, for the sweep's output

    # -- taking the cell ----------------------------------------------------------------------

    def begin(self):
        """Takes the cell's lock and decides under it: "busy" (another process holds the lock),
        "skip" (done, the lock let go again), or "start" / "resume" (the training runs)."""
        os.makedirs(self.files.dir, exist_ok=True)
        if not self.lock.acquire(self.lock_wait):
            return "busy"
        try:
            check_directory(self.files, self.cell)
            action = decision(self.files, self.cell, self.archive)
            if action == "skip":
                self._archive_finished()
                self.lock.release()
                return action
            self._start(action == "resume")
        except BaseException:
            self.lock.release()
            raise
        return action

    def _archive_finished(self):
        """A cell finished before --archive was given (or whose archiving failed) is archived
        now, from its directory."""
        if self.archive is None or not os.path.isfile(self.files.done) \
                or self.archive.holds(self.cell):
            return
        if not os.path.isfile(self.files.progress):
            self.problem = ("cell %s is done but has no %s to archive (trained by a ppos_train "
                            "without --progress); remove its done.json to train it again"
                            % (self.cell.name, self.files.progress))
            return
        self.notes.append("cell %s: archived into %s" % (
            self.cell.name, self.archive.store(self.cell, self.files)))

    def _start(self, resume):
        self.resumed = resume
        meta = read_json(self.files.spec) or {}
        attempts = meta.get("attempts", [])
        if resume and attempts and "seconds" not in attempts[-1]:
            attempts[-1].update(unrecorded_end(self.files, attempts[-1]))
        if resume:
            # ppos_train writes a new bag from the checkpoint on: the interrupted attempt's
            # goes to parts/, to be joined when the cell is done. The progress file stays: a
            # resumed ppos_train keeps its rows up to the checkpoint and appends.
            set_aside(self.files, max(len(attempts) - 1, 0))
        else:
            # Nothing to continue from: an earlier attempt's records would mix two runs.
            for path in (self.files.bag, self.files.bag + ".active", self.files.progress):
                remove(path)
        remove(self.files.failed)
        cmd = train_command(self.cell, self.files, self.binary, resume,
                            progress=trainer_writes_progress(self.binary))
        self.started = time.time()
        attempts.append({"started": self.started, "resume": resume,
                         "host": socket.gethostname(),
                         "slurm_job": os.environ.get("SLURM_JOB_ID"),
                         "train_sha256": sha256_of(self.binary), "source": source_commit()})
        write_json(self.files.spec, {"cell": self.cell.spec(), "command": cmd,
                                     "attempts": attempts})
        with open(self.files.log, "ab") as log:
            log.write(("\n=== ppos_sweep %s %s: %s\n" % (
                time.strftime("%Y-%m-%d %H:%M:%S"), "resume" if resume else "start",
                " ".join(shlex.quote(c) for c in cmd))).encode())
            log.flush()
            try:
                # The lock's descriptor goes to the training: the cell stays locked as long as
                # the training lives, even when this process is gone first.
                self.process = subprocess.Popen(
                    cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                    cwd=self.files.dir, preexec_fn=die_with_parent, pass_fds=(self.lock.fd,))
            except OSError as e:
                log.write(("ppos_sweep: cannot start %s: %s\n" % (cmd[0], e.strerror)).encode())
                self.process = None
        if self.process is None:
            self._ended(127)
            return
        write_json(self.files.running, {
            "host": socket.gethostname(), "pid": self.process.pid, "sweep_pid": os.getpid(),
            "started": self.started, "slurm_job": os.environ.get("SLURM_JOB_ID")})

    # -- while it runs ------------------------------------------------------------------------

    def poll(self):
        """None while the cell runs, else its exit status (markers written, lock let go)."""
        if self.process is None:
            return self.returncode
        rc = self.process.poll()
        if rc is None:
            if self.stopping is not None and time.monotonic() >= self.stopping:
                self.process.kill()
            return None
        return self._ended(rc)

    def stop(self):
        """SIGTERM to the training (ppos_train writes its checkpoint and closes its bag), its
        SIGKILL after kill_wait(grace); the cell is left to resume, neither done nor failed."""
        if self.process is None or self.stopping is not None:
            return
        self.stopping = time.monotonic() + kill_wait(self.grace)
        self.process.terminate()

    def log(self, text):
        with open(self.files.log, "a") as log:
            log.write("ppos_sweep: %s\n" % text)

    def _update_attempt(self, **values):
        meta = read_json(self.files.spec) or {}
        if meta.get("attempts"):
            meta["attempts"][-1].update(values)
            write_json(self.files.spec, meta)
        return meta

    def _ended(self, rc):
        self.process = None
        seconds = time.time() - self.started
        # Stopped by SIGINT or SIGTERM, whoever sent it (Slurm signals the training itself too,
        # maybe before this process hears of it): interrupted, to resume, not failed.
        if rc != 0 and (self.stopping is not None or rc in STOPPED_BY_SIGNAL):
            self.interrupted = True
            self._update_attempt(seconds=seconds, exit_status=rc, interrupted=True)
            self.log("stopped (exit status %d); the checkpoint stays for a resume" % rc)
            return self._release(rc)
        if rc == CHECKPOINT_UNREADABLE and self.resumed and self.stopping is None:
            moved = quarantine(self.files.checkpoint)
            self._update_attempt(seconds=seconds, exit_status=rc, checkpoint_quarantined=moved)
            note = ("ppos_train could not read the checkpoint (exit status %d): moved to %s; the "
                    "cell starts afresh" % (rc, moved))
            self.log(note)
            self.notes.append("cell %s: %s" % (self.cell.name, note))
            self._start(resume=False)
            return None if self.process is not None else self.returncode
        meta = self._update_attempt(seconds=seconds, exit_status=rc)
        return self._release(self._finish(rc, meta.get("attempts", []), seconds))

    def _release(self, rc):
        self.returncode = rc
        remove(self.files.running)
        self.lock.release()
        return rc

    def _finish(self, rc, attempts, seconds):
        """done.json (the bags joined, the archive entry written) or failed.json."""
        if rc == 0 and not os.path.isfile(self.files.bag):
            rc = 1
            self.log("ppos_train exited 0 but wrote no %s" % self.files.bag)
        if rc == 0 and attempts and attempts[-1].get("resume"):
            try:
                self.log(join_resumed(self.files, attempts))
            except Exception as e:  # rosbag's errors have no common base class
                rc = 1
                self.log("cannot join the records of the attempts in %s: %s" % (self.files.parts, e))
        if rc != 0:
            write_json(self.files.failed, {"exit_status": rc, "seconds": seconds,
                                           "finished": time.time()})
            return rc
        write_json(self.files.done, {"seconds": sum(a.get("seconds", 0.0) for a in attempts),
                                     "last_attempt_seconds": seconds, "attempts": len(attempts),
                                     "budget": self.cell.budget, "finished": time.time()})
        if self.archive is not None:
            try:
                self.log("archived into %s" % self.archive.store(self.cell, self.files))
            except (OSError, GridError) as e:
                # done.json stays: the next run archives the cell without training it again.
                self.log("cannot archive into %s: %s" % (self.archive.entry(self.cell), e))
                return 1
        return 0

    def failure_report(self):
        return "cell %s failed (exit status %s); end of %s:\n%s" % (
            self.cell.name, self.returncode, self.files.log, log_tail(self.files.log))


def wait_for_runs(runs, stop, on_end=None, interval=0.2):
    """Polls `runs` until each has ended, passing a stop request on to them; on_end(run, rc) for
    each as it ends."""
    while runs:
        if stop.signum is not None:
            for run in runs:
                run.stop()
        for run in list(runs):
            rc = run.poll()
            if rc is not None:
                runs.remove(run)
                if on_end:
                    on_end(run, rc)
        if runs:
            time.sleep(interval)


# ---------------------------------------------------------------------------------------------
# A grid here, one cell for Slurm
# ---------------------------------------------------------------------------------------------

def default_jobs(grid):
    return max(1, (os.cpu_count() or 1) // max(1, grid.settings["threads"]))


def run_local(grid, out, binary, jobs, analyze_binary, analyze=True, cells=None, archive=None,
              grace=DEFAULT_GRACE, stop=None):
    """Runs every unfinished cell of `cells` (default: the whole grid), `jobs` at a time. A cell
    that another process runs is waited for, and taken over if that process lets it go
    unfinished. Exit status 0 when every one of them is done and the analysis succeeded; 128 +
    the signal after a stop request."""
    cells = grid.cells if cells is None else cells
    stop = stop or StopSignals()
    bar = ProgressBar(len(grid.cells))
    queue, elsewhere = [], []

    def leave_to_other_process(cell):
        bar.message("cell %s is running in another process: left to it, and waited for"
                    % cell.name)
        elsewhere.append(cell)

    for cell in cells:
        action = next_action(out, cell, archive)
        if action == "busy":
            leave_to_other_process(cell)
        elif action != "skip" or (archive is not None and cell_state(out, cell) == "done"
                                  and not archive.holds(cell)):
            # A cell done before --archive was given goes through the queue to be archived.
            queue.append(cell)
    bar.message("ppos_sweep %s: %d cells%s, %d already finished, %d running elsewhere, %d to run, "
                "%d at a time, results in %s" % (
                    grid.name, len(cells), "" if len(cells) == len(grid.cells)
                    else " selected of %d" % len(grid.cells),
                    len(cells) - len(queue) - len(elsewhere), len(elsewhere), len(queue), jobs, out))
    running, failures = [], []

    def ended(run, rc):
        running.remove(run)
        if rc != 0 and not run.interrupted:
            failures.append(run.cell.name)
            bar.message(run.failure_report())
        for note in run.notes:
            bar.message(note)

    while (queue or running or elsewhere) and stop.signum is None:
        # A cell another process ran comes back to the queue once its lock is free: done by
        # then (skipped), or left unfinished (resumed here).
        for cell in list(elsewhere):
            if not lock_held(CellFiles(out, cell).lock):
                elsewhere.remove(cell)
                queue.insert(0, cell)
        while queue and len(running) < jobs and stop.signum is None:
            cell = queue.pop(0)
            run = CellRun(out, cell, binary, archive, grace)
            try:
                action = run.begin()
            except (GridError, OSError) as e:
                failures.append(cell.name)
                bar.message("ppos_sweep: cell %s: %s" % (cell.name, e))
                continue
            if action == "busy":
                leave_to_other_process(cell)
            elif action == "skip":
                if run.problem:
                    failures.append(cell.name)
                    bar.message("ppos_sweep: " + run.problem)
                for note in run.notes:
                    bar.message(note)
            else:
                if action == "resume":
                    bar.message("cell %s: resumed from its checkpoint" % cell.name)
                running.append(run)
        for run in list(running):
            rc = run.poll()
            if rc is not None:
                ended(run, rc)
        counts, _, left = grid_progress(out, grid, parallel=jobs, archive=archive)
        bar.show(progress_line(counts, len(grid.cells), left), counts)
        if running or elsewhere:
            time.sleep(0.5)
    if stop.signum is not None:
        bar.message("ppos_sweep: %s: stopping %d training(s); their checkpoints stay, run the same "
                    "command again to resume" % (stop.name, len(running)))
        wait_for_runs(list(running), stop, ended)
        bar.close()
        return stop.exit_status()
    counts, _, _ = grid_progress(out, grid, parallel=jobs, archive=archive)
    to_go = counts["pending"] + counts["interrupted"] + counts["running"]
    bar.message(progress_line(counts, len(grid.cells), 0.0 if to_go == 0 else None))
    bar.close()
    status = 0
    if failures:
        bar.message("ppos_sweep: %d cell(s) failed: %s" % (len(failures), ", ".join(failures)))
        status = 1
    else:
        unfinished = [c.name for c in cells
                      if next_action(out, c, archive) != "skip"]
        if unfinished:
            bar.message("ppos_sweep: %d cell(s) not finished: %s"
                        % (len(unfinished), ", ".join(unfinished)))
            status = 1
    if analyze:
        status = run_analysis(grid, out, analyze_binary, archive) or status
    return status


def lock_wait_for_task(files, grace):
    """How long an array task waits for its cell's lock: a moment, unless the holder is this
    same Slurm job (a requeued task whose first run is still stopping: Slurm starts it again
    with the same SLURM_JOB_ID), which is given its grace to let go."""
    job = os.environ.get("SLURM_JOB_ID")
    record = read_json(files.running) or {}
    if job and record.get("slurm_job") == job:
        return grace + GRACE_MARGIN
    return LOCK_RETRY_SECONDS


def run_one_cell(grid, out, index, binary, archive=None, grace=DEFAULT_GRACE, stop=None):
    """--cell I: what one Slurm array task runs. Exit status that of the cell; 0 when it is done
    already or another process runs it (a duplicate task of a resubmitted array); 128 + the
    signal when stopped (Slurm's --signal before the time limit, scancel, a requeue)."""
    if not 0 <= index < len(grid.cells):
        raise GridError("cell index %d out of range: the grid has %d cells (0..%d)"
                        % (index, len(grid.cells), len(grid.cells) - 1))
    stop = stop or StopSignals()
    cell = grid.cells[index]
    files = CellFiles(out, cell)
    run = CellRun(out, cell, binary, archive, grace, lock_wait_for_task(files, grace))
    action = run.begin()
    if action == "skip":
        for note in run.notes:
            print(note, flush=True)
        if run.problem:
            print("ppos_sweep: " + run.problem, flush=True)
            return 1
        print("cell %d %s: already finished" % (index, cell.name), flush=True)
        return 0
    if action == "busy":
        holder = read_json(files.running) or {}
        print("cell %d %s: running in another process (host %s, pid %s, Slurm job %s): left to it"
              % (index, cell.name, holder.get("host"), holder.get("pid"), holder.get("slurm_job")),
              flush=True)
        return 0
    print("cell %d %s: %s" % (index, cell.name, "resumed" if run.resumed else "started"),
          flush=True)
    rc = None

    def ended(_, status):
        nonlocal rc
        rc = status

    wait_for_runs([run], stop, ended)
    for note in run.notes:
        print(note, flush=True)
    if run.interrupted:
        print("cell %d %s: %s: stopped, its checkpoint stays for a resume"
              % (index, cell.name, stop.name or "a signal"), flush=True)
        return stop.exit_status() if stop.signum else rc
    if rc != 0:
        print(run.failure_report(), flush=True)
    else:
        print("cell %d %s: done" % (index, cell.name), flush=True)
    return rc
