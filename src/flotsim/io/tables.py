"""Time-series tables (CSV, long format) and the JSON run summary.

:class:`CsvWriter` writes the header when it opens, keeps the rows of its writes in memory
and appends them in large blocks: once :data:`FLUSH_ROWS` rows are waiting, or
:data:`FLUSH_SECONDS` wall-clock seconds after the last block, and always on
:meth:`CsvWriter.flush`, on :meth:`CsvWriter.checkpoint_state` (a checkpoint holds the file's
size after every row before it) and on :meth:`CsvWriter.close` (which the run loop calls after
a blow-up, an interruption or any other error too).  A block is written in pieces that each
end a row, so a run killed at any moment leaves a table that ``pandas.read_csv`` reads, with
every row of the blocks written before.

Floats are written with ``%.9g`` (nine significant digits, enough for depths and
velocities), the ``time`` column with ``%.6f`` (microseconds), integers with ``%d``, booleans
as ``0``/``1`` and anything else with ``str``; fields are quoted as :mod:`csv` quotes them.
The ``%.<P>g`` columns are rendered by the compiled pass of :mod:`flotsim.io.csvtext`, byte for
byte as Python's ``%`` operator writes them, the rest with Python per write (a scalar such as
the time of a row set once, not per row).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import time as _time
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from flotsim.errors import UserError

__all__ = ["CsvWriter", "FLUSH_ROWS", "FLUSH_SECONDS", "write_summary", "to_builtin"]

#: default printf formats by column name; other float columns use ``FLOAT_FORMAT``.
DEFAULT_FORMATS: dict[str, str] = {"time": "%.6f"}
FLOAT_FORMAT = "%.9g"
#: rows kept in memory before a block is written
FLUSH_ROWS = 65536
#: wall-clock seconds after which the waiting rows are written at the next write
FLUSH_SECONDS = 5.0
#: most bytes of one ``write`` call (each piece ends a row)
_PIECE = 1 << 20
_GENERAL = re.compile(r"%\.(\d+)g")


def _general_precision(fmt: str) -> int:
    """``P`` of a ``%.<P>g`` format that :mod:`flotsim.io.csvtext` renders, else 0."""
    from flotsim.io.csvtext import MAX_PRECISION

    m = _GENERAL.fullmatch(fmt)
    return int(m.group(1)) if m and 1 <= int(m.group(1)) <= MAX_PRECISION else 0


class _Text:
    """Cells of one column of one write, as text: ``data`` (the bytes of every cell, one
    after the other), the ``lengths`` of the cells, or one cell repeated on every row
    (``lengths`` None)."""

    __slots__ = ("data", "lengths")

    def __init__(self, data: bytes, lengths: np.ndarray | None):
        self.data = data
        self.lengths = lengths


class CsvWriter:
    """Append rows to a CSV file from column arrays, in large blocks.

    Parameters
    ----------
    path : str or pathlib.Path
        File to create (overwritten if it exists).
    header : list of str
        Column names, in file order.
    formats : dict of str, optional
        printf formats by column name for float columns, overriding ``%.9g`` (and ``%.6f``
        for ``time``).
    flush_rows : int, optional
        Rows kept in memory before they are written (default :data:`FLUSH_ROWS`; 1 writes
        every write at once).
    flush_seconds : float, optional
        Wall-clock seconds after which waiting rows are written at the next write (default
        :data:`FLUSH_SECONDS`).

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
        flush_rows: int = FLUSH_ROWS,
        flush_seconds: float = FLUSH_SECONDS,
    ):
        self.path = Path(path)
        self.header = [str(h) for h in header]
        if len(set(self.header)) != len(self.header):
            raise ValueError(f"duplicate column names in {self.header}")
        self._formats = {**DEFAULT_FORMATS, **(formats or {})}
        self.flush_rows = max(int(flush_rows), 1)
        self.flush_seconds = float(flush_seconds)
        from flotsim.io.checkpoint import is_reopening, missing_output

        reopen = is_reopening()
        if reopen and not self.path.is_file():
            raise missing_output(self.path)
        try:
            self._file = open(self.path, "ab" if reopen else "wb")  # noqa: SIM115
        except OSError as exc:
            raise UserError(f"cannot create output file {self.path}: {exc.strerror}") from None
        self._fd = self._file.fileno()
        self._precision = [_general_precision(self._formats.get(h, FLOAT_FORMAT))
                           for h in self.header]
        self._quoted: dict[str, bytes] = {}
        self._last_text: dict[int, tuple[Any, list, _Text]] = {}
        self._pending: list[tuple[int, list]] = []
        self._pending_rows = 0
        self._last_flush = _time.monotonic()
        self._closed = False
        self.n_rows = 0
        self._good_size = os.fstat(self._fd).st_size
        if not reopen:  # a resumed file is cut back to its checkpoint by restore_state
            self._write(self._quote_row(self.header))

    # ------------------------------------------------------------------ writing rows
    def write_columns(self, columns: Mapping[str, Any]) -> None:
        """Append rows given column by column (written at the next flush).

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
        known = {k: self._known_text(k, columns[h]) for k, h in enumerate(self.header)}
        arrays = {h: np.empty(len(columns[h]), dtype=np.int8) if known[k] is not None
                  else np.asarray(columns[h]) for k, h in enumerate(self.header)}
        n = _row_count(arrays, self.path.name)
        if n == 0:
            return
        cells = [known[k] or self._cells(k, h, columns[h], arrays[h], n)
                 for k, h in enumerate(self.header)]
        self._pending.append((n, cells))
        self._pending_rows += n
        self.n_rows += n
        if (self._pending_rows >= self.flush_rows
                or _time.monotonic() - self._last_flush >= self.flush_seconds):
            self.flush()

    def _cells(self, k: int, name: str, given: Any, values: np.ndarray, n: int
               ) -> np.ndarray | _Text:
        """Column ``k`` of one write: a float64 array (or 0-d) for the compiled pass, or
        :class:`_Text`."""
        kind = values.dtype.kind
        if kind == "f" and self._precision[k]:
            return np.array(values, dtype=np.float64)  # a copy: the caller may reuse it
        if values.ndim == 0:
            return _Text(self._quote(self._format(name, values.reshape(1), 1)[0]), None)
        texts = [self._quote(t) for t in self._format(name, values, n)]
        cells = _Text(b"".join(texts), np.fromiter(map(len, texts), np.int64, len(texts)))
        if kind in "OUS" and isinstance(given, list | tuple):
            self._last_text[k] = (given, type(given)(given), cells)
        return cells

    def _known_text(self, k: int, given: Any) -> _Text | None:
        """The cells of column ``k`` if ``given`` is the list (or tuple) of strings of the
        previous write, unchanged: the same names on every write are encoded once."""
        last = self._last_text.get(k)
        if last is not None and last[0] is given and last[1] == given:
            return last[2]
        return None

    def _quote(self, text: str) -> bytes:
        """One field as :mod:`csv` writes it in a row of several (quoted where needed)."""
        out = self._quoted.get(text)
        if out is None:
            if len(self.header) == 1:
                out = self._quote_row([text])[:-1]
            else:
                out = self._quote_row([text, ""])[:-2]
            if len(self._quoted) < 100_000:
                self._quoted[text] = out
        return out

    @staticmethod
    def _quote_row(row: Sequence[str]) -> bytes:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(row)
        return buf.getvalue().encode("utf-8")

    def flush(self) -> None:
        """Write the rows waiting in memory (whole rows; the file is flushed to the OS)."""
        if not self._pending:
            return
        blocks, n = self._pending, self._pending_rows
        self._pending, self._pending_rows = [], 0
        self._last_flush = _time.monotonic()
        self._write(self._render(blocks, n))

    def _render(self, blocks: list[tuple[int, list]], n: int) -> bytes:
        """The text of the rows of ``blocks`` (``n`` in all)."""
        from flotsim.io.csvtext import decimals, float_width, render

        n_cols = len(self.header)
        starts = np.zeros((n, n_cols), dtype=np.int64)
        lengths = np.full((n, n_cols), -1, dtype=np.int64)
        floats = np.zeros((n, n_cols))
        precision = np.zeros(n_cols, dtype=np.int64)
        pool: list[bytes] = []
        at = 0
        placed: dict[int, int] = {}
        widest = np.zeros(n_cols, dtype=np.int64)
        for c in range(n_cols):
            row = 0
            for rows, cells in blocks:
                cell = cells[c]
                sl = slice(row, row + rows)
                row += rows
                if isinstance(cell, np.ndarray):
                    floats[sl, c] = cell
                    precision[c] = self._precision[c]
                    widest[c] = max(widest[c], float_width(self._precision[c]))
                    continue
                base = placed.get(id(cell))
                if base is None:
                    base = placed[id(cell)] = at
                    pool.append(cell.data)
                    at += len(cell.data)
                if cell.lengths is None:
                    starts[sl, c] = base
                    lengths[sl, c] = len(cell.data)
                    widest[c] = max(widest[c], len(cell.data))
                else:
                    lengths[sl, c] = cell.lengths
                    starts[sl, c] = base + np.cumsum(cell.lengths) - cell.lengths
                    if cell.lengths.size:
                        widest[c] = max(widest[c], int(cell.lengths.max()))
        if precision.any():
            digits, exponents, unsure = decimals(floats, precision)
            for r, c in zip(*np.nonzero(unsure & (lengths < 0)), strict=True):
                text = (f"%.{self._precision[c]}g" % float(floats[r, c])).encode("ascii")
                starts[r, c], lengths[r, c] = at, len(text)
                pool.append(text)
                at += len(text)
        else:
            digits = exponents = np.zeros((n, n_cols), dtype=np.int64)
        data = np.frombuffer(b"".join(pool) or b"\0", dtype=np.uint8)
        out = np.empty(n * int(widest.sum() + n_cols), dtype=np.uint8)
        size = render(out, data, starts, lengths, floats, precision, digits, exponents,
                      ord(","), ord("\n"))
        return out[:size].tobytes()

    def _write(self, data: bytes) -> None:
        """Append ``data`` (whole rows) in pieces that each end a row; on a failed write
        (full disk) the file is cut back to its last whole row and the error raised."""
        view = memoryview(data)
        base = self._good_size
        at = 0
        try:
            while at < len(data):
                end = len(data)
                if end - at > _PIECE:
                    end = data.rfind(b"\n", at, at + _PIECE) + 1 or end
                while at < end:
                    at += os.write(self._fd, view[at:end])
                self._good_size = base + end
        except OSError:
            self._cut_back()
            raise

    def _cut_back(self) -> None:
        """After a failed write (full disk): drop a partial row, so the file stays readable."""
        try:
            os.ftruncate(self._fd, self._good_size)
        except (OSError, ValueError):
            pass

    def checkpoint_state(self) -> dict:
        """Rows and bytes written so far, after writing the waiting rows and forcing them to
        disk."""
        self.flush()
        os.fsync(self._fd)
        return {"n_rows": self.n_rows, "size": os.fstat(self._fd).st_size}

    def restore_state(self, state: dict) -> None:
        """Cut a reopened file back to a checkpoint's rows (drops rows written after it)."""
        self._pending, self._pending_rows = [], 0
        size = os.fstat(self._fd).st_size
        if size < state["size"]:
            raise _short_file(self.path, size, state["size"])
        os.ftruncate(self._fd, state["size"])
        self.n_rows = int(state["n_rows"])
        self._good_size = int(state["size"])

    def _format(self, name: str, values: np.ndarray, n: int) -> list[str]:
        """The column ``name`` as ``n`` strings (Python's formatting)."""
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
        """Write the waiting rows and close the file (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            self.flush()
        finally:
            self._file.close()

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
