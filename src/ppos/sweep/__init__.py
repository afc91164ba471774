"""ppos_sweep: a grid of ppos_train runs (tasks x methods x seeds x alphas x presets x configs),
on this machine or as a Slurm job array, resumable, analysed with ppos_analyze at the end.

    ppos_sweep --preset smoke                    # config/sweep/smoke.yaml, here, K cells at a time
    ppos_sweep GRID.yaml --out DIR --jobs 2      # a grid file of your own
    ppos_sweep GRID.yaml --slurm --partition P --time 02:00:00   # one array task per cell
    ppos_sweep GRID.yaml --status                # done/running/failed/pending and the time left
    ppos_sweep GRID.yaml --analyze               # ppos_analyze over every bag of the grid
    ppos_sweep GRID.yaml --cell I                # run cell I alone (what each array task runs)
    ppos_sweep GRID.yaml --archive DIR           # and keep each finished cell's products in DIR

Every cell is one ppos_train process with a directory of its own under the results directory
(default $ROS_HOME/ppos_sweep/<grid name>, ~/.ros without ROS_HOME): run.bag, run.ckpt,
progress.csv, log.txt, cell.json (what the cell is, the command, its attempts), lock, running.json
while it runs, done.json or failed.json when it ends. The process that runs a cell holds an
exclusive flock on its `lock` file from the decision to run until the training has exited (the
training inherits the descriptor), so two sweeps on one directory, a local sweep beside a Slurm
array or a resubmitted array never run a cell twice: whoever holds the lock runs it, the others
leave it. A finished cell is skipped; a cell cut short (the sweep killed, the node lost, a time
limit) resumes from its checkpoint with `ppos_train --resume`; a checkpoint ppos_train cannot read
(exit status 3) is moved aside and the cell starts again; a failed cell is reported with the end
of its log and the sweep goes on, with a non-zero exit status at the end. The progress, the state
of each cell and the time left are read from these files only, so `--status` works the same for
a local sweep and a Slurm one. Slurm does the scheduling on a cluster; this program only writes
and submits the sbatch script.

Modules: grid (grid files, cells, names), cells (a cell's files, state and lock), join (the
attempts' bags and progress files joined), run (local runs, one cell, signals), slurm (sbatch
scripts), archive (per-cell products kept outside the results directory), analysis
(ppos_analyze), binaries (finding ppos_train and ppos_analyze, what they support), progress
(status and the time left), cli (the command line).
"""
