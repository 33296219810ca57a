"""Figures and animations from synthetic output folders."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from flotsim import plotting
from flotsim.errors import UserError


def _assert_png(path, name):
    assert path.name == name and path.is_file()
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert min(image.size) > 100
        pixels = np.asarray(image.convert("L"))
    assert pixels.std() > 5  # something was drawn


def test_plot_gauges(run_dir):
    _assert_png(plotting.plot_gauges(run_dir), "gauges.png")


def test_plot_snapshots(run_dir):
    _assert_png(plotting.plot_snapshots(run_dir), "depth_snapshots.png")
    _assert_png(plotting.plot_snapshots(run_dir, times=[0.5, 1.9]), "depth_snapshots.png")


def test_plot_structure_forces(run_dir):
    _assert_png(plotting.plot_structure_forces(run_dir), "structure_forces.png")


def test_plot_run_makes_what_applies(run_dir):
    names = {p.name for p in plotting.plot_run(run_dir)}
    expected = {"gauges.png", "depth_snapshots.png", "structure_forces.png"}
    if (run_dir / "debris.csv").exists():
        expected.add("debris.png")
    assert names == expected


def test_animate_gif(run_dir):
    out = plotting.animate(run_dir, out=run_dir / "movie.gif", fps=5, max_frames=5)
    with Image.open(out) as image:
        assert image.format == "GIF"
        assert image.n_frames == 5


def test_animate_default_name(run_dir):
    out = plotting.animate(run_dir, max_frames=2)
    assert out.parent == run_dir and out.suffix in {".gif", ".mp4"} and out.stat().st_size > 0


@pytest.fixture
def debris_run(make_run):
    """Tables only (gauges, forces, debris), no fields.nc."""
    return make_run(two_d=False, bodies=True, fields=False)


def test_plot_debris(debris_run):
    _assert_png(plotting.plot_debris(debris_run), "debris.png")
    _assert_png(plotting.plot_debris(debris_run, gauge="3"), "debris.png")
    (debris_run / "gauges.csv").unlink()
    _assert_png(plotting.plot_debris(debris_run), "debris.png")  # debris panel only


def test_unknown_gauge_lists_the_gauges(debris_run):
    with pytest.raises(UserError, match="no gauge 'G9'; gauges are G1, G2, 3"):
        plotting.plot_debris(debris_run, gauge="G9")


def test_missing_and_malformed_inputs(tmp_path):
    with pytest.raises(UserError, match="not found"):
        plotting.plot_gauges(tmp_path / "nowhere")
    with pytest.raises(UserError, match="gauges.csv not found"):
        plotting.plot_gauges(tmp_path)
    (tmp_path / "gauges.csv").write_text("time,depth\n0,1\n")
    with pytest.raises(UserError, match="gauges.csv: missing column\\(s\\) gauge"):
        plotting.plot_gauges(tmp_path)
    (tmp_path / "gauges.csv").write_text("time,gauge,depth\n")
    with pytest.raises(UserError, match="no data rows"):
        plotting.plot_gauges(tmp_path)
    (tmp_path / "fields.nc").write_text("not netcdf")
    with pytest.raises(UserError, match="cannot read .*fields.nc"):
        plotting.plot_snapshots(tmp_path)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(UserError, match="holds no flotsim outputs"):
        plotting.plot_run(empty)


def test_snapshot_time_outside_the_record(run_dir):
    with pytest.raises(UserError, match="requested time 9 s is outside"):
        plotting.plot_snapshots(run_dir, times=[9.0])


def test_animation_extension_is_checked(run_dir):
    with pytest.raises(UserError, match="use a .mp4 or .gif"):
        plotting.animate(run_dir, out=run_dir / "movie.avi")
