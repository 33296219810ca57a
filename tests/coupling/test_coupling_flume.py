"""The dam-break flume tests of Xiong et al. (2018) as built-in cases.

Matsutomi et al. (cited in the paper's introduction) observed that floating debris never
outruns the bore front; the coupled model must reproduce that, and carry the log downstream.
"""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.api import build_model
from flotsim.case import builtin
from flotsim.case.families import CASES, DEBRIS
from flotsim.case.load import load_case
from flotsim.coupling import CoupledModel


def test_all_eighteen_tests_of_table_2_are_built_in_in_1d_and_2d():
    names = builtin.names()
    expected = {f"xiong2018-case{k}-{d}" for k, (_, _, logs) in CASES.items() for d in logs}
    assert len(expected) == 18
    assert expected <= set(names)
    assert {n + "-2d" for n in expected} <= set(names)
    assert builtin.DEFAULT_CASE == "xiong2018-case1-D2"
    case = load_case("xiong2018-case4-D3")
    s = case.spec
    assert s.grid.y is None and s.grid.cell_size == 0.01 and s.grid.x == (0.0, 35.5)
    assert [r.level for r in s.initial] == [0.3, 0.1]
    assert s.initial[0].x == (0.0, 5.5)
    body = s.debris[0]
    assert (body.shape, body.length, body.radius, body.x) == ("cylinder", *DEBRIS["D3"][1:],
                                                              6.25)
    assert "ASSUMED" in builtin.text("xiong2018-case4-D3")
    two_d = load_case("xiong2018-case1-D2-2d").spec
    assert two_d.grid.y == (0.0, 1.0) and two_d.debris[0].y == 0.5


@pytest.mark.parametrize(("name", "downstream", "travel"), [
    ("xiong2018-case1-D2", 0.0, 2.0),
    ("xiong2018-case2-D3", 0.1, 0.5),
])
def test_debris_never_outruns_the_bore_and_is_carried_downstream(name, downstream, travel):
    model = build_model(load_case(name))
    assert isinstance(model, CoupledModel)
    grid = model.flow.grid
    b = model.bodies
    x0 = b.x[0]
    assert model.fluid_forces(0.0).grounded[0] == (downstream == 0.0)
    passed = False
    worst = np.inf
    while model.time < 3.0:
        model.time_step(min(model.max_time_step(0.8), 3.0 - model.time))
        h = model.flow.depth[0]
        front = grid.x[np.flatnonzero(h > downstream + (1e-3 if downstream == 0 else 5e-3))
                       .max()]
        if front > b.x[0]:
            passed = True
        if passed:
            worst = min(worst, front - b.x[0])
            # no faster than the flow (a few per cent of lag while the flow decelerates)
            assert b.u[0] <= 1.02 * np.max(model.flow.u)
    assert passed
    assert worst > -grid.dx, worst  # behind the front (within the front's one-cell resolution)
    assert b.x[0] - x0 > travel
    assert b.u[0] > 0.0
