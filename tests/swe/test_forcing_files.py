"""Reading sides forced from files (issue 30): layouts, CF time, time_offset, crs, the values
beyond the end stations, segments, gauge lines, and the bad inputs (exit 2, one ``error:``
line naming the key)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from flotsim.api import build_model
from flotsim.case.load import load_case, loads
from flotsim.cli import main
from flotsim.errors import CaseError
from flotsim.swe.forcing_files import SideProfile

CASE = """
name = "forced"
[time]
end = 10.0
[grid]
x = [0.0, 100.0]
y = [0.0, 50.0]
cell_size = 10.0
{crs}
[bed]
elevation = {bed}
[[initial]]
level = {still}
[boundaries]
west = {west}
"""


def _stations(path, t, y, level, x=None, **extra):
    """A station NetCDF: ``level`` (nt, n) at ``(x, y)``."""
    n = len(y)
    data = {"eta": (("time", "station"), np.asarray(level, float)),
            "x": ("station", np.full(n, -5.0) if x is None else np.asarray(x, float)),
            "y": ("station", np.asarray(y, float))}
    for k, v in extra.items():
        data[k] = (("time", "station"), np.asarray(v, float))
    xr.Dataset(data, coords={"time": ("time", np.asarray(t, float), {"units": "s"})}
               ).to_netcdf(path)


def _model(tmp_path, west: str, bed: float = 250.0, still: float = 251.0, crs: str = ""):
    (tmp_path / "case.toml").write_text(CASE.format(west=west, bed=bed, still=still,
                                                    crs=crs))
    return build_model(load_case(tmp_path / "case.toml"))


def _ghost_levels(flow, t: float) -> np.ndarray:
    """The west ghost cells' levels (m, absolute) filled for time ``t``."""
    flow.time = t
    flow._fill_ghosts(0.0)
    return flow._eta[1:-1, 0] + flow.datum


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_level_side_between_and_beyond_stations(tmp_path, bed):
    """Stations at y = 10 and 30 m: linear between them, held beyond them (cells at y = 5
    and 45 m), linear in time between rows; the stations' x does not matter."""
    _stations(tmp_path / "s.nc", [0.0, 20.0], [10.0, 30.0],
              [[bed + 1.0, bed + 2.0], [bed + 3.0, bed + 6.0]], x=[-40.0, 7.0])
    flow = _model(tmp_path, '{ type = "level", file = "s.nc", variable = "eta" }', bed,
                  bed + 1.0)
    got = _ghost_levels(flow, 5.0)  # a quarter of the way: 1.5 at y = 10, 3 at y = 30
    expected = np.interp([5.0, 15.0, 25.0, 35.0, 45.0], [10.0, 30.0], [1.5, 3.0]) + bed
    assert np.allclose(got, expected, rtol=0, atol=1e-12)


def test_dates_reference_time_time_offset_and_offset(tmp_path):
    """Time in minutes since a date; reference_time sets t = 0 an hour after that date and
    time_offset 60 s more: at run t = 0 the file's minute 61 (level 61), plus offset."""
    t = np.arange(0.0, 200.0)
    level = np.tile(t[:, None], (1, 2))
    ds = xr.Dataset({"eta": (("time", "station"), level), "x": ("station", [-5.0, -5.0]),
                     "y": ("station", [0.0, 50.0])},
                    coords={"time": ("time", t, {"units": "minutes since 2011-03-11 05:46"})})
    ds.to_netcdf(tmp_path / "d.nc")
    flow = _model(tmp_path, '{ type = "level", file = "d.nc", variable = "eta", '
                  'reference_time = "2011-03-11T06:46:00", time_offset = 60.0, '
                  'offset = 250.0 }', bed=0.0, still=0.0)
    assert np.allclose(_ghost_levels(flow, 0.0), 250.0 + 61.0, atol=1e-9)
    assert np.allclose(_ghost_levels(flow, 30.0), 250.0 + 61.5, atol=1e-9)


