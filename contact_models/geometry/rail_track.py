"""The rail along s, packed for compiled kernels: the section at any s on a uniform lateral grid.

A kernel receives the pose's s and asks :func:`rail_section` for the rail there (so a later 3-D
contact can also ask for the rail at s + x inside the patch). Three representations, one layout:

* **constant** rail (``ConstantRail``): one section, its grid computed once.
* **points**: a surface that exposes ``segments`` (matched point sets along s, the crossing of
  :mod:`scenarios.geometry.crossing`): the section at s is the points interpolated along s as the
  surface does it (``interpolation`` "spline": scipy's not-a-knot cubic per segment, whose
  coefficients are packed here; "linear"), then a natural cubic spline in u through them, sampled on
  ``linspace(u_first, u_last, ceil(width/du) + 1)``, exactly as ``Profile.z_at`` samples a section
  (``nominal`` outside ``s_range``).
* **grid**: any other variable :class:`~contact_models.geometry.profiles.RailSurface`: its sampled
  sections (``sampled_s``) on the common grid of their overlapping width, heights and slopes linear in
  s between them and held at the ends. Exact for rails whose sections are constant or linear in s
  between samples; an approximation of other surfaces between their samples.

Natural splines are solved here once (Thomas algorithm, the same as ``scipy``'s natural
``CubicSpline`` to round-off), and :func:`spline_point` answers point queries (height, slope,
curvature) on the section the kernel holds.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..arena import f1, f2, f5, i1, iv
from ..uniform_table import bracket

__all__ = ["pack_rail", "rail_section", "rail_height_at", "spline_point", "natural_spline", "spline_on_grid", "profile_section",
           "block_max", "section_view", "track_view", "N_SECTION_LEAVES", "N_TRACK_LEAVES", "BLK", "RT_CONSTANT", "RT_POINTS", "RT_GRID"]

RT_CONSTANT, RT_POINTS, RT_GRID = 0, 1, 2
# ints: kind, number of segments, cubic (1) or linear (0) in s, grid points of the constant section
_I_KIND, _I_NSEG, _I_CUBIC = range(3)
# floats: s range, grid step
_F_SLO, _F_SHI, _F_DU = range(3)
# work state: s of the held section (NaN: none), its grid size, its point count
_W_S, _W_NG, _W_NP = range(3)
#: Grid points per block of a section's block maxima (``sec[7]``: height, ``sec[8]``: |slope|): the bounds
#: :func:`~contact_models.geometry.detection.separation_window` uses to skip wheel samples far from the rail.
BLK = 8


# -- compiled splines ------------------------------------------------------------------------------------
@numba.njit(cache=True)
def natural_spline(x, y, n, M, cp, dp):  # pragma: no cover - compiled
    """Second derivatives ``M[:n]`` of the natural cubic spline through ``(x[:n], y[:n])`` (M_0 = M_n-1 = 0).

    Thomas algorithm; ``cp``, ``dp`` are work arrays of n values (``cp`` returns the interval slopes).
    """
    for i in range(n):
        M[i] = 0.0
    if n <= 2:
        return
    for i in range(n - 1):   # interval slopes, one division each (kept in cp until overwritten below)
        cp[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i])
    sl0 = cp[0]
    h0 = x[1] - x[0]
    c_prev = 0.0
    d_prev = 0.0
    for i in range(1, n - 1):
        h1 = x[i + 1] - x[i]
        sl1 = cp[i]
        b = 2.0 * (h0 + h1)
        d = 6.0 * (sl1 - sl0)
        if i == 1:
            inv = 1.0 / b
            c_prev, d_prev = h1 * inv, d * inv
        else:
            inv = 1.0 / (b - h0 * c_prev)
            c_prev, d_prev = h1 * inv, (d - h0 * d_prev) * inv
        cp[i - 1] = c_prev
        dp[i - 1] = d_prev
        h0, sl0 = h1, sl1
    M[n - 2] = dp[n - 3]
    for k in range(n - 4, -1, -1):
        M[k + 1] = dp[k] - cp[k] * M[k + 2]


@numba.njit(cache=True)
def _spline_piece(x, y, M, j, t):  # pragma: no cover - compiled
    hj = x[j + 1] - x[j]
    A = (x[j + 1] - t) / hj
    B = (t - x[j]) / hj
    z = A * y[j] + B * y[j + 1] + ((A ** 3 - A) * M[j] + (B ** 3 - B) * M[j + 1]) * hj * hj / 6.0
    s = (y[j + 1] - y[j]) / hj - (3.0 * A * A - 1.0) / 6.0 * hj * M[j] + (3.0 * B * B - 1.0) / 6.0 * hj * M[j + 1]
    return z, s, A * M[j] + B * M[j + 1]


@numba.njit(cache=True)
def spline_on_grid(x, y, M, n, grid, ng, z_out, s_out):  # pragma: no cover - compiled
    """The spline of :func:`natural_spline` and its slope on the increasing ``grid[:ng]`` (inside [x0, xn])."""
    j = -1
    inv = hj = sl = c0 = c1 = 0.0
    for q in range(ng):
        t = grid[q]
        jn = j if j >= 0 else 0
        while jn < n - 2 and x[jn + 1] < t:
            jn += 1
        if jn != j:   # a new interval: its constants once
            j = jn
            hj = x[j + 1] - x[j]
            inv = 1.0 / hj
            sl = (y[j + 1] - y[j]) * inv
            c0 = hj * hj / 6.0
            c1 = hj / 6.0
        A = (x[j + 1] - t) * inv
        B = (t - x[j]) * inv
        z_out[q] = A * y[j] + B * y[j + 1] + ((A * A * A - A) * M[j] + (B * B * B - B) * M[j + 1]) * c0
        s_out[q] = sl - (3.0 * A * A - 1.0) * c1 * M[j] + (3.0 * B * B - 1.0) * c1 * M[j + 1]


@numba.njit(cache=True)
def spline_point(sec, t):  # pragma: no cover - compiled
    """(z [m], dz/du [-], signed curvature [1/m]) of the held section ``sec`` at ``t`` (NaN outside it)."""
    pu, pz, pM, n = sec[3], sec[4], sec[5], sec[6]
    if not (pu[0] <= t <= pu[n - 1]):
        return math.nan, math.nan, math.nan
    z, s, d2 = _spline_piece(pu, pz, pM, bracket(pu, 0, n, t), t)
    return z, s, d2 / (1.0 + s * s) ** 1.5


@numba.njit(cache=True)
def _linear(pu, pz, n, t):  # pragma: no cover - compiled
    if not (pu[0] <= t <= pu[n - 1]):
        return math.nan
    lo = bracket(pu, 0, n, t)
    return pz[lo] + (pz[lo + 1] - pz[lo]) / (pu[lo + 1] - pu[lo]) * (t - pu[lo])


@numba.njit(cache=True)
def block_max(z, slope, n, zb, sb):  # pragma: no cover - compiled
    """Block maxima of the grid heights ``z[:n]`` into ``zb`` and of ``|slope[:n]|`` into ``sb`` (blocks of
    :data:`BLK` grid points, the last one partial)."""
    nb = (n + BLK - 1) // BLK
    for b in range(nb):
        i0 = b * BLK
        i1 = min(i0 + BLK, n)
        zm = z[i0]
        sm = abs(slope[i0])
        for i in range(i0 + 1, i1):
            zm = max(zm, z[i])
            sm = max(sm, abs(slope[i]))
        zb[b] = zm
        sb[b] = sm


# -- compiled section at s -----------------------------------------------------------------------------
@numba.njit(cache=True)
def _points_at(track, s, pu, pz):  # pragma: no cover - compiled
    """Points of the section at s (points representation) into pu, pz; returns their number."""
    ints, knots, nk, npt, coef = track[0], track[3], track[4], track[5], track[6]
    nseg = ints[_I_NSEG]
    sg = 0
    for k in range(1, nseg):
        if s >= knots[k, 0]:
            sg = k
    # interval: searchsorted(knots, s, "right") - 1, clipped (scipy PPoly, extrapolating)
    lo = bracket(knots[sg], 0, nk[sg], s) if s >= knots[sg, 0] else 0
    t = s - knots[sg, lo]
    n = npt[sg]
    c = coef[sg, lo]
    for p in range(n):
        pu[p] = ((c[0, p, 0] * t + c[1, p, 0]) * t + c[2, p, 0]) * t + c[3, p, 0]
        pz[p] = ((c[0, p, 1] * t + c[1, p, 1]) * t + c[2, p, 1]) * t + c[3, p, 1]
    return n


@numba.njit(cache=True)
def _grid_blend(track, s, z_out, s_out):  # pragma: no cover - compiled
    """Heights and slopes of the grid representation at s (linear in s, held at the ends)."""
    gs, gz, gsl = track[7], track[8], track[9]
    ns = gs.size
    ng = gz.shape[1]
    if s <= gs[0]:
        k, w = 0, 0.0
    elif s >= gs[ns - 1]:
        k, w = ns - 2, 1.0
    else:
        k = bracket(gs, 0, ns, s)
        w = (s - gs[k]) / (gs[k + 1] - gs[k])
    for q in range(ng):
        z_out[q] = (1.0 - w) * gz[k, q] + w * gz[k + 1, q]
        s_out[q] = (1.0 - w) * gsl[k, q] + w * gsl[k + 1, q]
    return ng


@numba.njit(cache=True, inline="always")
def rail_section(track, s):  # pragma: no cover - compiled
    """The rail section at track coordinate s (:func:`_section_at`), inlined into the caller, which for the
    constant section (the common case) takes the packed section itself: no call, no tuple of views per call."""
    if track[0][_I_KIND] == RT_CONSTANT:
        return track[2]
    return _section_at(track, s)


@numba.njit(cache=True)
def _section_at(track, s):  # pragma: no cover - compiled
    """The rail section at track coordinate s: ``(u, z, slope, pu, pz, pM, n_points, z_blocks, slope_blocks)``.

    ``u`` is the uniform lateral grid of the section, ``z`` and ``slope`` its height and dz/du there;
    ``pu, pz, pM`` the section's points and natural-spline second derivatives (for
    :func:`spline_point`); ``z_blocks``, ``slope_blocks`` the :func:`block_max` of z and |slope|. Arrays are views into the packed rail: valid until the next call.
    """
    ints, flt, base, work = track[0], track[1], track[2], track[10]
    kind = ints[_I_KIND]
    if kind == RT_CONSTANT or (kind == RT_POINTS and not (flt[_F_SLO] <= s <= flt[_F_SHI])):
        return base
    state, grid, pts, tmp, blk = work[0], work[1], work[2], work[3], work[5]
    if state[_W_S] == s:
        ng = int(state[_W_NG])
        npt = int(state[_W_NP])
        nb = (ng + BLK - 1) // BLK
        return (grid[0, :ng], grid[1, :ng], grid[2, :ng], pts[0, :npt], pts[1, :npt], pts[2, :npt], npt, blk[0, :nb],
                blk[1, :nb])
    if kind == RT_POINTS:
        npt = _points_at(track, s, pts[0], pts[1])
        natural_spline(pts[0], pts[1], npt, pts[2], tmp[0], tmp[1])
        u0 = pts[0, 0]
        u1 = pts[0, npt - 1]
        ng = max(int(math.ceil((u1 - u0) / flt[_F_DU])) + 1, 4)
        if ng > grid.shape[1]:
            ng = grid.shape[1]
        step = (u1 - u0) / (ng - 1)
        for q in range(ng - 1):
            grid[0, q] = q * step + u0        # numpy.linspace
        grid[0, ng - 1] = u1
        spline_on_grid(pts[0], pts[1], pts[2], npt, grid[0], ng, grid[1], grid[2])
    else:
        gu = track[11]
        ng = _grid_blend(track, s, grid[1], grid[2])
        for q in range(ng):
            grid[0, q] = gu[q]
            pts[0, q] = gu[q]
            pts[1, q] = grid[1, q]
        npt = ng
        natural_spline(pts[0], pts[1], npt, pts[2], tmp[0], tmp[1])
    block_max(grid[1], grid[2], ng, blk[0], blk[1])
    state[_W_S] = s
    state[_W_NG] = ng
    state[_W_NP] = npt
    nb = (ng + BLK - 1) // BLK
    return (grid[0, :ng], grid[1, :ng], grid[2, :ng], pts[0, :npt], pts[1, :npt], pts[2, :npt], npt, blk[0, :nb],
            blk[1, :nb])


@numba.njit(cache=True)
def rail_height_at(track, s, t, spline):  # pragma: no cover - compiled
    """Height [m] of the section at s at lateral position t (NaN outside it), without disturbing the held
    section: through its points linearly (``spline=False``, ``Profile.z_linear``) or by its natural
    spline (``Profile.z_at``)."""
    ints, flt, base, work = track[0], track[1], track[2], track[10]
    kind = ints[_I_KIND]
    if kind == RT_CONSTANT or (kind == RT_POINTS and not (flt[_F_SLO] <= s <= flt[_F_SHI])):
        if spline:
            return spline_point(base, t)[0]
        return _linear(base[3], base[4], base[6], t)
    q, tmp = work[4], work[3]
    if kind == RT_POINTS:
        n = _points_at(track, s, q[0], q[1])
    else:
        gu = track[11]
        n = _grid_blend(track, s, q[1], q[2])
        for i in range(n):
            q[0, i] = gu[i]
    if not spline:
        return _linear(q[0], q[1], n, t)
    natural_spline(q[0], q[1], n, q[2], tmp[0], tmp[1])
    sec = (q[0, :n], q[1, :n], q[2, :n], q[0, :n], q[1, :n], q[2, :n], n)
    return spline_point(sec, t)[0]


# -- packing (host side, once per prepare) ---------------------------------------------------------------
def _grid_of(profile, du: float):
    """The uniform grid and scipy-spline heights and slopes of a Profile (as InterferenceGeometry samples it)."""
    n = max(int(math.ceil((profile.u_max - profile.u_min) / du)) + 1, 4)
    u = np.linspace(profile.u_min, profile.u_max, n)
    return u, np.asarray(profile.z_at(u), dtype=float), np.asarray(profile.slope_at(u), dtype=float)


def profile_section(profile, du: float) -> tuple:
    """A Profile as a section tuple of :func:`rail_section` (its grid at step du, its points and natural spline,
    the block maxima of its grid)."""
    u, z, sl = _grid_of(profile, du)
    pu = np.ascontiguousarray(profile.u, dtype=float)
    pz = np.ascontiguousarray(profile.z, dtype=float)
    pM = np.zeros(pu.size)
    natural_spline(pu, pz, pu.size, pM, np.zeros(pu.size), np.zeros(pu.size))
    nb = (u.size + BLK - 1) // BLK
    zb, sb = np.zeros(nb), np.zeros(nb)
    block_max(z, sl, u.size, zb, sb)
    return (u, z, sl, pu, pz, pM, int(pu.size), zb, sb)


def pack_rail(rail, du: float, base_s: float | None = None) -> tuple:
    """The rail surface ``rail`` packed for :func:`rail_section` (module docstring), grid step ``du`` [m].

    ``base_s``: on a constant rail, the s whose section is used (default ``rail.s_range[0]``).
    """
    du = float(du)
    if rail.is_constant:
        base = profile_section(rail.section(rail.s_range[0] if base_s is None else base_s), du)
        return _assemble(RT_CONSTANT, 0.0, 0.0, du, base, [], False, None, base[0].size, base[3].size)
    s_lo, s_hi = (float(v) for v in rail.s_range)
    segments = getattr(rail, "segments", None)
    interp = getattr(rail, "interpolation", "")
    nominal = getattr(rail, "nominal", None)
    if segments is not None and interp in ("spline", "linear") and nominal is not None:
        base = profile_section(nominal, du)
        segs = []
        for knots, pts in segments:
            knots = np.asarray(knots, dtype=float)
            pts = np.asarray(pts, dtype=float)
            if interp == "spline":
                from scipy.interpolate import CubicSpline
                c = CubicSpline(knots, pts, axis=0).c            # (4, n_int, n_pts, 2)
            else:
                c = np.zeros((4,) + (pts.shape[0] - 1,) + pts.shape[1:])
                c[2] = np.diff(pts, axis=0) / np.diff(knots)[:, None, None]
                c[3] = pts[:-1]
            segs.append((knots, np.ascontiguousarray(np.moveaxis(c, 0, 1))))  # (n_int, 4, n_pts, 2)
        max_pts = max(c.shape[2] for _, c in segs)
        width = max(float(np.max(c[:, 3, :, 0]) - np.min(c[:, 3, :, 0])) for _, c in segs)
        max_grid = int(math.ceil(1.5 * width / du)) + 8
        return _assemble(RT_POINTS, s_lo, s_hi, du, base, segs, interp == "spline", None, max_grid,
                         max(max_pts, base[3].size))
    # any other variable rail: its sampled sections on their common grid, linear in s
    ss = np.unique(np.asarray(rail.sampled_s, dtype=float))
    if ss.size < 2:
        ss = np.array([s_lo, s_hi]) if s_hi > s_lo else np.array([s_lo, s_lo + 1.0])
    secs = [rail.section(float(s)) for s in ss]
    lo = max(p.u_min for p in secs)
    hi = min(p.u_max for p in secs)
    n = max(int(math.ceil((hi - lo) / du)) + 1, 4)
    gu = np.linspace(lo, hi, n)
    gz = np.array([p.z_at(gu) for p in secs])
    gsl = np.array([p.slope_at(gu) for p in secs])
    base = profile_section(secs[0], du)
    return _assemble(RT_GRID, float(ss[0]), float(ss[-1]), du, base, [], False, (ss, gz, gsl, gu), n, n)


def _assemble(kind, s_lo, s_hi, du, base, segs, cubic, grid, max_grid, max_pts) -> tuple:
    nseg = len(segs)
    mk = max((k.size for k, _ in segs), default=1)
    mi = max((c.shape[0] for _, c in segs), default=1)
    mp = max((c.shape[2] for _, c in segs), default=1)
    knots = np.full((max(nseg, 1), mk), np.inf)
    nk = np.zeros(max(nseg, 1), dtype=np.int64)
    npt = np.zeros(max(nseg, 1), dtype=np.int64)
    coef = np.zeros((max(nseg, 1), mi, 4, mp, 2))
    for i, (k, c) in enumerate(segs):
        knots[i, :k.size] = k
        nk[i] = k.size
        npt[i] = c.shape[2]
        coef[i, :c.shape[0], :, :c.shape[2]] = c
    if grid is None:
        gs, gz, gsl, gu = np.zeros(2), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros(1)
    else:
        gs, gz, gsl, gu = (np.ascontiguousarray(a, dtype=float) for a in grid)
    ints = np.array([kind, nseg, int(cubic), 0], dtype=np.int64)
    flt = np.array([s_lo, s_hi, du, 0.0])
    mp_all = max(max_pts, mp, 4)
    mg = max(max_grid, 4)
    work = (np.array([math.nan, 0.0, 0.0]), np.zeros((3, mg)), np.zeros((3, mp_all)), np.zeros((2, mp_all)),
            np.zeros((3, mp_all)), np.zeros((2, (mg + BLK - 1) // BLK)))
    return (ints, flt, base, knots, nk, npt, coef, gs, gz, gsl, work, gu)


# -- the packed forms rebuilt from a kernel's arena (contact_models.arena), mirroring the packers above --------
#: Leaves of a :func:`profile_section` tuple and of a :func:`pack_rail` tuple.
N_SECTION_LEAVES = 9
N_TRACK_LEAVES = 25


@numba.njit(cache=True, inline="always")
def section_view(F, I, H, k):  # pragma: no cover - compiled
    """(the :func:`profile_section` tuple packed from leaf k on, the next leaf)."""
    return ((f1(F, H, k), f1(F, H, k + 1), f1(F, H, k + 2), f1(F, H, k + 3), f1(F, H, k + 4), f1(F, H, k + 5),
             iv(I, H, k + 6), f1(F, H, k + 7), f1(F, H, k + 8)), k + N_SECTION_LEAVES)


@numba.njit(cache=True, inline="always")
def track_view(F, I, H, k):  # pragma: no cover - compiled
    """(the :func:`pack_rail` tuple packed from leaf k on, the next leaf)."""
    base, j = section_view(F, I, H, k + 2)
    work = (f1(F, H, j + 7), f2(F, H, j + 8), f2(F, H, j + 9), f2(F, H, j + 10), f2(F, H, j + 11),
            f2(F, H, j + 12))
    return ((i1(I, H, k), f1(F, H, k + 1), base, f2(F, H, j), i1(I, H, j + 1), i1(I, H, j + 2), f5(F, H, j + 3),
             f1(F, H, j + 4), f2(F, H, j + 5), f2(F, H, j + 6), work, f1(F, H, j + 13)), k + N_TRACK_LEAVES)
