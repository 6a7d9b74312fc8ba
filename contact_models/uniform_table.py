"""Rows of values on a uniform grid, read by linear interpolation from Python and from compiled kernels.

The small lookup tables of the building blocks (Kalker's coefficients vs ln(a/b), the wheel's rolling
radius and curvature vs u) are one :class:`UniformTable` each: ``rows[k, i]`` is row ``k`` at
``x0 + i dx``. Outside the grid the end values are used (clamped). ``packed`` gives the arrays a
Numba kernel reads with :func:`table_lookup`; both paths do the same arithmetic.
"""

from __future__ import annotations

import numba
import numpy as np

from .arena import f2, fs

__all__ = ["UniformTable", "table_lookup", "table_view", "interp_sorted", "bracket"]


class UniformTable:
    """Rows of values on a uniform grid, linear interpolation, clamped at the ends.

    Parameters
    ----------
    x : numpy.ndarray
        Uniform, increasing abscissae.
    rows : numpy.ndarray
        Values, shape ``(k, x.size)`` (or ``(x.size,)`` for one row).
    """

    __slots__ = ("x0", "inv_dx", "nmax", "rows", "array")

    def __init__(self, x: np.ndarray, rows: np.ndarray):
        x = np.asarray(x, dtype=float)
        self.x0 = float(x[0])
        self.inv_dx = (x.size - 1) / float(x[-1] - x[0])
        self.nmax = x.size - 1
        self.array = np.ascontiguousarray(np.atleast_2d(np.asarray(rows, dtype=float)))
        self.rows = [list(map(float, r)) for r in self.array]

    def __call__(self, x: float) -> list[float]:
        t = (x - self.x0) * self.inv_dx
        if t <= 0.0:
            return [r[0] for r in self.rows]
        if t >= self.nmax:
            return [r[-1] for r in self.rows]
        i = int(t)
        w = t - i
        return [r[i] + w * (r[i + 1] - r[i]) for r in self.rows]

    @property
    def packed(self) -> tuple[float, float, np.ndarray]:
        """``(x0, inv_dx, rows)`` for :func:`table_lookup`."""
        return self.x0, self.inv_dx, self.array


@numba.njit(cache=True)
def table_lookup(x0, inv_dx, rows, k, x):  # pragma: no cover - compiled
    """Row ``k`` of a packed :class:`UniformTable` at ``x`` (the same arithmetic as ``UniformTable.__call__``)."""
    n = rows.shape[1] - 1
    t = (x - x0) * inv_dx
    if t <= 0.0:
        return rows[k, 0]
    if t >= n:
        return rows[k, n]
    i = int(t)
    w = t - i
    return rows[k, i] + w * (rows[k, i + 1] - rows[k, i])


@numba.njit(cache=True)
def bracket(xp, lo, hi, x):  # pragma: no cover - compiled
    """Binary search on the increasing ``xp[lo:hi]``: the last index k in [lo, hi - 1) with ``xp[k] <= x``
    (``searchsorted(xp, x, "right") - 1`` clipped to the intervals), for ``xp[lo] <= x``."""
    hi -= 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def interp_sorted(xp, fp, x):  # pragma: no cover - compiled
    """``numpy.interp(x, xp, fp)`` for one x on an increasing grid (clamped to the end values)."""
    n = xp.size
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    lo = bracket(xp, 0, n, x)
    return fp[lo] + (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo]) * (x - xp[lo])


@numba.njit(cache=True, inline="always")
def table_view(F, H, k):  # pragma: no cover - compiled
    """(a :attr:`UniformTable.packed` tuple packed in a kernel's arena from leaf k on, the next leaf)."""
    return (fs(F, H, k), fs(F, H, k + 1), f2(F, H, k + 2)), k + 3
