"""``[[gauge_lines]]``: rows of gauges, expanded into ordinary ``[[gauges]]`` when a case is
loaded (so outputs, checks and the station readers of :mod:`flotsim.case.forcing` see plain
gauges)."""

from __future__ import annotations

import math

from flotsim.case.schema import CaseSchema, Gauge
from flotsim.case.schema_forcing import GaugeLine


def line_points(line: GaugeLine) -> list[tuple[str, float, float]]:
    """Names and positions (m) of the gauges of one line: ``<name>-1`` at ``from``, then one
    every ``spacing`` towards ``to`` (the last at ``to`` when the length is a whole number of
    spacings, to 1e-9 of a spacing)."""
    (x0, y0), (x1, y1) = line.from_, line.to
    length = math.hypot(x1 - x0, y1 - y0)
    n = int(math.floor(length / line.spacing + 1e-9)) + 1
    out = []
    for k in range(n):
        f = 0.0 if length == 0.0 else min(k * line.spacing / length, 1.0)
        out.append((f"{line.name}-{k + 1}", x0 + f * (x1 - x0), y0 + f * (y1 - y0)))
    return out


def line_gauges(lines: list[GaugeLine], one_dimensional: bool) -> list[Gauge]:
    """The gauges of ``lines`` (in 1D without y)."""
    return [Gauge(name=name, x=x, y=None if one_dimensional else y)
            for line in lines for name, x, y in line_points(line)]


def expand_gauge_lines(spec: CaseSchema) -> CaseSchema:
    """The case with its gauge lines appended to ``gauges`` (and no gauge lines left, so
    :meth:`flotsim.case.load.Case.replace` does not expand twice)."""
    if not spec.gauge_lines:
        return spec
    gauges = list(spec.gauges) + line_gauges(spec.gauge_lines, spec.grid.y is None)
    return spec.model_copy(update={"gauges": gauges, "gauge_lines": []})
