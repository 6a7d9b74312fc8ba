"""The compiled voco-like kernel: table lookups, eq. (6) springs, STRIPES strips and the creep forces of each
strip, for one wheel (the method: :mod:`.model`; the contract: :mod:`contact_models.kernel`).

``data`` (built by :func:`pack` as an arena of :mod:`contact_models.arena`;
:func:`unpack` rebuilds it): ``(prm, tabs, work)``. ``prm`` is indexed by the ``P_*`` constants;
``tabs = (s, z0, tau, zwc, Kh, lo, cnt, off, Z, K, C, zr, slope, kal)`` are the arrays of
:class:`~.tables.VocoTables` plus the packed Kalker table; ``work = (strips, outline, outline_n, totals, nodes,
index, fastsim)`` with strip rows ``S_*`` (defined in :mod:`._strips`), the wheel totals ``T_*`` (eq. (3) Y and Q, the contact level, the
vertical interference and the STRIPES depth) of the last call, the four table nodes of the current lookup,
integer rows ``I_*`` (the strips that can carry load, the strips FASTSIM marches) and the work array of
:func:`~contact_models.tangential.fastsim.fastsim_batch`.

Where the time goes, and what the kernel avoids doing: :mod:`._strips` (the strip-level helpers).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...arena import arena, f1, f2, f3, g1, i1, i2
from ...geometry.kinematics import pose_trig
from ...kernel import (A, ANGLE, AREA, B, DX, ETA, FX, FY, LATERAL, LATERAL_RATE, MZ, N, PEN, PEN_RATE, PHI, PMAX,
                       ROLL, S, SPEED, VERTICAL, VERTICAL_RATE, XI, Y_RAIL, Y_WHEEL, Z_RAIL)
from ...uniform_table import bracket, table_view
from ...tangential.fastsim import FB_ROWS, bound_shape
from ._strips import (DEPTH_MARGIN, N_STRIP_ROWS, S_C, S_CS, S_CW, S_CZ, S_DELTA, S_ETA, S_FN, S_HA, S_K, S_PHI,
                      S_SHAPE, S_SL, S_SN, S_W, S_WK, S_WSUM, S_XI, S_Z, S_ZR, argmin, candidates,
                      depth, gather_z, strip_creep, strip_kc, strip_kc_runs, strip_loads_runs, strip_slips, weights)

__all__ = ["pack", "unpack", "voco_kernel", "MAX_PATCHES", "ERR_RANGE", "ERR_PATCHES", "ERR_WIDTH", "CREEP_METHODS"]

MAX_PATCHES = 8
ERR_RANGE = -1
ERR_PATCHES = -2
ERR_WIDTH = -4
#: creep_method parameter values -> prm[P_METHOD]
CREEP_METHODS = {"strip-closed-form": 0, "fastsim": 1}
#: Default of voco-like's ``closed_form_spin_limit``: the closed form solves a strip whose spin turns its rigid
#: slip by at most this share along the strip (|phi/L3| a_i <= limit |w|, w the slip at the strip centre); there
#: it is within 3 % of mu f_n of FASTSIM's continuum solution (tests/contact_models/test_voco_like.py); strips
#: beyond it are marched by FASTSIM.
SPIN_SHARE_LIMIT = 0.1

(P_KZ, P_KY, P_CY, P_CZ, P_MU, P_G, P_NX, P_GAP, P_R0, P_KLO, P_DY, P_U0, P_DU, P_SLO, P_SHI, P_METHOD, P_YLO,
 P_YHI, P_SPIN_LIMIT) = range(19)
N_PRM = 19
#: integer work rows: strips that can carry load (ascending), the strips of the FASTSIM batch
(I_CAND, I_MARCH) = range(2)
(T_Y, T_Q, T_YC, T_ZD, T_DEPTH) = range(5)
N_TOTALS = 5


def pack(model, tab, kal: tuple) -> tuple:
    """The kernel's ``data`` for a prepared :class:`~.model.VocoLike` on its tables ``tab``:
    an :class:`~contact_models.arena.Arena` of the tuple returned (``.tree``; ``.data`` for the kernel)."""
    mat = model.material
    prm = np.zeros(N_PRM)
    prm[P_KZ] = -1.0 if model.K_z is None else float(model.K_z)
    prm[P_KY], prm[P_CY], prm[P_CZ] = model.K_y, model.C_y, model.C_z
    prm[P_MU], prm[P_G], prm[P_NX], prm[P_GAP] = mat.mu, mat.G, model.cells_x, model.gap_window
    prm[P_R0] = model.wheel.nominal_radius
    prm[P_KLO], prm[P_DY] = tab.k_lo, tab.step
    prm[P_U0], prm[P_DU] = float(tab.u[0]), tab.du
    prm[P_SLO], prm[P_SHI] = tab.s_lo, tab.s_hi
    prm[P_METHOD] = CREEP_METHODS[model.creep_method]
    prm[P_YLO], prm[P_YHI] = tab.lateral_range
    prm[P_SPIN_LIMIT] = model.closed_form_spin_limit
    width = int(np.max(tab.cnt)) if tab.cnt.size else 0
    lo_span = int(np.max(tab.lo) - np.min(tab.lo[tab.cnt > 0])) if np.any(tab.cnt > 0) else 0
    nmax = max(width + lo_span + 8, 16)
    tabs = (tab.s, tab.z0, tab.tau, tab.zwc, tab.Kh, tab.lo, tab.cnt, tab.off, tab.Z, tab.K, tab.C, tab.zr, tab.slope,
            kal)
    work = (np.zeros((N_STRIP_ROWS, max(nmax, int(model.cells_x) + 1))),
            np.zeros((MAX_PATCHES, 2 * nmax + 1 if model.outline else 1, 2)), np.zeros(MAX_PATCHES, dtype=np.int64),
            np.zeros(N_TOTALS), np.zeros((4, 4)), np.zeros((2, nmax), dtype=np.int64), np.zeros((FB_ROWS, nmax)))
    return arena((prm, tabs, work))


@numba.njit(cache=True, error_model="numpy", inline="always")
def _s_nodes(sn, s_lo, s_hi, s):  # pragma: no cover - compiled
    """(k0, k1, w): the two sections around track position s and the weight of k1 (linear in s)."""
    n = sn.size
    if n == 1 or s < s_lo:
        return 0, 0, 0.0
    if s > s_hi:
        return n - 1, n - 1, 0.0
    k = min(max(bracket(sn, 0, n, s), 1), n - 3)   # searchsorted(sn, s, "right") - 1
    w = (s - sn[k]) / (sn[k + 1] - sn[k])
    return k, k + 1, min(max(w, 0.0), 1.0)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _y_index(y, dy, k_lo, ny):  # pragma: no cover - compiled
    """(j, w): lattice interval of lateral position y and its weight (independent of the tabulated range)."""
    q = y / dy
    qf = math.floor(q)
    j = int(qf) - k_lo
    w = q - qf
    if j < 0:
        return 0, 0.0
    if j > ny - 2:
        return ny - 2, 1.0
    return j, w


@numba.njit(cache=True, error_model="numpy", inline="always")
def _lookup2(tab, k0, k1, ws, j, wy):  # pragma: no cover - compiled
    a = (1.0 - wy) * tab[k0, j] + wy * tab[k0, j + 1]
    b = (1.0 - wy) * tab[k1, j] + wy * tab[k1, j + 1]
    return (1.0 - ws) * a + ws * b


@numba.njit(cache=True, error_model="numpy", inline="always")
def _nodes(tabs, k0, k1, ws, j, wy, nd):  # pragma: no cover - compiled
    """The four nodes around (s, y): their weights and windows in ``nd[q] = (w, lo, cnt, off)``, and the
    union window of those with strips: (first grid index, number of strips)."""
    lo, cnt, off = tabs[5], tabs[6], tabs[7]
    a = 1 << 30
    b = -1
    for q in range(4):
        kk = k0 if q < 2 else k1
        jj = j if (q % 2) == 0 else j + 1
        nd[q, 0] = ((1.0 - ws) if q < 2 else ws) * ((1.0 - wy) if (q % 2) == 0 else wy)
        nd[q, 1] = lo[kk, jj]
        nd[q, 2] = cnt[kk, jj]
        nd[q, 3] = off[kk, jj]
        if cnt[kk, jj] > 0:
            a = min(a, lo[kk, jj])
            b = max(b, lo[kk, jj] + cnt[kk, jj])
    if b <= a:
        return a, 0
    return a, b - a


@numba.njit(cache=True, error_model="numpy", inline="always")
def _lateral_balance(pose, tabs, prm, k0, k1, ws, ds_nodes, y_eff, mcorr):  # pragma: no cover - compiled
    """Eq. (6): the contact level y_c with K_y (y_w - y_c) + C_y (ydot - ycdot) + Y_n(y_c) = 0 (Newton on the
    table lookups) and the vertical law there. Returns (y_c, Q, z_delta, dz_delta/dt); Q <= 0: no contact."""
    z0t, taut, Kht = tabs[1], tabs[2], tabs[4]
    ny = z0t.shape[1]
    dy, k_lo = prm[P_DY], int(prm[P_KLO])
    K_y, C_y, C_z = prm[P_KY], prm[P_CY], prm[P_CZ]
    z_w, ydot, zdot, V = pose[VERTICAL], pose[LATERAL_RATE], pose[VERTICAL_RATE], pose[SPEED]
    yc = y_eff
    ycdot = ydot
    Q = 0.0
    zd = 0.0
    zdd = 0.0
    for _ in range(8):
        j, wy = _y_index(yc, dy, k_lo, ny)
        z0 = _lookup2(z0t, k0, k1, ws, j, wy) - mcorr
        dz0 = ((1.0 - ws) * (z0t[k0, j + 1] - z0t[k0, j]) + ws * (z0t[k1, j + 1] - z0t[k1, j])) / dy
        tau = _lookup2(taut, k0, k1, ws, j, wy)
        dz0ds = 0.0
        if ds_nodes > 0.0:
            dz0ds = ((1.0 - wy) * (z0t[k1, j] - z0t[k0, j]) + wy * (z0t[k1, j + 1] - z0t[k0, j + 1])) / ds_nodes
        dtau = ((1.0 - ws) * (taut[k0, j + 1] - taut[k0, j]) + ws * (taut[k1, j + 1] - taut[k1, j])) / dy
        zd = z0 - z_w
        if zd <= 0.0:
            return yc, 0.0, zd, 0.0
        Kz = prm[P_KZ]
        if Kz <= 0.0:
            Kz = _lookup2(Kht, k0, k1, ws, j, wy)
        Qe = Kz * zd ** 1.5
        dQe = 1.5 * Kz * math.sqrt(zd)
        zdd = dz0 * ycdot + dz0ds * V - zdot
        Q = Qe + C_z * zdd
        if K_y <= 0.0:
            break
        Gf = K_y * (y_eff - yc) - Qe * tau + C_y * (ydot - ycdot)
        dG = -K_y - dQe * dz0 * tau - Qe * dtau
        # sensitivities of the elastic balance -> contact-level velocity
        ycdot = (-K_y / dG) * ydot + (-(dQe * tau) / dG) * zdot
        step = -Gf / dG
        step = min(max(step, -2e-4), 2e-4)
        yc += step
        if abs(step) < 1e-10:
            break
    return yc, Q, zd, zdd


@numba.njit(cache=True, inline="always")
def unpack(data):  # pragma: no cover - compiled
    """``(prm, tabs, work)`` of :func:`pack` from the kernel's arena ``data`` (:mod:`contact_models.arena`)."""
    F, G, I, H = data
    kal, _ = table_view(F, H, 14)
    tabs = (f1(F, H, 1), f2(F, H, 2), f2(F, H, 3), f2(F, H, 4), f2(F, H, 5), i2(I, H, 6), i2(I, H, 7), i2(I, H, 8),
            g1(G, H, 9), g1(G, H, 10), g1(G, H, 11), f2(F, H, 12), f2(F, H, 13), kal)
    work = (f2(F, H, 17), f3(F, H, 18), i1(I, H, 19), f1(F, H, 20), f2(F, H, 21), i2(I, H, 22), f2(F, H, 23))
    return f1(F, H, 0), tabs, work


