"""`python3 -m ppos.sweep`: what the Slurm array tasks run (no script path to find on the node)."""

import sys

from ppos.sweep.cli import main

sys.exit(main())
