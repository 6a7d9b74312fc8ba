"""Compiled normal-to-surface overlap (MUBODyn, Fig. 3a) on the rail grid of
:mod:`contact_models.geometry.detection`: the overlap along the rail normal of an interference interval, the
wheel point it hits and the collinearity residual (:func:`normal_overlap`), and the refinements of its extremum
(:func:`parabolic_max`, :func:`root_near`). The same geometry as
:meth:`contact_models.geometry.interference.InterferenceGeometry.normal_overlap` (its NumPy statement and tested
reference)."""

from __future__ import annotations

import math

import numba

__all__ = ["normal_overlap", "parabolic_max", "root_near", "interp_grid"]


@numba.njit(cache=True)
def interp_grid(x, u, i0, n, vals):  # pragma: no cover - compiled
    """numpy.interp(x, u[i0:i0+n], vals[:n]) on the uniform rail grid (clamped)."""
    if x <= u[i0]:
        return vals[0]
    if x >= u[i0 + n - 1]:
        return vals[n - 1]
    j = int((x - u[i0]) / (u[i0 + 1] - u[i0]))
    if j > n - 2:
        j = n - 2
    while j > 0 and u[i0 + j] > x:
        j -= 1
    while j < n - 2 and u[i0 + j + 1] <= x:
        j += 1
    x0 = u[i0 + j]
    return vals[j] + (vals[j + 1] - vals[j]) / (u[i0 + j + 1] - x0) * (x - x0)


@numba.njit(cache=True)
def normal_overlap(g, zr, slope, u, lo, hi, a, b, d, u_hit, F, W, dW):  # pragma: no cover - compiled
    """Overlap along the rail normal for the grid points a:b into ``d, u_hit, F[:b-a]`` (as
    ``InterferenceGeometry.normal_overlap``): d > 0 inside, the wheel point hit and the collinearity
    residual. ``W, dW``: work arrays (wheel height and its slope on the grid)."""
    h = u[1] - u[0]
    depth = 0.0
    for j in range(a, b):
        if -g[j] > depth:
            depth = -g[j]
    mm = int(math.ceil(depth / h)) + 3
    l2 = max(a - mm, lo)
    h2 = min(b + mm, hi)
    nW = h2 - l2
    for i in range(nW):
        W[i] = g[l2 + i] + zr[l2 + i]
    if nW > 2:
        for i in range(1, nW - 1):
            dW[i] = (W[i + 1] - W[i - 1]) * (0.5 / h)
        dW[0] = (W[1] - W[0]) / h
        dW[nW - 1] = (W[nW - 1] - W[nW - 2]) / h
    else:
        for i in range(nW):
            dW[i] = 0.0
    for j in range(a, b):
        sl = slope[j]
        cg = 1.0 / math.sqrt(1.0 + sl * sl)
        sg = sl * cg
        t0 = g[j] * cg
        t = t0
        for _ in range(2):
            uq = u[j] - t * sg
            f = interp_grid(uq, u, l2, nW, W) - zr[j] - t * cg
            fp = -sg * interp_grid(uq, u, l2, nW, dW) - cg
            t = t - f / fp if fp != 0.0 else math.nan
        if not math.isfinite(t) or abs(t) > 2.0 * abs(g[j]) + 1e-9:
            t = t0
        uq = u[j] - t * sg
        d[j - a] = -t
        u_hit[j - a] = uq
        F[j - a] = interp_grid(uq, u, l2, nW, dW) - sl


@numba.njit(cache=True)
def parabolic_max(u, d, k, n):  # pragma: no cover - compiled
    """Vertex of the parabola through d's points (k-1, k, k+1) on u[:n] (the maximum): (u, d)."""
    if k - 1 < 0 or k + 1 >= n:
        return u[k], d[k]
    dm, d0, dp = -d[k - 1], -d[k], -d[k + 1]
    den = dm - 2.0 * d0 + dp
    if not den > 0.0:
        return u[k], d[k]
    s = 0.5 * (dm - dp) / den
    s = min(max(s, -0.5), 0.5)
    return u[k] + s * (u[k + 1] - u[k]), -(d0 - 0.25 * (dm - dp) * s)


@numba.njit(cache=True)
def root_near(u, F, d, k, n):  # pragma: no cover - compiled
    """Zero crossing of F[:n] (linear interpolation) nearest to index k, within 3 points: (found, u, d there)."""
    best = -1
    bd = 1e30
    for j in range(n - 1):
        if (F[j] < 0.0 or (F[j] == 0.0 and math.copysign(1.0, F[j]) < 0.0)) != \
                (F[j + 1] < 0.0 or (F[j + 1] == 0.0 and math.copysign(1.0, F[j + 1]) < 0.0)):
            dist = abs(j + 0.5 - k)
            if dist < bd:
                bd = dist
                best = j
    if best < 0 or bd > 3.0:
        return False, 0.0, 0.0
    j = best
    w = F[j] / (F[j] - F[j + 1])
    return True, u[j] + w * (u[j + 1] - u[j]), d[j] + w * (d[j + 1] - d[j])
