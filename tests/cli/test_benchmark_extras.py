"""Every script of ``benchmarks/`` starts on the core install (the ``dependencies`` of
pyproject.toml), or says in one line which extra it needs and exits with code 2.

The optional packages are blocked (``sys.modules[name] = None``) in one child process, which
runs each script's ``--help`` (scripts with an argument parser) or imports it (the others,
whose arguments are numbers), so no model is run."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import SRC

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"

#: the top-level modules of the extras of pyproject.toml (and of the test extra's hypothesis)
OPTIONAL = ("rasterio", "geopandas", "pyogrio", "shapely", "pyproj", "pyvista", "dask",
            "distributed", "cv2", "clawpack", "hypothesis")

#: scripts that cannot start without an extra, and which
NEEDS = {"bench_nthmp.py": "gis", "seaside_schemes.py": "gis", "bench_ensemble.py": "ensemble",
         "fuzz_case.py": "test"}

_CHILD = r"""
import contextlib, io, json, os, runpy, sys, traceback
for name in sys.argv[1].split(","):
    sys.modules[name] = None  # import name -> ImportError, find_spec(name) -> None
results = []
for path, argv, as_main in json.loads(sys.argv[2]):
    out, err = io.StringIO(), io.StringIO()
    saved_path, saved_argv = list(sys.path), list(sys.argv)
    sys.argv = [path, *argv]
    sys.path.insert(0, os.path.dirname(path))
    code = 0
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            runpy.run_path(path, run_name="__main__" if as_main else "imported")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if isinstance(exc.code, str):
            err.write(exc.code + "\n")
    except BaseException:
        code = "traceback"
        err.write(traceback.format_exc())
    finally:
        sys.path[:], sys.argv[:] = saved_path, saved_argv
    results.append({"script": os.path.basename(path), "argv": argv, "code": code,
                    "stderr": err.getvalue()})
print(json.dumps(results))
"""


def _message(script: str, extra: str) -> re.Pattern:
    return re.compile(rf'{re.escape(script)} needs the {extra} extra[^:]*: '
                      rf'pip install "flotsim\[{extra}\]"')


def _run(runs: list[tuple[str, list[str], bool]]) -> list[dict]:
    env = {**os.environ, "PYTHONPATH": str(SRC), "NUMBA_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", _CHILD, ",".join(OPTIONAL), json.dumps(runs)],
                          capture_output=True, text=True, timeout=300, env=env,
                          cwd=BENCHMARKS)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def _scripts() -> list[Path]:
    return sorted(p for p in BENCHMARKS.glob("*.py") if not p.name.startswith("_"))


def test_every_benchmark_starts_without_the_extras_or_names_the_one_it_needs():
    runs = []
    for path in _scripts():
        parses = "ArgumentParser" in path.read_text()
        # --help for scripts with a parser; the others take numbers: imported only
        runs.append((str(path), ["--help"] if parses else [], parses))
    results = _run(runs)
    assert {r["script"] for r in results} >= set(NEEDS) | {"bench_town.py", "bench_swe.py"}
    for r in results:
        extra = NEEDS.get(r["script"])
        if extra is None:
            assert r["code"] == 0, r
            assert "needs the" not in r["stderr"], r
        else:
            lines = r["stderr"].splitlines()
            assert r["code"] == 2 and len(lines) == 1, r
            assert _message(r["script"], extra).fullmatch(lines[0]), r


def test_options_that_need_an_extra_say_so(tmp_path):
    data = tmp_path / "data"
    (data / "monai_valley_bp7").mkdir(parents=True)
    runs = [(str(BENCHMARKS / "bench_maxima.py"), ["--case", "seaside", "--data", str(data)],
             True),
            (str(BENCHMARKS / "compare_schemes.py"),
             ["--data", str(data), "--only", "monai", "--out", str(tmp_path / "out")], True)]
    for r in _run(runs):
        lines = r["stderr"].splitlines()
        assert r["code"] == 2 and len(lines) == 1, r
        assert _message(r["script"], "gis").fullmatch(lines[0]), r


def test_missing_finds_only_absent_modules():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from _extras import missing
    finally:
        sys.path.remove(str(BENCHMARKS))
    assert missing("numpy", "json") == []
    assert missing("numpy", "flotsim_no_such_module") == ["flotsim_no_such_module"]


@pytest.mark.parametrize("angle", [0.0, 30.0, 45.0])
def test_town_without_shapely_is_the_town_with_it(angle):
    """``bench_town.town_blocks`` (NumPy) gives shapely's rotated boxes bit for bit."""
    affinity = pytest.importorskip("shapely.affinity")
    box = pytest.importorskip("shapely.geometry").box
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from bench_town import town_blocks
    finally:
        sys.path.remove(str(BENCHMARKS))
    centre, area = (240.0, 150.0), box(150.0, 20.0, 330.0, 280.0)
    expected = []
    for x in np.arange(60.0, 420.0, 30.0):
        for y in np.arange(-60.0, 360.0, 22.0):
            b = affinity.rotate(box(x, y, x + 20.0, y + 12.0), angle, origin=centre)
            if area.contains(b):
                expected.append(np.asarray(b.exterior.coords)[:-1])
    got = [s.polygon for s in town_blocks(angle)]
    assert len(got) == len(expected) > 50
    for a, b in zip(got, expected, strict=True):
        assert a.tobytes() == b.tobytes()
