"""Compiled contact detection: the wheel-point solve, the vertical separation on the rail grid and its
interference intervals. The same geometry as :class:`contact_models.geometry.interference.InterferenceGeometry`
(its NumPy statement and tested reference; see that module's docstring for the equations), written once
for the kernels of every online pipeline.

Layouts
-------
*Wheel* (``wheel`` tuple, :func:`wheel_arrays`): ``(u_w, z_w, R_w, zmax, Rmax)`` on a uniform wheel grid.

*Curve* buffer ``curve[CURVE_ROWS, m]``: for each wheel sample in the window, the rail-frame lateral
position ``C_U`` and height ``C_Z`` of the lowest point of its (yawed) circle, its lead ``C_DX``, its
profile coordinate ``C_UW`` and circle radius ``C_R``.

*Region* record ``regs[k, :N_REGION]`` of one ``g < 0`` interval: grid index range ``R_START:R_STOP``,
deepest grid point ``R_IMAX``, refined deepest point ``R_U`` [m] with its vertical penetration
``R_PEN`` [m], rail height ``R_Z`` [m], contact angle ``R_ANGLE`` [rad], wheel coordinate ``R_UW`` [m],
rolling radius ``R_RADIUS`` [m] and lead ``R_DX`` [m].

Compiled with ``error_model="numpy"``: no zero-division check (and branch) per division in the hot loops. Every
divisor there is non-zero by construction (grid steps, ``cos`` of roll and yaw, ``sqrt(1 + x^2)``, curve
differences tested ``> 0`` first), so the results are those of the default model bit for bit; a zero divisor
would give inf or NaN instead of raising.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..arena import f1, fs, iv
from ..kernel import LATERAL, ROLL, S, VERTICAL, YAW
from ..uniform_table import bracket
from .rail_track import BLK, rail_section, track_view

__all__ = ["detect", "detect_window", "wheel_arrays", "wheel_chunks", "wheel_view", "chunks_view", "online_view", "yaw_point", "separation", "separation_window",
           "intervals", "curve_interp", "curve_on_grid",
           "grid_lerp",
           "C_U", "C_Z", "C_DX", "C_UW", "C_R", "CURVE_ROWS",
           "R_START", "R_STOP", "R_IMAX", "R_U", "R_PEN", "R_Z", "R_ANGLE", "R_UW", "R_RADIUS", "R_DX", "N_REGION"]

C_U, C_Z, C_DX, C_UW, C_R = range(5)
CURVE_ROWS = 5
R_START, R_STOP, R_IMAX, R_U, R_PEN, R_Z, R_ANGLE, R_UW, R_RADIUS, R_DX = range(10)
N_REGION = 10


def wheel_arrays(geo) -> tuple:
    """``(u_w, z_w, R_w, zmax, Rmax)`` of an :class:`~contact_models.geometry.interference.InterferenceGeometry`
    (its uniform wheel samples, as :func:`separation` reads them)."""
    return (np.ascontiguousarray(geo._uw), np.ascontiguousarray(geo._zw), np.ascontiguousarray(geo._Rw),
            float(geo._zmax), float(geo._Rmax))


#: Length of a chunk of wheel samples of :func:`wheel_chunks` [m] (the resolution of the window's scan).
CHUNK_LENGTH = 1.5e-3
#: Sub-chunks per chunk: the window's first and last chunks are trimmed to them (the resolution of its bounds).
N_SUB = 5


def _chunk_bounds(zw, Rw, ch: int) -> tuple:
    n = zw.size
    nc = (n - 1 + ch - 1) // ch
    zmin, zmax, rmax = np.zeros(nc), np.zeros(nc), np.zeros(nc)
    for c in range(nc):
        sl = slice(c * ch, min((c + 1) * ch, n - 1) + 1)
        zmin[c], zmax[c], rmax[c] = zw[sl].min(), zw[sl].max(), Rw[sl].max()
    return (ch, zmin, zmax, rmax)


def wheel_chunks(wheel: tuple, length: float = CHUNK_LENGTH, n_sub: int = N_SUB) -> tuple:
    """Bounds of the wheel samples of :func:`wheel_arrays` by chunks, for :func:`separation_window`:
    ``(ch, zw_min, zw_max, R_max)`` of the chunks, then the same of the sub-chunks (``n_sub`` to a chunk, ``ch =
    n_sub sch``); chunk c holds the samples ``c ch .. (c + 1) ch`` (both ends, so every pair of neighbouring
    samples lies in one chunk), sub-chunk s the samples ``s sch .. (s + 1) sch``."""
    uw, zw, Rw = wheel[0], wheel[1], wheel[2]
    hw = float(uw[1] - uw[0])
    sch = max(int(round(length / n_sub / hw)), 2)
    return _chunk_bounds(zw, Rw, n_sub * sch) + _chunk_bounds(zw, Rw, sch)


@numba.njit(cache=True, error_model="numpy")
def grid_lerp(arr, u0, h, x):  # pragma: no cover - compiled
    """Linear interpolation of a uniform-grid array (start u0, step h) at x, clamped to the end intervals."""
    t = (x - u0) / h
    n = arr.size
    j = int(t)
    if j < 0:
        j = 0
    if j > n - 2:
        j = n - 2
    w = t - j
    return arr[j] + w * (arr[j + 1] - arr[j])


@numba.njit(cache=True, error_model="numpy")
def curve_interp(uc, vals, m, x):  # pragma: no cover - compiled
    """``numpy.interp(x, uc[:m], vals[:m])`` over the (non-decreasing) curve abscissae, clamped."""
    if x <= uc[0]:
        return vals[0]
    if x >= uc[m - 1]:
        return vals[m - 1]
    lo = bracket(uc, 0, m, x)
    d = uc[lo + 1] - uc[lo]
    w = (x - uc[lo]) / d if d > 0.0 else 0.0
    return vals[lo] + w * (vals[lo + 1] - vals[lo])


@numba.njit(cache=True, error_model="numpy")
def curve_on_grid(uc, vals, m, u, i0, i1, out):  # pragma: no cover - compiled
    """:func:`curve_interp` at the increasing grid points ``u[i0:i1]`` into ``out[:i1-i0]`` (one merge walk)."""
    q = 0
    for i in range(i0, i1):
        x = u[i]
        if x <= uc[0]:
            out[i - i0] = vals[0]
            continue
        if x >= uc[m - 1]:
            out[i - i0] = vals[m - 1]
            continue
        while q < m - 2 and uc[q + 1] <= x:
            q += 1
        d = uc[q + 1] - uc[q]
        w = (x - uc[q]) / d if d > 0.0 else 0.0
        out[i - i0] = vals[q] + w * (vals[q + 1] - vals[q])


@numba.njit(cache=True, error_model="numpy", inline="always")
def _slope_at(slope_grid, uq, u0g, inv_h):  # pragma: no cover - compiled
    """The rail slope at uq, linear between the grid points ``u0g + i h`` (``inv_h = 1/h``), clamped."""
    m = slope_grid.size
    t = (uq - u0g) * inv_h
    if t <= 0.0:
        return slope_grid[0]
    if t >= m - 1:
        return slope_grid[m - 1]
    j = int(t)
    w = t - j
    return slope_grid[j] + w * (slope_grid[j + 1] - slope_grid[j])


@numba.njit(cache=True, error_model="numpy")
def yaw_point(d, z, R, lateral, cp, sp, u0g, inv_h, slope_grid):  # pragma: no cover - compiled
    """The wheel-point solve: lowest point of a yawed wheel circle above a locally straight rail.

    The circle of radius R through the (rolled) profile point at lateral offset ``d`` [m] and height
    ``z`` [m], yawed by psi (``cp, sp`` = cos, sin psi): ``tan(theta) = z_r'(u(theta)) sin(psi)`` by two
    fixed-point passes on the rail slope (uniform grid ``u0g + i h``, ``inv_h = 1/h``). Returns the
    point's rail-frame lateral position, height and lead ahead of the wheel centre [m].
    """
    u0 = lateral + cp * d
    uq = u0
    st = 0.0
    q = 1.0
    for _ in range(2):
        x = _slope_at(slope_grid, uq, u0g, inv_h) * sp
        q = 1.0 / math.sqrt(1.0 + x * x)
        st = x * q
        uq = u0 + R * st * sp
    return u0 + R * st * sp, z + R * (1.0 - q), R * st * cp - sp * d


@numba.njit(cache=True, error_model="numpy")
def separation(wheel, lateral, vertical, roll, yaw, u, zr, slope, g, curve):  # pragma: no cover - compiled
    """Vertical separation g = wheel height - rail height on the rail grid ``u`` (uniform), as
    ``InterferenceGeometry.separation``; ``g = inf`` where no wheel is above.

    Fills ``g[:u.size]`` and the ``curve`` buffer (module docstring). Returns ``(lo, hi, m)``: the grid
    slice where the wheel is defined and the number of curve samples.
    """
    uw, zw, Rw, zmax, Rmax = wheel
    n = u.size
    u0 = u[0]
    h = u[1] - u[0]
    hw = uw[1] - uw[0]
    for i in range(n):
        g[i] = np.inf
    marg = abs(math.sin(roll)) * zmax + abs(math.sin(yaw)) * Rmax * 0.5 + 2 * h
    c = math.cos(roll) * math.cos(yaw)
    aa = (u[0] - lateral - marg) / c
    bb = (u[n - 1] - lateral + marg) / c
    i0 = max(int((aa - uw[0]) / hw) - 1, 0)
    i1 = min(int((bb - uw[0]) / hw) + 3, uw.size)
    m = i1 - i0
    if m < 2:
        return 0, 0, 0
    _curve_range(uw, zw, Rw, i0, m, roll, yaw, vertical, lateral, u0, 1.0 / h, slope, curve, -math.inf)
    uc = curve[C_U]
    zc = curve[C_Z]
    lo, hi = _gap_on_grid(uc, zc, m, u, zr, g, u0, h, n)
    return lo, hi, m


@numba.njit(cache=True, error_model="numpy")
def _gap_on_grid(uc, zc, m, u, zr, g, u0, h, n):  # pragma: no cover - compiled
    """The separation ``g[lo:hi]`` of the curve ``(uc, zc)[:m]`` above the rail grid points it covers (merge
    walk, numpy.interp semantics); returns ``(lo, hi)`` with ``hi >= lo``."""
    lo = max(int(math.ceil((uc[0] - u0) / h - 1e-9)), 0)
    hi = min(int(math.floor((uc[m - 1] - u0) / h + 1e-9)) + 1, n)
    q = 0
    for i in range(lo, hi):
        x = u[i]
        while q < m - 2 and uc[q + 1] <= x:
            q += 1
        dd = uc[q + 1] - uc[q]
        w = (x - uc[q]) / dd if dd > 0.0 else 0.0
        if w > 1.0:
            w = 1.0
        g[i] = zc[q] + w * (zc[q + 1] - zc[q]) - zr[i]
    return lo, max(hi, lo)


@numba.njit(cache=True, error_model="numpy")
def _block_max(blk, n, i0, i1):  # pragma: no cover - compiled
    """An upper bound of a quantity over the grid points i0..i1 (clipped to 0..n-1) from its block maxima
    (the maximum over the blocks they touch); -inf when no grid point is in range."""
    i0 = max(i0, 0)
    i1 = min(i1, n - 1)
    if i1 < i0:
        return -math.inf
    b1 = i1 // BLK
    m = blk[i0 // BLK]
    for b in range(i0 // BLK + 1, b1 + 1):
        if blk[b] > m:
            m = blk[b]
    return m


@numba.njit(cache=True, error_model="numpy")
def _curve_range(uw, zw, Rw, i0, m, roll, yaw, vertical, lateral, u0g, inv_h, slope, curve, run):  # pragma: no cover
    """The curve samples of the wheel samples i0 .. i0 + m - 1 into ``curve[:, :m]`` (module docstring; the
    rolled profile point, then the yawed circle's lowest point by :func:`yaw_point`), with the folding guard (a
    running maximum of the lateral positions from sample i0, started at ``run``: -inf, or the guard's value
    after the samples before i0). Returns the guard's last value."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(yaw), math.sin(yaw)
    cu, cz, cdx, cuw, cR = curve[C_U], curve[C_Z], curve[C_DX], curve[C_UW], curve[C_R]
    if yaw == 0.0:
        for q in range(m):
            i = i0 + q
            cuw[q] = uw[i]
            cR[q] = Rw[i]
            if roll == 0.0:
                cu[q] = uw[i] + lateral
                cz[q] = zw[i] + vertical
            else:
                cu[q] = cr * uw[i] - sr * zw[i] + lateral
                cz[q] = vertical + sr * uw[i] + cr * zw[i]
            cdx[q] = 0.0
    else:
        # yaw_point's arithmetic in passes, the slope lookups (gathers) apart: vector sqrt/div, the same IEEE ops
        for q in range(m):
            i = i0 + q
            cuw[q] = uw[i]
            cR[q] = Rw[i]
            if roll == 0.0:
                cdx[q] = uw[i]        # d, the lateral offset (C_DX until the last pass)
                cz[q] = zw[i] + vertical
            else:
                cdx[q] = cr * uw[i] - sr * zw[i]
                cz[q] = vertical + sr * uw[i] + cr * zw[i]
        for q in range(m):            # C_U: the slope at u0 = lateral + cp d
            cu[q] = _slope_at(slope, lateral + cp * cdx[q], u0g, inv_h)
        for q in range(m):            # C_U: the first fixed-point pass's uq
            x = cu[q] * sp
            st = x * (1.0 / math.sqrt(1.0 + x * x))
            cu[q] = (lateral + cp * cdx[q]) + cR[q] * st * sp
        for q in range(m):            # C_U: the slope at uq
            cu[q] = _slope_at(slope, cu[q], u0g, inv_h)
        for q in range(m):
            d = cdx[q]
            R = cR[q]
            x = cu[q] * sp
            qq = 1.0 / math.sqrt(1.0 + x * x)
            st = x * qq
            cu[q] = (lateral + cp * d) + R * st * sp
            cz[q] = cz[q] + R * (1.0 - qq)
            cdx[q] = R * st * cp - sp * d
    if roll != 0.0 or yaw != 0.0:
        for q in range(m):  # guard against folding (InterferenceGeometry's class notes)
            if cu[q] < run:
                cu[q] = run
            else:
                run = cu[q]
    return run


