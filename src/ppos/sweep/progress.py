"""The state of a grid read from its results directory: counts, the time left, --status, and
the progress shown while a local sweep runs (a tqdm bar on a terminal, else a line whenever
the counts change)."""

import os
import sys
import time

import yaml

from ppos.sweep.cells import CellFiles, STATES, cell_state, log_tail, read_json
from ppos.sweep.grid import source_root


def nominal_budget(cell):
    """Steps of a cell for the time estimate: its budget, else the total_steps of its config,
    its task file or its preset's task file or base file (the config's own budget), else 1."""
    if cell.budget is not None:
        return cell.budget
    preset_dir = os.path.join(source_root(), "config", "" if cell.preset == "default" else cell.preset)
    candidates = [cell.config] if cell.config else []
    candidates += [cell.task] if cell.task_is_file() else \
        [os.path.join(preset_dir, cell.task + ".yaml")]
    for path in candidates + [os.path.join(preset_dir, "base.yaml")]:
        try:
            with open(path) as f:
                value = (yaml.safe_load(f) or {}).get("total_steps")
        except (OSError, yaml.YAMLError, AttributeError):
            continue
        if isinstance(value, int) and value > 0:
            return value
    return 1


def finished_seconds(out, cell, state, archive):
    """Wall-clock seconds a finished cell took, over its attempts (0 when unknown)."""
    if state == "done":
        return (read_json(CellFiles(out, cell).done) or {}).get("seconds") or 0.0
    if state == "archived":
        return archive.seconds(cell) or 0.0
    return 0.0


def grid_progress(out, grid, parallel=None, archive=None):
    """Counts per state, the states by cell name, and the time left: each unfinished cell's
    budget at the rate (steps per second of wall-clock) measured on the finished cells of its
    task and preset (else on all finished cells), divided over the cells that run at once."""
    counts = dict.fromkeys(STATES, 0)
    states = {}
    rates = {}
    for cell in grid.cells:
        state = cell_state(out, cell, archive)
        states[cell.name] = state
        counts[state] += 1
        seconds = finished_seconds(out, cell, state, archive)
        if seconds > 0:
            for key in ((cell.task, cell.preset), None):
                steps, secs = rates.get(key, (0, 0.0))
                rates[key] = (steps + nominal_budget(cell), secs + seconds)
    left = None
    if rates:
        total = 0.0
        now = time.time()
        for cell in grid.cells:
            state = states[cell.name]
            if state in ("done", "archived", "failed"):
                continue
            steps, secs = rates.get((cell.task, cell.preset), rates[None])
            need = nominal_budget(cell) * secs / steps
            if state == "running":
                running = read_json(CellFiles(out, cell).running) or {}
                need = max(0.0, need - (now - running.get("started", now)))
            total += need
        lanes = parallel or max(1, counts["running"])
        left = total / lanes
    return counts, states, left


def format_duration(seconds):
    if seconds is None:
        return "unknown (no cell finished yet)"
    seconds = int(round(seconds))
    if seconds >= 3600:
        return "%dh%02dm" % (seconds // 3600, seconds % 3600 // 60)
    if seconds >= 60:
        return "%dm%02ds" % (seconds // 60, seconds % 60)
    return "%ds" % seconds


def progress_summary(counts, total, left):
    """D/T done (A of them archived), R running, F failed, G to go; time left X."""
    done = counts["done"] + counts["archived"]
    archived = " (%d archived)" % counts["archived"] if counts["archived"] else ""
    return "%d/%d done%s, %d running, %d failed, %d to go; time left %s" % (
        done, total, archived, counts["running"], counts["failed"],
        counts["pending"] + counts["interrupted"], format_duration(left))


def progress_line(counts, total, left, width=30):
    """The summary behind a bar of '#' for the cells done."""
    done = counts["done"] + counts["archived"]
    filled = int(width * done / total) if total else width
    return "[%s] %s" % ("#" * filled + "." * (width - filled),
                        progress_summary(counts, total, left))


class ProgressBar:
    """A tqdm bar on a terminal, else progress_line whenever the counts change; messages go
    above the bar."""

    def __init__(self, total, stream=None):
        self.stream = stream or sys.stderr
        self.total = total
        self.last = None
        self.bar = None
        if self.stream.isatty():
            try:
                import tqdm
            except ImportError:
                return
            # No monitor thread: the trainings are started with a preexec_fn, which is safe
            # only while this process has one thread.
            tqdm.tqdm.monitor_interval = 0
            # The summary says the counts and the time left (from the cells' rate per task,
            # which tqdm's own rate and ETA over cells of all tasks would contradict).
            self.bar = tqdm.tqdm(total=total, file=self.stream, dynamic_ncols=True, leave=False,
                                 bar_format="{percentage:3.0f}%|{bar:30}| {desc}")

    def show(self, line, counts):
        if self.bar is not None:
            self.bar.n = counts["done"] + counts["archived"]
            self.bar.set_description_str(line.split("] ", 1)[-1], refresh=False)
            self.bar.refresh()
        elif counts != self.last:
            self.stream.write(line + "\n")
            self.stream.flush()
        self.last = dict(counts)

    def message(self, text):
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            self.stream.write(text + "\n")
            self.stream.flush()
        self.last = None

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def print_status(grid, out, archive=None, stream=None):
    """--status: the counts, the cells not done or pending, the Slurm jobs, the analysis. Exit
    status 0 when every cell is done."""
    stream = stream or sys.stdout
    jobs = read_json(os.path.join(out, "slurm", "jobs.json"))
    counts, states, left = grid_progress(out, grid, archive=archive)
    stream.write("grid %s in %s: %s\n" % (grid.name, out,
                                          progress_line(counts, len(grid.cells), left)))
    for cell in grid.cells:
        state = states[cell.name]
        if state in ("failed", "running", "interrupted"):
            stream.write("  %-10s %s\n" % (state, cell.name))
            if state == "failed":
                tail = log_tail(CellFiles(out, cell).log, 5)
                stream.write("".join("             | %s\n" % l for l in tail.splitlines()))
    if counts["archived"]:
        stream.write("archive %s: %d cell(s) done there only (no done.json here)\n"
                     % (archive.dir, counts["archived"]))
    if jobs:
        stream.write("slurm: array job %s, analysis job %s (submitted %s)\n" % (
            jobs.get("array_job"), jobs.get("analysis_job"),
            time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(jobs.get("submitted", 0)))))
    if os.path.isfile(os.path.join(out, "analysis", "table1.md")):
        stream.write("analysis: %s\n" % os.path.join(out, "analysis", "table1.md"))
    return 0 if counts["done"] + counts["archived"] == len(grid.cells) else 1
