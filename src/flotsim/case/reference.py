"""The case-file reference, generated from the schema: every key, its type, default, unit,
allowed values and meaning.

The documentation's case-file page is :func:`reference_markdown`; the test suite checks with
:func:`keys_used` that every key of :func:`case_tables` appears in a built-in case, a test or
a gallery example.  Nothing here is written by hand: a key added to the schema (with
:func:`flotsim.case.keys.key`) appears in the reference at once.
"""

from __future__ import annotations

import types
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from flotsim.case.schema import CaseSchema

__all__ = ["KeyRow", "Table", "case_tables", "keys_used", "reference_markdown"]


@dataclass(frozen=True)
class KeyRow:
    """One key of a table: what the reference prints about it, and ``owner``, the schema
    class that declares it (a key shared by several tables through a base class, such as a
    side's ``file``, is one key, tested once)."""

    key: str
    type: str
    default: str
    unit: str
    allowed: str
    doc: str
    owner: type | None = None


def declared_by(model: type[BaseModel], name: str) -> type:
    """The class of ``model``'s bases that declares field ``name`` itself."""
    for cls in model.__mro__:
        if name in getattr(cls, "__annotations__", {}) and cls is not BaseModel:
            owner = cls
    return owner


@dataclass
class Table:
    """One schema model: where it appears in a case file, and its keys.

    Attributes
    ----------
    model : type[pydantic.BaseModel]
        The schema class.
    places : list of str
        Where the table appears (``"[time]"``, ``"[[initial]] solitary"``, ...).
    rows : list of KeyRow
        Its keys, in declaration order.
    """

    model: type[BaseModel]
    places: list[str] = field(default_factory=list)
    rows: list[KeyRow] = field(default_factory=list)

    @property
    def title(self) -> str:
        """Where the table appears: ``[boundaries] west | east | south | north = {...}``
        for places that differ in one word only, else the first place."""
        words = [p.split(" ") for p in self.places]
        if len(words) > 1 and len({len(w) for w in words}) == 1:
            differ = [k for k in range(len(words[0])) if len({w[k] for w in words}) > 1]
            if len(differ) == 1:
                k = differ[0]
                return " ".join(words[0][:k] + [" | ".join(w[k] for w in words)]
                                + words[0][k + 1:])
        return self.places[0]


# ---------------------------------------------------------------------------- the walk

def _strip(annotation: Any) -> tuple[Any, list[Any]]:
    """The annotation without ``Annotated`` wrappers, and their metadata."""
    meta: list[Any] = []
    while get_origin(annotation) is Annotated:
        args = get_args(annotation)
        annotation, meta = args[0], meta + list(args[1:])
    return annotation, meta


def _alternatives(annotation: Any) -> list[Any]:
    """The members of a union (one member for any other type), each still ``Annotated``
    with its own constraints."""
    bare, _ = _strip(annotation)
    if get_origin(bare) in (Union, types.UnionType):
        out: list[Any] = []
        for a in get_args(bare):
            out.extend(_alternatives(a))
        return out
    return [annotation]


def _bare(annotation: Any) -> Any:
    return _strip(annotation)[0]


def _models_in(annotation: Any) -> tuple[list[type[BaseModel]], bool]:
    """The schema models a field holds, and whether it is a list of them."""
    models: list[type[BaseModel]] = []
    is_list = False
    for alt in map(_bare, _alternatives(annotation)):
        if get_origin(alt) is list:
            inner = [a for a in _alternatives(get_args(alt)[0])
                     if isinstance(a, type) and issubclass(a, BaseModel)]
            if inner:
                models += inner
                is_list = True
        elif isinstance(alt, type) and issubclass(alt, BaseModel):
            models.append(alt)
    return models, is_list


def _discriminator(model: type[BaseModel]) -> str | None:
    """``type = "..."`` of a variant of a discriminated union, else None."""
    f = model.model_fields.get("type")
    if f is None:
        return None
    values = [v for a in map(_bare, _alternatives(f.annotation)) if get_origin(a) is Literal
              for v in get_args(a)]
    return " | ".join(f'"{v}"' for v in values) or None


