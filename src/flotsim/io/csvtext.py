"""The text of CSV tables, rendered by one compiled pass over the rows.

:func:`render` writes a table whose columns are either text (bytes already formatted,
referenced by offset into one byte pool, so that a value repeated on many rows, such as a
gauge name or the time of a row set, is stored once) or floats written as Python's
``"%.<P>g" % value`` writes them: the correctly rounded decimal of the binary value, ties to
even.  A float is scaled by a power of ten to ``P`` digits in floating point (one rounding
while the power is within 10^+-22, each exact); :func:`decimals` marks every value whose
scaled form lies so near a rounding boundary that those roundings could move it across (a
margin of eight units in the last place per rounding: about one value in 10^5 at random,
and every exact tie), and the caller formats those few with Python and passes them as text.
So the text is byte for byte that of the ``%`` operator (and of ``numpy.char.mod``), without
a Python call per value.

The kernels are compiled without fast-math: the scaling relies on IEEE rounding.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["MAX_PRECISION", "decimals", "float_width", "render"]

#: the largest precision ``P`` of ``%.<P>g`` rendered here (above it, too many values
#: would be near a boundary)
MAX_PRECISION = 12
#: exact powers of ten, 10^0 ... 10^22
_EXACT = 10.0 ** np.arange(23)
_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}


def float_width(precision: int) -> int:
    """The most bytes ``"%.<precision>g"`` writes: sign, digits, point and an exponent
    ``e-308`` (or ``-inf``)."""
    return max(int(precision) + 7, 4)


@njit(**_OPTIONS)
def _scale(a: float, shift: int) -> tuple[float, int]:
    """``a * 10**shift`` and the number of roundings it took (products or quotients by the
    exact powers up to 10^22)."""
    steps = 0
    while shift != 0:
        k = min(max(shift, -22), 22)
        p = _EXACT[abs(k)]
        a = a * p if k > 0 else a / p
        steps += 1
        shift -= k
    return a, steps


@njit(**_OPTIONS)
def _decimal(a: float, p: int) -> tuple[int, int, bool]:
    """For positive finite ``a``: its ``p`` significant digits ``N`` (in [10^(p-1), 10^p)),
    the decimal exponent of the rounded value, and whether that rounding is certain."""
    lo = _EXACT[p - 1]
    hi = _EXACT[p]
    x = int(math.floor(math.log10(a)))
    s, steps = _scale(a, p - 1 - x)
    # log10 may be one off near a power of ten, and a value that rounds up to 10^p has the
    # next exponent: the scaled value of the right one lies in [10^(p-1) - 0.05, 10^p - 0.5)
    for _ in range(3):
        if s >= hi - 0.5:
            x += 1
        elif s < lo - 0.05:
            x -= 1
        else:
            break
        s, steps = _scale(a, p - 1 - x)
    tol = hi * 2.0**-53 * 8.0 * (steps + 1)
    frac = s - math.floor(s)
    sure = (abs(frac - 0.5) > tol and abs(s - (lo - 0.05)) > tol
            and lo - 0.05 <= s < hi - 0.5)
    return int(math.floor(s + 0.5)), x, sure


@njit(**_OPTIONS)
def decimals(values: np.ndarray, precision: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The digits ``N`` and decimal exponents of ``values`` (``(n_rows, n_columns)``, each
    column to its ``precision``, none where it is 0), and a mask of the finite nonzero values
    whose rounding is not certain (to be formatted by Python and rendered as text)."""
    n_rows, n_cols = values.shape
    digits = np.zeros((n_rows, n_cols), dtype=np.int64)
    exponents = np.zeros((n_rows, n_cols), dtype=np.int64)
    unsure = np.zeros((n_rows, n_cols), dtype=np.bool_)
    for r in range(n_rows):
        for c in range(n_cols):
            p = precision[c]
            v = values[r, c]
            if p > 0 and v != 0.0 and math.isfinite(v):
                n, x, sure = _decimal(abs(v), p)
                digits[r, c] = n
                exponents[r, c] = x
                unsure[r, c] = not sure
    return digits, exponents, unsure


