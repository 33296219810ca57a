"""The model interface: what the run loop, the outputs and the API may ask of any model.

Two models implement it, and declare so by subclassing :class:`Model`:

- :class:`flotsim.swe.model.ShallowWaterModel`, the flow alone (1D or 2D: the same class);
- :class:`flotsim.coupling.model.CoupledModel`, the flow and the debris bodies coupled.

Everything outside the models (:mod:`flotsim.simulation`, :mod:`flotsim.outputs`,
:mod:`flotsim.api`) uses these names only, without probing for attributes.  ``flow`` is the
public handle on the shallow-water model: the model itself for a bare flow, the coupled
model's flow otherwise.  A model with bodies (``body_names`` not empty) also offers
:class:`BodyModel`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np

    from flotsim.compiling import CompilePart
    from flotsim.grid import Grid
    from flotsim.swe.model import ShallowWaterModel, StepStats

__all__ = ["BodyModel", "Model"]


@runtime_checkable
class Model(Protocol):
    """A model the run loop can advance and the outputs can read.

    Attributes
    ----------
    time : float
        Simulated time (s); the run loop sets it to an output time it stepped onto exactly.
    steps : int
        Steps taken.
    flow : ShallowWaterModel
        The shallow-water model: the model itself for a bare flow.
    grid : Grid
        The flow grid.
    default_cfl : float
        Courant number used when the case gives no ``time.cfl``.
    body_names : list of str
        Names of the debris bodies (empty for a bare flow).

    Notes
    -----
    The members above are declared as attributes, not properties, so that an implementation
    may hold them as attributes or offer them as (read-only) properties.
    """

    time: float
    steps: int
    flow: ShallowWaterModel
    grid: Grid
    default_cfl: float
    body_names: list[str]

    def max_time_step(self, cfl: float) -> float:
        """Largest stable step (s) for Courant number ``cfl``."""
        ...

    def time_step(self, dt: float) -> StepStats:
        """Advance by ``dt`` seconds."""
        ...

    def instability_site(self) -> str:
        """Where the model is least stable, in words (for blow-up messages)."""
        ...

    def summary(self) -> dict[str, Any]:
        """Figures of the model for ``summary.json`` beyond those of the flow and the run
        loop (empty for a bare flow)."""
        ...

    def compile_parts(self) -> list[CompilePart]:
        """Independent groups of the model's kernels, for :func:`flotsim.compiling.compile_ahead`
        to compile in parallel processes before the first step."""
        ...


@runtime_checkable
class BodyModel(Model, Protocol):
    """A model with debris bodies (``body_names`` not empty): what the body outputs read."""

    def body_static(self) -> dict[str, np.ndarray]:
        """Static body data for ``fields.nc`` (each shape (n,))."""
        ...

    def body_fields(self) -> dict[str, np.ndarray]:
        """Body state for ``fields.nc`` (each shape (n,))."""
        ...

    def structure_contact_forces(self) -> np.ndarray:
        """Force of the bodies on each structure (N), shape (n_structures, 2)."""
        ...
