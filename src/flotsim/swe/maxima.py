"""Per-cell maxima and arrival times of the flow, tracked at every step.

:class:`MaximaTracker` keeps, for every cell of a :class:`~flotsim.swe.model.ShallowWaterModel`:

- the maximum depth ``h`` (m) and the time it was reached (s): the time at which the depth
  came within :data:`~flotsim.swe.kernels.update.DEPTH_RESOLUTION` (1e-9 m) of its maximum,
  so that round-off rises in still water (1e-16 to 1e-13 m) do not move it;
- the maximum speed ``|u|`` (m/s) and momentum flux ``h |u|^2`` (m^3/s^2);
- the arrival time: the first time the depth exceeded ``arrival_depth`` (m).

The maximum level follows from the maximum depth, since the bed of a cell does not change:
``max_level = bed + max_depth`` (the level of a dry cell is its bed, as in ``fields.nc``).
Velocities are those of ``fields.nc``: ``u = q / h`` where ``h > dry_depth``, 0 elsewhere.

The arrival time is reached when the maximum depth first exceeds ``arrival_depth``, so it is
set inside the (rare) update of the maximum depth and costs no extra memory traffic.  It is
the end time of the first step after which the depth exceeds the threshold (no interpolation
inside the step: within one time step of the true crossing).

After each step the maxima are raised inside the step kernel itself
(:meth:`flotsim.swe.model.ShallowWaterModel.track_maxima`,
:func:`flotsim.swe.kernels.update.raise_maxima_row`), row by row while the updated rows are in
cache: a separate pass over the whole grid after the step cost 15-18 % of a 10^6-cell step,
most of it reading the state from memory again.  Only the columns that can hold water after
the step are visited: those within one cell of the water at its start (every other cell is
dry and cannot raise a maximum).  :func:`update_maxima`, the same row function over the
padded state, records the first state.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

from flotsim._jit import FAST
from flotsim._jit import serial_twin as _serial_twin
from flotsim.swe.kernels.step import SERIAL_CELLS, _active_columns
from flotsim.swe.kernels.update import raise_maxima_row


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def update_maxima(eta, qx, qy, z, row_lo, row_hi, t, h_dry, arrival_depth, max_h, max_speed2,
                  max_flux, t_max, h_t_max, arrival):
    """Raise the maxima with the current state (in place).

    Parameters
    ----------
    eta, qx, qy, z : (ny+2, nx+2) float64
        Padded level (m, over the model datum), unit discharges (m^2/s) and bed (m, over the
        datum) of the model.
    row_lo, row_hi : (ny+2,) int64
        First and last column of each padded row that held water at the start of the step
        (the step's own work space); only columns within one cell of them are visited.
    t : float
        Time of the state (s).
    h_dry, arrival_depth : float
        Dry depth (m) and arrival threshold (m).
    max_h, max_speed2, max_flux, t_max, h_t_max, arrival : (ny, nx) float64
        Maximum depth (m), squared speed (m^2/s^2), momentum flux (m^3/s^2), time of the
        maximum depth (s) and the depth then (m), arrival time (s, NaN until the depth first
        exceeds ``arrival_depth``); updated in place.
    """
    ny2, nx2 = eta.shape
    nx = nx2 - 2
    for j in prange(1, ny2 - 1):
        i0, i1 = _active_columns(j, row_lo, row_hi, nx)
        if i1 >= i0:
            k = j - 1
            raise_maxima_row(eta[j, i0:i1 + 1], z[j, i0:i1 + 1], qx[j, i0:i1 + 1],
                             qy[j, i0:i1 + 1], max_h[k, i0 - 1:i1],
                             max_speed2[k, i0 - 1:i1], max_flux[k, i0 - 1:i1],
                             t_max[k, i0 - 1:i1], h_t_max[k, i0 - 1:i1],
                             arrival[k, i0 - 1:i1], t, h_dry, arrival_depth)


update_maxima_serial = _serial_twin(update_maxima, "update_maxima_serial")


def maxima_kernel(cells: int):
    """:func:`update_maxima` for a grid of ``cells`` cells, or its serial twin below
    :data:`~flotsim.swe.kernels.step.SERIAL_CELLS` (as the step itself)."""
    return update_maxima_serial if cells < SERIAL_CELLS else update_maxima


#: names of the per-cell arrays, in the order of :func:`update_maxima`
TRACKED = ("max_depth", "max_speed_squared", "max_momentum_flux", "time_of_max_depth",
           "depth_at_time_of_max", "arrival_time")


class MaximaTracker:
    """Per-cell maxima of a shallow-water model, raised by the model's own steps.

    The tracker records the model's current state, then asks the model to raise the maxima
    in each of its steps (:meth:`~flotsim.swe.model.ShallowWaterModel.track_maxima`); a model
    tracks for one tracker at a time (the latest).

    Parameters
    ----------
    flow : ShallowWaterModel
        The model whose state is tracked; its current state is the first one recorded.
    arrival_depth : float
        Depth (m) whose first exceedance is the arrival time (default 0.01 m).

    Attributes
    ----------
    arrays : dict of (ny, nx) float64
        ``max_depth`` (m), ``max_speed_squared`` (m^2/s^2: the square root is taken once,
        in :meth:`fields`), ``max_momentum_flux`` (m^3/s^2),
        ``time_of_max_depth`` (s), ``depth_at_time_of_max`` (m, the depth then: within
        :data:`~flotsim.swe.kernels.update.DEPTH_RESOLUTION` of ``max_depth``),
        ``arrival_time`` (s, NaN where not arrived yet).
    """

    def __init__(self, flow: Any, arrival_depth: float = 0.01):
        if not arrival_depth > 0.0:
            raise ValueError(f"arrival_depth must be > 0 m, got {arrival_depth}")
        self.flow = flow
        self.arrival_depth = float(arrival_depth)
        ny, nx = flow.grid.ny, flow.grid.nx
        self.arrays = {name: np.zeros((ny, nx)) for name in TRACKED}
        self.arrays["max_depth"][:] = -1.0  # below any depth: the first state is recorded
        self.arrays["depth_at_time_of_max"][:] = -1.0
        self.arrays["time_of_max_depth"][:] = np.nan
        self.arrays["arrival_time"][:] = np.nan
        self._kernel = maxima_kernel(flow.grid.cells)
        self._all = np.zeros(ny + 2, dtype=np.int64), np.full(ny + 2, nx + 1, dtype=np.int64)
        self._update(*self._all)
        flow.track_maxima(self.arrays, self.arrival_depth)

    def record_now(self) -> None:
        """Raise the maxima with the model's current state (e.g. one set between steps),
        over every cell."""
        self._update(*self._all)

    def _update(self, row_lo: np.ndarray, row_hi: np.ndarray) -> None:
        f = self.flow
        a = self.arrays
        self._kernel(f._eta, f._qx, f._qy, f._z, row_lo, row_hi, float(f.time),
                     f.parameters.dry_depth, self.arrival_depth, a["max_depth"],
                     a["max_speed_squared"], a["max_momentum_flux"], a["time_of_max_depth"],
                     a["depth_at_time_of_max"], a["arrival_time"])

    def fields(self) -> dict[str, np.ndarray]:
        """The maxima as written to ``maxima.nc``, each (ny, nx) float64.

        ``max_depth`` (m), ``max_level`` (m, absolute: bed + max_depth), ``max_speed`` (m/s),
        ``max_momentum_flux`` (m^3/s^2), ``time_of_max_depth`` (s; NaN where the cell never
        held more than the dry depth), ``arrival_time`` (s; NaN where the depth never exceeded
        ``arrival_depth``).
        """
        a = {k: v.copy() for k, v in self.arrays.items()}
        depth = np.maximum(a["max_depth"], 0.0)
        t_max = a["time_of_max_depth"]
        t_max[~(depth > self.flow.parameters.dry_depth)] = np.nan
        return {"max_depth": depth, "max_level": self.flow.bed + depth,
                "max_speed": np.sqrt(a["max_speed_squared"]),
                "max_momentum_flux": a["max_momentum_flux"],
                "time_of_max_depth": t_max, "arrival_time": a["arrival_time"]}

    # ------------------------------------------------------------------ checkpointing
    def checkpoint_state(self) -> dict[str, Any]:
        """Everything needed to continue tracking: copies of the arrays and the threshold."""
        state: dict[str, Any] = {k: v.copy() for k, v in self.arrays.items()}
        state["arrival_depth"] = self.arrival_depth
        return state

    def restore_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`checkpoint_state` of a tracker on the same grid.

        A checkpoint written before ``depth_at_time_of_max`` was tracked takes the maximum
        depth for it (the time of the maximum then moves with the next rise of more than
        :data:`~flotsim.swe.kernels.update.DEPTH_RESOLUTION`).
        """
        state = dict(state)
        state.setdefault("depth_at_time_of_max", state["max_depth"])
        for name in TRACKED:
            arr = np.asarray(state[name], dtype=np.float64)
            if arr.shape != self.arrays[name].shape:
                raise ValueError(f"checkpoint {name} has shape {arr.shape}, "
                                 f"expected {self.arrays[name].shape}")
            self.arrays[name][...] = arr
        self.arrival_depth = float(state["arrival_depth"])
        self.flow.track_maxima(self.arrays, self.arrival_depth)
