"""Benchmark of the shallow-water step (prints figures; not a test).

    python benchmarks/bench_swe.py [N] [STEPS] [REPEATS]

First the standard case of ``flotsim bench`` (a 2D wet/dry dam break on N x N cells, default
1000: 1 m of water west of the dam, dry bed east of it), then the same dam break fully wet
(0.5 m downstream), where no cell can be skipped.
"""

import sys

from flotsim.benchmark import print_report, run_benchmark

if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:4]]
    print_report(run_benchmark(*args))
    print("\nfully wet variant (0.5 m downstream):")
    print_report(run_benchmark(*args, downstream=0.5))
