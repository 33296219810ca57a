"""``key()``: a case-file key's pydantic field with its meaning and unit.

Every key of the case-file schema is declared with :func:`key`, so the case-file reference
of the documentation (generated from the schema, :mod:`flotsim.case.reference`) gives each
key's unit and meaning from the code itself.
"""

from __future__ import annotations

from typing import Any

from pydantic import Field
from pydantic_core import PydanticUndefined

__all__ = ["key"]


def key(default: Any = PydanticUndefined, *, doc: str, unit: str | None = None,
        **constraints: Any) -> Any:
    """A schema field with its description and unit.

    Parameters
    ----------
    default : optional
        The key's default; omitted: the key is required (or give ``default_factory``).
    doc : str
        What the key means, one or two sentences (the reference's description).
    unit : str, optional
        SI unit of the value (``"m"``, ``"m2 s-1"``, ``"s m-1/3"``...); None for text,
        flags, counts and dimensionless numbers.
    **constraints
        Passed to :func:`pydantic.Field` (``alias``, ``min_length``, ``default_factory``,
        ``gt``...).

    Returns
    -------
    pydantic.fields.FieldInfo
    """
    extra = {"unit": unit} if unit else None
    return Field(default, description=doc, json_schema_extra=extra, **constraints)
