"""The ``[ensemble]`` table of a case file (public contract) and loading an ensemble case.

.. code-block:: toml

    [ensemble]
    members = 200
    seed = 2026                  # member k draws from a stream derived from (seed, k)
    depth_thresholds = [0.1, 0.5, 1.0]   # m, for the exceedance probabilities (default)
    [[ensemble.vary]]
    key = "debris.D2.x"          # any case-file key; list entries (bodies) by name
    uniform = [6.0, 6.5]         # or normal = [mean, sd] (+ truncated = [lo, hi]),
                                 # lognormal = [mu, sigma], choice = [...], values = [...]

Everything but the ``[ensemble]`` table is an ordinary case (the base of every member).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from flotsim.case.keys import key as case_key
from flotsim.case.load import Case, _clean_loc, format_key, from_dict, locate
from flotsim.errors import CaseError

#: the distributions of a ``[[ensemble.vary]]`` entry
DISTRIBUTIONS = ("uniform", "normal", "lognormal", "choice", "values")


class VarySpec(BaseModel):
    """``[[ensemble.vary]]``: one varied case-file key and how it varies."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    key: str = case_key(min_length=1, doc=(
        "The varied case-file key, dotted (`debris.D2.x`, `physics.manning`); list entries by "
        "name."))
    uniform: tuple[float, float] | None = case_key(None, doc="Uniform distribution `[low, high]`.")
    normal: tuple[float, Annotated[float, Field(ge=0.0)]] | None = case_key(None, doc=(
        "Normal distribution `[mean, sd]`."))
    truncated: tuple[float, float] | None = case_key(None, doc=(
        "Bounds `[low, high]` that truncate `normal`."))
    lognormal: tuple[float, Annotated[float, Field(ge=0.0)]] | None = case_key(None, doc=(
        "Log-normal distribution `[mu, sigma]` of the logarithm."))
    choice: list[Any] | None = case_key(None, doc="Values drawn with equal probability.")
    values: list[Any] | None = case_key(None, doc="One value per member, in member order.")

    @field_validator("key")
    @classmethod
    def _key(cls, v: str) -> str:
        if v == "grid" or v.startswith("grid."):
            raise ValueError(f"{v!r}: the grid cannot vary (the per-cell aggregates need one "
                             "grid for every member)")
        if v.endswith(".name") or v == "name":
            raise ValueError(f"{v!r}: names cannot vary (bodies and structures are matched "
                             "across members by name)")
        return v

    @model_validator(mode="after")
    def _one(self):
        given = [d for d in DISTRIBUTIONS if getattr(self, d) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(DISTRIBUTIONS)}"
                             + (f" (got {', '.join(given)})" if given else ""))
        if self.uniform is not None and not self.uniform[1] >= self.uniform[0]:
            raise ValueError(f"uniform must be [low, high] with high >= low, "
                             f"got {list(self.uniform)}")
        if self.truncated is not None:
            if self.normal is None:
                raise ValueError("truncated goes with normal only")
            lo, hi = self.truncated
            if not hi > lo:
                raise ValueError(f"truncated must be [low, high] with high > low, got {[lo, hi]}")
        for name in ("choice", "values"):
            items = getattr(self, name)
            if items is not None and not items:
                raise ValueError(f"{name} needs at least one value")
        return self


class EnsembleSection(BaseModel):
    """``[ensemble]``: number of members, seed, thresholds and the varied keys."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    members: Annotated[int, Field(ge=1, le=1_000_000)] = case_key(doc="Number of members.")
    seed: Annotated[int, Field(ge=0)] = case_key(0, doc=(
        "Seed; member k draws from a stream derived from (seed, k)."))
    depth_thresholds: list[Annotated[float, Field(gt=0.0)]] = case_key(
        default_factory=lambda: [0.1, 0.5, 1.0], min_length=1, unit="m", doc=(
        "Depths of the exceedance probabilities of the aggregates."))
    vary: list[VarySpec] = case_key(default_factory=list,
                                    doc="`[[ensemble.vary]]`: the varied keys.")

    @model_validator(mode="after")
    def _checks(self):
        keys = [v.key for v in self.vary]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"key {dup[0]!r} is varied more than once")
        for v in self.vary:
            if v.values is not None and len(v.values) != self.members:
                raise ValueError(f"vary key {v.key!r}: values has {len(v.values)} entries, "
                                 f"expected one per member ({self.members})")
        return self


@dataclass(frozen=True)
class EnsembleCase:
    """An ensemble case: the ``[ensemble]`` table and the base case of its members.

    Attributes
    ----------
    ensemble : EnsembleSection
        The validated ``[ensemble]`` table.
    base : Case
        The case without the ``[ensemble]`` table (validated as an ordinary case).
    data : dict
        The base case as parsed TOML (what member values are written into).
    text : str
        The whole case file, copied to ``DIR/case.toml``.
    """

    ensemble: EnsembleSection
    base: Case
    data: dict
    text: str

    @property
    def source(self) -> str:
        """Where the case came from, for messages."""
        return self.base.source


def load_ensemble(path: str | Path) -> EnsembleCase:
    """Load an ensemble case file.

    Raises
    ------
    CaseError
        A missing file, bad TOML, a missing or bad ``[ensemble]`` table (naming the key,
        e.g. ``ensemble.vary[1].uniform``), or a base case that does not load.
    """
    path = Path(path)
    if not path.is_file():
        raise CaseError(f"case file {path} not found")
    text = path.read_text(encoding="utf-8")
    source = str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: TOML syntax error: {exc}") from None
    table = data.pop("ensemble", None)
    if table is None:
        raise CaseError(f"{source}: ensemble: an ensemble case needs an [ensemble] table "
                        "(members, seed, [[ensemble.vary]])", key="ensemble")
    try:
        section = EnsembleSection.model_validate(table)
    except ValidationError as exc:
        raise _ensemble_error(exc, source, text) from None
    base = from_dict(data, base_dir=path.resolve().parent, source=source,
                     text=_base_text(data))
    return EnsembleCase(ensemble=section, base=base, data=data, text=text)


def _ensemble_error(exc: ValidationError, source: str, text: str) -> CaseError:
    """One message naming the ``ensemble.*`` key (and its line) of the first error."""
    err = exc.errors()[0]
    loc = ("ensemble", *_clean_loc(err["loc"]))
    if not err["loc"] and "vary key" in err["msg"]:
        loc = ("ensemble", "vary")
    key = format_key(loc)
    msg = {"extra_forbidden": "unknown key", "missing": "required key is missing"}.get(
        err["type"], err["msg"].removeprefix("Value error, "))
    # [[ensemble.vary]] tables are numbered under their dotted name by the locator
    line = locate(text, ("ensemble.vary", *loc[2:]) if loc[1:2] == ("vary",) and len(loc) > 2
                  else loc)
    where = f" (line {line})" if line else ""
    return CaseError(f"{source}: {key}: {msg}{where}", key=key)


def _base_text(data: dict) -> str:
    import tomli_w

    return tomli_w.dumps(data)