def test_station_positions_in_another_crs(tmp_path):
    """Stations given in longitude, latitude (EPSG:4326) on a UTM grid: transformed, they
    sit at y = 10 and 40 m of the grid."""
    from pyproj import Transformer

    x0, y0 = 500000.0, 4000000.0
    tr = Transformer.from_crs("EPSG:32610", "EPSG:4326", always_xy=True)
    lon, lat = tr.transform([x0 - 5.0, x0 - 5.0], [y0 + 10.0, y0 + 40.0])
    _stations(tmp_path / "g.nc", [0.0, 20.0], [0.0, 0.0], [[1.0, 4.0], [1.0, 4.0]])
    with xr.open_dataset(tmp_path / "g.nc") as ds:
        ds = ds.load()
    ds["x"] = ("station", np.asarray(lon))
    ds["y"] = ("station", np.asarray(lat))
    ds.to_netcdf(tmp_path / "geo.nc")
    text = CASE.format(west='{ type = "level", file = "geo.nc", variable = "eta", '
                       'crs = "EPSG:4326" }', bed=0.0, still=1.0, crs='crs = "EPSG:32610"')
    text = text.replace("x = [0.0, 100.0]", f"x = [{x0}, {x0 + 100.0}]").replace(
        "y = [0.0, 50.0]", f"y = [{y0}, {y0 + 50.0}]")
    flow = build_model(loads(text, base_dir=tmp_path))
    assert np.allclose(_ghost_levels(flow, 0.0), [1.0, 1.5, 2.5, 3.5, 4.0], atol=1e-6)


def test_a_segment_forced_from_a_gauges_csv_with_positions(tmp_path):
    """A level segment from 20 to 50 m forced by a CSV in gauges.csv's layout with x, y
    columns; the rest of the side stays a wall."""
    rows = [(t, name, y, 260.0 + y / 10.0 + t) for t in (0.0, 10.0)
            for name, y in (("a", 20.0), ("b", 50.0))]
    pd.DataFrame([{"time": t, "gauge": n, "x": -5.0, "y": y, "level": lv}
                  for t, n, y, lv in rows]).to_csv(tmp_path / "g.csv", index=False)
    flow = _model(tmp_path, '"wall"\n[[boundary_segments]]\nside = "west"\nfrom = 20.0\n'
                  'to = 50.0\ntype = "level"\nfile = "g.csv"\nvariable = "level"\n')
    got = _ghost_levels(flow, 5.0)
    assert np.allclose(got[2:], [267.5, 268.5, 269.5], atol=1e-12)
    from flotsim.swe.kernels import PRESCRIBED, SOLID

    assert list(flow._kind[1:-1, 0]) == [SOLID, SOLID] + [PRESCRIBED] * 3


def test_gauge_lines_expand_into_gauges(tmp_path):
    case = loads(CASE.format(west='"wall"', bed=0.0, still=1.0, crs="") + """
[[gauge_lines]]
name = "row"
from = [5.0, 5.0]
to = [5.0, 45.0]
spacing = 20.0
""")
    assert [(g.name, g.x, g.y) for g in case.spec.gauges] == [
        ("row-1", 5.0, 5.0), ("row-2", 5.0, 25.0), ("row-3", 5.0, 45.0)]
    assert case.spec.gauge_lines == []


def test_profile_holds_its_end_rows_and_points():
    p = SideProfile(np.array([0.0, 1.0]), np.array([0.0, 1.0]),
                    np.array([[0.0, 1.0], [2.0, 3.0]]))
    value, u, v = p.at(2.0, np.array([-1.0, 0.5, 5.0]))
    assert np.array_equal(value, [2.0, 2.5, 3.0]) and u is None and v is None


