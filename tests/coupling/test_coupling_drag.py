"""A body released at rest in a uniform stream (one-way): m dw/dt = c rho (beta u - w)^2 S.

With r = beta u - w and k = c rho S: dr/dt = -(k / m) r^2, so for w(0) = 0

    w(t) = beta u (k beta u t / m) / (1 + k beta u t / m),
    x(t) = x0 + beta u t - (m / k) ln(1 + k beta u t / m).
"""

from __future__ import annotations

import numpy as np
import pytest

from ._flows import RHO, coupled, run, uniform_channel

U = 0.6
DEPTH = 0.25


def _closed_form(t, m, k, beta, x0):
    a = k * beta * U / m
    w = beta * U * a * t / (1.0 + a * t)
    x = x0 + beta * U * t - (m / k) * np.log1p(a * t)
    return w, x


@pytest.mark.parametrize(("body", "model", "beta"), [
    (dict(shape="box", length=0.2, width=0.3, height=0.1, density=500.0, heading=0.0),
     "pressure", 1.0),
    (dict(shape="cylinder", length=0.4, radius=0.02, density=600.0, heading=np.pi / 2),
     "pressure", 1.0),
    (dict(shape="cylinder", length=0.4, radius=0.02, density=600.0, heading=np.pi / 2),
     "drag", 1.0),
    (dict(shape="disc", radius=0.1, thickness=0.05, density=400.0, heading=0.0),
     "pressure", 0.8),
])
def test_body_at_rest_in_a_uniform_stream_follows_the_closed_form(body, model, beta):
    flow = uniform_channel(DEPTH, U, length=8.0)
    x0 = 1.0
    m = coupled(flow, [dict(name="b", x=x0, y=0.5, **body)], two_way=False, force_model=model,
                drag_coefficient=1.2, beta=beta, face_samples=8)
    b = m.bodies
    draft = b.draft[0]
    if body["shape"] == "box":
        area = body["width"] * draft  # heading 0: the stream sees the width
    elif body["shape"] == "cylinder":
        area = body["length"] * draft  # lying across the stream
    else:
        area = 2.0 * body["radius"] * draft
    c = 1.0 if model == "pressure" else 0.6
    k = c * RHO * area
    times, ws, xs = [], [], []

    def record(model_):
        times.append(model_.time)
        ws.append(b.u[0])
        xs.append(b.x[0])

    run(m, 3.0, record=record)
    t = np.array(times)
    w_ref, x_ref = _closed_form(t, b.mass[0], k, beta, x0)
    w_err = np.max(np.abs(np.array(ws) - w_ref)) / (beta * U)
    x_err = np.max(np.abs(np.array(xs) - x_ref)) / (x_ref[-1] - x0)
    assert w_err < 0.01, w_err
    assert x_err < 0.01, x_err
    assert ws[-1] > 0.5 * beta * U  # well into the transient
    assert np.all(np.diff(ws) >= 0.0) and max(ws) < beta * U  # never overtakes the stream
    # one-way: the stream is untouched
    assert np.max(np.abs(m.flow.u - U)) < 1e-12


def test_two_way_slows_the_stream_where_the_body_is():
    flow = uniform_channel(DEPTH, U, length=8.0)
    m = coupled(flow, [dict(name="b", shape="box", length=0.3, width=0.8, height=0.2,
                            density=500.0, x=2.0, y=0.5)], two_way=True)
    run(m, 0.2)
    u = m.flow.u[0]
    i = np.argmin(np.abs(m.flow.grid.x - m.bodies.x[0]))
    assert u[i] < U - 1e-3  # the counter-force brakes the flow under the body


def test_body_leaving_through_an_open_side_is_removed_and_reported():
    flow = uniform_channel(DEPTH, U, length=4.0)
    m = coupled(flow, [dict(name="gone", shape="box", length=0.2, width=0.3, height=0.1,
                            density=500.0, x=3.7, y=0.5, u=U),
                       dict(name="stays", shape="box", length=0.2, width=0.3, height=0.1,
                            density=500.0, x=1.0, y=0.5)])
    run(m, 1.0)
    b = m.bodies
    assert list(b.active) == [False, True]
    s = m.summary()
    assert s["bodies_in_domain"] == 1
    [removed] = s["bodies_removed"]
    assert removed["body"] == "gone" and removed["side"] == "east"
    assert 0.3 / U < removed["time"] < 1.0
    fields = m.body_fields()
    assert np.isnan(fields["x"][0]) and np.isfinite(fields["x"][1])
    # no force and no counter-force once it has left
    assert np.all(m.fluid_forces(0.0).force[0] == 0.0)
