"""Numba threads that follow the cores actually free, so that threads never hurt.

A step is many short parallel regions, each ending in a barrier.  When another process holds
a core, one of the run's threads shares that core with it and is descheduled for whole time
slices, and every region waits for it: on 2 cores with the other one busy, 2 threads ran
3x slower than 1 (issue 28).  :class:`ThreadGovernor` watches how many cores the *other*
processes use and sets the number of Numba threads of the run to the cores left:

    ``others = (dB - dP) / dW``,  ``threads = clip(floor(N - others + 0.3), 1, T_0)``

over the last ``interval`` seconds of wall time ``dW``, with ``dB`` the busy CPU time of the
whole machine (every state but idle and I/O wait; time stolen by the hypervisor counts as
busy), ``dP`` the CPU time of this process (all its threads), ``N`` the logical CPUs and
``T_0`` the thread count when the run started (``NUMBA_NUM_THREADS``, or what the ensemble
runner gave the member), which it never exceeds.  The results do not depend on the thread
count (the kernels are written so), so a run may change it between any two steps.

``FLOTSIM_THREADS=fixed`` in the environment keeps the thread count as it is.
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import numba
import psutil

__all__ = ["ThreadGovernor", "busy_cpu_seconds", "threads_for"]

#: environment variable: ``fixed`` turns the governor off
ENV = "FLOTSIM_THREADS"


def busy_cpu_seconds() -> float:
    """Busy CPU time of the whole machine (s, summed over the logical CPUs): every state of
    ``psutil.cpu_times()`` but idle and I/O wait."""
    t = psutil.cpu_times()
    return sum(t) - t.idle - getattr(t, "iowait", 0.0)


def _own_cpu_seconds() -> float:
    t = os.times()
    return t.user + t.system


def threads_for(free_cores: float, most: int) -> int:
    """Threads for ``free_cores`` (cores not used by other processes): ``floor(free + 0.3)``,
    between 1 and ``most``."""
    return max(1, min(most, int(math.floor(free_cores + 0.3))))


class ThreadGovernor:
    """A per-step observer of the run loop (:class:`flotsim.simulation.Simulation`) that sets
    the Numba threads to the cores the other processes leave free (module docstring).

    Parameters
    ----------
    interval : float
        Wall-clock seconds between decisions.
    cpus : int, optional
        Logical CPUs of the machine (default ``os.cpu_count()``).
    """

    def __init__(self, interval: float = 1.0, cpus: int | None = None):
        self.interval = float(interval)
        self.cpus = int(cpus or os.cpu_count() or 1)
        self.most = numba.get_num_threads()
        self.enabled = os.environ.get(ENV, "").lower() != "fixed" and self.most > 1
        self.changes = 0
        self.thread_seconds: dict[int, float] = {}  # threads -> wall seconds run with them
        self._mark = self._reading()

    def _reading(self) -> tuple[float, float, float]:
        return time.perf_counter(), busy_cpu_seconds(), _own_cpu_seconds()

    def after_step(self, model: Any = None) -> None:
        """Decide again once ``interval`` s of wall time have passed."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._mark[0] < self.interval:
            return
        wall, busy, own = self._reading()
        dw = wall - self._mark[0]
        others = max(0.0, (busy - self._mark[1]) - (own - self._mark[2])) / dw
        current = numba.get_num_threads()
        self.thread_seconds[current] = self.thread_seconds.get(current, 0.0) + dw
        self._mark = (wall, busy, own)
        threads = threads_for(self.cpus - others, self.most)
        if threads != current:
            numba.set_num_threads(threads)
            self.changes += 1

    def close(self) -> None:
        """Give the run's thread count back."""
        if self.enabled:
            numba.set_num_threads(self.most)

    def summary(self) -> dict[str, Any]:
        """For ``summary.json``: the thread counts used and for how long."""
        return {"adaptive": self.enabled, "max_threads": self.most, "changes": self.changes,
                "wall_seconds_by_threads": {str(k): round(v, 3) for k, v in
                                            sorted(self.thread_seconds.items())}}

    # checkpoints: nothing to keep (the machine's load is not part of the run's state)
    def checkpoint_state(self) -> dict:
        """Nothing: the governor measures the machine afresh after a restart."""
        return {}

    def restore_state(self, state: dict) -> None:
        """Nothing to restore (see :meth:`checkpoint_state`)."""
