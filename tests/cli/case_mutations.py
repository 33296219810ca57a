"""Mutations of valid case files for fuzzing the case loader (used by
``tests/cli/test_case_fuzz.py`` and ``benchmarks/fuzz_case.py``).

A mutated case must end in a valid model build or a :class:`flotsim.errors.UserError` with
a one-line message (the command line's ``error:`` line and exit code 2), never in another
exception (a traceback).
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import strategies as st

from flotsim.case import builtin
from flotsim.errors import UserError

#: built-in cases the mutations start from: 1D and 2D, flow only and with debris
BASES = ("dam-break-1d", "dam-break-2d", "xiong2018-case2-D1", "xiong2018-case1-D4-2d")

#: values of a wrong type or an absurd size put in place of any value
ODD_VALUES: tuple[Any, ...] = (
    "text", "", "Ωμέγα ☃ \u202e", "x" * 300, True, False, [], {}, [1, "a"], [[1, 2]],
    {"a": 1}, math.nan, math.inf, -math.inf, -1.0, 0.0, -0.0, 1e300, -1e300, 1e-300, 10**30,
    -(10**30), 1e15, 3, [math.nan, 1.0], [1.0, math.inf], [0.0, 0.0], [1.0, 0.0],
)

#: tables with non-increasing, non-finite or too few times (hydrographs)
BAD_TABLES: tuple[Any, ...] = (
    [[0.0, 1.0], [0.0, 2.0]], [[1.0, 1.0], [0.0, 2.0]], [[0.0, 1.0], [math.nan, 2.0]],
    [[0.0, 1.0]], [], [[0.0, 1.0, 2.0], [1.0, 2.0]], [[0.0, -1.0], [1.0, 2.0]],
    [[0.0, 1.0], [1.0, math.inf]], [[0.0, "a"], [1.0, 2.0]], [0.0, 1.0],
)

#: degenerate polygons: repeated points, collinear, zero area, self-crossing, too few
BAD_POLYGONS: tuple[Any, ...] = (
    [[10.0, 0.5], [10.0, 0.5], [10.0, 0.5]], [[10.0, 0.4], [10.1, 0.4], [10.2, 0.4]],
    [[10.0, 0.4], [10.2, 0.6], [10.2, 0.4], [10.0, 0.6]], [[10.0, 0.4], [10.2, 0.4]], [],
    [[10.0, math.nan], [10.2, 0.4], [10.1, 0.6]], [[1e300, 0.4], [-1e300, 0.4], [0.0, 1e300]],
    [[-5.0, -5.0], [-4.0, -5.0], [-4.5, -4.0]], [[10.0, 0.4, 1.0], [10.2, 0.4], [10.1, 0.6]],
)


def base_case(name: str) -> dict:
    """A built-in case as nested dictionaries (parsed TOML)."""
    return tomllib.loads(builtin.text(name))


def paths(tree: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path in a nested dict/list tree (the root excluded)."""
    out = []
    items = tree.items() if isinstance(tree, dict) else (
        enumerate(tree) if isinstance(tree, list) else ())
    for key, value in items:
        out.append(prefix + (key,))
        out.extend(paths(value, prefix + (key,)))
    return out


def _parent(tree: Any, path: tuple) -> Any:
    for key in path[:-1]:
        tree = tree[key]
    return tree


def set_value(tree: dict, path: tuple, value: Any) -> None:
    """Replace the value at ``path``."""
    _parent(tree, path)[path[-1]] = copy.deepcopy(value)


def delete(tree: dict, path: tuple) -> None:
    """Remove the key or list entry at ``path``."""
    parent = _parent(tree, path)
    del parent[path[-1]]


def add_extra(tree: dict, path: tuple, name: str) -> None:
    """Add an unknown key to the table at or above ``path``."""
    target = _parent(tree, path + ("_",))
    for _ in range(3):
        if isinstance(target, dict):
            target[name] = 1.0
            return
        path = path[:-1]
        target = _parent(tree, path + ("_",))
    tree[name] = 1.0


def duplicate(tree: dict, section: str) -> None:
    """Repeat the first entry of a list section (gauges, structures, debris, initial)."""
    items = tree.get(section)
    if isinstance(items, list) and items:
        items.append(copy.deepcopy(items[0]))


