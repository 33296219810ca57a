"""Checkpoints and interruptions of a run over MPI.

A checkpoint of a run over MPI is a serial checkpoint: before writing, the ranks gather the
state, the structures' wall forces and the maxima into rank 0's mirror, and rank 0 writes,
with the serial :class:`~flotsim.io.checkpoint.Checkpointer`, the checkpoint of a *shadow*
run loop: a :class:`~flotsim.simulation.Simulation` over the mirror with the serial outputs,
holding the clock, statistics and output schedules of the ranks' loop.  So a run may resume
on any number of processes, or in one (and a serial checkpoint may resume over MPI):
:func:`restore` reads the checkpoint on rank 0 into the shadow loop and hands every rank
its window.

The decision to write is rank 0's (wall-clock intervals differ between processes) and is
broadcast after every step; a SIGINT or SIGTERM of any rank is agreed on in the step's own
reduction (:attr:`~flotsim.parallel.window.WindowFlow.stop_agreed`), so every rank writes
and stops after the same step.
"""

from __future__ import annotations

import dataclasses
import signal
from typing import Any

from flotsim.io.checkpoint import (
    STATIC_ATTRIBUTES,
    RunInterrupted,
    attribute_state,
    decode_tree,
    encode_tree,
    restore_attributes,
)
from flotsim.parallel.outputs import on_root

__all__ = ["ParallelCheckpointer", "copy_coupling", "coupling_state", "restore"]

#: what is not copied between a rank's coupled model and rank 0's serial one: their
#: configuration, the flow (gathered and scattered on its own), the footprint entries (in
#: the layout of a window) and the rank's own bookkeeping
_NOT_COPIED = (*STATIC_ATTRIBUTES["flotsim.coupling.model.CoupledModel"], "flow", "_touched",
               "_share", "_start", "_count", "_cell_weight", "_n_touched", "comm",
               "_col_cuts", "_row_cuts", "_px", "_radius")


def coupling_state(model: Any) -> tuple:
    """The bodies and the coupling's state of a coupled model (everything but the flow and
    the footprint entries), encoded as in a checkpoint."""
    return encode_tree(attribute_state(model, _NOT_COPIED))


def copy_coupling(state: tuple, model: Any) -> None:
    """Give ``model`` the :func:`coupling_state` ``state``, with no footprint entries and no
    momentum source: the next step clears the cells its previous step wrote and writes
    them afresh, so a step from here is the step from the state the entries came from."""
    restore_attributes(model, decode_tree(*state), _NOT_COPIED)
    model._count[:] = 0
    model._n_touched = 0
    src = model.flow.padded
    src.source_x[...] = 0.0
    src.source_y[...] = 0.0


class ParallelCheckpointer:
    """The run loop's checkpointer on every rank of a run over MPI.

    Parameters
    ----------
    mirror : flotsim.parallel.outputs.Mirror
        The ranks' windows and rank 0's mirror.
    maxima : flotsim.parallel.outputs.GatheredMaxima or None
        The maxima, if tracked.
    inner : Checkpointer or None
        Rank 0's serial checkpointer (None elsewhere).
    shadow : Simulation or None
        Rank 0's shadow run loop over the mirror (None elsewhere).
    enabled : bool
        Whether the case or the command asks for checkpoints (the same on every rank);
        without, SIGINT/SIGTERM still stop every rank after the same step.
    resume_hint : str
        The command that resumes the run.
    """

    def __init__(self, mirror: Any, maxima: Any, inner: Any, shadow: Any, enabled: bool,
                 resume_hint: str):
        self.mirror = mirror
        self.maxima = maxima
        self.inner = inner
        self.shadow = shadow
        self.enabled = enabled
        self.resume_hint = resume_hint

    def start(self, time: float) -> None:
        """Align rank 0's schedule with a run starting (or resuming) at ``time``."""
        if self.inner is not None:
            self.inner.start(time)

    def after_step(self, sim: Any) -> None:
        """Write a checkpoint when rank 0 says one is due, or when any rank got a signal
        (then every rank stops after it with :class:`RunInterrupted`)."""
        flow = self.mirror.flow
        stop = flow.stop_agreed
        due = False
        if self.enabled:
            due = self.mirror.comm.bcast(
                self.inner.due(flow.time) if self.inner is not None else None, root=0)
        if self.enabled and (due or stop):
            self.write(sim)
        if stop:
            name = signal.Signals(stop).name
            what = (f"checkpoint written; resume with: {self.resume_hint}" if self.enabled
                    else "outputs written so far are readable")
            raise RunInterrupted(f"interrupted by {name} at t = {flow.time:.6g} s on all "
                                 f"{self.mirror.comm.size} processes, {what}", stop)

    def write(self, sim: Any) -> None:
        """Gather into the mirror and write the shadow loop's checkpoint on rank 0."""
        m = self.mirror
        m.state()
        m.walls()
        if m.coupled is not None and self.shadow is not None:
            copy_coupling(coupling_state(m.coupled), self.shadow.model)
        if self.maxima is not None:
            self.maxima.gather()
        if self.shadow is not None:
            self.shadow.stats = dataclasses.replace(sim.stats)
            for mine, theirs in zip(self.shadow.schedules, sim.schedules, strict=True):
                mine.k = theirs.k
        on_root(m.comm, lambda: self.inner.write(self.shadow), self.shadow is not None)


def restore(mirror: Any, maxima: Any, shadow: Any, saved: dict | None, sim: Any) -> None:
    """Continue the ranks' run loop ``sim`` from the checkpoint ``saved`` (read on rank 0,
    None elsewhere): rank 0's shadow loop and outputs are restored from it, then every
    rank's window, maxima, statistics and output schedules from the shadow."""
    loop = None
    if shadow is not None:
        shadow.restore_state(saved["state"])
        loop = (dataclasses.replace(shadow.stats), [s.k for s in shadow.schedules])
    mirror.scatter()
    if mirror.coupled is not None:
        state = coupling_state(shadow.model) if shadow is not None else None
        copy_coupling(mirror.comm.bcast(state, root=0), mirror.coupled)
    if maxima is not None:
        maxima.scatter()
    stats, ks = mirror.comm.bcast(loop, root=0)
    sim.stats = stats
    for sched, k in zip(sim.schedules, ks, strict=True):
        sched.k = k
