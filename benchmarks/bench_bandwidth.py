"""Memory bandwidth and arithmetic rate of this machine on one and on two processes (prints
figures).

    python benchmarks/bench_bandwidth.py [--mib 256] [--repeats 5]

The ceiling of ``bench_mpi.py``'s strong scaling: a shallow-water step of 10^6 cells or
more streams about 100 bytes a cell through memory, far more than the caches hold, so two
ranks can be at most as much faster than one as two processes stream more bytes than one.
This measures it: a compiled STREAM triad ``a = b + s c`` (McCalpin's kernel, 24 bytes a
cell moved, 3 arrays of ``--mib`` MiB each) in one process, then in two processes at once,
each pinned to its own core where the OS allows.  Prints the median GB/s of each and the
ratio of the pair's total to the single one's.  Then the same for arithmetic that stays in
the L1 cache (a square root and a division a value, over 4,096 doubles, 2,000 times): two
cores that are really two give 2x; two hardware threads of one core much less.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

import numpy as np
from numba import njit


@njit(cache=True, fastmath=True)
def triad(a, b, c, s):
    """``a = b + s c`` (the STREAM triad)."""
    for i in range(a.shape[0]):
        a[i] = b[i] + s * c[i]


@njit(cache=True, fastmath=True)
def arithmetic(a, passes):
    """``a <- sqrt(a + 1) / (a + 2)`` over ``a``, ``passes`` times (L1-resident work)."""
    for _ in range(passes):
        for i in range(a.shape[0]):
            a[i] = np.sqrt(a[i] + 1.0) / (a[i] + 2.0)


def _compute(n: int, repeats: int, core: int | None, start, out) -> None:
    _pin(core)
    a = np.ones(4096)
    arithmetic(a, 1)
    if start is not None:
        start.wait()
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        arithmetic(a, 2000)
        rates.append(4096 * 2000 / (time.perf_counter() - t) / 1e9)
    out.put(float(np.median(rates)))


def _pin(core: int | None) -> None:
    if core is not None and hasattr(os, "sched_setaffinity"):
        try:
            os.sched_setaffinity(0, {core})
        except OSError:
            pass


def _stream(n: int, repeats: int, core: int | None, start, out) -> None:
    _pin(core)
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    triad(a, b, c, 3.0)  # compile and touch the pages
    if start is not None:
        start.wait()
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        triad(a, b, c, 3.0)
        rates.append(24.0 * n / (time.perf_counter() - t) / 1e9)
    out.put(float(np.median(rates)))


def measure(processes: int, n: int, repeats: int, target=None) -> list[float]:
    """Median rate of each of ``processes`` processes running ``target`` (the triad, GB/s;
    or :func:`_compute`, G values/s) at once."""
    target = target or _stream
    ctx = mp.get_context("spawn")
    start = ctx.Barrier(processes)
    out = ctx.Queue()
    procs = [ctx.Process(target=target, args=(n, repeats, k, start, out))
             for k in range(processes)]
    for p in procs:
        p.start()
    rates = [out.get() for _ in procs]
    for p in procs:
        p.join()
    return rates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mib", type=int, default=256, help="size of each array (MiB)")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    n = args.mib * 2**20 // 8
    print(f"STREAM triad, 3 arrays of {args.mib} MiB, {os.cpu_count()} CPUs")
    one = measure(1, n, args.repeats)[0]
    print(f"1 process : {one:6.1f} GB/s")
    two = measure(2, n, args.repeats)
    print(f"2 processes: {two[0]:6.1f} + {two[1]:6.1f} = {sum(two):6.1f} GB/s "
          f"({sum(two) / one:.2f}x one process)")
    one = measure(1, n, args.repeats, _compute)[0]
    two = measure(2, n, args.repeats, _compute)
    print(f"arithmetic in L1, 1 process : {one:5.2f} G values/s")
    print(f"arithmetic in L1, 2 processes: {two[0]:5.2f} + {two[1]:5.2f} = {sum(two):5.2f} "
          f"G values/s ({sum(two) / one:.2f}x one process)")


if __name__ == "__main__":
    main()