def case_tables(root: type[BaseModel] = CaseSchema, extra: Iterable[tuple[str, type[BaseModel]]]
                = ()) -> list[Table]:
    """Every table of the case file, in the order a reader meets them.

    Parameters
    ----------
    root : type[pydantic.BaseModel]
        The whole case (:class:`flotsim.case.schema.CaseSchema`).
    extra : iterable of (place, model)
        Further top-level tables validated elsewhere (``("[ensemble]", EnsembleSection)``).

    Returns
    -------
    list of Table
    """
    tables: dict[type[BaseModel], Table] = {}
    order: list[type[BaseModel]] = []

    def visit(model: type[BaseModel], place: str) -> None:
        table = tables.get(model)
        if table is None:
            table = tables[model] = Table(model)
            order.append(model)
            table.rows = [_row(model, name, f) for name, f in model.model_fields.items()]
            table.places.append(place)
            for name, f in model.model_fields.items():
                models, is_list = _models_in(f.annotation)
                key = f.alias or name
                for sub in models:
                    tag = _discriminator(sub) if len(models) > 1 else None
                    visit(sub, _place(place, key, is_list, tag))
        elif place not in table.places:
            table.places.append(place)

    visit(root, "top level")
    for place, model in extra:
        visit(model, place)
    return [tables[m] for m in order]


def _place(parent: str, key: str, is_list: bool, tag: str | None) -> str:
    """How a reader finds a table: ``[time]``, ``[[ensemble.vary]]``,
    ``[boundaries] west = { type = "wave", ... }``, ``[[initial]] solitary = { ... }``."""
    inline = f'{{ type = {tag}, ... }}' if tag else "{ ... }"
    if parent == "top level":
        text = f"[[{key}]]" if is_list else f"[{key}]"
        return text + (f" type = {tag}" if tag else "")
    if is_list and parent.startswith("[") and not parent.startswith("[["):
        return f"[[{parent.strip('[]')}.{key}]]"
    return f"{parent} {key} = {inline}" if not is_list else f"{parent} {key} = [{inline}, ...]"


# ---------------------------------------------------------------------------- one row

def _row(model: type[BaseModel], name: str, f: FieldInfo) -> KeyRow:
    extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
    return KeyRow(key=f.alias or name, type=_type_name(f.annotation),
                  default=_default(f), unit=str(extra.get("unit", "")),
                  allowed=_allowed(f), doc=f.description or "",
                  owner=declared_by(model, name))


def _default(f: FieldInfo) -> str:
    if f.default_factory is not None:
        value = f.default_factory()
        return "[]" if value == [] else _toml(value)
    if f.default is PydanticUndefined:
        return "required"
    if f.default is None:
        return "—"
    if isinstance(f.default, BaseModel):
        return "—"
    return _toml(f.default)


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


_SIMPLE = {float: "float", int: "integer", str: "string", bool: "boolean", Any: "any"}


def _type_name(annotation: Any) -> str:
    """A reader's name of a field's type (``float``, ``[float, float]``, ``table``...)."""
    names: list[str] = []
    for alt in map(_bare, _alternatives(annotation)):
        if alt is type(None):
            continue
        name = _one_type(alt)
        if name not in names:
            names.append(name)
    return " or ".join(names)


def _one_type(alt: Any) -> str:
    origin = get_origin(alt)
    if alt in _SIMPLE:
        return _SIMPLE[alt]
    if origin is Literal:
        return "string" if all(isinstance(v, str) for v in get_args(alt)) else "value"
    if origin is tuple:
        return "[" + ", ".join(_type_name(a) for a in get_args(alt)) + "]"
    if origin is list:
        inner = _type_name(get_args(alt)[0])
        return f"[{inner}, ...]" if not inner.startswith("table") else "array of tables"
    if isinstance(alt, type) and issubclass(alt, BaseModel):
        return "table"
    return getattr(alt, "__name__", str(alt))


def _constraints(meta: Iterable[Any]) -> list[str]:
    out = []
    for m in meta:
        for cls, attr, sym in ((at.Gt, "gt", ">"), (at.Ge, "ge", "≥"), (at.Lt, "lt", "<"),
                               (at.Le, "le", "≤")):
            if isinstance(m, cls):
                out.append(f"{sym} {getattr(m, attr)}")
        if isinstance(m, at.MinLen) and m.min_length > 1:
            out.append(f"at least {m.min_length} entries")
        if isinstance(m, FieldInfo):
            out.extend(_constraints(m.metadata))
    return out