@njit(**_OPTIONS)
def _put(out: np.ndarray, pos: int, text: bytes) -> int:
    for k in range(len(text)):
        out[pos + k] = text[k]
    return pos + len(text)


@njit(**_OPTIONS)
def _put_general(out: np.ndarray, pos: int, v: float, p: int, n0: int, x: int,
                 digits: np.ndarray) -> int:
    """Write ``"%.<p>g" % v`` at ``out[pos:]``, given the digits ``n0`` and exponent ``x``
    of :func:`decimals` (``v`` not marked unsure there); the position after it."""
    if v != v:
        out[pos] = 110  # nan
        out[pos + 1] = 97
        out[pos + 2] = 110
        return pos + 3
    if math.copysign(1.0, v) < 0.0:
        out[pos] = 45  # -
        pos += 1
        v = -v
    if v == 0.0:
        out[pos] = 48
        return pos + 1
    if math.isinf(v):
        out[pos] = 105  # inf
        out[pos + 1] = 110
        out[pos + 2] = 102
        return pos + 3
    n = np.uint64(n0)
    nd = 0
    for k in range(p - 1, -1, -1):
        q = n // np.uint64(10)
        d = n - q * np.uint64(10)
        digits[k] = d
        if nd == 0 and d != 0:
            nd = k + 1
        n = q
    if -4 <= x < p:
        if x < 0:
            out[pos] = 48
            out[pos + 1] = 46
            pos += 2
            for _ in range(-x - 1):
                out[pos] = 48
                pos += 1
            for k in range(nd):
                out[pos] = 48 + digits[k]
                pos += 1
        else:
            for k in range(max(nd, x + 1)):
                out[pos] = 48 + digits[k]
                pos += 1
                if k == x and nd > x + 1:
                    out[pos] = 46
                    pos += 1
        return pos
    out[pos] = 48 + digits[0]
    pos += 1
    if nd > 1:
        out[pos] = 46
        pos += 1
        for k in range(1, nd):
            out[pos] = 48 + digits[k]
            pos += 1
    out[pos] = 101  # e
    out[pos + 1] = 45 if x < 0 else 43
    pos += 2
    e = abs(x)
    if e >= 100:
        out[pos] = 48 + e // 100
        pos += 1
    out[pos] = 48 + (e // 10) % 10
    out[pos + 1] = 48 + e % 10
    return pos + 2


@njit(**_OPTIONS)
def render(out: np.ndarray, pool: np.ndarray, starts: np.ndarray, lengths: np.ndarray,
           floats: np.ndarray, precision: np.ndarray, digits: np.ndarray,
           exponents: np.ndarray, delimiter: int, terminator: int) -> int:
    """Write the rows of a table into ``out``; the number of bytes written.

    Parameters
    ----------
    out : (size,) uint8
        Room for the text (at most the sum of the columns' widths plus a separator each).
    pool : (m,) uint8
        The bytes of the text values.
    starts, lengths : (n_rows, n_columns) int64
        Where the text of each cell lies in ``pool``; a length of -1 marks a float cell,
        written from ``floats``.
    floats : (n_rows, n_columns) float64
        The float cells (rows of the text columns are unused).
    precision : (n_columns,) int64
        ``P`` of each float column's ``%.<P>g``.
    digits, exponents : (n_rows, n_columns) int64
        Of the float cells, from :func:`decimals`.
    delimiter, terminator : int
        The bytes between fields and after each row.
    """
    n_rows, n_cols = starts.shape
    scratch = np.empty(MAX_PRECISION, dtype=np.int64)
    pos = 0
    for r in range(n_rows):
        for c in range(n_cols):
            if c:
                out[pos] = delimiter
                pos += 1
            length = lengths[r, c]
            if length >= 0:
                s = starts[r, c]
                for k in range(length):
                    out[pos + k] = pool[s + k]
                pos += length
            else:
                pos = _put_general(out, pos, floats[r, c], precision[c], digits[r, c],
                                   exponents[r, c], scratch)
        out[pos] = terminator
        pos += 1
    return pos