@numba.njit(cache=True, error_model="numpy", inline="always")
def _chunk_reaches(uw, chunks, cc, lateral, vertical, cr, sr, cp, roll, yaw, asp, fy, u0g, inv_h, n,
                   zblk):  # pragma: no cover - compiled
    """:func:`separation_window`'s test of chunk cc: whether its samples can reach the rail, and the bound of
    their curve's lateral position."""
    ch, czmin, czmax, crmax = chunks
    ua = uw[cc * ch]
    ub = uw[min((cc + 1) * ch, uw.size - 1)]
    zl, zh = czmin[cc], czmax[cc]
    if roll == 0.0:
        dmin, dmax, zlow = ua, ub, zl + vertical
    else:
        dmin = cr * ua - max(sr * zl, sr * zh)
        dmax = cr * ub - min(sr * zl, sr * zh)
        zlow = vertical + min(sr * ua, sr * ub) + cr * zl
    umin = lateral + cp * dmin
    umax = lateral + cp * dmax
    dy = 0.0 if yaw == 0.0 else crmax[cc] * asp * fy + 1e-12
    ja = int(math.floor((umin - dy - u0g) * inv_h)) - 1
    jb = int(math.ceil((umax + dy - u0g) * inv_h)) + 1
    return zlow - _block_max(zblk, n, ja, jb) < 1e-12, umax + dy