def raster_case(folder: Path, nodata_inside: bool, all_nodata: bool = False) -> dict:
    """A 2D case whose bed is an ESRI ASCII raster in ``folder``, optionally with no-data
    cells inside the domain (which must be refused naming ``bed.file``)."""
    from flotsim.io.gis import write_grid_values as write_esri_ascii

    z = np.fromfunction(lambda j, i: 250.0 + 0.01 * i, (12, 22))
    if nodata_inside:
        z[5, 7] = np.nan
    if all_nodata:
        z[:] = np.nan
    x = 0.25 + 0.5 * np.arange(22)  # cell centres (m), 0.5 m cells covering 11 m x 6 m
    y = 0.25 + 0.5 * np.arange(12)
    write_esri_ascii(folder / "bed.asc", x, y, z)
    return {
        "name": "raster", "time": {"end": 1.0},
        "grid": {"x": [0.0, 10.0], "y": [0.0, 5.0], "cell_size": 0.25},
        "bed": {"file": "bed.asc"},
        "initial": [{"x": [0.0, 3.0], "level": 250.5}],
    }


@st.composite
def mutated_cases(draw, folder: Path | None = None) -> dict:
    """A built-in case (or a raster-bed case in ``folder``) with one to three mutations."""
    if folder is not None and draw(st.integers(0, 5)) == 0:
        tree = raster_case(folder, draw(st.booleans()), draw(st.integers(0, 5)) == 0)
    else:
        tree = base_case(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 3))):
        mutate(draw, tree)
    return tree


def mutate(draw, tree: dict) -> None:
    """Apply one random mutation to ``tree`` in place."""
    kind = draw(st.sampled_from(("value", "value", "value", "delete", "extra", "duplicate",
                                 "table", "polygon", "name", "number")))
    every = paths(tree)
    if kind == "duplicate":
        duplicate(tree, draw(st.sampled_from(("gauges", "structures", "debris", "initial"))))
    elif kind == "table":
        side = draw(st.sampled_from(("west", "east", "south", "north")))
        which = draw(st.sampled_from(("level", "discharge")))
        key = "q" if which == "discharge" else "level"
        tree.setdefault("boundaries", {})
        if isinstance(tree["boundaries"], dict):
            tree["boundaries"][side] = {"type": which, key: draw(st.sampled_from(BAD_TABLES))}
    elif kind == "polygon":
        polygon = draw(st.sampled_from(BAD_POLYGONS))
        if isinstance(tree.get("structures"), list) and tree["structures"]:
            tree["structures"][0]["polygon"] = copy.deepcopy(polygon)
        else:
            tree["initial"] = [{"polygon": copy.deepcopy(polygon), "level": 0.2}]
    elif not every:
        return
    else:
        path = every[draw(st.integers(0, len(every) - 1))]
        if kind == "value":
            set_value(tree, path, draw(st.sampled_from(ODD_VALUES)))
        elif kind == "delete":
            delete(tree, path)
        elif kind == "extra":
            add_extra(tree, path, draw(st.sampled_from(("extra", "ünïcode", "", "time"))))
        elif kind == "name":
            names = [p for p in every if p[-1] == "name"]
            if names:
                set_value(tree, draw(st.sampled_from(names)),
                          draw(st.sampled_from(("", " ", "G1", "D1", "ζ☃", "a\nb", "x" * 200))))
        else:  # a number made negative, zero, enormous or tiny
            numbers = [p for p in every if isinstance(_parent(tree, p)[p[-1]], int | float)
                       and not isinstance(_parent(tree, p)[p[-1]], bool)]
            if numbers:
                p = draw(st.sampled_from(numbers))
                v = _parent(tree, p)[p[-1]]
                set_value(tree, p, draw(st.sampled_from(
                    (-abs(v) - 1.0, 0.0, v * 1e12, v * 1e-12, v + 1e6, -v))))


#: above this many cells a valid mutated case is validated but not built (CI time)
BUILD_CELLS = 400_000


def outcome(tree: dict, base_dir: Path) -> str:
    """Load (and, when small enough, build) a mutated case the way ``flotsim run`` does.

    Returns
    -------
    str
        ``"built"``, ``"valid"`` (too large to build here) or ``"refused"``.

    Raises
    ------
    AssertionError
        A refusal whose message is not one line naming the case.
    Exception
        Any other exception: a bug the fuzzing found.
    """
    from flotsim.api import build_model
    from flotsim.case.load import from_dict

    try:
        case = from_dict(tree, base_dir=base_dir, source="fuzz.toml")
        if case.spec.grid.y is None:
            cells = (case.spec.grid.x[1] - case.spec.grid.x[0]) / case.spec.grid.cell_size
        else:
            cells = ((case.spec.grid.x[1] - case.spec.grid.x[0])
                     * (case.spec.grid.y[1] - case.spec.grid.y[0]) / case.spec.grid.cell_size**2)
        if cells > BUILD_CELLS:
            return "valid"
        model = build_model(case)
    except UserError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg.strip() and msg.startswith("fuzz.toml"), repr(msg)
        return "refused"
    flow = getattr(model, "flow", model)
    assert np.isfinite(flow.depth).all() and np.isfinite(flow.level).all()
    assert np.isfinite(flow.max_time_step(0.5)) or not np.any(flow.depth > 0)
    return "built"