# ---------------------------------------------------------------------- bad input
def _cli_error(tmp_path, capsys, west: str) -> str:
    (tmp_path / "case.toml").write_text(CASE.format(west=west, bed=250.0, still=251.0,
                                                    crs=""))
    rc = main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"),
               "--quiet", "--no-plots"])
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("west, make, words", [
    # every station beyond the north end of the side
    ('{ type = "wave", file = "s.nc", variable = "eta" }',
     dict(y=[60.0, 90.0]), ("boundaries.west.file", "outside the west side")),
    # the file ends at 5 s, the run at 10 s
    ('{ type = "wave", file = "s.nc", variable = "eta" }',
     dict(t=[0.0, 5.0]), ("boundaries.west.file", "0..10 s")),
    # time_offset moves the run before the file's start
    ('{ type = "level", file = "s.nc", variable = "eta", time_offset = -1.0 }',
     dict(), ("boundaries.west.file", "time.end")),
    ('{ type = "wave", file = "s.nc", variable = "level" }',
     dict(), ("boundaries.west.variable", "no variable 'level'")),
    ('{ type = "wave", file = "s.nc", variable = "eta", u = "speed" }',
     dict(), ("boundaries.west.u", "no variable 'speed'")),
    # a velocity without a level
    ('{ type = "wave", file = "s.nc", u = "u" }',
     dict(), ("boundaries.west", "a velocity without a level", "variable")),
    # NaN at 12 s is outside the run (0..10 s): fine; NaN at 6 s is inside it
    ('{ type = "wave", file = "s.nc", variable = "eta" }',
     dict(t=[0.0, 6.0, 12.0], nan=1), ("boundaries.west.variable", "NaN", "t = 6")),
    ('{ type = "discharge", file = "s.nc", variable = "eta", u = "u" }',
     dict(), ("boundaries.west", "takes no velocity")),
])
def test_bad_forcing_files_exit_2_naming_the_key(tmp_path, capsys, west, make, words):
    t = make.get("t", [0.0, 20.0])
    y = make.get("y", [10.0, 30.0])
    level = np.full((len(t), 2), 251.0)
    if "nan" in make:
        level[make["nan"], 0] = np.nan
    _stations(tmp_path / "s.nc", t, y, level, u=np.zeros((len(t), 2)))
    line = _cli_error(tmp_path, capsys, west)
    for w in words:
        assert w in line, (w, line)


def test_nan_outside_the_run_window_is_not_used(tmp_path):
    level = np.full((3, 2), 251.0)
    level[2, 0] = np.nan  # at 30 s, after the run's 10 s and after the row at 20 s
    _stations(tmp_path / "s.nc", [0.0, 20.0, 30.0], [10.0, 30.0], level)
    flow = _model(tmp_path, '{ type = "wave", file = "s.nc", variable = "eta" }')
    assert np.allclose(_ghost_levels(flow, 9.0), 251.0)


def test_gauges_csv_without_positions_or_case_toml_names_the_file(tmp_path):
    pd.DataFrame({"time": [0.0, 20.0], "gauge": ["a", "a"], "level": [1.0, 1.0]}
                 ).to_csv(tmp_path / "g.csv", index=False)
    with pytest.raises(CaseError, match=r"boundaries\.west\.file.*case\.toml"):
        _model(tmp_path, '{ type = "level", file = "g.csv", variable = "level" }')


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_discharge_varying_along_the_side_enters_exactly(tmp_path, bed):
    """q from 0.1 to 0.3 m^2/s between stations at y = 5 and 45 m (the cell centres): the
    inflow is the sum of the cells' q times their width, to round-off."""
    from flotsim.validation.core import run_to

    _stations(tmp_path / "q.nc", [0.0, 20.0], [5.0, 45.0], [[0.1, 0.3], [0.1, 0.3]])
    flow = _model(tmp_path, '{ type = "discharge", file = "q.nc", variable = "eta" }', bed,
                  bed + 1.0)
    run_to(flow, 2.0, 0.5)
    q = np.interp(flow.grid.y, [5.0, 45.0], [0.1, 0.3])
    assert -flow.boundary_outflow == pytest.approx(q.sum() * flow.grid.dy * 2.0, rel=1e-12)


def test_unit_discharges_hu_hv_prescribe_a_level_sides_velocity(tmp_path):
    """hu, hv on a level side: the ghost cells carry exactly those discharges where the
    file's level is wet."""
    n = 2
    _stations(tmp_path / "s.nc", [0.0, 20.0], [0.0, 50.0], np.full((2, n), 252.0),
              hu=np.full((2, n), 0.4), hv=np.full((2, n), -0.1))
    flow = _model(tmp_path, '{ type = "level", file = "s.nc", variable = "eta", hu = "hu", '
                  'hv = "hv" }')
    _ghost_levels(flow, 1.0)
    assert np.allclose(flow._qx[1:-1, 0], 0.4, rtol=1e-14)
    assert np.allclose(flow._qy[1:-1, 0], -0.1, rtol=1e-14)