@numba.njit(cache=True, error_model="numpy")
def separation_window(wheel, chunks, lateral, vertical, roll, yaw, u, zr, slope, zblk, sblk, g, curve,
                      work):  # pragma: no cover - compiled
    """:func:`separation` on the wheel samples that can reach the rail only: every grid point where the
    separation is negative gets exactly the value :func:`separation` gives it, others may be left out.

    A chunk of wheel samples (:func:`wheel_chunks`) is skipped when the lowest its samples can be (their
    rolled height: the yaw construction only lifts a sample, ``z + R (1 - cos theta)``) lies above the highest
    rail grid point their curve points can cover (their rolled lateral range widened by the yaw shift
    ``|R sin(theta) sin(psi)| <= R |sin psi| min(1, |slope|max |sin psi|)``, ``tan theta = slope sin psi``,
    |slope|max the section's largest: the yaw solve reads the grid's slopes only; heights bounded by the
    section's block maxima ``zblk``, slopes by ``sblk``). The curve is computed for the samples of the first to
    the last chunk kept (found from either end), trimmed to their first and last sub-chunks kept (the same test
    on the sub-chunks' bounds), its folding guard (a running maximum from the first sample)
    started from the samples before them that can lie beyond the first kept one (``work[0]``: per chunk up to
    it, the running bound of the curve's lateral position; near it, per sample and local slopes).
    ``curve[:, :m]`` holds the kept samples, ``g[lo:hi]`` the grid points under them (elsewhere ``g`` is not
    written). Returns ``(lo, hi, m)``; m = 0: the wheel cannot touch the rail.
    """
    uw, zw, Rw, zmax, Rmax = wheel
    ch, czmin, czmax, crmax = chunks[0], chunks[1], chunks[2], chunks[3]
    top_chunks = (ch, czmin, czmax, crmax)
    subs = (chunks[4], chunks[5], chunks[6], chunks[7])
    sch = subs[0]
    bound = work[0]
    n = u.size
    u0g = u[0]
    h = u[1] - u[0]
    hw = uw[1] - uw[0]
    marg = abs(math.sin(roll)) * zmax + abs(math.sin(yaw)) * Rmax * 0.5 + 2 * h
    c = math.cos(roll) * math.cos(yaw)
    aa = (u[0] - lateral - marg) / c
    bb = (u[n - 1] - lateral + marg) / c
    i0 = max(int((aa - uw[0]) / hw) - 1, 0)
    i1 = min(int((bb - uw[0]) / hw) + 3, uw.size)
    if i1 - i0 < 2:
        return 0, 0, 0
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(yaw), math.sin(yaw)
    asp = abs(sp)
    inv_h = 1.0 / h
    nb = zblk.size
    smax = math.inf
    if nb > 0:
        smax = sblk[0]
        for bq in range(1, nb):
            if sblk[bq] > smax:
                smax = sblk[bq]
    fy = min(1.0, smax * asp) * (1.0 + 1e-9)
    c0 = i0 // ch
    c1 = (i1 - 2) // ch          # chunks holding the pairs (q, q + 1), i0 <= q < i1 - 1
    ca = -1
    run = -math.inf
    for cc in range(c0, c1 + 1):     # the first chunk that can reach the rail, the bounds up to it
        hit, top = _chunk_reaches(uw, top_chunks, cc, lateral, vertical, cr, sr, cp, roll, yaw, asp, fy, u0g, inv_h,
                                  n, zblk)
        run = max(run, top)
        bound[cc - c0] = run
        if hit:
            ca = cc
            break
    if ca < 0:
        return 0, 0, 0
    cb = ca
    for cc in range(c1, ca, -1):     # the last one (the chunks between are kept without a test)
        if _chunk_reaches(uw, top_chunks, cc, lateral, vertical, cr, sr, cp, roll, yaw, asp, fy, u0g, inv_h, n,
                          zblk)[0]:
            cb = cc
            break
    qa = max(ca * ch, i0)
    qb = min((cb + 1) * ch, i1 - 1)
    # trimmed to the sub-chunks that can reach: the pairs (q, q + 1) of a sub-chunk that cannot lie inside it
    sa = qa // sch
    while (sa + 1) * sch < qb and not _chunk_reaches(uw, subs, sa, lateral, vertical, cr, sr, cp, roll, yaw, asp, fy,
                                                      u0g, inv_h, n, zblk)[0]:
        sa += 1
    qa = max(qa, sa * sch)
    sb = (qb - 1) // sch
    while sb * sch > qa and not _chunk_reaches(uw, subs, sb, lateral, vertical, cr, sr, cp, roll, yaw, asp, fy, u0g,
                                               inv_h, n, zblk)[0]:
        sb -= 1
    qb = min(qb, (sb + 1) * sch)
    run = -math.inf
    if (roll != 0.0 or yaw != 0.0) and qa > i0:
        # the guard's value at qa: the samples from qs, none before which can lie beyond sample qa (lower bound
        # lo_qa); chunk cq holding qa - 1 per sample (a chunk's bound covers its end sample, the next one's first)
        if roll == 0.0:
            dq = uw[qa]
        else:
            dq = cr * uw[qa] - sr * zw[qa]
        cq = (qa - 1) // ch
        zl, zh = czmin[cq], czmax[cq]
        ua = uw[cq * ch]
        dmin = ua if roll == 0.0 else cr * ua - max(sr * zl, sr * zh)
        # their yaw shifts from the rail slopes their fixed-point passes can read (within R |sin psi| of u0)
        reach = max(crmax[cq], Rw[qa]) * asp * (1.0 + 1e-9) + 1e-12
        ja = int(math.floor((lateral + cp * dmin - reach - u0g) * inv_h)) - 1
        dmx = max(dq, uw[qa - 1] if roll == 0.0 else cr * uw[qa - 1] - min(sr * zl, sr * zh))
        jb = int(math.ceil((lateral + cp * dmx + reach - u0g) * inv_h)) + 1
        sl = _block_max(sblk, n, min(max(ja, 0), n - 1), min(max(jb, 0), n - 1))
        fq = min(fy, min(1.0, sl * asp) * (1.0 + 1e-9))
        lo_qa = lateral + cp * dq - Rw[qa] * asp * fq - 1e-12
        dyq = 0.0 if yaw == 0.0 else crmax[cq] * asp * fq + 1e-12
        qs = qa          # every sample in i0 .. qs - 1 bounded by lo_qa
        q0 = max(cq * ch, i0)
        if q0 > i0 and bound[cq - 1 - c0] > lo_qa:
            cs = cq      # the chunks before cq reach beyond: whole chunks
            while cs > c0 and bound[cs - 1 - c0] > lo_qa:
                cs -= 1
            qs = max(cs * ch, i0)
        else:
            # chunk cq's samples back from qa - 1: the earliest one that can lie beyond lo_qa (its own bound) until
            # the rest are bounded together (through the last of them: uw increases; the chunk's heights)
            for p in range(qa - 1, q0 - 1, -1):
                dm = uw[p] if roll == 0.0 else cr * uw[p] - min(sr * zl, sr * zh)
                if lateral + cp * dm + dyq <= lo_qa:
                    break
                d = uw[p] if roll == 0.0 else cr * uw[p] - sr * zw[p]
                dys = 0.0 if yaw == 0.0 else Rw[p] * asp * fq + 1e-12
                if lateral + cp * d + dys > lo_qa:
                    qs = p
        if qs < qa:
            run = _curve_range(uw, zw, Rw, qs, qa - qs, roll, yaw, vertical, lateral, u0g, inv_h, slope, curve, run)
    m = qb + 1 - qa
    _curve_range(uw, zw, Rw, qa, m, roll, yaw, vertical, lateral, u0g, inv_h, slope, curve, run)
    uc = curve[C_U]
    zc = curve[C_Z]
    lo, hi = _gap_on_grid(uc, zc, m, u, zr, g, u0g, h, n)
    return lo, hi, m