def _allowed(f: FieldInfo) -> str:
    """Literal choices and numeric bounds of a field, for the reader."""
    parts: list[str] = []
    choices: list[str] = []
    for alt in _alternatives(f.annotation):
        bare, meta = _strip(alt)
        if get_origin(bare) is Literal:
            choices += [_toml(v) for v in get_args(bare)]
        parts += _constraints(meta)
        if get_origin(bare) in (tuple, list):
            for a in get_args(bare):
                parts += [p for b in _alternatives(a) for p in _constraints(_strip(b)[1])]
    parts = _constraints(f.metadata) + parts
    if choices and len(_alternatives(f.annotation)) <= len(choices) + 1:
        parts.insert(0, " \\| ".join(choices))
    elif choices:
        parts.insert(0, " \\| ".join(choices) + ", or a table (below)")
    seen: list[str] = []
    for p in parts:
        if p not in seen:
            seen.append(p)
    return "; ".join(seen)


# ---------------------------------------------------------------------------- the page

def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ") if "\\|" not in text else text


def reference_markdown(tables: list[Table] | None = None) -> str:
    """The case-file reference as MyST Markdown: one section and table per schema table."""
    if tables is None:
        from flotsim.ensemble.spec import EnsembleSection
        tables = case_tables(extra=[("[ensemble]", EnsembleSection)])
    lines = ["# Case-file reference", "",
             "Generated from the schema (`flotsim.case.schema`) when the documentation is "
             "built: every key a case file may hold, its type, default, unit (SI), allowed "
             "values and meaning. Unknown keys are refused. Levels are absolute, in the datum "
             "of the bed. See the [user guide](/guide/case-files.md) for how the keys work "
             "together.", ""]
    for table in tables:
        if table.model is CaseSchema:
            title = "Top level"
        else:
            title = table.title
        lines += [f"## `{title}`" if title != "Top level" else "## Top level", ""]
        doc = (table.model.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ")
        if doc and table.model is not CaseSchema:
            lines += [_rst_to_md(doc), ""]
        if len(table.places) > 1 and table.title == table.places[0]:
            lines += ["Also: " + ", ".join(f"`{p}`" for p in table.places[1:]) + ".", ""]
        lines += ["| key | type | default | unit | allowed | meaning |",
                  "|---|---|---|---|---|---|"]
        for r in table.rows:
            default = r.default if r.default in ("required", "—") else f"`{r.default}`"
            lines.append(f"| `{r.key}` | {_cell(r.type)} | {default} | {r.unit} | "
                         f"{_cell(r.allowed)} | {_cell(r.doc)} |")
        lines.append("")
    return "\n".join(lines)


def _rst_to_md(text: str) -> str:
    return (text.replace("``", "`").replace(":mod:", "").replace(":func:", "")
            .replace(":class:", ""))


# ---------------------------------------------------------------------------- usage

def keys_used(data: dict, model: type[BaseModel] = CaseSchema) -> Iterator[tuple[type, str]]:
    """(declaring schema class, key) for every key given in a parsed case, walked with the
    schema (the class is :attr:`KeyRow.owner`).

    Parameters
    ----------
    data : dict
        A case file as parsed TOML (or a fragment of one at ``model``'s level).
    model : type[pydantic.BaseModel]
        The schema table ``data`` belongs to.
    """
    by_key = {(f.alias or n): (n, f) for n, f in model.model_fields.items()}
    for k, value in data.items():
        if k not in by_key:
            continue
        name, f = by_key[k]
        yield declared_by(model, name), k
        models, _ = _models_in(f.annotation)
        if not models:
            continue
        items = value if isinstance(value, list) else [value]
        for item in items:
            if not isinstance(item, dict):
                continue
            sub = _variant(models, item)
            if sub is not None:
                yield from keys_used(item, sub)


def _variant(models: list[type[BaseModel]], item: dict) -> type[BaseModel] | None:
    if len(models) == 1:
        return models[0]
    for m in models:
        tag = m.model_fields.get("type")
        if tag is not None and item.get("type") in [
                v for a in map(_bare, _alternatives(tag.annotation))
                if get_origin(a) is Literal for v in get_args(a)]:
            return m
    return None



