"""The shallow-water solitary wave (the initial condition ``[[initial]] solitary``).

The level of a solitary wave of height ``H`` on still water of depth ``d`` (Boussinesq's
profile, also the standard initial condition of shallow-water run-up benchmarks)::

    eta(s) = H sech^2(k s),   k = sqrt(3 H / (4 d^3)),

with ``s`` the distance ahead of the crest along the direction of travel.  Its unit
discharge is that of a wave of constant form moving at ``c = sqrt(g (d + H))``:
``q = c eta`` (mass conservation of a permanent wave), so the depth-averaged velocity is
``u = c eta / (d + eta)``.  In the shallow-water equations the centroid of ``eta`` then moves
at exactly ``c``: ``d/dt int x eta dx = int q dx = c int eta dx``, and on a flat bed
``int q dx`` is conserved while the wave is away from the boundaries.
"""

from __future__ import annotations

import numpy as np


def solitary_wave(s: np.ndarray, height: float, depth: float, g: float = 9.81
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Level above still water (m) and unit discharge in the direction of travel (m^2/s).

    Parameters
    ----------
    s : array
        Signed distance from the crest along the direction of travel (m).
    height, depth : float
        Wave height H and still-water depth d (m), both > 0.
    g : float
        Gravity (m/s^2).

    Returns
    -------
    eta, q : arrays shaped like ``s``
    """
    k = np.sqrt(3.0 * height / (4.0 * depth**3))
    eta = height / np.cosh(k * np.asarray(s, dtype=float)) ** 2
    return eta, solitary_celerity(height, depth, g) * eta


def solitary_celerity(height: float, depth: float, g: float = 9.81) -> float:
    """Celerity ``sqrt(g (d + H))`` (m/s) of a solitary wave."""
    return float(np.sqrt(g * (depth + height)))
