"""Time-series tables (CSV, long format) and the JSON run summary.

:class:`CsvWriter` writes the header when it opens and flushes after every
:meth:`CsvWriter.write_columns`, so a run that blows up leaves a table that ``pandas.read_csv``
reads with every row written so far.  Floats are written with ``%.9g`` (nine significant
digits, enough for depths and velocities), the ``time`` column with ``%.6f`` (microseconds),
integers with ``%d``, booleans as ``0``/``1`` and anything else with ``str``.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from flotsim.errors import UserError

__all__ = ["CsvWriter", "write_summary", "to_builtin"]

#: default printf formats by column name; other float columns use ``FLOAT_FORMAT``.
DEFAULT_FORMATS: dict[str, str] = {"time": "%.6f"}
FLOAT_FORMAT = "%.9g"


class CsvWriter:
    """Append rows to a CSV file from column arrays, flushing after each write.

    Parameters
    ----------
    path : str or pathlib.Path
        File to create (overwritten if it exists).
    header : list of str
        Column names, in file order.
    formats : dict of str, optional
        printf formats by column name for float columns, overriding ``%.9g`` (and ``%.6f``
        for ``time``).

    Examples
    --------
    >>> with CsvWriter(run_dir / "gauges.csv", ["time", "gauge", "depth"]) as w:
    ...     w.write_columns({"time": 0.5, "gauge": names, "depth": h_at_gauges})
    """

    def __init__(
        self,
        path: str | Path,
        header: Sequence[str],
        formats: Mapping[str, str] | None = None,
    ):
        self.path = Path(path)
        self.header = [str(h) for h in header]
        if len(set(self.header)) != len(self.header):
            raise ValueError(f"duplicate column names in {self.header}")
        self._formats = {**DEFAULT_FORMATS, **(formats or {})}
        from flotsim.io.checkpoint import is_reopening, missing_output

        reopen = is_reopening()
        if reopen and not self.path.is_file():
            raise missing_output(self.path)
        try:
            self._file = open(self.path, "a" if reopen else "w", newline="", encoding="utf-8")
        except OSError as exc:
            raise UserError(f"cannot create output file {self.path}: {exc.strerror}") from None
        self._csv = csv.writer(self._file, lineterminator="\n")
        if not reopen:  # a resumed file is cut back to its checkpoint by restore_state
            self._csv.writerow(self.header)
        self._file.flush()
        self.n_rows = 0
        self._good_size = os.fstat(self._file.fileno()).st_size

    def write_columns(self, columns: Mapping[str, Any]) -> None:
        """Append rows given column by column, then flush.

        Parameters
        ----------
        columns : dict
            One entry per header column: equal-length 1D arrays (n_rows,) or scalars, which
            are repeated on every row.  With only scalars, one row is written.
        """
        missing = [h for h in self.header if h not in columns]
        extra = [k for k in columns if k not in self.header]
        if missing or extra:
            raise ValueError(f"{self.path.name}: missing columns {missing}, unknown {extra}")
        arrays = {h: np.asarray(columns[h]) for h in self.header}
        n = _row_count(arrays, self.path.name)
        text = [self._format(h, arrays[h], n) for h in self.header]
        try:
            self._csv.writerows(zip(*text, strict=True))
            self._file.flush()
        except OSError:
            self._cut_back()
            raise
        self.n_rows += n
        self._good_size = os.fstat(self._file.fileno()).st_size

    def _cut_back(self) -> None:
        """After a failed write (full disk): drop a partial row, so the file stays readable."""
        try:
            os.ftruncate(self._file.fileno(), self._good_size)
        except (OSError, ValueError):
            pass

    def checkpoint_state(self) -> dict:
        """Rows and bytes written so far, after forcing them to disk."""
        self._file.flush()
        os.fsync(self._file.fileno())
        return {"n_rows": self.n_rows, "size": os.fstat(self._file.fileno()).st_size}

    def restore_state(self, state: dict) -> None:
        """Cut a reopened file back to a checkpoint's rows (drops rows written after it)."""
        self._file.flush()
        size = os.fstat(self._file.fileno()).st_size
        if size < state["size"]:
            raise _short_file(self.path, size, state["size"])
        os.ftruncate(self._file.fileno(), state["size"])
        self._file.seek(0, os.SEEK_END)
        self.n_rows = int(state["n_rows"])
        self._good_size = int(state["size"])

    def _format(self, name: str, values: np.ndarray, n: int) -> list[str]:
        """The column ``name`` as ``n`` strings."""
        values = np.broadcast_to(values, (n,)) if values.ndim == 0 else values
        kind = values.dtype.kind
        if kind == "b":
            return values.astype(np.int8).astype(str).tolist()
        if kind in "iu":
            return np.char.mod("%d", values).tolist()
        if kind == "f":
            return np.char.mod(self._formats.get(name, FLOAT_FORMAT), values).tolist()
        return values.astype(str).tolist()

    def close(self) -> None:
        """Close the file (idempotent)."""
        try:
            self._file.close()
        except OSError:
            self._cut_back()
            raise

    def __enter__(self) -> CsvWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _short_file(path: Path, size: int, expected: int) -> UserError:
    from flotsim.io.checkpoint import CheckpointError

    return CheckpointError(f"cannot resume: {path} holds {size} bytes, fewer than the "
                           f"{expected} of the checkpoint; start the run anew with --overwrite")


def _row_count(arrays: Mapping[str, np.ndarray], label: str) -> int:
    """The common length of the 1D columns (1 if every column is a scalar)."""
    lengths = {}
    for name, arr in arrays.items():
        if arr.ndim > 1:
            raise ValueError(f"{label}: column {name!r} has shape {arr.shape}, expected 1D")
        if arr.ndim == 1:
            lengths[name] = arr.size
    if len(set(lengths.values())) > 1:
        raise ValueError(f"{label}: columns have different lengths {lengths}")
    return next(iter(lengths.values()), 1)


def to_builtin(value: Any) -> Any:
    """Convert numpy scalars/arrays, paths and tuples to JSON-ready Python objects.

    Non-finite floats (NaN, inf) become ``None`` (JSON ``null``) so the output is strict
    JSON.
    """
    if isinstance(value, Mapping):
        return {str(k): to_builtin(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return to_builtin(value.tolist())
    if isinstance(value, list | tuple | set | frozenset):
        return [to_builtin(v) for v in value]
    if isinstance(value, np.generic):
        return to_builtin(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, str | int | bool) or value is None:
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


def write_summary(path: str | Path, summary: Mapping[str, Any]) -> Path:
    """Write a run summary as pretty (indented, key-order preserving) strict JSON.

    Parameters
    ----------
    path : str or pathlib.Path
        File to write, usually ``summary.json``; replaced atomically (written to a temporary
        file in the same folder, then renamed).
    summary : dict
        Any nesting of dicts, lists, numbers, strings, numpy scalars and arrays; NaN and
        infinities are written as ``null``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    text = json.dumps(to_builtin(summary), indent=2, allow_nan=False) + "\n"
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc.strerror}") from None
    return path
