"""--analyze: ppos_analyze over the grid's records into OUT/analysis. Per cell its bag in the
results directory when there is one, else its archived progress file (decompressed into a
temporary directory) when ppos_analyze reads progress files."""

import os
import subprocess
import sys
import tempfile

from ppos.sweep.binaries import analyzer_reads_progress
from ppos.sweep.cells import CellFiles, CellLock, log_tail

# How long an analysis waits for another one of the same results directory.
ANALYSIS_LOCK_WAIT = 3600


def grid_inputs(out, grid, archive=None, extract_dir=None):
    """The inputs of the analysis: each cell's bag (a cut one counts: ppos_analyze reads
    BAG.active), else, with `extract_dir`, its archived progress extracted there; and the names
    of the cells with neither."""
    inputs, missing = [], []
    for cell in grid.cells:
        bag = CellFiles(out, cell).bag_written()
        if bag is not None:
            inputs.append(bag)
        elif extract_dir is not None and archive is not None and archive.holds(cell):
            inputs.append(archive.extract_progress(cell, extract_dir))
        else:
            missing.append(cell.name)
    return inputs, missing


def run_analysis(grid, out, analyze_binary, archive=None):
    """ppos_analyze over every cell of the grid into OUT/analysis; exit status 0 when every
    cell was analysed."""
    with tempfile.TemporaryDirectory(prefix="ppos_sweep_progress.") as extracted:
        reads_progress = archive is not None and analyzer_reads_progress(analyze_binary)
        inputs, missing = grid_inputs(out, grid, archive, extracted if reads_progress else None)
        if missing:
            print("ppos_sweep: %d cell(s) without a bag%s, left out of the analysis: %s"
                  % (len(missing), " or an archived progress file" if reads_progress else "",
                     ", ".join(missing)), file=sys.stderr)
        if not inputs:
            print("ppos_sweep: nothing to analyse in %s" % out, file=sys.stderr)
            return 1
        analysis = os.path.join(out, "analysis")
        log_path = os.path.join(out, "analysis.log")
        cmd = [analyze_binary, "--out", analysis] + inputs
        archived = sum(1 for i in inputs if i.startswith(extracted))
        print("ppos_sweep: analysing %d cells (%d bags, %d archived progress files) into %s"
              % (len(inputs), len(inputs) - archived, archived, analysis), flush=True)
        # Two sweeps that end together (or a sweep and the Slurm analysis job) take turns.
        with CellLock(os.path.join(out, "analysis.lock")) as lock:
            if not lock.acquire(wait=ANALYSIS_LOCK_WAIT):
                print("ppos_sweep: another analysis of %s has held %s for %d s"
                      % (out, lock.path, ANALYSIS_LOCK_WAIT), file=sys.stderr)
                return 1
            try:
                with open(log_path, "wb") as log:
                    rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
            except OSError as e:
                print("ppos_sweep: cannot run %s: %s" % (analyze_binary, e.strerror),
                      file=sys.stderr)
                return 1
    print(log_tail(log_path, 60))
    if rc != 0:
        print("ppos_sweep: ppos_analyze exited %d (log: %s)" % (rc, log_path), file=sys.stderr)
        return 1
    return 0 if not missing else 1
