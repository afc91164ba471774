"""--slurm: the array script (one task per unfinished cell, each running `--cell I`) and the
analysis script after it, written to OUT/slurm/ and submitted with sbatch.

Every value that reaches a script is quoted for whoever reads it: the #SBATCH lines by
sbatch's own parser (quotes and backslashes as in a shell, '#' starting a comment, no way to
write a newline), the commands by bash (shlex.quote), and '%' in file names doubled (Slurm
expands %a, %j ...)."""

import os
import shlex
import subprocess
import time

import ppos.sweep
from ppos.sweep.cells import next_action, write_json
from ppos.sweep.grid import GridError

PYTHON = "/usr/bin/python3"   # Debian's, with the ROS modules (rosbag) that pyenv's lack


def sbatch_quoted(value, field):
    """`value` in double quotes for an #SBATCH line, '\\' and '"' escaped; a GridError naming
    `field` for a value with a newline or a NUL, which no #SBATCH line can hold."""
    text = str(value)
    if any(c in text for c in "\n\r\0"):
        raise GridError("%s %r holds a line break or a NUL: it cannot go into an #SBATCH line"
                        % (field, text))
    return '"%s"' % text.replace("\\", "\\\\").replace('"', '\\"')


def sbatch_line(option, value, field):
    return "#SBATCH %s=%s" % (option, sbatch_quoted(value, field))


def extra_lines(options):
    """--sbatch-option values as #SBATCH lines: each split as a shell would ("--mem 4G" is two
    words, "--comment='a b'" one), every word quoted."""
    lines = []
    for option in options:
        sbatch_quoted(option, "--sbatch-option")   # refuses line breaks before the split
        try:
            words = shlex.split(option)
        except ValueError as e:
            raise GridError("--sbatch-option %r: %s" % (option, e))
        if not words or not words[0].startswith("-"):
            raise GridError("--sbatch-option %r: expected an sbatch option such as --account=X"
                            % option)
        lines.append("#SBATCH " + " ".join(sbatch_quoted(w, "--sbatch-option") for w in words))
    return lines


def slurm_file_name(path):
    """A path for --output: Slurm reads '%' as the start of a pattern."""
    return path.replace("%", "%%")


def array_spec(indices, max_parallel=None):
    """--array's value: a range when the indices are one, else a list; %N for max_parallel."""
    array = ",".join(str(i) for i in indices)
    if indices == list(range(indices[0], indices[-1] + 1)):
        array = "%d-%d" % (indices[0], indices[-1]) if len(indices) > 1 else str(indices[0])
    if max_parallel:
        array += "%%%d" % max_parallel
    return array


def python_command(args, before=""):
    """The lines that run ppos.sweep on a node, from the same package as this process: `before`
    as it is (shell syntax), then `args` quoted for bash."""
    package_parent = os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(ppos.sweep.__file__))))
    words = ["exec", PYTHON, "-m", "ppos.sweep"] + ([before] if before else []) \
        + [shlex.quote(a) for a in args]
    return ["export PYTHONPATH=%s${PYTHONPATH:+:$PYTHONPATH}" % shlex.quote(package_parent),
            " ".join(words)]


