"""``[[racks]]``: rows of square bars, expanded into ordinary ``[[structures]]`` entries when a
case is loaded (as :mod:`flotsim.case.gauge_lines` expands gauge lines), so the flow, the
bodies, ``structure_forces.csv`` and ``impacts.csv`` see plain structures.

A rack of line length L and centre-to-centre ``spacing`` s has ``n = floor(L / s)`` bars, the
row centred on the line: bar k (k = 1..n) is a square of side ``bar_width`` whose centre lies
``(L - n s)/2 + (k - 1/2) s`` along the line, its sides parallel and normal to the line.  The
bars are named ``<rack>-<k>``.

The racks stay in the case (``jams.csv`` reports each rack as one group); the expansion is
idempotent: bars already present (a case dumped and loaded again) are not added twice.
"""

from __future__ import annotations

import math

import numpy as np

from flotsim.case.schema import CaseSchema, StructureSpec
from flotsim.case.schema_structures import RackSpec
from flotsim.errors import CaseError

__all__ = ["bar_centres", "expand_racks", "jam_holders", "rack_bars", "rack_name",
           "rack_groups"]


def rack_name(rack: RackSpec, k: int) -> str:
    """The name of rack ``k`` (0-based): its ``name``, or ``rack-<k+1>``."""
    return rack.name if rack.name is not None else f"rack-{k + 1}"


def bar_centres(rack: RackSpec) -> np.ndarray:
    """Centres (m) of the rack's bars along its line, shape (n, 2)."""
    (x0, y0), (x1, y1) = rack.points
    length = math.hypot(x1 - x0, y1 - y0)
    n = int(math.floor(length / rack.spacing + 1e-9))
    along = 0.5 * (length - n * rack.spacing) + (np.arange(n) + 0.5) * rack.spacing
    t = along / length
    return np.column_stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)])


def rack_bars(rack: RackSpec, k: int) -> list[StructureSpec]:
    """The bars of rack ``k`` (0-based) as structure entries."""
    (x0, y0), (x1, y1) = rack.points
    length = math.hypot(x1 - x0, y1 - y0)
    tx, ty = (x1 - x0) / length, (y1 - y0) / length
    half = 0.5 * rack.bar_width
    name = rack_name(rack, k)
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * half
    out = []
    for j, (cx, cy) in enumerate(bar_centres(rack)):
        poly = [(float(cx + a * tx - b * ty), float(cy + a * ty + b * tx)) for a, b in corners]
        out.append(StructureSpec(name=f"{name}-{j + 1}", polygon=poly))
    return out


def rack_groups(spec: CaseSchema) -> dict[str, list[int]]:
    """Each rack's name and the indices of its bars in ``spec.structures``."""
    index = {s.name: i for i, s in enumerate(spec.structures)}
    groups = {}
    for k, rack in enumerate(spec.racks):
        groups[rack_name(rack, k)] = [index[b.name] for b in rack_bars(rack, k)
                                      if b.name in index]
    return groups


def expand_racks(spec: CaseSchema, source: str) -> CaseSchema:
    """The case with the bars of its racks appended to ``structures`` (once).

    Raises
    ------
    CaseError
        A structure that has a bar's name but not its footprint (a name taken twice).
    """
    if not spec.racks:
        return spec
    have = {s.name: s for s in spec.structures}
    structures = list(spec.structures)
    for k, rack in enumerate(spec.racks):
        bars = rack_bars(rack, k)
        present = [b for b in bars if b.name in have]
        if len(present) == len(bars) and all(
                np.allclose(have[b.name].polygon, b.polygon) for b in bars):
            continue  # expanded before
        if present:
            raise CaseError(f"{source}: racks[{k}].name: the bar name {present[0].name!r} of "
                            f"rack {rack_name(rack, k)!r} is taken by a structure",
                            key=f"racks[{k}].name")
        structures += bars
    return spec.model_copy(update={"structures": structures})


def jam_holders(spec: CaseSchema) -> tuple[int, ...]:
    """The obstacles of the bodies whose jams freeze (:mod:`flotsim.coupling.freeze`), as
    indices into the model's structures (``spec.structures``, then one deck per bridge,
    :func:`flotsim.coupling.bridges.obstacle_structures`): the bars of the racks, the piers
    (``<bridge>-pier<k>``) and the decks of the bridges."""
    held = {i for bars in rack_groups(spec).values() for i in bars}
    piers = {f"{b.name}-pier{k}" for b in spec.bridges for k in range(1, len(b.piers) + 1)}
    held |= {i for i, s in enumerate(spec.structures) if s.name in piers}
    held |= {len(spec.structures) + k for k in range(len(spec.bridges))}
    return tuple(sorted(held))