@numba.njit(cache=True, error_model="numpy")
def intervals(g, lo, hi, u, zr, slope, curve, m, yaw, regs):  # pragma: no cover - compiled
    """The ``g < 0`` intervals of a separation, one region record each (module docstring), in u order, as
    ``InterferenceGeometry.regions(split="intervals")``. Returns the number of records written, or -1 when
    there are more intervals than ``regs`` has rows."""
    u0 = u[0]
    h = u[1] - u[0]
    uc = curve[C_U]
    nr = 0
    i = lo
    while i < hi:
        if not g[i] < 0.0:
            i += 1
            continue
        if nr == regs.shape[0]:
            return -1
        a = i
        while i < hi and g[i] < 0.0:
            i += 1
        b = i
        k = a
        for j in range(a, b):
            if g[j] < g[k]:
                k = j
        ur = u[k]
        gm = g[k]
        if k - 1 >= a and k + 1 < b:  # parabolic refinement (exact for a locally quadratic gap)
            den = g[k - 1] - 2.0 * g[k] + g[k + 1]
            if den > 0.0:
                s = 0.5 * (g[k - 1] - g[k + 1]) / den
                s = min(max(s, -0.5), 0.5)
                ur = u[k] + s * (u[k + 1] - u[k])
                gm = g[k] - 0.25 * (g[k - 1] - g[k + 1]) * s
        r = regs[nr]
        r[R_START] = a
        r[R_STOP] = b
        r[R_IMAX] = k
        r[R_U] = ur
        r[R_PEN] = -gm
        r[R_Z] = grid_lerp(zr, u0, h, ur)
        r[R_ANGLE] = math.atan(grid_lerp(slope, u0, h, ur))
        r[R_UW] = curve_interp(uc, curve[C_UW], m, ur)
        r[R_RADIUS] = curve_interp(uc, curve[C_R], m, ur)
        r[R_DX] = curve_interp(uc, curve[C_DX], m, ur) if yaw != 0.0 else 0.0
        nr += 1
    return nr


