"""CsvWriter and write_summary."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from flotsim.io.tables import CsvWriter, write_summary

HEADER = ["time", "gauge", "depth", "level", "u", "v"]


def test_rows_from_columns_read_back_with_pandas(tmp_path):
    path = tmp_path / "gauges.csv"
    names = np.array(["G1", "G,2"])  # a comma must be quoted
    with CsvWriter(path, HEADER) as w:
        for k, t in enumerate([0.0, 0.123456789]):
            depth = np.array([0.1234567891234, 1e-7]) * (k + 1)
            w.write_columns(
                {
                    "time": t,
                    "gauge": names,
                    "depth": depth,
                    "level": depth + 1.0,
                    "u": np.array([np.nan, -2.5]),
                    "v": 0.0,
                }
            )
        assert w.n_rows == 4
    table = pd.read_csv(path, dtype={"gauge": str})
    assert list(table.columns) == HEADER
    assert list(table["gauge"]) == ["G1", "G,2", "G1", "G,2"]
    np.testing.assert_array_equal(table["time"], [0.0, 0.0, 0.123457, 0.123457])
    np.testing.assert_allclose(table["depth"][:2], [0.1234567891234, 1e-7], rtol=1e-9)
    assert np.isnan(table["u"][0]) and table["u"][1] == -2.5
    assert path.read_text().splitlines()[1] == "0.000000,G1,0.123456789,1.12345679,nan,0"


def _reference_text(header, writes, formats=None) -> bytes:
    """The text of ``writes`` as the writer wrote it before it buffered (issue 28): every
    column formatted by Python (``numpy.char.mod``), every row through :mod:`csv`."""
    import csv
    import io

    fmts = {"time": "%.6f", **(formats or {})}
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(header)
    for cols in writes:
        arrays = {h: np.asarray(cols[h]) for h in header}
        n = max([a.size for a in arrays.values() if a.ndim == 1], default=1)
        text = []
        for h in header:
            a = np.broadcast_to(arrays[h], (n,)) if arrays[h].ndim == 0 else arrays[h]
            if a.dtype.kind == "b":
                text.append(a.astype(np.int8).astype(str).tolist())
            elif a.dtype.kind in "iu":
                text.append(np.char.mod("%d", a).tolist())
            elif a.dtype.kind == "f":
                text.append(np.char.mod(fmts.get(h, "%.9g"), a).tolist())
            else:
                text.append(a.astype(str).tolist())
        out.writerows(zip(*text, strict=True))
    return buf.getvalue().encode("utf-8")


def _awkward_writes(rng, n_writes=60, n=40):
    """Row sets with every kind of cell: quoted names, NaN, infinities, -0, subnormals,
    huge and tiny values, ties, integers, booleans, scalars repeated on every row."""
    names = [f"G{k}" for k in range(n)]
    names[1], names[2], names[3] = 'a,"b"', "é", "line\nbreak"
    specials = np.array([np.nan, -np.nan, np.inf, -np.inf, 0.0, -0.0, 5e-324, 1.7e308, 0.5,
                         2.5, 9.999999995, 9.9999999995, 1e-5, 1e-4, 1e16, 123456789.5])
    writes = []
    for k in range(n_writes):
        depth = rng.random(n) * 10.0 ** rng.integers(-12, 12, n)
        depth[: specials.size] = specials if k % 2 else depth[: specials.size]
        writes.append({
            "time": k * 0.0123456789, "gauge": names, "depth": depth,
            "level": np.round(rng.standard_normal(n) * 1e3, 3),
            "u": np.where(rng.random(n) < 0.3, 0.0, rng.standard_normal(n)),
            "v": rng.integers(-9, 9, n) / 8.0, "n": rng.integers(-5, 500, n),
            "flag": rng.random(n) < 0.5,
        })
    writes.append({"time": np.array([1.5, 2.25]), "gauge": "solo", "depth": 1.0,
                   "level": np.array([1, 2]), "u": 0.0, "v": np.float32(0.1), "n": 3,
                   "flag": True})
    return writes


AWKWARD = ["time", "gauge", "depth", "level", "u", "v", "n", "flag"]


@pytest.mark.parametrize("flush_rows", [1, 97, 100_000])
def test_buffered_text_equals_the_unbuffered_text(tmp_path, flush_rows):
    """Whatever the block size, the file holds byte for byte the text of the writer that
    formatted every value with Python and flushed every write."""
    writes = _awkward_writes(np.random.default_rng(7))
    path = tmp_path / "t.csv"
    with CsvWriter(path, AWKWARD, flush_rows=flush_rows) as w:
        for cols in writes:
            w.write_columns(cols)
    assert path.read_bytes() == _reference_text(AWKWARD, writes)
    table = pd.read_csv(path, dtype={"gauge": str})
    assert len(table) == 60 * 40 + 2 == w.n_rows


def test_rows_wait_in_memory_until_a_flush(tmp_path):
    path = tmp_path / "debris.csv"
    w = CsvWriter(path, ["time", "body", "x", "grounded", "step"], flush_rows=5)
    cols = {"time": 1.5, "body": ["a", "b"], "x": [0.5, 1.0],
            "grounded": np.array([True, False]), "step": 7}
    w.write_columns(cols)
    w.write_columns(cols)
    assert len(pd.read_csv(path)) == 0  # 4 rows wait (fewer than 5)
    w.write_columns(cols)  # 6 rows: written
    table = pd.read_csv(path)
    assert len(table) == 6 and path.read_bytes().endswith(b"\n")
    assert list(table["grounded"]) == [1, 0] * 3 and list(table["step"]) == [7] * 6
    w.write_columns(cols)
    w.flush()
    assert len(pd.read_csv(path)) == 8
    w.write_columns(cols)
    w.close()
    w.close()  # idempotent
    assert len(pd.read_csv(path)) == 10


def test_rows_wait_at_most_flush_seconds(tmp_path):
    import time

    path = tmp_path / "g.csv"
    w = CsvWriter(path, ["time", "v"], flush_seconds=0.2)
    w.write_columns({"time": 0.0, "v": 1.0})
    time.sleep(0.3)
    w.write_columns({"time": 1.0, "v": 2.0})  # the first row waited 0.3 s: both written
    assert pd.read_csv(path)["v"].tolist() == [1.0, 2.0]
    w.close()


def test_a_killed_writer_leaves_whole_rows(tmp_path):
    """A process killed (SIGKILL) after 250 rows in blocks of 100 leaves the header and
    exactly the 200 rows of its two blocks, all whole."""
    import subprocess
    import sys

    path = tmp_path / "g.csv"
    code = (
        "import os, signal, numpy as np\n"
        "from flotsim.io.tables import CsvWriter\n"
        f"w = CsvWriter({str(path)!r}, ['time', 'gauge', 'depth'], flush_rows=100)\n"
        "for k in range(25):\n"
        "    w.write_columns({'time': k * 0.01, 'gauge': [f'G{j}' for j in range(10)],\n"
        "                     'depth': np.arange(10) / 3.0})\n"
        "os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=300)
    assert proc.returncode == -9, proc.stderr
    data = path.read_bytes()
    assert data.endswith(b"\n") and data.count(b"\n") == 201
    table = pd.read_csv(path)
    assert len(table) == 200 and table["depth"].notna().all()
    assert table["time"].max() == pytest.approx(0.19)


def test_csvtext_general_format_is_pythons():
    """The compiled ``%.<P>g`` equals Python's ``%`` on values that stress the rounding:
    random over 60 decades, powers of ten and their neighbours, ties, subnormals."""
    from flotsim.io import csvtext

    rng = np.random.default_rng(3)
    powers = 10.0 ** np.arange(-320, 308)
    values = np.concatenate([
        rng.standard_normal(20000) * 10.0 ** rng.integers(-30, 30, 20000),
        powers, np.nextafter(powers, 0.0), np.nextafter(powers, np.inf), -powers[300:340],
        np.arange(-2000, 2000) / 8.0, np.round(rng.random(5000) * 1000, 3),
        (rng.random(2000) * 2e9).round() + 0.5,
        [0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, 9.999999995, 9.9999999995, 0.5, 2.5],
    ])
    for p in (1, 2, 6, 9, 12):
        grid = values[:, None]
        prec = np.array([p])
        digits, exponents, unsure = csvtext.decimals(grid, prec)
        lengths = np.where(unsure, 0, -1).astype(np.int64)  # unsure cells: left empty
        out = np.empty(values.size * (csvtext.float_width(p) + 1), dtype=np.uint8)
        size = csvtext.render(out, np.zeros(1, np.uint8), np.zeros_like(lengths), lengths,
                              grid, prec, digits, exponents, ord(","), ord("\n"))
        got = out[:size].tobytes().decode().split("\n")[:-1]
        want = ["" if u else f"%.{p}g" % v for v, u in zip(values, unsure[:, 0], strict=True)]
        assert got == want, p
    # Python is left only the values near a rounding boundary: few of ordinary ones
    normal = rng.standard_normal((100_000, 1))
    assert csvtext.decimals(normal, np.array([9]))[2].mean() < 1e-4


def test_column_mismatches_are_rejected(tmp_path):
    with CsvWriter(tmp_path / "t.csv", ["time", "a"]) as w:
        with pytest.raises(ValueError, match="missing columns \\['a'\\]"):
            w.write_columns({"time": 0.0})
        with pytest.raises(ValueError, match="unknown \\['b'\\]"):
            w.write_columns({"time": 0.0, "a": 1.0, "b": 2.0})
        with pytest.raises(ValueError, match="different lengths"):
            w.write_columns({"time": [0.0, 1.0], "a": [1.0, 2.0, 3.0]})


def test_summary_is_strict_pretty_json(tmp_path):
    summary = {
        "steps": np.int64(12),
        "max_depth": np.float32(0.5),
        "ok": np.bool_(True),
        "gauges": {"G1": np.array([0.25, np.nan])},
        "wall_time": float("inf"),
        "case": tmp_path / "case.toml",
    }
    path = write_summary(tmp_path / "summary.json", summary)
    text = path.read_text()
    assert text.startswith('{\n  "steps": 12,')
    data = json.loads(text)
    assert data == {
        "steps": 12,
        "max_depth": 0.5,
        "ok": True,
        "gauges": {"G1": [0.25, None]},
        "wall_time": None,
        "case": str(tmp_path / "case.toml"),
    }
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
