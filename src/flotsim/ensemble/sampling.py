"""Drawing the varied values of each member, reproducibly and independently of order.

Member ``k`` draws from its own stream, ``numpy.random.SeedSequence(seed, spawn_key=(k,))``
(the ``k``-th child of ``SeedSequence(seed)``), so its values depend only on ``(seed, k)``:
not on the number of members, on the workers or on the order members run in.  The
``[[ensemble.vary]]`` entries draw in file order, one draw each from that stream:

- ``uniform = [lo, hi]``: uniform on ``[lo, hi)``;
- ``normal = [mean, sd]``, optionally ``truncated = [lo, hi]``: normal (truncated by
  inversion of the CDF, so every draw lies in ``[lo, hi]``);
- ``lognormal = [mu, sigma]``: ``exp(N(mu, sigma))``;
- ``choice = [a, b, ...]``: one of the values, equally likely;
- ``values = [v0, v1, ...]``: member ``k`` takes ``values[k]`` (no draw).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flotsim.ensemble.spec import EnsembleSection, VarySpec


def member_rng(seed: int, k: int) -> np.random.Generator:
    """The random generator of member ``k``: a stream derived from ``(seed, k)`` only."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,)))


def draw(vary: VarySpec, rng: np.random.Generator, k: int) -> Any:
    """One value of a varied key for member ``k`` (a Python scalar or TOML value)."""
    if vary.values is not None:
        return vary.values[k]
    if vary.choice is not None:
        return vary.choice[int(rng.integers(len(vary.choice)))]
    if vary.uniform is not None:
        lo, hi = vary.uniform
        return float(rng.uniform(lo, hi))
    if vary.lognormal is not None:
        mu, sigma = vary.lognormal
        return float(rng.lognormal(mu, sigma))
    mean, sd = vary.normal
    if vary.truncated is None or sd == 0.0:
        value = float(rng.normal(mean, sd))
        return value if vary.truncated is None else float(np.clip(value, *vary.truncated))
    from scipy.stats import truncnorm

    lo, hi = vary.truncated
    a, b = (lo - mean) / sd, (hi - mean) / sd
    return float(truncnorm.ppf(rng.uniform(), a, b, loc=mean, scale=sd))


def member_values(ensemble: EnsembleSection, k: int) -> dict[str, Any]:
    """The values of every varied key for member ``k`` (``{key: value}``, in file order)."""
    rng = member_rng(ensemble.seed, k)
    return {v.key: draw(v, rng, k) for v in ensemble.vary}