@numba.njit(cache=True, error_model="numpy", inline="always")
def detect_window(pose, wheel, chunks, track, g, curve, regs, work):  # pragma: no cover - compiled
    """:func:`detect` through :func:`separation_window`: the same interference intervals (every grid point
    with g < 0 is computed as :func:`detect` computes it), ``g`` written on ``lo:hi`` only and the curve
    buffer holding the samples kept. For kernels that read ``g`` and the curve inside the intervals only.
    Inlined into the kernel: the section it returns is then the packed one itself on a constant rail (no
    references taken and dropped per call)."""
    sec = rail_section(track, pose[S])
    u, zr, slope = sec[0], sec[1], sec[2]
    lo, hi, m = separation_window(wheel, chunks, pose[LATERAL], pose[VERTICAL], pose[ROLL], pose[YAW], u, zr, slope,
                                  sec[7], sec[8], g, curve, work)
    nr = intervals(g, lo, hi, u, zr, slope, curve, m, pose[YAW], regs) if m > 0 else 0
    return sec, lo, hi, m, nr


@numba.njit(cache=True, error_model="numpy")
def detect(pose, wheel, track, g, curve, regs):  # pragma: no cover - compiled
    """Online detection for a pose row: the rail section at pose s (:func:`~.rail_track.rail_section`), the
    separation and its interference intervals. Returns ``(section, lo, hi, m, n_regions)`` (n_regions -1:
    more intervals than ``regs`` has rows)."""
    sec = rail_section(track, pose[S])
    u, zr, slope = sec[0], sec[1], sec[2]
    lo, hi, m = separation(wheel, pose[LATERAL], pose[VERTICAL], pose[ROLL], pose[YAW], u, zr, slope, g, curve)
    nr = intervals(g, lo, hi, u, zr, slope, curve, m, pose[YAW], regs) if m > 0 else 0
    return sec, lo, hi, m, nr


