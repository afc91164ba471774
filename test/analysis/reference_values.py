#!/usr/bin/python3
"""Reference values of the analysis tests, computed independently of ppos with SciPy.

Run: /usr/bin/python3 test/analysis/reference_values.py [SECTION...]
(python3-scipy, python3-numpy). Each test that uses a value names its section; the values are
pasted there as this script prints them.
"""
import sys

import numpy as np
from scipy import stats


def t_tails():
    print("sf(12, 3) =", repr(stats.t.sf(12.0, 3)))
    print("sf(40, 5) =", repr(stats.t.sf(40.0, 5)))


SECTIONS = {
    "t_tails": t_tails,
}

if __name__ == "__main__":
    for name in sys.argv[1:] or SECTIONS:
        print("##", name)
        SECTIONS[name]()
