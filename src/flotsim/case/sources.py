"""Expanding the GIS sources of a case into ordinary case entries, when the case is loaded.

- ``[grid] crs`` is resolved (given, or the bed raster's) and checked: projected, in metres.
- ``[[structures]] file = ...`` becomes one ``[[structures]]`` polygon per polygon of the
  layer (multipolygons give one structure per part, holes are kept).
- ``[[debris_source]]`` becomes ordinary ``[[debris]]`` bodies named ``<source>-<k>``
  (k = 1, 2, ...), from a point layer or placed at random without overlap in an area.

The rest of flotsim (checks, flow, coupling, outputs) then sees plain structures and bodies.
The expanded case keeps no source keys, so :meth:`Case.replace` does not expand twice.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from flotsim.case.schema import CaseSchema, DebrisSpec, StructureSpec
from flotsim.errors import CaseError
from flotsim.grid import Grid

#: footprints from layers are grown by this fraction of a cell, so that a cell centre on a
#: wall two buildings share, or in a digitising sliver between them (up to twice this), is
#: inside one of them: the flow finds no gap between touching buildings
TOUCH_MARGIN = 0.01
#: random positions tried for each generated body before giving up
ATTEMPTS_PER_BODY = 5000
_DIM_KEYS = {"disc": ("radius", "thickness"), "cylinder": ("length", "radius"),
             "box": ("length", "width", "height")}
_BODY_KEYS = ("shape", "length", "radius", "thickness", "width", "height", "density",
              "heading", "u", "v", "contact_stiffness")


def needs_expansion(spec: CaseSchema) -> bool:
    """True when the case uses a key that this module resolves."""
    return bool(spec.grid.crs or (spec.bed.file and spec.grid.y is not None)
                or spec.debris_source or any(s.file for s in spec.structures)
                or spec.output.gis)


def expand_sources(spec: CaseSchema, base_dir: Path, source: str) -> CaseSchema:
    """The case with its CRS resolved and its file structures and debris sources expanded.

    Raises
    ------
    CaseError
        A bad or missing CRS, layer or geometry, or bodies that cannot be placed.
    """
    if not needs_expansion(spec):
        return spec
    from flotsim.io import gis

    crs = _resolve_crs(spec, base_dir, source)
    if spec.output.gis:
        if crs is None:
            raise CaseError(f"{source}: output.gis: GIS files need the case's coordinate "
                            "system: give [grid] crs or a georeferenced bed.file",
                            key="output.gis")
        for module in ("rasterio", "geopandas", "pyogrio"):
            gis.require(module, "output.gis", source)
    grid_spec = spec.grid
    if crs is not None:
        grid_spec = spec.grid.model_copy(update={"crs": gis.crs_text(crs)})
    if spec.grid.y is None and (spec.debris_source or any(s.file for s in spec.structures)):
        key = "debris_source" if spec.debris_source else "structures"
        raise CaseError(f"{source}: {key}: GIS layers need a 2D grid (give grid.y)", key=key)
    grid = Grid(spec.grid.x[0], spec.grid.x[1], *(spec.grid.y or (0.0, 1.0)),
                spec.grid.cell_size)
    structures = _expand_structures(spec, grid, crs, base_dir, source)
    debris = list(spec.debris)
    if spec.debris_source:
        debris += _expand_debris(spec, grid, structures, crs, base_dir, source)
    return spec.model_copy(update={"grid": grid_spec, "structures": structures,
                                   "debris": debris, "debris_source": []})


def resolve_path(base_dir: Path, name: str) -> Path:
    """A file name of the case, relative to the case file's folder."""
    path = Path(name)
    return path if path.is_absolute() else base_dir / path


def _resolve_crs(spec: CaseSchema, base_dir: Path, source: str):
    from flotsim.io import gis

    if spec.grid.crs:
        return gis.parse_crs(spec.grid.crs, "grid.crs", source)
    if spec.bed.file and spec.grid.y is not None:
        crs = gis.raster_crs(resolve_path(base_dir, spec.bed.file), "bed.file", source)
        if crs is not None:
            gis.check_projected(crs, "bed.file", source)
        return crs
    return None


# ---------------------------------------------------------------------- structures
def _expand_structures(spec: CaseSchema, grid: Grid, crs, base_dir: Path,
                       source: str) -> list[StructureSpec]:
    out: list[StructureSpec] = []
    for k, st in enumerate(spec.structures):
        if st.file is None:
            out.append(st)
            continue
        out += _layer_structures(st, k, grid, crs, base_dir, source)
    return out


