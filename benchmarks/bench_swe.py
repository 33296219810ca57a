"""Benchmark of the shallow-water step (prints figures; not a test).

    python benchmarks/bench_swe.py [N] [STEPS] [REPEATS]

Same as ``flotsim bench``: a 2D wet/dry dam break on N x N cells (default 1000).
"""

import sys

from flotsim.benchmark import print_report, run_benchmark

if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:4]]
    print_report(run_benchmark(*args))