@numba.njit(cache=True, error_model="numpy", _nrt=False)
def voco_kernel(pose, data, out):  # pragma: no cover - compiled
    """n = kernel(pose, data, out): voco-like for one wheel (contract of :mod:`contact_models.kernel`).

    Compiled without reference counting (``_nrt=False``, see :mod:`._strips`): it must allocate no array."""
    prm, tabs, work = unpack(data)
    st, ol, ol_n, tot, nd, iw, fb = work
    y_w = pose[LATERAL]
    if not (prm[P_YLO] <= y_w <= prm[P_YHI]):
        return ERR_RANGE
    z_last = tot[T_DEPTH]   # the previous call's depth: the start of this one's (the result does not depend on it)
    for k in range(N_TOTALS):
        tot[k] = 0.0
    sn_, zwct = tabs[0], tabs[3]
    k0, k1, ws = _s_nodes(sn_, prm[P_SLO], prm[P_SHI], pose[S])
    ds_nodes = sn_[k1] - sn_[k0] if k1 != k0 else 0.0
    ny = zwct.shape[1]
    dy, k_lo = prm[P_DY], int(prm[P_KLO])
    u0, du, big = prm[P_U0], prm[P_DU], prm[P_GAP]
    z_w = pose[VERTICAL]
    sr = math.sin(pose[ROLL])
    # -- roll: effective lateral position of the wheel origin and the lift correction -------------
    j, wy = _y_index(y_w, dy, k_lo, ny)
    y_eff = y_w - sr * _lookup2(zwct, k0, k1, ws, j, wy)

    j, wy = _y_index(y_eff, dy, k_lo, ny)
    a, n = _nodes(tabs, k0, k1, ws, j, wy, nd)
    if n <= 0:
        return 0
    if n > st.shape[1]:
        return ERR_WIDTH
    Z, K, C, zr, slope = tabs[8], tabs[9], tabs[10], tabs[11], tabs[12]
    wz, wk, wc, wzr, wsl, wkc, wsum = st[S_Z], st[S_K], st[S_C], st[S_ZR], st[S_SL], st[S_WK], st[S_WSUM]
    cz, cw, cand = st[S_CZ], st[S_CW], iw[I_CAND]
    gather_z(Z, nd, a, n, big, wz)
    # interpolated lifted gaps (+ roll) may not touch zero: the lift is reduced by their minimum
    for i in range(n):
        cz[i] = wz[i] + sr * (u0 + (a + i) * du - y_eff)
    _, mcorr = argmin(cz, n)
    mcorr = min(mcorr, 1e30)
    # -- eq. (6): contact level and vertical load -------------------------------------------------
    yc, Q, zd, zdd = _lateral_balance(pose, tabs, prm, k0, k1, ws, ds_nodes, y_eff, mcorr)
    if not Q > 0.0:
        return 0
    # -- strips at y_c -------------------------------------------------------------------------------
    j, wy = _y_index(yc, dy, k_lo, ny)
    a, n = _nodes(tabs, k0, k1, ws, j, wy, nd)
    if n <= 0:
        return 0
    if n > st.shape[1]:
        return ERR_WIDTH
    gather_z(Z, nd, a, n, big, wz)
    for i in range(n):
        wz[i] += sr * (u0 + (a + i) * du - yc)
    imin, zmin = argmin(wz, n)
    if not zmin < 1e30:
        imin, zmin = 0, 1e30
    for i in range(n):
        wz[i] -= zmin
    # strip weights k cos^2 only where a strip can carry load: below DEPTH_MARGIN times the previous call's
    # depth (checked against the depth found; if a strip outside lies below it, all strips are weighed)
    z_up = z_last if z_last > 0.0 else 0.0
    zdep = 0.0
    m = 0
    done = False
    if z_up > 0.0:
        m, zout = candidates(wz, n, False, DEPTH_MARGIN * z_up, imin, cand)
        strip_kc_runs(K, C, slope, nd, a, k0, k1, ws, wk, wc, wsum, wsl, wkc, cand, m)
        weights(wz, wkc, cand, m, cz, cw)
        zdep = depth(cz, cw, m, Q, z_up)
        done = zout >= zdep
    if not done:
        m, _ = candidates(wz, n, True, 0.0, imin, cand)
        strip_kc(K, C, slope, nd, a, 0, n, k0, k1, ws, wk, wc, wsum, wsl, wkc)
        weights(wz, wkc, cand, m, cz, cw)
        zdep = depth(cz, cw, m, Q, wz[imin] + Q / wkc[imin])
    cs, sn, sw = st[S_CS], st[S_SN], st[S_W]
    delta, fn, ha = st[S_DELTA], st[S_FN], st[S_HA]
    # the strips that carry load lie within the candidates' span
    strip_loads_runs(zr, a, k0, k1, ws, zdep, du, cand, m, wz, wk, wc, wsl, cs, sn, sw, wzr, delta, fn, ha)
    lo_c, hi_c = cand[0], cand[m - 1] + 1
    xi_a, eta_a, phi_a = st[S_XI], st[S_ETA], st[S_PHI]
    shape = st[S_SHAPE]
    march = iw[I_MARCH]
    trig = pose_trig(pose)
    R0 = prm[P_R0]
    # -- patches: connected runs of strips in contact ------------------------------------------------
    mu, G, nx, method, kal = prm[P_MU], prm[P_G], int(prm[P_NX]), int(prm[P_METHOD]), tabs[13]
    bound_shape(nx, False, shape)
    np_ = 0
    i = lo_c
    Ytot = 0.0
    Qtot = 0.0
    while i < hi_c:
        if fn[i] <= 0.0:
            i += 1
            continue
        if np_ >= out.shape[0]:
            return ERR_PATCHES
        i0 = i
        while i < hi_c and fn[i] > 0.0:
            i += 1
        i1 = i
        # local creepages: the undeformed wheel surface point above each strip
        strip_slips(pose, trig, R0, u0, a, du, yc, zd, z_w, i0, i1, wzr, wz, cs, sn, xi_a, eta_a, phi_a)
        Fs = 0.0
        Fc = 0.0
        F = 0.0
        Fu = 0.0
        Fz = 0.0
        area = 0.0
        amax = 0.0
        width = 0.0
        pen = 0.0
        pmax = 0.0
        xi_p = 0.0
        eta_p = 0.0
        phi_p = 0.0
        for q in range(i0, i1):
            f = fn[q]
            w = sw[q]
            F += f
            Fs += f * sn[q]
            Fc += f * cs[q]
            Fu += f * (u0 + (a + q) * du)
            Fz += f * wzr[q]
            area += 2.0 * ha[q] * w
            width += w
            amax = max(amax, ha[q])
            pen = max(pen, delta[q])
            if ha[q] > 0.0:
                pmax = max(pmax, 2.0 * f / (math.pi * ha[q] * w))
            xi_p += f * xi_a[q]
            eta_p += f * eta_a[q]
            phi_p += f * phi_a[q]
        xi_p /= F
        eta_p /= F
        phi_p /= F
        gp = math.atan2(Fs, Fc)
        cgp, sgp = math.cos(gp), math.sin(gp)
        up = Fu / F
        zp = Fz / F
        Nn = math.sqrt(Fs * Fs + Fc * Fc)
        # width between the interpolated edges (where z_d - z_i changes sign), so that the flexibilities
        # do not step when a strip enters (edge strips count from their centre to the crossing, <= 1 strip)
        dl = zdep - wz[i0]
        wl = min(dl / (dl - (zdep - wz[i0 - 1])), 1.0) if i0 > 0 else 0.5
        dr = zdep - wz[i1 - 1]
        wr = min(dr / (dr - (zdep - wz[i1])), 1.0) if i1 < n else 0.5
        if i1 - i0 == 1:
            width = sw[i0] * (wl + wr)
        else:
            width += sw[i0] * (wl - 0.5) + sw[i1 - 1] * (wr - 0.5)
        bp = 0.5 * width
        ap = amax
        Fx = 0.0
        Tu = 0.0
        Tz = 0.0
        Mz = 0.0
        if mu > 0.0 and ap > 0.0 and bp > 0.0 and nx > 0:
            Fx, Tu, Tz, Mz = strip_creep(i0, i1, a, u0, du, up, cgp, nx, method, prm[P_SPIN_LIMIT], mu, G, ap, bp,
                                         kal, st, fb, march)
        # the patch's (n, t) components of its eq. (3) totals
        Np = Nn + (-Tu * sgp + Tz * cgp)
        Tp = Tu * cgp + Tz * sgp
        # every strip obeys |f_t| <= mu f_n, but the strip normals are not parallel, so the patch
        # total may exceed mu N_p by the angular spread (~1e-5 relative): clip it to mu N_p
        Ft = math.sqrt(Fx * Fx + Tp * Tp)
        if Ft > mu * Np and Ft > 0.0:
            cf = mu * Np / Ft
            Fx *= cf
            Tp *= cf
            Mz *= cf
        Ytot += -Np * sgp + Tp * cgp   # eq. (3): sum f_t cos g - f_n sin g
        Qtot += Np * cgp + Tp * sgp    #          sum f_n cos g + f_t sin g
        o = out[np_]
        o[Y_RAIL] = up
        o[Y_WHEEL] = up - yc
        o[Z_RAIL] = zp
        o[DX] = 0.0
        o[ANGLE] = gp
        o[PEN] = pen
        o[PEN_RATE] = zdd * cgp
        o[AREA] = area
        o[N] = Np
        o[XI] = xi_p
        o[ETA] = eta_p
        o[PHI] = phi_p
        o[FX] = Fx
        o[FY] = Tp
        o[MZ] = Mz
        o[A] = ap
        o[B] = bp
        o[PMAX] = pmax
        # outline (x, u_r): leading edges along u, trailing edges back, closed
        kk = i1 - i0
        if ol.shape[1] >= 2 * kk + 1:
            op = ol[np_]
            for q in range(kk):
                uq = u0 + (a + i0 + q) * du
                op[q, 0] = ha[i0 + q]
                op[q, 1] = uq
                op[2 * kk - 1 - q, 0] = -ha[i0 + q]
                op[2 * kk - 1 - q, 1] = uq
            op[2 * kk, 0] = op[0, 0]
            op[2 * kk, 1] = op[0, 1]
            ol_n[np_] = 2 * kk + 1
        np_ += 1
    tot[T_Y] = Ytot
    tot[T_Q] = Qtot
    tot[T_YC] = yc
    tot[T_ZD] = zd
    tot[T_DEPTH] = zdep
    return np_
