"""A misspelt key is reported by name, with the closest accepted key, before the errors it
causes (a required key then looks missing)."""

from __future__ import annotations

import pytest

from flotsim.case import load_case
from flotsim.errors import CaseError

BASE = """name = "t"
[time]
end = 1.0
[grid]
x = [0.0, 10.0]
{grid}
[physics]
{physics}
"""


@pytest.mark.parametrize("grid, physics, key, hint", [
    ("cel_size = 0.1", "", "grid.cel_size", "'cell_size'"),
    ("cell_size = 0.1", "maning = 0.02", "physics.maning", "'manning'"),
    ("cell_size = 0.1", "limitter = 'mc'", "physics.limitter", "'limiter'"),
])
def test_unknown_key_named_first_with_a_suggestion(tmp_path, grid, physics, key, hint):
    path = tmp_path / "case.toml"
    path.write_text(BASE.format(grid=grid, physics=physics))
    with pytest.raises(CaseError) as info:
        load_case(path)
    msg = str(info.value)
    assert f"{key}: unknown key; did you mean {hint}?" in msg
    assert info.value.key == key


def test_unknown_key_without_a_close_match(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(BASE.format(grid="cell_size = 0.1", physics="zzzz = 1"))
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert "physics.zzzz: unknown key (line" in str(info.value)
    assert "did you mean" not in str(info.value)
