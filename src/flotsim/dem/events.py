"""What one call of :func:`flotsim.dem.advance` reports: exits, impact events, target forces.

**Impacts.**  A contact event of a body with a wall or a structure lasts from the first sub-step
in which they touch to the last; it records the peak and the time integral (impulse) of the
total normal force the body exerts on that target (summed over its contact points):
J = sum over the sub-steps in contact of F_n dt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flotsim.dem.kernels import N_WALL_TARGETS
from flotsim.dem.obstacles import WALL_NAMES, Structures
from flotsim.dem.state import BodyState

__all__ = ["ExitRecord", "ImpactEvent", "StepReport", "open_impacts"]


@dataclass(frozen=True, slots=True)
class ExitRecord:
    """A body that left the domain through an open side."""

    index: int
    name: str
    side: str
    time: float


@dataclass(frozen=True, slots=True)
class ImpactEvent:
    """One contact of a body with a wall or a structure, from first to last touching sub-step.

    Attributes
    ----------
    body : int
        Body index.
    body_name : str
    target : str
        Structure name, or ``"wall_west"``, ``"wall_east"``, ``"wall_south"``, ``"wall_north"``.
    t_start, t_end : float
        Start of the first and end of the last sub-step in contact (s).
    peak_force : float
        Peak normal force (N).
    impulse : float
        Time integral of the normal force (N s).
    stiffness : float
        Normal stiffness k of the contact (N/m) the peak force rests on: the body's own
        ``contact_stiffness``, else the global one (:func:`flotsim.dem.body_stiffness`; NaN
        when not known).  For an undamped impact at speed v, F_peak = v sqrt(k m); the
        impulse does not depend on k.
    """

    body: int
    body_name: str
    target: str
    t_start: float
    t_end: float
    peak_force: float
    impulse: float
    stiffness: float = math.nan


@dataclass(eq=False)
class StepReport:
    """What happened during one call of :func:`advance`.

    Attributes
    ----------
    time : float
        Time at the end of the step (s).
    dt : float
        Step covered (s).
    substeps : int
        Number of DEM sub-steps.
    substep : float
        Sub-step length (s).
    stiffness : float
        Global normal contact stiffness used (N/m): that of the contacts no body's own
        ``contact_stiffness`` governs.
    exits : list of ExitRecord
        Bodies that left the domain during the step.
    impacts : list of ImpactEvent
        Wall and structure contact events that ended during the step.
    structure_force : ndarray, shape (n_structures, 3)
        Mean over the step of (summed normal force N, force x, force y) exerted by the bodies
        ON each structure (N).
    structure_peak_normal : ndarray, shape (n_structures,)
        Largest per-sub-step summed normal force on each structure (N).
    wall_force : ndarray, shape (4, 3)
        Same as ``structure_force`` for the walls (west, east, south, north).
    wall_peak_normal : ndarray, shape (4,)
    max_overlap_ratio : float
        Largest contact overlap divided by the smaller capsule radius during the step.
    body_substeps : int
        Sub-steps summed over the bodies (``substeps`` times the active bodies when every
        body is sub-stepped).
    contact_bodies : int
        Bodies stepped with contacts (in a contact cluster, or all when every body is
        sub-stepped).
    clusters : int
        Contact clusters (1 when every body is sub-stepped together).
    cluster_tries : int
        Tries of the per-cluster sub-steps (``advance(..., clusters=True)``; a try is
        repeated with wider travel bounds when a member outran its bound);
        :data:`flotsim.dem.integrator.CLUSTER_ATTEMPTS` + 1 when they all failed and every
        body was sub-stepped instead; 0 without clusters.
    """

    time: float
    dt: float
    substeps: int
    substep: float
    stiffness: float
    exits: list[ExitRecord] = field(default_factory=list)
    impacts: list[ImpactEvent] = field(default_factory=list)
    structure_force: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    structure_peak_normal: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    wall_force: NDArray[np.float64] = field(default_factory=lambda: np.zeros((4, 3)))
    wall_peak_normal: NDArray[np.float64] = field(default_factory=lambda: np.zeros(4))
    max_overlap_ratio: float = 0.0
    body_substeps: int = 0
    contact_bodies: int = 0
    clusters: int = 0
    cluster_tries: int = 0


def open_impacts(state: BodyState, structures: Structures | None = None,
                 stiffness: float | None = None) -> list[ImpactEvent]:
    """Wall/structure contact events still in progress (e.g. to close them at the end of a run).

    ``t_end`` is the end of the last sub-step in contact so far; ``stiffness`` (N/m) is the
    global contact stiffness in use (:func:`flotsim.dem.contact_stiffness`) for the bodies
    without their own (None: their events carry NaN).
    """
    names = list(WALL_NAMES) + (list(structures.names) if structures is not None else [])
    fallback = math.nan if stiffness is None else float(stiffness)
    k_body = np.where(state.contact_stiffness > 0.0, state.contact_stiffness, fallback)
    out = []
    for i in np.flatnonzero(state.event_count > 0):
        for k in range(int(state.event_count[i])):
            tg = int(state.event_target[i, k])
            out.append(
                ImpactEvent(
                    body=int(i),
                    body_name=state.names[i],
                    target=names[tg] if tg < len(names) else f"structure{tg - N_WALL_TARGETS}",
                    t_start=float(state.event_start[i, k]),
                    t_end=float(state.event_last[i, k]),
                    peak_force=float(state.event_peak[i, k]),
                    impulse=float(state.event_impulse[i, k]),
                    stiffness=float(k_body[i]),
                )
            )
    return out
