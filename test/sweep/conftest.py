"""pytest setup of the sweep's tests: this tree's src/ first on sys.path, so that `ppos.sweep`
is the code under test even where a devel space on PYTHONPATH provides another `ppos`."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "src"))
