"""Checks of a case that need more than one key at a time (after schema validation)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from flotsim.errors import CaseError

if TYPE_CHECKING:
    from flotsim.case.load import Case


def check_case(case: Case) -> None:
    """Raise :class:`CaseError` naming the key of the first inconsistency found."""
    s = case.spec
    src = case.source
    x0, x1 = s.grid.x
    extent = [x1 - x0]
    if s.grid.y is not None:
        extent.append(s.grid.y[1] - s.grid.y[0])
    if s.grid.cell_size > min(extent):
        _fail(src, "grid.cell_size",
              f"{s.grid.cell_size} m is larger than the domain ({min(extent):g} m)")
    cells = math.prod(round(e / s.grid.cell_size) for e in extent)
    if cells > 200_000_000:
        _fail(src, "grid.cell_size", f"{cells:.3g} cells is more than this machine can hold")
    if s.time.output_interval is not None and s.time.output_interval > s.time.end:
        _fail(src, "time.output_interval", "is longer than time.end")
    _check_gauges(case)
    _check_structures(case)
    _check_debris(case)


def _fail(source: str, key: str, message: str) -> None:
    raise CaseError(f"{source}: {key}: {message}", key=key)


def _inside(case: Case, x: float, y: float | None) -> bool:
    g = case.spec.grid
    if not g.x[0] <= x <= g.x[1]:
        return False
    if g.y is None:
        return y is None or 0.0 <= y <= g.width
    return y is not None and g.y[0] <= y <= g.y[1]


def _check_gauges(case: Case) -> None:
    s = case.spec
    seen = set()
    for k, gauge in enumerate(s.gauges):
        key = f"gauges[{k}]"
        if gauge.name in seen:
            _fail(case.source, f"{key}.name", f"duplicate gauge name {gauge.name!r}")
        seen.add(gauge.name)
        if s.grid.y is not None and gauge.y is None:
            _fail(case.source, f"{key}.y", f"gauge {gauge.name!r} needs y in a 2D case")
        if not _inside(case, gauge.x, gauge.y):
            _fail(case.source, key, f"gauge {gauge.name!r} at ({gauge.x}, {gauge.y}) is "
                  "outside the domain")


def _check_structures(case: Case) -> None:
    s = case.spec
    seen = set()
    for k, st in enumerate(s.structures):
        key = f"structures[{k}]"
        if st.name in seen:
            _fail(case.source, f"{key}.name", f"duplicate structure name {st.name!r}")
        seen.add(st.name)
        if s.grid.y is None:
            _fail(case.source, key, "structures need a 2D grid (give grid.y)")
        xs = [p[0] for p in st.polygon]
        ys = [p[1] for p in st.polygon]
        if (max(xs) < s.grid.x[0] or min(xs) > s.grid.x[1] or max(ys) < s.grid.y[0]
                or min(ys) > s.grid.y[1]):
            _fail(case.source, f"{key}.polygon", f"structure {st.name!r} is outside the domain")


def _check_debris(case: Case) -> None:
    s = case.spec
    seen = set()
    for k, body in enumerate(s.debris):
        key = f"debris[{k}]"
        if body.name in seen:
            _fail(case.source, f"{key}.name", f"duplicate body name {body.name!r}")
        seen.add(body.name)
        if s.grid.y is not None and body.y is None:
            _fail(case.source, f"{key}.y", f"body {body.name!r} needs y in a 2D case")
        if not _inside(case, body.x, body.y):
            _fail(case.source, key, f"body {body.name!r} at ({body.x}, {body.y}) is outside "
                  "the domain")
