"""The rank's part of a case under MPI: the decomposition and the window's flow model."""

from __future__ import annotations

from typing import Any

import numpy as np

from flotsim.case.build import FlowParts, build_flow_parts, check_structures_cover
from flotsim.case.load import Case
from flotsim.parallel.decomposition import Decomposition, choose_process_grid, work_weight
from flotsim.parallel.window import WindowFlow
from flotsim.swe.structures import rasterise_structures

__all__ = ["build_window_flow", "highest_level"]


def highest_level(parts: FlowParts) -> float:
    """The highest water level (m) the case can bring anywhere: its initial levels and its
    prescribed sides' values, for the work weights of the decomposition."""
    levels = [float(np.max(parts.level))]
    for bc in parts.boundaries.values():
        levels.append(_highest(bc))
    for seg in parts.segments:
        levels.append(_highest(seg.boundary))
    return max(levels)


def _highest(bc: Any) -> float:
    """The highest level (m) a side condition prescribes (-inf for none: walls, open
    sides; +inf for a discharge, which may wet any cell)."""
    if bc.type == "level":
        return float(np.max(bc.values))
    if bc.type in ("wave", "discharge"):
        return float("inf")
    return float("-inf")


def build_window_flow(case: Case, comm: Any) -> tuple[WindowFlow, Decomposition, FlowParts,
                                                       np.ndarray]:
    """This rank's window flow of ``case``, the decomposition (the case's
    ``[parallel] ranks``, else chosen by :func:`~flotsim.parallel.decomposition.
    choose_process_grid` from the work weights), the serial flow parts and the serial
    structure labels.  Every rank computes the same decomposition from the same inputs.

    Raises
    ------
    flotsim.errors.CaseError
        A bad case, or a grid that cannot be cut as asked (key ``parallel.ranks``).
    """
    parts = build_flow_parts(case)
    labels = rasterise_structures(parts.grid, parts.structures)
    check_structures_cover(case, labels)
    fixed = case.spec.parallel.ranks
    weight = work_weight(parts.bed, np.maximum(parts.level - parts.bed, 0.0),
                         highest_level(parts), labels > 0)
    if parts.grid.one_dimensional:
        fixed = fixed or (comm.size, 1)
    decomposition = choose_process_grid(weight, comm.size, None if fixed is None
                                        else tuple(fixed))
    datum = float(np.min(parts.bed))
    flow = WindowFlow(parts, labels, datum, decomposition, comm)
    return flow, decomposition, parts, labels