def test_stations_pattern_selects_the_side_stations_of_a_gauges_csv(tmp_path):
    """An outer run's gauges.csv holds a side's row and an interior gauge: ``stations``
    keeps the row; the positions come from its case.toml (a gauge line)."""
    (tmp_path / "outer").mkdir()
    (tmp_path / "outer" / "case.toml").write_text("""
[grid]
x = [-20.0, 100.0]
y = [0.0, 50.0]
[[gauges]]
name = "inside"
x = 50.0
y = 25.0
[[gauge_lines]]
name = "w"
from = [-5.0, 5.0]
to = [-5.0, 45.0]
spacing = 40.0
""")
    rows = [{"time": t, "gauge": g, "depth": 1.0, "level": lv + t, "u": 0.0, "v": 0.0}
            for t in (0.0, 20.0) for g, lv in (("w-1", 1.0), ("inside", 9.0), ("w-2", 3.0))]
    pd.DataFrame(rows).to_csv(tmp_path / "outer" / "gauges.csv", index=False)
    flow = _model(tmp_path, '{ type = "level", file = "outer/gauges.csv", variable = "level"'
                  ', stations = "w-*" }', bed=0.0, still=1.0)
    assert np.allclose(_ghost_levels(flow, 0.0), [1.0, 1.5, 2.0, 2.5, 3.0], atol=1e-12)


def test_a_grid_file_in_longitude_latitude(tmp_path):
    """A (time, lat, lon) grid whose level is linear in longitude and latitude, on a UTM
    case: the west ghost cells get the level at their own centres (transformed into the
    file's CRS), to the interpolation's round-off on a linear field."""
    from pyproj import Transformer

    x0, y0 = 500000.0, 4000000.0
    to_geo = Transformer.from_crs("EPSG:32610", "EPSG:4326", always_xy=True)
    lon0, lat0 = to_geo.transform(x0 - 50.0, y0 - 50.0)
    lon = lon0 + np.linspace(0.0, 0.003, 7)
    lat = lat0 + np.linspace(0.0, 0.002, 5)

    def level(lo, la):
        return 1.0 + 100.0 * (lo - lon0) + 300.0 * (la - lat0)

    field = level(lon[None, :], lat[:, None])
    xr.Dataset({"eta": (("time", "lat", "lon"), np.stack([field, field]))},
               coords={"time": ("time", [0.0, 20.0], {"units": "s"}), "lat": lat,
                       "lon": lon}).to_netcdf(tmp_path / "geo.nc")
    text = CASE.format(west='{ type = "level", file = "geo.nc", variable = "eta", '
                       'crs = "EPSG:4326" }', bed=0.0, still=1.0, crs='crs = "EPSG:32610"')
    text = text.replace("x = [0.0, 100.0]", f"x = [{x0}, {x0 + 100.0}]").replace(
        "y = [0.0, 50.0]", f"y = [{y0}, {y0 + 50.0}]")
    flow = build_model(loads(text, base_dir=tmp_path))
    lo, la = to_geo.transform(np.full(5, x0 - 5.0), y0 + flow.grid.y - y0)
    assert np.allclose(_ghost_levels(flow, 0.0), level(np.asarray(lo), np.asarray(la)),
                       rtol=0, atol=1e-9)


def test_a_checkpoint_of_a_forced_run_resumes_bitwise(tmp_path):
    """A run with a side forced from stations, checkpointed at 4 s (encoded as a checkpoint
    file is), restored into a model built afresh from the case and continued to 10 s, is
    the uninterrupted run bit for bit."""
    from flotsim.io.checkpoint import decode_tree, encode_tree
    from flotsim.validation.core import run_to

    t = [0.0, 5.0, 20.0]
    _stations(tmp_path / "s.nc", t, [0.0, 50.0],
              [[251.0, 251.0], [251.4, 251.1], [251.0, 251.0]], u=np.zeros((3, 2)),
              v=np.full((3, 2), 0.05))
    west = '{ type = "wave", file = "s.nc", variable = "eta", u = "u", v = "v" }'
    ref = _model(tmp_path, west)
    run_to(ref, 4.0, 0.8)  # its steps land on 4 s too
    run_to(ref, 10.0, 0.8)
    first = _model(tmp_path, west)
    run_to(first, 4.0, 0.8)
    meta, arrays = encode_tree(first.checkpoint_state())
    again = _model(tmp_path, west)
    again.restore_state(decode_tree(meta, arrays))
    run_to(again, 10.0, 0.8)
    assert np.array_equal(again.level, ref.level) and again.time == ref.time
    assert np.array_equal(again.discharge[0], ref.discharge[0])
    assert np.max(np.abs(ref.level - 251.0)) > 0.05  # the wave came in
