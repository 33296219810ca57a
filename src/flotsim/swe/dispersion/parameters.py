"""Parameters of the dispersive correction (no compiled code: imported by the model)."""

from __future__ import annotations

from dataclasses import dataclass

#: the dispersive models (``[physics] dispersion``); "none" adds nothing to the step
MODELS = ("none", "sgn")
#: GeoClaw's alpha of the improved SGN equations (Bonneton et al. 2011; Berger & LeVeque 2023)
DEFAULT_ALPHA = 1.153
#: range of alpha accepted: (0, ALPHA_MAX]; alpha = 1 is the original SGN system, the
#: dispersion relation stays bounded (and positive) for every alpha >= 1 and alpha in (0, 1)
#: gives a real wave speed only for kh < sqrt(3 / (1 - alpha)); 3 is well past every value of
#: the literature (1 to 1.159)
ALPHA_MAX = 3.0


@dataclass(frozen=True)
class DispersionParameters:
    """The SGN correction's parameters (``[physics]`` keys in brackets).

    Parameters
    ----------
    alpha : float
        The dispersion parameter of the improved SGN equations (``alpha``): 1 for the
        original Serre-Green-Naghdi system, 1.153 (the default, GeoClaw's) for the improved
        linear dispersion of Bonneton et al. (2011).
    off_depth : float
        Depth (m) at or below which the dispersive terms are off (``dispersion_off_depth``),
        also in every cell with such a neighbour (wet/dry fronts).
    breaking_slope : float
        Surface slope ``|grad eta|`` above which a cell is taken to break
        (``breaking_criterion``): the dispersive terms are off in it and its neighbours, and
        the shock-capturing step alone carries the bore; 0 switches the criterion off.
    rtol : float
        Relative residual of the 2D iterative solves.
    """

    alpha: float = DEFAULT_ALPHA
    off_depth: float = 0.01
    breaking_slope: float = 0.577
    rtol: float = 1e-5

    def __post_init__(self):
        if not 0.0 < self.alpha <= ALPHA_MAX:
            raise ValueError(f"alpha must be in (0, {ALPHA_MAX:g}], got {self.alpha}")
        if not self.off_depth >= 0.0:
            raise ValueError(f"dispersion_off_depth must be >= 0, got {self.off_depth}")
        if not self.breaking_slope >= 0.0:
            raise ValueError(f"breaking_criterion must be >= 0, got {self.breaking_slope}")
