"""``[[initial]] solitary``: the analytic profile, and the wave's speed in the model."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.analytic.solitary import solitary_celerity, solitary_wave
from flotsim.api import build_model
from flotsim.case.load import loads
from flotsim.errors import CaseError
from flotsim.validation.core import run_to

G = 9.81


def _case(direction="+x", crest="crest_x = 30.0", bed=-30.0, y=True):
    grid_y = "y = [0.0, 1.0]" if y else ""
    if direction.endswith("y"):
        grid = "x = [0.0, 1.0]\ny = [0.0, 100.0]"
    else:
        grid = f"x = [0.0, 100.0]\n{grid_y}"
    return loads(f"""
[time]
end = 5.0
[grid]
{grid}
cell_size = 0.1
[bed]
elevation = {bed}
[[initial]]
level = {bed + 1.0}
solitary = {{ height = 0.1, depth = 1.0, {crest}, direction = "{direction}" }}
""")


def test_profile_is_the_analytic_solitary_wave_far_from_zero():
    flow = build_model(_case())
    x = flow.grid.x
    eta, q = solitary_wave(x - 30.0, 0.1, 1.0, G)
    k = np.sqrt(3 * 0.1 / 4.0)
    assert np.allclose(flow.level[0] - (-29.0), 0.1 / np.cosh(k * (x - 30.0)) ** 2, atol=1e-12)
    assert np.allclose(flow.level[0], -29.0 + eta, atol=1e-12)
    c = np.sqrt(G * 1.1)
    assert np.allclose(flow.discharge[0][0], c * eta, rtol=1e-12, atol=1e-15)
    assert np.all(flow.v == 0.0)


@pytest.mark.parametrize("direction, crest", [("-x", "crest_x = 70.0"),
                                              ("+y", "crest_y = 30.0"),
                                              ("-y", "crest_y = 70.0")])
def test_directions(direction, crest):
    flow = build_model(_case(direction, crest))
    along = flow.grid.x if direction.endswith("x") else flow.grid.y
    c0 = float(crest.split("=")[1])
    sign = 1.0 if direction[0] == "+" else -1.0
    eta, q = solitary_wave(sign * (along - c0), 0.1, 1.0, G)
    if direction.endswith("x"):
        assert np.allclose(flow.level[0] + 29.0, eta, atol=1e-12)
        assert np.allclose(flow.discharge[0][0], sign * q, atol=1e-12)
    else:
        assert np.allclose(flow.level[:, 0] + 29.0, eta, atol=1e-12)
        assert np.allclose(flow.discharge[1][:, 0], sign * q, atol=1e-12)


def test_wave_moves_at_the_solitary_celerity():
    """The centroid of the hump moves at c = sqrt(g (d + H)) (within 1 %, measured 1.5e-5).

    Without dispersion the shallow-water crest runs faster than the hump, at its
    characteristic speed u + sqrt(g h) = c H / (d + H) + c at the crest (within 2 % over the
    first second, measured 0.9 %): the crest speed checks the initial velocity."""
    flow = build_model(_case(y=False))
    x = flow.grid.x

    def centroid():
        eta = flow.level[0] + 29.0
        return float((x * eta).sum() / eta.sum())

    def crest():
        k = int(np.argmax(flow.level[0]))
        # parabola through the three highest cells
        a, b, c = flow.level[0, k - 1:k + 2]
        return x[k] + 0.5 * flow.grid.dx * (a - c) / (a - 2 * b + c)

    x0, c0 = centroid(), crest()
    run_to(flow, 1.0, 0.8)
    crest_speed = crest() - c0
    run_to(flow, 5.0, 0.8)
    speed = (centroid() - x0) / 5.0
    celerity = solitary_celerity(0.1, 1.0, G)
    assert abs(speed / celerity - 1.0) < 0.01
    characteristic = celerity * 0.1 / 1.1 + celerity
    assert abs(crest_speed / characteristic - 1.0) < 0.02


def test_solitary_needs_the_matching_crest_key():
    with pytest.raises(CaseError) as err:
        _case("+y", "crest_x = 30.0")
    assert err.value.key == "initial[0].solitary"