# -- the packed forms rebuilt from a kernel's arena (contact_models.arena), mirroring the packers above --------
@numba.njit(cache=True, inline="always")
def wheel_view(F, H, k):  # pragma: no cover - compiled
    """(the :func:`wheel_arrays` tuple packed from leaf k on, the next leaf)."""
    return (f1(F, H, k), f1(F, H, k + 1), f1(F, H, k + 2), fs(F, H, k + 3), fs(F, H, k + 4)), k + 5


@numba.njit(cache=True, inline="always")
def chunks_view(F, I, H, k):  # pragma: no cover - compiled
    """(the :func:`wheel_chunks` tuple packed from leaf k on, the next leaf)."""
    return (iv(I, H, k), f1(F, H, k + 1), f1(F, H, k + 2), f1(F, H, k + 3),
            iv(I, H, k + 4), f1(F, H, k + 5), f1(F, H, k + 6), f1(F, H, k + 7)), k + 8


@numba.njit(cache=True, inline="always")
def online_view(data):  # pragma: no cover - compiled
    """``(F, I, H, prm, wheel, track, next leaf)`` of an online-detection kernel's arena, whose tree starts
    ``(prm, wheel_arrays(...), pack_rail(...))`` (hertz-simple, kp-fastsim, mubodyn-like)."""
    F, _, I, H = data
    wheel, k = wheel_view(F, H, 1)
    track, k = track_view(F, I, H, k)
    return F, I, H, f1(F, H, 0), wheel, track, k
