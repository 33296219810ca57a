"""A checkpoint keeps the bridge decks' forces of the last step and their impulse, so that
``impulse_on_bridges`` and the deck rows of ``structure_forces.csv`` continue after a resume
as in the uninterrupted run."""

from __future__ import annotations

import numpy as np

from flotsim import load_case
from flotsim.case.build import build_flow_model

CASE = """
name = "deck checkpoint"
[time]
end = 1.0
[grid]
x = [0.0, 20.0]
y = [0.0, 4.0]
cell_size = 0.5
[bed]
elevation = 250.0
[[initial]]
x = [0.0, 8.0]
level = 252.0
[[initial]]
x = [8.0, 20.0]
level = 250.8
[[bridges]]
name = "deck"
polygon = [[10.0, -1.0], [12.0, -1.0], [12.0, 5.0], [10.0, 5.0]]
soffit = 250.9
deck_top = 251.3
"""


def _steps(model, n: int) -> None:
    for _ in range(n):
        model.time_step(model.max_time_step(0.5))


def test_a_checkpoint_keeps_the_decks_forces_and_impulse(tmp_path):
    from flotsim.io.checkpoint import decode_tree, encode_tree

    (tmp_path / "case.toml").write_text(CASE, encoding="utf-8")
    case = load_case(tmp_path / "case.toml")
    whole, resumed = build_flow_model(case), build_flow_model(case)
    _steps(whole, 40)
    assert abs(whole.decks.impulse[0]) > 0.0 and whole.decks.force[0, 2] > 0.0  # submerged
    resumed.restore_state(decode_tree(*encode_tree(whole.checkpoint_state())))
    for name in ("force", "impulse", "last_impulse"):
        assert np.array_equal(getattr(resumed.decks, name), getattr(whole.decks, name)), name
    _steps(whole, 10)
    _steps(resumed, 10)
    assert np.array_equal(resumed.decks.impulse, whole.decks.impulse)
    assert np.array_equal(resumed.level, whole.level)
