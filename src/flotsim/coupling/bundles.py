r"""The flat bundles the coupling kernels take (module-level ``NamedTuple``\ s, see
:mod:`flotsim._jit` for the rules): the bodies, the force law, the force outputs and the cell
entries of the counter-force.  The flow is :class:`flotsim.swe.state.PaddedState`."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from flotsim.dem import BodyState

__all__ = ["BodyArrays", "Entries", "ForceLaw", "ForceOut", "body_arrays"]


class BodyArrays(NamedTuple):
    """The body arrays the force kernels read (views of :class:`flotsim.dem.BodyState`).

    ``shape`` (n,) int64 shape codes; ``dims`` (n, 3) dimensions (m); ``x, y`` centres (m);
    ``heading`` (rad); ``u, v`` (m/s); ``omega`` (rad/s); ``mass`` (kg); ``inertia`` yaw moment
    of inertia (kg m^2); ``density`` (kg/m^3); ``draft`` equilibrium draft (m); ``active``
    (n,) bool.
    """

    shape: np.ndarray
    dims: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    u: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    density: np.ndarray
    draft: np.ndarray
    active: np.ndarray


class ForceLaw(NamedTuple):
    """Scalars of the force law: ``n_pts`` sample points per face, water density ``rho``
    (kg/m^3), gravity ``g`` (m/s^2), surface-velocity factor ``beta``, dynamic-pressure
    coefficient ``c_dyn`` (1 for Eq. 5, C_d / 2 for the drag law) and the step ``dt`` (s) the
    force is held over."""

    n_pts: int
    rho: float
    g: float
    beta: float
    c_dyn: float
    dt: float


class ForceOut(NamedTuple):
    """Outputs of the force kernel, each (n,) unless noted: ``force`` and ``dynamic`` (n, 2)
    total and dynamic force (N), ``torque`` (N m), ``bed_load`` (N), ``grounded`` (bool),
    ``immersion`` immersed height and ``depth`` centre depth (m)."""

    force: np.ndarray
    torque: np.ndarray
    dynamic: np.ndarray
    bed_load: np.ndarray
    grounded: np.ndarray
    immersion: np.ndarray
    depth: np.ndarray


def body_arrays(state: BodyState) -> BodyArrays:
    """The force kernels' view of a body state (no copies)."""
    return BodyArrays(state.shape, state.dims, state.x, state.y, state.heading, state.u,
                      state.v, state.omega, state.mass, state.inertia, state.density,
                      state.draft, state.active)


class Entries(NamedTuple):
    """The wet cells under the bodies' footprints and their shares of the counter-force
    (:func:`flotsim.coupling.spreading.footprint_water`).

    ``touched`` (capacity,) int64 flat padded cell index of each entry; ``share`` (capacity,)
    share of the body's force; ``start`` (n + 1,) int64: body ``i`` owns the slot
    ``start[i] .. start[i + 1] - 1``; ``count`` (n,) int64: its entries are the first
    ``count[i]`` of its slot; ``water`` (n, 3): exchange mass (kg) and mean velocity
    (m/s, x and y) of the water under each body; ``cell_weight`` ((ny + 2) (nx + 2),) work
    array of zeros.
    """

    touched: np.ndarray
    share: np.ndarray
    start: np.ndarray
    count: np.ndarray
    water: np.ndarray
    cell_weight: np.ndarray
