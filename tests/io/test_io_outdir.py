"""prepare_output_dir: creation, refusal, safe overwrite."""

from __future__ import annotations

import pytest

from flotsim.errors import UserError
from flotsim.io.outdir import prepare_output_dir


def test_creates_missing_directories(tmp_path):
    out = prepare_output_dir(tmp_path / "a" / "b", overwrite=False)
    assert out.is_dir()
    assert prepare_output_dir(out, overwrite=False) == out  # empty: fine again


def test_refuses_a_non_empty_directory(tmp_path):
    (tmp_path / "fields.nc").write_text("old")
    with pytest.raises(
        UserError,
        match=f"output directory {tmp_path} is not empty; use --overwrite to replace its contents",
    ):
        prepare_output_dir(tmp_path, overwrite=False)
    assert (tmp_path / "fields.nc").exists()


def test_overwrite_removes_flotsim_outputs(tmp_path):
    names = ["fields.nc", "gauges.csv", "summary.json", "case.toml", "depth.gif", "g.png"]
    for name in names:
        (tmp_path / name).write_text("old")
    prepare_output_dir(tmp_path, overwrite=True)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("stranger", ["notes.txt", "subdir"])
def test_overwrite_deletes_nothing_if_unknown_entries_exist(tmp_path, stranger):
    (tmp_path / "fields.nc").write_text("old")
    if stranger == "subdir":
        (tmp_path / stranger).mkdir()
    else:
        (tmp_path / stranger).write_text("mine")
    with pytest.raises(
        UserError, match=f"{stranger}.*flotsim did not write|did not write.*{stranger}"
    ):
        prepare_output_dir(tmp_path, overwrite=True)
    assert (tmp_path / "fields.nc").exists() and (tmp_path / stranger).exists()


def test_extra_outputs_extend_the_known_names(tmp_path):
    (tmp_path / "tracks_cam1.csv").write_text("old")
    prepare_output_dir(tmp_path, overwrite=True, extra_outputs=["tracks_*.csv"])
    assert not (tmp_path / "tracks_cam1.csv").exists()


def test_a_file_is_not_a_directory(tmp_path):
    target = tmp_path / "out"
    target.write_text("x")
    with pytest.raises(UserError, match="is a file"):
        prepare_output_dir(target, overwrite=True)
