"""ESRI ASCII grids: round trip, bilinear sampling, malformed files."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.errors import UserError
from flotsim.io.raster import Raster, read_esri_ascii, write_esri_ascii

HEADER = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 10\ncellsize 2\n"


def _linear(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 0.3 + 0.07 * x[None, :] - 0.02 * y[:, None]


@pytest.fixture
def linear_raster(tmp_path) -> tuple[Raster, np.ndarray, np.ndarray]:
    x = 100.0 + 0.5 * np.arange(9) + 0.25
    y = -4.0 + 0.5 * np.arange(6) + 0.25
    path = write_esri_ascii(tmp_path / "bed.asc", x, y, _linear(x, y))
    return read_esri_ascii(path), x, y


def test_round_trip_is_exact(linear_raster):
    raster, x, y = linear_raster
    np.testing.assert_array_equal(raster.x, x)
    np.testing.assert_array_equal(raster.y, y)
    np.testing.assert_array_equal(raster.values, _linear(x, y))
    assert raster.values.dtype == np.float64
    assert raster.shape == (6, 9)
    assert raster.cellsize == 0.5


def test_bilinear_sampling_of_a_linear_field_is_exact(linear_raster):
    raster, x, y = linear_raster
    # a finer, offset grid reaching into the half-cell margins at both ends
    xc = np.linspace(x[0] - 0.24, x[-1] + 0.24, 23)
    yc = np.linspace(y[0] - 0.25, y[-1] + 0.25, 17)
    out = raster.sample(xc, yc)
    assert out.shape == (17, 23)
    np.testing.assert_allclose(out, _linear(xc, yc), rtol=0, atol=1e-12)


def test_sampling_at_the_raster_centres_returns_the_values(linear_raster):
    raster, x, y = linear_raster
    np.testing.assert_array_equal(raster.sample(x, y), raster.values)


def test_rows_are_stored_south_first_and_nodata_is_nan(tmp_path):
    path = tmp_path / "g.asc"
    path.write_text(HEADER + "NODATA_value -9999\n1 2 3\n4 -9999 6\n")
    r = read_esri_ascii(path)
    np.testing.assert_array_equal(r.x, [1.0, 3.0, 5.0])
    np.testing.assert_array_equal(r.y, [11.0, 13.0])
    np.testing.assert_array_equal(r.values[1], [1.0, 2.0, 3.0])  # first file row: north
    assert np.isnan(r.values[0, 1])


def test_header_is_case_insensitive_and_accepts_centres_and_wrapped_rows(tmp_path):
    path = tmp_path / "g.asc"
    path.write_text("NCOLS 3\nNRows 2\nXLLCENTER 1\nyllCenter 11\nCELLSIZE 2\n1 2 3 4\n5 6\n")
    r = read_esri_ascii(path)
    np.testing.assert_array_equal(r.x, [1.0, 3.0, 5.0])
    np.testing.assert_array_equal(r.values, [[4.0, 5.0, 6.0], [1.0, 2.0, 3.0]])


def test_nodata_in_the_sampled_area_is_an_error(tmp_path):
    path = tmp_path / "holes.asc"
    path.write_text(HEADER + "NODATA_value -9999\n1 2 3\n4 -9999 6\n")
    r = read_esri_ascii(path)
    np.testing.assert_array_equal(r.sample([1.0], [13.0]), [[1.0]])  # zero weight on hole
    with pytest.raises(UserError, match="holes.asc.*no data"):
        r.sample(np.array([2.5, 3.0]), np.array([11.5]))


@pytest.mark.parametrize(
    ("xc", "yc"),
    [([-0.1, 1.0], [12.0]), ([1.0, 6.2], [12.0]), ([1.0], [9.8]), ([1.0], [14.3])],
)
def test_target_outside_the_raster_is_an_error(tmp_path, xc, yc):
    path = tmp_path / "small.asc"
    path.write_text(HEADER + "1 2 3\n4 5 6\n")
    r = read_esri_ascii(path)
    r.sample([0.0, 6.0], [10.0, 14.0])  # the extent itself is fine
    with pytest.raises(UserError, match="small.asc.*outside its extent"):
        r.sample(np.array(xc), np.array(yc))


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("ncols 3\nnrows 2\nxllcorner 0\ncellsize 2\n1 2 3\n4 5 6\n", "'yllcorner'.*missing"),
        ("nrows 2\nxllcorner 0\nyllcorner 0\ncellsize 2\n1 2 3\n4 5 6\n", "'ncols'.*missing"),
        (HEADER + "1 2 3\n4 5\n", "expected nrows\\*ncols = 2\\*3 = 6 values.*found 5"),
        (HEADER + "1 2 3\n4 5 6\n7\n", "found 7"),
        (HEADER + "1 2 3\n4 x5 6\n", "line 7: value 'x5' is not a number"),
        (HEADER.replace("cellsize 2", "cellsize two"), "line 5: .*'cellsize'"),
        (HEADER.replace("cellsize 2", "cellsize -2") + "1 2 3\n4 5 6\n", "positive"),
        (HEADER.replace("ncols 3", "ncols 2.5") + "1 2 3\n4 5 6\n", "positive integer"),
        ("colour red\n" + HEADER, "line 1: unknown header key 'colour'"),
        (HEADER + "ncols 3\n1 2 3\n4 5 6\n", "line 6: header key 'ncols' given twice"),
        ("", "'ncols'.*missing"),
    ],
)
def test_malformed_files_name_the_file(tmp_path, text, pattern):
    path = tmp_path / "broken.asc"
    path.write_text(text)
    with pytest.raises(UserError, match=f"broken.asc.*{pattern}"):
        read_esri_ascii(path)


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(UserError, match="raster file .*nowhere.asc not found"):
        read_esri_ascii(tmp_path / "nowhere.asc")


def test_writer_rejects_non_square_or_wrongly_shaped_grids(tmp_path):
    x, y = np.arange(3.0), np.arange(2.0) * 2.0
    with pytest.raises(UserError, match="uniform square cells"):
        write_esri_ascii(tmp_path / "a.asc", x, y, np.zeros((2, 3)))
    with pytest.raises(UserError, match="shape"):
        write_esri_ascii(tmp_path / "a.asc", x, x, np.zeros((2, 3)))


def test_writer_round_trips_nan_as_nodata(tmp_path):
    x = y = np.array([0.5, 1.5])
    values = np.array([[1.0, np.nan], [3.0, 4.0]])
    r = read_esri_ascii(write_esri_ascii(tmp_path / "n.asc", x, y, values))
    np.testing.assert_array_equal(r.values, values)
