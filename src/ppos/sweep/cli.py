"""The command line of ppos_sweep (scripts/ppos_sweep, `python3 -m ppos.sweep`)."""

import argparse
import os
import sys

import ppos.sweep
from ppos.sweep.analysis import run_analysis
from ppos.sweep.archive import Archive
from ppos.sweep.binaries import resolve, trainer_writes_progress
from ppos.sweep.cells import cell_state
from ppos.sweep.grid import GridError, load_grid, ordered_cells, parse_only, parse_order, \
    prepare_out, preset_grid_path, selected_cells
from ppos.sweep.progress import print_status
from ppos.sweep.run import DEFAULT_GRACE, StopSignals, default_jobs, run_local, run_one_cell
from ppos.sweep.slurm import submit_slurm


def default_out(grid):
    """$ROS_HOME/ppos_sweep/<grid>, ~/.ros/ppos_sweep/<grid> without ROS_HOME (ROS's own rule
    for where a node writes)."""
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(ros_home, "ppos_sweep", grid.name)


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="ppos_sweep", description=ppos.sweep.__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Presets: config/sweep/{paper,recommended,alpha,smoke}.yaml. docs/sweeps.md.")
    p.add_argument("grid", nargs="?", help="grid YAML file (or --preset NAME)")
    p.add_argument("--preset", help="a grid of config/sweep: paper, recommended, alpha, smoke")
    p.add_argument("--out", help="results directory (default $ROS_HOME/ppos_sweep/GRID_NAME, "
                                 "~/.ros without ROS_HOME)")
    p.add_argument("--jobs", type=int, help="cells at a time here (default: cores / threads per cell)")
    p.add_argument("--train-binary", help="ppos_train executable (default: the package's)")
    p.add_argument("--analyze-binary", help="ppos_analyze executable (default: the package's)")
    p.add_argument("--no-analyze", action="store_true", help="skip the analysis at the end")
    p.add_argument("--archive", metavar="DIR",
                   help="keep each finished cell's progress file (gzipped) and what it is in "
                        "DIR/<cell>/, to commit to git; a cell archived there counts as done "
                        "(needs a ppos_train with --progress)")
    p.add_argument("--grace", type=int, default=DEFAULT_GRACE, metavar="SECONDS",
                   help="from the SIGTERM to a training until its SIGKILL; with --slurm also how "
                        "long before the time limit the task is warned (--signal=B:TERM@SECONDS; "
                        "default %(default)s)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--slurm", action="store_true", help="submit the grid as a Slurm job array")
    mode.add_argument("--status", action="store_true", help="progress read from the results directory")
    mode.add_argument("--analyze", action="store_true", help="only the analysis of the cells there")
    mode.add_argument("--cell", type=int, metavar="INDEX", help="run cell INDEX alone (array tasks)")
    mode.add_argument("--list", action="store_true", help="print the cells and their state")
    p.add_argument("--only", action="append", default=[], metavar="FIELD=VALUES",
                   help="run (or submit) only the cells whose FIELD (task, method, seed, alpha, "
                        "preset) is one of the comma-separated VALUES (seeds also A-B); "
                        "repeatable, every one must match. Status and analysis cover the grid")
    p.add_argument("--order", metavar="FIELD[,FIELD...]",
                   help="start the cells sorted by these fields in turn (task, method, seed, "
                        "alpha, preset; each field's values in the order the grid lists them), "
                        "not in the grid's order: `--order seed` takes every task and method to "
                        "a seed before the next seed. Local runs only (a Slurm array starts its "
                        "tasks by index)")
    p.add_argument("--partition", help="--slurm: the partition")
    p.add_argument("--time", dest="time_limit", help="--slurm: time limit per cell (sbatch --time)")
    p.add_argument("--max-parallel", type=int, help="--slurm: array tasks at once (--array=...%%N)")
    p.add_argument("--requeue", action="store_true",
                   help="--slurm: tasks may be requeued (#SBATCH --requeue: after a preemption or "
                        "a node failure Slurm runs the task again, and it resumes its cell)")
    p.add_argument("--sbatch-option", action="append", default=[], metavar="OPT",
                   help="--slurm: another #SBATCH line, e.g. --sbatch-option=--account=X")
    args = p.parse_args(argv)
    if (args.grid is None) == (args.preset is None):
        p.error("give a grid file or --preset NAME (one of them)")
    if args.jobs is not None and args.jobs <= 0:
        p.error("--jobs must be positive")
    if args.max_parallel is not None and args.max_parallel <= 0:
        p.error("--max-parallel must be positive")
    if args.order is not None and (args.slurm or args.cell is not None):
        p.error("--order orders a local run's cells; a Slurm array starts its tasks by index")
    if not 1 <= args.grace <= 65535:
        p.error("--grace must be 1..65535 seconds (sbatch --signal's range)")
    return args


def main(argv=None):
    """ppos_sweep's exit status: 0 when everything asked for is done, 1 when a cell failed or
    is unfinished, 2 on a bad grid or command line, 128 + the signal when stopped."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    stop = StopSignals().install()
    try:
        grid = load_grid(args.grid or preset_grid_path(args.preset))
        out = os.path.abspath(os.path.expanduser(args.out or default_out(grid)))
        binary = resolve(args.train_binary, "ppos_train")
        analyze_binary = resolve(args.analyze_binary, "ppos_analyze")
        archive = Archive(args.archive) if args.archive else None
        if args.status:
            return print_status(grid, out, archive)
        if args.list:
            for cell in grid.cells:
                print("%4d %-12s %s" % (cell.index, cell_state(out, cell, archive), cell.name))
            return 0
        cells = selected_cells(grid, parse_only(args.only))
        if args.order is not None:
            cells = ordered_cells(cells, parse_order(args.order))
        stored_grid = prepare_out(grid, out)
        if args.analyze:
            return run_analysis(grid, out, analyze_binary, archive)
        if archive is not None and not trainer_writes_progress(binary):
            # An archive entry without the progress file would count the cell as done while
            # holding nothing to analyse.
            raise GridError("--archive %s: %s has no --progress flag (its --help does not name "
                            "it), so its cells would leave nothing to archive"
                            % (archive.dir, binary))
        if args.cell is not None:
            return run_one_cell(grid, out, args.cell, binary, archive, args.grace, stop)
        if args.slurm:
            return submit_slurm(grid, out, stored_grid, binary, analyze_binary, args.partition,
                                args.time_limit, args.max_parallel, args.sbatch_option, cells,
                                args.grace, args.requeue, archive)
        return run_local(grid, out, binary, args.jobs or default_jobs(grid), analyze_binary,
                         analyze=not args.no_analyze, cells=cells, archive=archive,
                         grace=args.grace, stop=stop)
    except GridError as e:
        print("ppos_sweep: %s" % e, file=sys.stderr)
        return 2