def _layer_structures(st: StructureSpec, k: int, grid: Grid, crs, base_dir: Path,
                      source: str) -> list[StructureSpec]:
    """One structure per polygon (per part of a multipolygon) of a layer that covers a cell
    centre; polygons smaller than the grid resolves are left out."""
    from flotsim.io import gis

    key = f"structures[{k}]"
    path = resolve_path(base_dir, st.file)
    frame = gis.read_layer(path, st.layer, st.where, crs, "polygon", key, source)
    if st.name_field is not None and st.name_field not in frame.columns:
        raise CaseError(f"{source}: {key}.name_field: {path} has no attribute "
                        f"{st.name_field!r} (it has {', '.join(map(str, frame.columns))})",
                        key=f"{key}.name_field")
    stem = st.name or path.stem
    margin = TOUCH_MARGIN * grid.dx
    out, seen = [], set()
    for n, (_, row) in enumerate(frame.iterrows(), start=1):
        label = row[st.name_field] if st.name_field else None
        name = str(label) if label is not None and label == label else f"{stem}-{n}"
        parts = gis.polygon_parts(row.geometry.buffer(margin, join_style="mitre"))
        parts = [p for p in parts if gis.cells_inside(p, grid).any()]
        for p, part in enumerate(parts, start=1):
            part_name = name if len(parts) == 1 else f"{name}-p{p}"
            while part_name in seen:
                part_name = f"{part_name}-{n}"
            seen.add(part_name)
            ring = [(float(x), float(y)) for x, y in gis.keyhole_ring(part)]
            out.append(StructureSpec(name=part_name, polygon=ring))
    return out


# ---------------------------------------------------------------------- debris sources
def _expand_debris(spec: CaseSchema, grid: Grid, structures: list[StructureSpec], crs,
                   base_dir: Path, source: str) -> list[DebrisSpec]:
    out: list[DebrisSpec] = []
    for k, src in enumerate(spec.debris_source):
        key = f"debris_source[{k}]"
        rng = np.random.default_rng(src.seed)
        if src.count is None:
            out += _point_bodies(src, key, rng, crs, base_dir, source)
        else:
            out += _generated_bodies(src, key, rng, grid, structures, out + list(spec.debris),
                                     crs, base_dir, source)
    return out


def _draw(value: Any, rng: np.random.Generator) -> Any:
    """A fixed value, a uniform draw from a ``(min, max)`` range, or 0-360 for ``random``."""
    if isinstance(value, tuple):
        return float(rng.uniform(value[0], value[1]))
    if value == "random":
        return float(rng.uniform(0.0, 360.0))
    return value


def _body(values: dict, key: str, source: str) -> DebrisSpec:
    try:
        return DebrisSpec(**{k: v for k, v in values.items() if v is not None})
    except ValidationError as exc:
        err = exc.errors()[0]
        field = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        where = f"{field}: " if field else ""
        raise CaseError(f"{source}: {key}: body {values.get('name')!r}: {where}{msg}",
                        key=key) from None


def _point_bodies(src, key: str, rng: np.random.Generator, crs, base_dir: Path,
                  source: str) -> list[DebrisSpec]:
    """One body per point of the layer; columns named like the body keys override the
    section's values."""
    from flotsim.io import gis

    path = resolve_path(base_dir, src.file)
    frame = gis.read_layer(path, src.layer, src.where, crs, "point", key, source)
    frame = frame.explode(index_parts=False)
    out = []
    for n, (_, row) in enumerate(frame.iterrows(), start=1):
        values: dict[str, Any] = {"name": f"{src.name}-{n}", "x": float(row.geometry.x),
                                  "y": float(row.geometry.y)}
        for name in _BODY_KEYS:
            value = row[name] if name in frame.columns else None
            if value is None or (isinstance(value, float) and np.isnan(value)):
                value = _draw(getattr(src, name), rng)
            values[name] = value.item() if hasattr(value, "item") else value
        if values["shape"] is not None:
            for name in ("length", "radius", "thickness", "width", "height"):
                if name not in _DIM_KEYS[values["shape"]]:
                    values[name] = None
        out.append(_body(values, key, source))
    return out


def _area(src, key: str, grid: Grid, structures: list[StructureSpec], crs, base_dir: Path,
          source: str):
    """The free area of a generator (shapely): its polygon(s), inside the domain, minus the
    structures."""
    import shapely
    from shapely.geometry import Polygon, box

    from flotsim.io import gis

    gis.require("shapely", f"{key}.polygon", source)
    if src.polygon is not None:
        area = Polygon(src.polygon)
        if not area.is_valid:
            area = shapely.make_valid(area)
    else:
        path = resolve_path(base_dir, src.file)
        frame = gis.read_layer(path, src.layer, src.where, crs, "polygon", key, source)
        area = shapely.union_all(frame.geometry.values)
    area = area.intersection(box(grid.x0, grid.y0, grid.x1, grid.y1))
    if structures:
        area = area.difference(shapely.union_all([Polygon(s.polygon) for s in structures]))
    return area


