"""FieldWriter: layout, CF metadata, values, and readability after a crash."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

import flotsim
from flotsim.io.netcdf import FieldWriter

NX, NY = 7, 4
X = 0.25 + 0.5 * np.arange(NX)
Y = -1.0 + 0.5 * np.arange(NY)
BED = 0.01 * X[None, :] + 0.002 * Y[:, None]
TIMES = [0.0, 0.25, 0.6]
NAMES = ["log", "box-2"]


def _state(k: int) -> dict[str, np.ndarray]:
    depth = 0.1 + 0.01 * k + 1e-3 * np.arange(NX * NY).reshape(NY, NX)
    return {"depth": depth, "level": depth + BED, "u": 0.3 * k + depth, "v": -depth / 3.0}


def _bodies(k: int) -> dict[str, np.ndarray]:
    return {
        "x": np.array([1.0, 2.0]) + 0.1 * k,
        "y": np.array([0.0, 0.2]),
        "heading": np.array([0.1 * k, 0.0]),
        "grounded": np.array([False, k == 2]),
    }


def _write(path, n: int, close: bool = True) -> FieldWriter:
    w = FieldWriter(
        path,
        X,
        Y,
        bed=BED,
        attrs={"title": "test run", "structures_json": [{"name": "wall", "polygon": [[0, 0]]}]},
        bodies=NAMES,
        body_static={"shape": ["cylinder", "box"], "length": [1.0, 0.4], "width": [0.2, 0.3]},
    )
    for k in range(n):
        w.write(TIMES[k], **_state(k), bodies=_bodies(k))
    if close:
        w.close()
    return w


def test_layout_coordinates_and_values(tmp_path):
    path = tmp_path / "fields.nc"
    _write(path, 3)
    with xr.open_dataset(path) as ds:
        assert dict(ds.sizes) == {"time": 3, "y": NY, "x": NX, "body": 2}
        np.testing.assert_array_equal(ds["time"].values, TIMES)
        np.testing.assert_array_equal(ds["x"].values, X)
        np.testing.assert_array_equal(ds["y"].values, Y)
        np.testing.assert_array_equal(ds["bed"].values, BED)
        assert ds["bed"].dims == ("y", "x")
        for name in ("depth", "level", "u", "v"):
            assert ds[name].dims == ("time", "y", "x")
            assert ds[name].dtype == np.float64
            for k in range(3):
                np.testing.assert_array_equal(ds[name].isel(time=k).values, _state(k)[name])
        assert list(ds["body"].values) == NAMES
        assert ds["body_x"].dims == ("time", "body")
        np.testing.assert_array_equal(ds["body_x"].values[2], [1.2, 2.2])
        np.testing.assert_array_equal(ds["body_grounded"].values[:, 1], [0.0, 0.0, 1.0])
        assert list(ds["body_shape"].values) == ["cylinder", "box"]
        np.testing.assert_array_equal(ds["body_length"].values, [1.0, 0.4])


def test_cf_attributes(tmp_path):
    path = tmp_path / "fields.nc"
    _write(path, 1)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["Conventions"] == "CF-1.8"
        assert ds.attrs["title"] == "test run"
        assert ds.attrs["source"] == f"flotsim {flotsim.__version__}"
        assert "created by flotsim" in ds.attrs["history"]
        assert json.loads(ds.attrs["structures_json"])[0]["name"] == "wall"
        assert ds["time"].attrs["units"] == "s"
        assert ds["x"].attrs["units"] == "m"
        assert ds["x"].attrs["standard_name"] == "projection_x_coordinate"
        assert ds["depth"].attrs["units"] == "m"
        assert ds["depth"].attrs["standard_name"] == "sea_floor_depth_below_sea_surface"
        assert ds["level"].attrs["standard_name"] == "water_surface_height_above_reference_datum"
        assert ds["u"].attrs["units"] == "m s-1"
        assert ds["body_heading"].attrs["units"] == "rad"


def test_one_dimensional_run(tmp_path):
    path = tmp_path / "fields.nc"
    bed = 0.05 * X
    with FieldWriter(path, X, bed=bed, attrs={}) as w:
        for k, t in enumerate(TIMES):
            h = np.full(NX, 0.1 * (k + 1))
            w.write(t, h, h + bed, np.zeros(NX), np.zeros(NX))
        assert w.n_records == 3
    with xr.open_dataset(path) as ds:
        assert ds["depth"].dims == ("time", "x")
        assert "y" not in ds.dims and "body" not in ds.dims
        np.testing.assert_array_equal(ds["level"].values[1], 0.2 + bed)


def test_readable_after_sync_without_close(tmp_path):
    path = tmp_path / "fields.nc"
    writer = _write(path, 2, close=False)
    try:
        copy = tmp_path / "copy.nc"
        shutil.copy(path, copy)
        with xr.open_dataset(copy) as ds:
            assert ds.sizes["time"] == 2
            np.testing.assert_array_equal(ds["depth"].values[1], _state(1)["depth"])
        writer.write(TIMES[2], **_state(2), bodies=_bodies(2))
    finally:
        writer.close()
    with xr.open_dataset(path) as ds:
        assert ds.sizes["time"] == 3


def test_readable_after_the_writing_process_dies(tmp_path):
    """A process killed after two writes (no close, no atexit) leaves a valid file."""
    path = tmp_path / "fields.nc"
    script = textwrap.dedent(
        f"""
        import os, sys
        import numpy as np
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from test_io_netcdf import _write
        _write({str(path)!r}, 2, close=False)
        os._exit(9)
        """
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=120)
    assert result.returncode == 9, result.stderr.decode()
    with netCDF4.Dataset(path) as nc:
        assert len(nc.dimensions["time"]) == 2
    with xr.open_dataset(path) as ds:
        np.testing.assert_array_equal(ds["time"].values, TIMES[:2])
        np.testing.assert_array_equal(ds["u"].values[1], _state(1)["u"])
        np.testing.assert_array_equal(ds["body_x"].values[1], _bodies(1)["x"])


def test_bad_writes_are_rejected(tmp_path):
    with FieldWriter(tmp_path / "f.nc", X, Y, bed=BED, bodies=NAMES) as w:
        w.write(1.0, **_state(0))
        with pytest.raises(ValueError, match="does not increase"):
            w.write(1.0, **_state(0))
        with pytest.raises(ValueError, match="depth has shape"):
            w.write(2.0, depth=np.zeros(3), level=BED, u=BED, v=BED)
        with pytest.raises(ValueError, match="bodies\\['x'\\] has shape"):
            w.write(2.0, **_state(0), bodies={"x": np.zeros(3)})
    with pytest.raises(ValueError, match="bed has shape"):
        FieldWriter(tmp_path / "g.nc", X, Y, bed=np.zeros(NX))


def _writer(path, background: bool) -> FieldWriter:
    return FieldWriter(path, X, Y, bed=BED, attrs={"title": "test run"}, bodies=NAMES,
                       body_static={"shape": ["cylinder", "box"]}, background=background)


def test_background_writer_writes_the_same_file(tmp_path):
    """Records written by the writer's own thread hold what the synchronous writer writes,
    although the caller overwrites its arrays as soon as ``write`` returns."""
    files = {}
    for background in (False, True):
        path = tmp_path / f"fields-{background}.nc"
        w = _writer(path, background)
        for k in range(3):
            state = _state(k)
            w.write(TIMES[k], **state, bodies=_bodies(k))
            for a in state.values():
                a[...] = np.nan  # the next step's values, while the record is written
        assert w.n_records == 3
        w.close()
        w.close()  # idempotent
        with xr.open_dataset(path) as ds:
            files[background] = ds.load()
            del files[background].attrs["history"]  # the time of creation, to the second
    xr.testing.assert_identical(files[False], files[True])
    np.testing.assert_array_equal(files[True]["depth"].values[2], _state(2)["depth"])


def test_background_write_error_is_raised_by_the_next_call_and_the_file_closes(tmp_path):
    """A failed record (the disk, say) stops the run at the next write, checkpoint or close,
    as an OSError, and the file still closes with the records before it readable."""
    path = tmp_path / "fields.nc"
    w = _writer(path, True)
    w.write(0.0, **_state(0), bodies=_bodies(0))
    real = w._put

    def fail(*args):
        raise OSError(28, "No space left on device (test)")

    w._put = fail
    w.write(0.25, **_state(1), bodies=_bodies(1))  # returns; the thread fails
    with pytest.raises(OSError, match="No space left"):
        w.checkpoint_state()
    w._put = real
    w.write(0.6, **_state(2), bodies=_bodies(2))
    w._put = fail
    w.write(0.9, **_state(1), bodies=_bodies(1))
    with pytest.raises(OSError, match="No space left"):
        w.close()
    assert not w._ds.isopen()
    with xr.open_dataset(path) as ds:
        np.testing.assert_array_equal(ds["time"].values, [0.0, 0.6])
