"""Numba threads that follow the cores other processes leave free (flotsim.threads)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import numba
import numpy as np
import pytest

from flotsim import threads as th
from flotsim.threads import ThreadGovernor, busy_cpu_seconds, threads_for


def test_threads_for_the_free_cores():
    assert threads_for(2.0, 2) == 2
    assert threads_for(1.75, 2) == 2  # a little background load keeps both
    assert threads_for(1.6, 2) == 1
    assert threads_for(1.0, 2) == 1
    assert threads_for(0.1, 2) == 1  # never fewer than one
    assert threads_for(8.0, 4) == 4  # never more than the run started with
    assert threads_for(5.2, 8) == 5


def _feed(monkeypatch, readings):
    """Make the governor read ``(wall, machine busy, own)`` seconds from ``readings``."""
    it = iter(readings)
    monkeypatch.setattr(ThreadGovernor, "_reading", lambda self: next(it))


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_the_governor_follows_another_process_on_the_cores(monkeypatch):
    """Another process holding one of 2 cores takes the run to 1 thread; when it stops, the
    run gets its 2 back; the decision waits for its interval; close gives them back."""
    numba.set_num_threads(2)
    try:
        # t = 0: start; 0.5 s: too early; 1 s: others used 1.0 core (busy 2.9 - own 1.9 s)
        _feed(monkeypatch, [(0.0, 0.0, 0.0), (1.0, 2.9, 1.9), (2.0, 4.85, 2.85),
                            (3.0, 5.9, 3.85)])
        g = ThreadGovernor(interval=1.0, cpus=2)
        monkeypatch.setattr(th.time, "perf_counter", lambda: 0.5)
        g.after_step()
        assert numba.get_num_threads() == 2 and g.changes == 0
        monkeypatch.setattr(th.time, "perf_counter", lambda: 1.0)
        g.after_step()
        assert numba.get_num_threads() == 1
        monkeypatch.setattr(th.time, "perf_counter", lambda: 2.0)
        g.after_step()  # others still ~1 core (0.95): stays at 1
        assert numba.get_num_threads() == 1
        monkeypatch.setattr(th.time, "perf_counter", lambda: 3.0)
        g.after_step()  # others 0.05 core: both threads again
        assert numba.get_num_threads() == 2 and g.changes == 2
        s = g.summary()
        assert s["adaptive"] and s["max_threads"] == 2
        assert s["wall_seconds_by_threads"] == {"1": 2.0, "2": 1.0}
        numba.set_num_threads(1)
        g.close()
        assert numba.get_num_threads() == 2
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def test_fixed_in_the_environment_keeps_the_threads(monkeypatch):
    monkeypatch.setenv(th.ENV, "fixed")
    before = numba.get_num_threads()
    g = ThreadGovernor(interval=0.0)
    g.after_step()
    assert not g.enabled and numba.get_num_threads() == before


def test_busy_cpu_time_counts_another_process():
    """The machine's busy CPU time grows by the CPU a spinning child uses (whatever else
    runs), measured against the child's own CPU time."""
    child = subprocess.Popen([sys.executable, "-c",
                              "import time\nt = time.time()\nwhile time.time() - t < 0.6: pass"])
    try:
        b0 = busy_cpu_seconds()
        child.wait(timeout=30)
        b1 = busy_cpu_seconds()
    finally:
        if child.poll() is None:
            os.kill(child.pid, signal.SIGKILL)
            child.wait()
    assert b1 - b0 >= 0.3


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_a_coupled_run_is_bitwise_the_same_when_the_threads_change_between_steps():
    """The governor may change the thread count between any two steps: a coupled run on
    the parallel paths (62,500 cells, 300 bodies) alternating 1 and 2 threads is bit for bit
    the run on 2 threads."""
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benchmarks"))
    from bench_coupled import bodies_on_lattice, flow_model

    from flotsim.coupling import CoupledModel, CouplingParams
    from flotsim.dem import DemParams

    def build():
        flow = flow_model(250, "dam", "lab")
        bodies = bodies_on_lattice(300)
        return CoupledModel(flow, bodies, DemParams(), CouplingParams())

    runs = []
    try:
        for alternate in (False, True):
            m = build()
            for k in range(30):
                numba.set_num_threads(1 + (k % 2) if alternate else 2)
                m.time_step(m.max_time_step(0.5))
            runs.append(m)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    a, b = runs
    assert a.flow.steps == 30 and np.any(a.bodies.u != 0.0)
    np.testing.assert_array_equal(a.flow.level, b.flow.level)
    for name in ("x", "y", "heading", "u", "v", "omega"):
        np.testing.assert_array_equal(getattr(a.bodies, name), getattr(b.bodies, name))
