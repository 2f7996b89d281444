"""Benchmarks against SciPy peers: ``python scripts/bench.py [--quick] [--json FILE]`` (the same as ``launchopt bench``).

The benchmarks live in :mod:`launchopt.benchmarks`; see BENCHMARKS.md.
"""

import sys

from launchopt.benchmarks import main

if __name__ == "__main__":
    sys.exit(main())