def sbatch_scripts(grid, out, grid_file, binary, analyze_binary, indices, partition=None,
                   time_limit=None, max_parallel=None, extra=(), grace=120, requeue=False,
                   archive_dir=None):
    """The array script (one task per cell index) and the analysis script, as text."""
    slurm_dir = os.path.join(out, "slurm")
    common = []
    if partition:
        common.append(sbatch_line("--partition", partition, "--partition"))
    common += extra_lines(extra)
    archive_args = ["--archive", archive_dir] if archive_dir else []
    cell_script = "\n".join([
        "#!/bin/bash",
        "# ppos_sweep grid %s: one array task per cell (%d cells of %d)."
        % (grid.name, len(indices), len(grid.cells)),
        "#SBATCH --job-name=ppos_%s" % grid.name,
        "#SBATCH --array=%s" % array_spec(indices, max_parallel),
        "#SBATCH --ntasks=1",
        "#SBATCH --cpus-per-task=%d" % grid.settings["threads"],
        sbatch_line("--output", slurm_file_name(slurm_dir) + "/cell-%a.out", "--out"),
        # A requeued or resubmitted task adds to its cell's output instead of replacing it.
        "#SBATCH --open-mode=append",
        # SIGTERM to the task (python, exec'd below) GRACE seconds before the time limit: it
        # passes it on to ppos_train, which writes its checkpoint; the cell resumes later.
        "#SBATCH --signal=B:TERM@%d" % grace,
    ] + (["#SBATCH --requeue"] if requeue else [])
      + ([sbatch_line("--time", time_limit, "--time")] if time_limit else []) + common + [
        "cd -- %s || exit 1" % shlex.quote(out),
    ] + python_command(["--out", out, "--train-binary", binary, "--grace", str(grace)]
                       + archive_args + [grid_file], before='--cell "$SLURM_ARRAY_TASK_ID"')
      + [""])
    analysis_script = "\n".join([
        "#!/bin/bash",
        "# ppos_sweep grid %s: ppos_analyze over every cell, once the array has ended." % grid.name,
        "#SBATCH --job-name=ppos_%s_analysis" % grid.name,
        "#SBATCH --ntasks=1",
        "#SBATCH --cpus-per-task=1",
        sbatch_line("--output", slurm_file_name(os.path.join(slurm_dir, "analysis.out")), "--out"),
    ] + common + [
        "cd -- %s || exit 1" % shlex.quote(out),
    ] + python_command(["--analyze", "--out", out, "--analyze-binary", analyze_binary]
                       + archive_args + [grid_file]) + [""])
    return cell_script, analysis_script


def sbatch(args):
    """sbatch --parsable: the job id (the part before ';cluster')."""
    try:
        result = subprocess.run(["sbatch", "--parsable"] + args, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, universal_newlines=True)
    except OSError as e:
        raise GridError("cannot run sbatch (%s): is Slurm's client (slurm-client) installed?"
                        % e.strerror)
    if result.returncode != 0:
        raise GridError("sbatch %s failed (exit status %d): %s"
                        % (" ".join(args), result.returncode, result.stderr.strip()))
    return result.stdout.strip().split(";")[0]


def submit_slurm(grid, out, grid_file, binary, analyze_binary, partition, time_limit,
                 max_parallel, extra, cells=None, grace=120, requeue=False, archive=None):
    """Submits the cells of `cells` (default: the grid's) that are neither finished nor locked
    by a running process. A cell whose earlier array task is still pending is submitted again:
    whichever task comes second finds it done or locked and leaves it."""
    cells = grid.cells if cells is None else cells
    indices = [c.index for c in cells if next_action(out, c, archive) in ("start", "resume")]
    slurm_dir = os.path.join(out, "slurm")
    os.makedirs(slurm_dir, exist_ok=True)
    if not indices:
        print("ppos_sweep: every cell of %s is finished or running; nothing to submit" % grid.name)
        return 0
    cell_script, analysis_script = sbatch_scripts(
        grid, out, grid_file, binary, analyze_binary, indices, partition, time_limit,
        max_parallel, extra, grace, requeue, archive.dir if archive else None)
    cell_path = os.path.join(slurm_dir, "cells.sbatch")
    analysis_path = os.path.join(slurm_dir, "analysis.sbatch")
    for path, text in ((cell_path, cell_script), (analysis_path, analysis_script)):
        with open(path, "w") as f:
            f.write(text)
    array_job = sbatch([cell_path])
    analysis_job = sbatch(["--dependency=afterany:%s" % array_job, analysis_path])
    write_json(os.path.join(slurm_dir, "jobs.json"),
               {"array_job": array_job, "analysis_job": analysis_job, "cells": indices,
                "submitted": time.time()})
    print("ppos_sweep: submitted array job %s (%d cells) and analysis job %s; "
          "`ppos_sweep %s --out %s --status` shows the progress"
          % (array_job, len(indices), analysis_job, shlex.quote(grid_file), shlex.quote(out)))
    print(array_job)
    return 0