def _footprint(shape: str, dims: np.ndarray, x: float, y: float, heading: float):
    """Plan-view footprint (shapely) of one body: its exact polygon and its contact capsule."""
    import shapely
    from shapely.geometry import LineString, Point, Polygon

    from flotsim.dem import SHAPE_CODES, capsule, footprint_polygon

    code = np.array([SHAPE_CODES[shape]])
    poly = footprint_polygon(code, dims[None, :], np.array([x]), np.array([y]),
                             np.array([heading]), 16)[0]
    half, radius, offset = capsule(code, dims[None, :])
    a = heading + offset[0]
    d = half[0] * np.array([np.cos(a), np.sin(a)])
    core = (LineString([(x - d[0], y - d[1]), (x + d[0], y + d[1])]) if half[0] > 0
            else Point(x, y))
    return shapely.union(Polygon(poly), core.buffer(radius[0], quad_segs=8))


def _generated_bodies(src, key: str, rng: np.random.Generator, grid: Grid,
                      structures: list[StructureSpec], others: list[DebrisSpec], crs,
                      base_dir: Path, source: str) -> list[DebrisSpec]:
    """``count`` bodies at random positions inside the area, none overlapping another (by
    ``spacing``), a structure or an existing body."""
    import shapely
    import shapely.affinity

    area = _area(src, key, grid, structures, crs, base_dir, source)
    if area.is_empty or area.area <= 0.0:
        raise CaseError(f"{source}: {key}: the area of source {src.name!r} has no free "
                        "space inside the domain", key=key)
    shapely.prepare(area)
    x0, y0, x1, y1 = area.bounds
    placed = _Placed([_footprint(b.shape, _dims(b), b.x, b.y, np.radians(b.heading))
                      for b in others if b.y is not None])
    gap = 0.5 * src.spacing
    out: list[DebrisSpec] = []
    for n in range(1, src.count + 1):
        values = {name: _draw(getattr(src, name), rng) for name in _BODY_KEYS}
        values["name"] = f"{src.name}-{n}"
        dims = np.array([values[k] for k in _DIM_KEYS[src.shape]] + [0.0] * 3)[:3]
        if any(values[k] is None for k in _DIM_KEYS[src.shape]):
            missing = [k for k in _DIM_KEYS[src.shape] if values[k] is None]
            raise CaseError(f"{source}: {key}: a {src.shape} needs "
                            f"{', '.join(_DIM_KEYS[src.shape])}: missing {', '.join(missing)}",
                            key=key)
        heading = np.radians(values["heading"])
        foot0 = _footprint(src.shape, dims, 0.0, 0.0, heading)
        grown0 = foot0.buffer(gap) if gap > 0 else foot0
        for _ in range(ATTEMPTS_PER_BODY):
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
            foot = shapely.affinity.translate(foot0, x, y)
            if not area.contains(foot):
                continue
            grown = shapely.affinity.translate(grown0, x, y) if gap > 0 else foot
            if placed.hits(grown):
                continue
            placed.add(grown)
            values.update(x=float(x), y=float(y))
            out.append(_body(values, key, source))
            break
        else:
            cover = sum(g.area for g in placed.geoms[len(placed.geoms) - len(out):])
            raise CaseError(
                f"{source}: {key}.count: could place only {len(out)} of the {src.count} bodies "
                f"of source {src.name!r} without overlap in its area ({area.area:.4g} m², of "
                f"which the {len(out)} placed cover {cover:.4g} m²): enlarge the area or "
                "lower count (or spacing)", key=f"{key}.count")
    return out


def _dims(body: DebrisSpec) -> np.ndarray:
    return np.array([getattr(body, k) for k in _DIM_KEYS[body.shape]] + [0.0] * 3)[:3]


class _Placed:
    """The footprints placed so far (shapely) and their bounding boxes, an array that grows
    by doubling, so each test of a new footprint reads the boxes without copying them."""

    def __init__(self, geoms: list) -> None:
        self.geoms: list = []
        self._boxes = np.empty((max(64, 2 * len(geoms)), 4))
        for g in geoms:
            self.add(g)

    def add(self, geom) -> None:
        n = len(self.geoms)
        if n == self._boxes.shape[0]:
            self._boxes = np.concatenate([self._boxes, np.empty_like(self._boxes)])
        self._boxes[n] = geom.bounds
        self.geoms.append(geom)

    def hits(self, geom) -> bool:
        """True when ``geom`` intersects one of the placed footprints (bounding boxes
        first)."""
        if not self.geoms:
            return False
        b = self._boxes[:len(self.geoms)]
        gx0, gy0, gx1, gy1 = geom.bounds
        near = np.nonzero((b[:, 0] <= gx1) & (b[:, 2] >= gx0) & (b[:, 1] <= gy1)
                          & (b[:, 3] >= gy0))[0]
        return any(geom.intersects(self.geoms[i]) for i in near)
