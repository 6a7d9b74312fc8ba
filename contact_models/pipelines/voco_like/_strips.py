"""The strip-level work of the compiled voco-like kernel (:mod:`._kernel`): the union window's gaps interpolated
from the table nodes, the strips that can carry load, their stiffness and weight, the STRIPES depth, the strip
loads and the creep forces of a patch's strips.

Cost notes (the kernel is called ~150,000 times per simulated second)
---------------------------------------------------------------------
* The union window of the four table nodes holds every strip within ``gap_window`` of contact (hundreds on a
  conformal or two-point contact), but only the strips below the STRIPES depth carry load. The window's gaps are
  gathered for every strip (one branch-free loop per node); the stiffness, half-length factor and slope are
  interpolated and weighed only on the strips below ``DEPTH_MARGIN`` times the previous call's depth (checked
  against the depth found: when another strip lies below it, every strip is weighed), and the depth is solved
  on those alone. Every sum runs in strip order, so the result does not depend on the subset worked on.
* The strips FASTSIM marches are marched together
  (:func:`~contact_models.tangential.fastsim.fastsim_batch`).
* The kernel is compiled without Numba's reference counting (``_nrt=False`` on
  :func:`~._kernel.voco_kernel`): it allocates nothing and every array it touches belongs to the caller (``data``,
  ``out``) for the whole call. With it, each array taken from ``data`` and each row view costs an atomic
  increment/decrement pair that Numba's pruning leaves in a function this large: ~25 % of a tread call and ~15 %
  of a two-point call (Run 1 poses, measured by sampling: the atomics were ~20 % of the kernel's samples).
* Each strip's width along the profile, du / cos g_i, is divided once (``S_W``, in :func:`strip_loads_runs`), the
  rigid slips of :func:`strip_creep` in branch-free loops, and the creepages of a patch's strips in one
  vectorised loop each (:func:`strip_slips`, ``point_slip`` inlined): the same operations as before, so the
  results are bit-identical.
* Loops over a range of strips index with unsigned integers (``_u``): Numba then emits no negative-index
  wrap-around, so LLVM vectorises them, and no array view is made (each view costs an atomic reference count
  pair). Helpers take the strip rows as arrays and are inlined into the kernel.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...geometry import kinematics
from ...tangential.fastsim import (FB_G0, FB_H, FB_SP, FB_SX, FB_SXY, FB_SY, FB_WX, FB_WY, FB_XLE, fastsim_batch,
                                   tabulated_flexibilities)
from ...tangential.strip_closed_form import fastsim_strip_closed, strip_spin_slip

__all__ = ["DEPTH_MARGIN", "strip_slips", "gather_z", "argmin", "candidates", "strip_kc", "strip_kc_runs", "weights", "depth",
           "strip_loads_runs", "strip_creep"]

#: The strips interpolated and weighed for the STRIPES depth: gaps below this factor times the previous call's
#: depth (a speed choice only: when a strip outside lies below the depth found, every strip is weighed).
DEPTH_MARGIN = 1.5

_JIT = dict(cache=True, error_model="numpy", inline="always")

#: rows of the kernel's strip work array (``S_W``: the strip width du / cos g_i; ``S_WX, S_WY, S_SP``: the rigid
#: slips xi/L1, eta/L2, phi/L3 of :func:`strip_creep`)
(S_Z, S_K, S_C, S_ZR, S_SL, S_WK, S_CS, S_SN, S_DELTA, S_FN, S_HA, S_XI, S_ETA, S_PHI, S_SHAPE, S_WSUM, S_SX,
 S_SY, S_SXY, S_CZ, S_CW, S_W, S_WX, S_WY, S_SP) = range(25)
N_STRIP_ROWS = 25


#: :func:`~contact_models.geometry.kinematics.point_slip` compiled inline into :func:`strip_slips` (the same
#: function; no cache: it is never compiled on its own)
_point_slip = numba.njit(inline="always")(kinematics.point_slip.py_func)


@numba.njit(**_JIT)
def _u(i):  # pragma: no cover - compiled
    """i as an unsigned index (no wrap-around test when indexing)."""
    return np.uint64(i)


@numba.njit(**_JIT)
def gather_z(Z, nd, a, n, big, wz):  # pragma: no cover - compiled
    """Lifted gaps of the union window (first grid index a, n strips) interpolated from the four nodes
    ``nd[q] = (w, lo, cnt, off)`` into ``wz[:n]``; a node without the strip gives ``big`` (beyond its gap
    window). Per node, the strips before, inside and after its window in three branch-free loops."""
    for i in range(n):
        wz[i] = 0.0
    for q in range(4):
        w = nd[q, 0]
        if w == 0.0:
            continue
        l0, c0, o0 = int(nd[q, 1]), int(nd[q, 2]), int(nd[q, 3])
        i0 = min(max(l0 - a, 0), n)
        i1 = min(max(l0 - a + c0, i0), n)
        wb = w * big
        for i in range(i0):
            wz[i] += wb
        iu, bu = _u(i0), _u(o0 + a - l0 + i0)
        for k in range(_u(i1 - i0)):
            wz[iu + k] += w * Z[bu + k]
        iu = _u(i1)
        for k in range(_u(n - i1)):
            wz[iu + k] += wb


@numba.njit(**_JIT)
def argmin(x, n):  # pragma: no cover - compiled
    """(first index of the smallest of x[:n], that value): four interleaved scans (a minimum is exact in any
    order, so the result is that of one scan; the lanes break the compare-select dependency chain)."""
    m0 = m1 = m2 = m3 = math.inf
    j0 = j1 = j2 = j3 = 0
    n4 = n - n % 4
    for i in range(0, n4, 4):
        if x[i] < m0:
            m0 = x[i]
            j0 = i
        if x[i + 1] < m1:
            m1 = x[i + 1]
            j1 = i + 1
        if x[i + 2] < m2:
            m2 = x[i + 2]
            j2 = i + 2
        if x[i + 3] < m3:
            m3 = x[i + 3]
            j3 = i + 3
    for i in range(n4, n):
        if x[i] < m0:
            m0 = x[i]
            j0 = i
    best, jb = m0, j0
    if m1 < best or (m1 == best and j1 < jb):
        best, jb = m1, j1
    if m2 < best or (m2 == best and j2 < jb):
        best, jb = m2, j2
    if m3 < best or (m3 == best and j3 < jb):
        best, jb = m3, j3
    return jb, best


@numba.njit(**_JIT)
def candidates(wz, n, all_strips, thr, imin, cand):  # pragma: no cover - compiled
    """The strips of 0:n that can carry load (all, or those below ``thr`` and the deepest, ``imin``) into
    ``cand`` (ascending); returns their number and the smallest gap of the others."""
    m = 0
    zout = math.inf
    for i in range(n):
        if all_strips or wz[i] < thr or i == imin:
            cand[m] = i
            m += 1
        elif wz[i] < zout:
            zout = wz[i]
    return m, zout


@numba.njit(**_JIT)
def strip_kc(K, C, slope, nd, a, lo, hi, k0, k1, ws, wk, wc, wsum, wsl, wkc):  # pragma: no cover - compiled
    """Stiffness k and half-length factor c of the strips lo:hi, interpolated over the nodes that have them
    (``wk``, ``wc``), their slope (``wsl``, linear in s) and STRIPES weight k cos^2 (``wkc``)."""
    if hi <= lo:
        return
    m = _u(hi - lo)
    l = _u(lo)
    for k in range(m):
        wk[l + k] = 0.0
    for k in range(m):
        wc[l + k] = 0.0
    for k in range(m):
        wsum[l + k] = 0.0
    for q in range(4):
        w = nd[q, 0]
        if w == 0.0:
            continue
        l0, c0, o0 = int(nd[q, 1]), int(nd[q, 2]), int(nd[q, 3])
        i0 = min(max(l0 - a, lo), hi)
        i1 = min(max(l0 - a + c0, i0), hi)
        iu, bu, mq = _u(i0), _u(o0 + a - l0 + i0), _u(i1 - i0)
        # one array written per loop: LLVM vectorises a loop only while its run-time overlap checks are few
        for k in range(mq):
            wk[iu + k] += w * K[bu + k]
        for k in range(mq):
            wc[iu + k] += w * C[bu + k]
        for k in range(mq):
            wsum[iu + k] += w
    for k in range(m):
        wk[l + k] = wk[l + k] / wsum[l + k] if wsum[l + k] > 0.0 else wk[l + k]
    for k in range(m):
        wc[l + k] = wc[l + k] / wsum[l + k] if wsum[l + k] > 0.0 else wc[l + k]
    r0, r1, la = _u(k0), _u(k1), _u(a + lo)
    for k in range(m):
        wsl[l + k] = (1.0 - ws) * slope[r0, la + k] + ws * slope[r1, la + k]
    for k in range(m):
        wkc[l + k] = wk[l + k] / (1.0 + wsl[l + k] * wsl[l + k])


@numba.njit(**_JIT)
def strip_kc_runs(K, C, slope, nd, a, k0, k1, ws, wk, wc, wsum, wsl, wkc, cand, m):  # pragma: no cover
    """:func:`strip_kc` on each run of consecutive strips of ``cand[:m]`` (the load-carrying candidates of a
    two-point contact are two runs far apart: the strips between them are not interpolated)."""
    r = 0
    while r < m:
        e = r + 1
        while e < m and cand[e] == cand[e - 1] + 1:
            e += 1
        strip_kc(K, C, slope, nd, a, cand[r], cand[e - 1] + 1, k0, k1, ws, wk, wc, wsum, wsl, wkc)
        r = e


@numba.njit(**_JIT)
def weights(wz, wkc, cand, m, cz, cw):  # pragma: no cover - compiled
    """Gaps and STRIPES weights of the strips ``cand[:m]`` into ``cz``, ``cw`` (compact, strip order)."""
    for k in range(m):
        i = cand[k]
        cz[k] = wz[i]
        cw[k] = wkc[i]


@numba.njit(**_JIT)
def depth(cz, cw, m, Q, z_start):  # pragma: no cover - compiled
    """STRIPES depth z_d with sum w_i (z_d - z_i)+ = Q over the m strips (gaps cz, weights w_i = k_i cos^2 in cw).

    The active-set iteration (Newton on the convex, piecewise-linear load), from ``z_start`` (e.g. the
    previous call's depth) or, if that is not usable, from the deepest strip alone; the result is the
    exact root of the final active set, summed in strip order, whatever the start.
    """
    z = z_start
    for _ in range(200):
        F = -Q
        dF = 0.0
        for k in range(m):
            on = cz[k] < z
            F += cw[k] * (z - cz[k]) if on else 0.0
            dF += cw[k] if on else 0.0
        if dF <= 0.0:       # the start lies below every strip: restart from the deepest one
            kmin = 0
            for k in range(m):
                if cz[k] < cz[kmin]:
                    kmin = k
            z = cz[kmin] + Q / cw[kmin]
            continue
        znew = z - F / dF
        # converged when the active set no longer changes: recompute the root from it in strip order
        same = True
        for k in range(m):
            if (cz[k] < z) != (cz[k] < znew):
                same = False
                break
        z = znew
        if same:
            num = Q
            den = 0.0
            for k in range(m):
                on = cz[k] < z
                num += cw[k] * cz[k] if on else 0.0
                den += cw[k] if on else 0.0
            return num / den
    return z


@numba.njit(**_JIT)
def _strip_loads(zr, a, lo, hi, k0, k1, ws, zdep, du, wz, wk, wc, wsl, cs, sn, sw, wzr, delta, fn,
                 ha):  # pragma: no cover - compiled
    m = _u(hi - lo)
    l, r0, r1, la = _u(lo), _u(k0), _u(k1), _u(a + lo)
    # one array written per loop (see strip_kc)
    for k in range(m):
        cs[l + k] = 1.0 / math.sqrt(1.0 + wsl[l + k] * wsl[l + k])
    for k in range(m):
        sn[l + k] = wsl[l + k] * cs[l + k]
    for k in range(m):
        sw[l + k] = du / cs[l + k]
    for k in range(m):
        wzr[l + k] = (1.0 - ws) * zr[r0, la + k] + ws * zr[r1, la + k]
    for k in range(m):
        d = zdep - wz[l + k]
        delta[l + k] = d * cs[l + k] if d > 0.0 else 0.0
    for k in range(m):
        fn[l + k] = wk[l + k] * delta[l + k] if delta[l + k] > 0.0 else 0.0
    for k in range(m):
        ha[l + k] = wc[l + k] * math.sqrt(delta[l + k]) if delta[l + k] > 0.0 else 0.0


@numba.njit(**_JIT)
def strip_loads_runs(zr, a, k0, k1, ws, zdep, du, cand, m, wz, wk, wc, wsl, cs, sn, sw, wzr, delta, fn,
                     ha):  # pragma: no cover - compiled
    """Eqs. (1), (4) on the runs of ``cand[:m]``: normal approach delta_i = (z_d - z_i) cos g_i, force
    k_i delta_i, local Hertz half-length c_i sqrt(delta_i) (0 above the depth), cos g_i, sin g_i, the strip's
    width along the profile du / cos g_i (``sw``) and the rail height; 0 on the strips between the runs (every
    strip below the depth is a candidate)."""
    for i in range(cand[0], cand[m - 1] + 1):
        fn[i] = 0.0
        ha[i] = 0.0
        delta[i] = 0.0
    r = 0
    while r < m:
        e = r + 1
        while e < m and cand[e] == cand[e - 1] + 1:
            e += 1
        _strip_loads(zr, a, cand[r], cand[e - 1] + 1, k0, k1, ws, zdep, du, wz, wk, wc, wsl, cs, sn, sw, wzr, delta,
                     fn, ha)
        r = e


@numba.njit(**_JIT)
def strip_slips(pose, trig, R0, u0, a, du, yc, zd, z_w, i0, i1, wzr, wz, cs, sn, xi_a, eta_a,
                phi_a):  # pragma: no cover - compiled
    """Creepages (xi, eta, phi) of the strips i0:i1 into ``xi_a, eta_a, phi_a``: those of the undeformed wheel
    surface point above each strip (lateral ``u_0 + (a + i) du - y_c`` from the wheel origin, a the window's
    first grid index; height ``z_r + z_i - z_delta - z_w``), by
    :func:`~contact_models.geometry.kinematics.point_slip`. One creepage per loop: each loop vectorises (the
    same operations as one call per strip)."""
    m, l = _u(i1 - i0), _u(i0)
    for k in range(m):
        q = l + k
        xi_a[q] = _point_slip(pose, trig, R0, 0.0, u0 + (a + q) * du - yc, wzr[q] + wz[q] - zd - z_w, cs[q],
                              sn[q])[0]
    for k in range(m):
        q = l + k
        eta_a[q] = _point_slip(pose, trig, R0, 0.0, u0 + (a + q) * du - yc, wzr[q] + wz[q] - zd - z_w, cs[q],
                               sn[q])[1]
    for k in range(m):
        q = l + k
        phi_a[q] = _point_slip(pose, trig, R0, 0.0, u0 + (a + q) * du - yc, wzr[q] + wz[q] - zd - z_w, cs[q],
                               sn[q])[2]


@numba.njit(**_JIT)
def strip_creep(i0, i1, a, u0, du, up, cgp, nx, method, lim, mu, G, ap, bp, kal, st, fb,
                march):  # pragma: no cover - compiled
    """Creep forces of the strips i0:i1 of one patch: (Fx, T_u, T_z, Mz) (module docstring of .model).

    ``st``: the kernel's strip rows (``S_*``; in: loads, widths, creepages, bound shape). Each strip's
    integrals (s_x, s_y, s_xy) go to ``ssx, ssy, ssxy``: the closed form's strip by strip, the marched strips'
    (``method`` 1, or a spin share above ``lim``) from one
    :func:`~contact_models.tangential.fastsim.fastsim_batch`; then the sums in strip order."""
    cs, sn, sw, fn, ha = st[S_CS], st[S_SN], st[S_W], st[S_FN], st[S_HA]
    xi_a, eta_a, phi_a, swx, swy, ssp = st[S_XI], st[S_ETA], st[S_PHI], st[S_WX], st[S_WY], st[S_SP]
    ssx, ssy, ssxy, shape = st[S_SX], st[S_SY], st[S_SXY], st[S_SHAPE]
    L1, L2, L3 = tabulated_flexibilities(ap, bp, G, kal)
    acc = 0.0
    for ic in range(nx):
        acc += shape[ic]
    # the rigid slips of every strip (branch-free: one array written per loop, see strip_kc)
    m, l = _u(i1 - i0), _u(i0)
    for k in range(m):
        swx[l + k] = xi_a[l + k] / L1
    for k in range(m):
        swy[l + k] = eta_a[l + k] / L2
    for k in range(m):
        ssp[l + k] = phi_a[l + k] / L3
    nm = 0
    for q in range(i0, i1):
        h = ha[q]
        if h <= 0.0:
            continue
        wx = swx[q]
        wy = swy[q]
        sp = ssp[q]
        if method == 1 or abs(sp) * h > lim * math.sqrt(wx * wx + wy * wy):
            # FASTSIM: cells along the strip's local Hertz length, bound normalised so that the cell
            # pressures sum to f_n (midpoint rule on the semi-ellipse); also the closed form's fallback on
            # strips whose rigid slip the spin turns within the strip (closed_form_spin_limit)
            j = _u(nm)
            fb[FB_XLE, j] = h
            fb[FB_H, j] = h
            fb[FB_G0, j] = mu * fn[q] / (acc * (2.0 * h / nx) * sw[q])
            fb[FB_WX, j] = wx
            fb[FB_WY, j] = wy
            fb[FB_SP, j] = sp
            march[j] = q
            nm += 1
        else:
            # the strip's FASTSIM in closed form, spin by its equivalent constant slips
            g0 = mu * 2.0 * fn[q] / (math.pi * h * sw[q])
            wy_f, wy_m = strip_spin_slip(wy, sp, 0.0, h)
            ssx[q], ssy[q], ssxy[q] = fastsim_strip_closed(h, h, g0, wx, wy_f, wy_m, False)
    if nm > 0:
        fastsim_batch(fb, nm, nx, shape)
        for k in range(_u(nm)):
            q = _u(march[k])
            ssx[q] = fb[FB_SX, k]
            ssy[q] = fb[FB_SY, k]
            ssxy[q] = fb[FB_SXY, k]
    Fx = 0.0
    Tu = 0.0
    Tz = 0.0
    Mz = 0.0
    for q in range(i0, i1):
        if ha[q] <= 0.0:
            continue
        w = sw[q]
        yq = (u0 + (a + q) * du - up) / cgp
        sx = ssx[q]
        fx = sx * w
        fy = ssy[q] * w
        Fx += fx
        Tu += fy * cs[q]
        Tz += fy * sn[q]
        Mz += (ssxy[q] - yq * sx) * w
    return Fx, Tu, Tz, Mz
