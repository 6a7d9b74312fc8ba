"""The element-wise passes of one iteration of the normal solver's constrained CG (:mod:`.solver`), compiled.

Each pass runs over one block's grid once and returns its partial sums; :func:`.solver.solve_normal`
combines the blocks' sums (the rigid approach, the CG coefficients and the load scaling are common to
all blocks) and applies the influence operator between the passes. ``p > 0`` is the contact set
``I_c`` of the iteration throughout (the pressures ``p`` change only in :func:`step`, into a new array).
The plain-Python functions (``.py_func``) are the oracle of the tests.
"""

from __future__ import annotations

import numba

__all__ = ["gap", "shift_gap", "direction", "masked_sum", "project", "step", "scale_change"]


@numba.njit(cache=True)
def gap(h, u, p, g):  # pragma: no cover - compiled
    """``g = h + u``; returns ``(sum of g over I_c, number of elements of I_c)``."""
    s = 0.0
    n = 0
    ny, nx = h.shape
    for i in range(ny):
        for j in range(nx):
            v = h[i, j] + u[i, j]
            g[i, j] = v
            if p[i, j] > 0:
                s += v
                n += 1
    return s, n


@numba.njit(cache=True)
def shift_gap(g, p, ac):  # pragma: no cover - compiled
    """``g -= ac`` (the rigid approach times the block's weight); returns ``sum g^2`` over ``I_c``."""
    s = 0.0
    ny, nx = g.shape
    for i in range(ny):
        for j in range(nx):
            v = g[i, j] - ac
            g[i, j] = v
            if p[i, j] > 0:
                s += v * v
    return s


@numba.njit(cache=True)
def direction(g, p, t, beta):  # pragma: no cover - compiled
    """The search direction in place: ``t = g + beta t`` on ``I_c``, 0 elsewhere."""
    ny, nx = g.shape
    for i in range(ny):
        for j in range(nx):
            t[i, j] = g[i, j] + beta * t[i, j] if p[i, j] > 0 else 0.0


@numba.njit(cache=True)
def masked_sum(a, p):  # pragma: no cover - compiled
    """``sum a`` over ``I_c``."""
    s = 0.0
    ny, nx = a.shape
    for i in range(ny):
        for j in range(nx):
            if p[i, j] > 0:
                s += a[i, j]
    return s


@numba.njit(cache=True)
def project(r, t, g, rc):  # pragma: no cover - compiled
    """``r -= rc`` in place (the direction's response projected onto the load constraint); returns
    ``(sum r t, sum g t)`` (``t`` is zero outside ``I_c``)."""
    rt = 0.0
    gt = 0.0
    ny, nx = r.shape
    for i in range(ny):
        for j in range(nx):
            v = r[i, j] - rc
            r[i, j] = v
            rt += v * t[i, j]
            gt += g[i, j] * t[i, j]
    return rt, gt


@numba.njit(cache=True)
def step(p, t, g, u, Kt, tau, p_new, rows, cols, values):  # pragma: no cover - compiled
    """The CG step ``p - tau t`` cut to zero, the elements outside the contact set that penetrate
    (``g < 0``) reactivated at ``-tau g``, into ``p_new``; ``u -= tau Kt`` (the displacements of the step).

    The elements where ``p_new`` differs from the step go to ``(rows, cols, values)`` (as many as they
    hold: the difference, to be added to ``u`` through the influence coefficients). Returns ``(number
    of such elements, whether any was reactivated, sum p_new)``.
    """
    n = 0
    react = False
    s = 0.0
    cap = rows.size
    ny, nx = p.shape
    for i in range(ny):
        for j in range(nx):
            st = p[i, j] - tau * t[i, j]
            q = st if st > 0 else 0.0
            if q <= 0 and g[i, j] < 0:
                q = q - tau * g[i, j]
                react = True
            p_new[i, j] = q
            d = q - st
            if d != 0:
                if n < cap:
                    rows[n] = i
                    cols[n] = j
                    values[n] = d
                n += 1
            u[i, j] -= tau * Kt[i, j]
            s += q
    return n, react, s


@numba.njit(cache=True)
def scale_change(p, u, p_old, f):  # pragma: no cover - compiled
    """``p *= f`` and ``u *= f`` in place (``u`` may be a 0 x 0 array: none); returns ``sum |p - p_old|``."""
    s = 0.0
    ny, nx = p.shape
    with_u = u.shape[0] == ny
    for i in range(ny):
        for j in range(nx):
            v = p[i, j] * f
            p[i, j] = v
            if with_u:
                u[i, j] *= f
            s += abs(v - p_old[i, j])
    return s
