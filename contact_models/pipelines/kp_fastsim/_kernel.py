"""The compiled kp-fastsim kernel: detection, KP patches per interference region, damping-ratio force and
FASTSIM on the cells, for one wheel (see :mod:`contact_models.kernel` for the contract and
:mod:`.model` for the method). Composed from the building blocks' compiled primitives:
:mod:`contact_models.geometry.detection`, :mod:`~contact_models.geometry.rail_track`,
:mod:`~contact_models.geometry.kinematics`, :func:`contact_models.normal.kik_piotrowski.influence_at`,
:func:`contact_models.tangential.fastsim.fastsim_batch`.

``data`` layout (built by :func:`pack` as an arena of :mod:`contact_models.arena`;
:func:`unpack` rebuilds it): ``(prm, wheel, track, kptab, kal, work, chunks)`` with ``prm`` indexed
by the ``P_*`` constants, ``wheel`` of :func:`~contact_models.geometry.detection.wheel_arrays`, ``track``
of :func:`~contact_models.geometry.rail_track.pack_rail`, ``kptab`` the KP line-kernel table, ``kal`` the
packed Kalker table, ``work = (g, curve, regs, strips, outline, outline_n, bound, fb)`` (strip rows ``W_*``; ``fb`` FASTSIM's
batch rows) and
``chunks`` the wheel's :func:`~contact_models.geometry.detection.wheel_chunks` (the detection works on the
wheel samples that can reach the rail only: :func:`~contact_models.geometry.detection.detect_window`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...arena import arena, f1, f2, f3, i1
from ...geometry.detection import (C_DX, C_R, C_U, C_UW, CURVE_ROWS, N_REGION, R_ANGLE, R_DX, R_PEN, R_RADIUS,
                                   R_START, R_STOP, R_U, R_UW, R_Z, chunks_view, curve_interp, curve_on_grid,
                                   detect_window, online_view, wheel_chunks)
from ...geometry.kinematics import point_slip, pose_trig
from ...geometry.rail_track import rail_height_at
from ...kernel import (A, ANGLE, AREA, B, DX, ETA, FX, FY, LATERAL, MZ, N, PEN, PEN_RATE, PHI, PMAX, S, SPEED,
                       VERTICAL, XI, Y_RAIL, Y_WHEEL, YAW, Z_RAIL)
from ...normal.kik_piotrowski import influence_at, kernel_table_view
from ...tangential.fastsim import (FB_ADH, FB_G0, FB_H, FB_ROWS, FB_SP, FB_SX, FB_SXY, FB_SY, FB_WX, FB_WY, FB_XLE,
                                   bound_shape, fastsim_batch, tabulated_flexibilities)
from ...uniform_table import table_view

__all__ = ["pack", "unpack", "kp_fastsim_kernel", "fastsim_cells", "creep_strips", "MAX_PATCHES", "MAX_REGIONS", "ERRORS"]

MAX_PATCHES = 8
MAX_REGIONS = 8
#: Error codes of the kernel.
ERR_PATCHES = -2
ERR_REGIONS = -3
_NAME = "kp-fastsim"
ERRORS = {ERR_PATCHES: f"kp-fastsim: more than {MAX_PATCHES} contact patches on one wheel",
          ERR_REGIONS: f"{_NAME}: more than {MAX_REGIONS} interference regions on one wheel"}

(P_EPS, P_BAND, P_STRIDE, P_ESTAR, P_ZETA, P_MEFF, P_CREEP, P_G, P_MU, P_NX, P_R0, P_RISE, P_SLO, P_SHI,
 P_OUTLINE) = range(15)
N_PRM = 15
(W_H, W_L, W_Y, W_WT, W_XI, W_ETA, W_PHI, W_ZW, W_SL, W_DX, W_UR, W_XM, W_PM, W_SHAPE) = range(14)
N_WORK = 14
_RISE_H = 1e-3  # forward difference of the rail's rise along s [m]


def pack(model, wheel_arrays: tuple, track: tuple, kptab: tuple, kal: tuple, n_grid: int, outline: bool) -> tuple:
    """The kernel's ``data`` for a prepared :class:`~.model.KPFastsim` (see the module docstring):
    an :class:`~contact_models.arena.Arena` of the tuple returned (``.tree``; ``.data`` for the kernel)."""
    mat = model.material
    rail = model.rail
    prm = np.zeros(N_PRM)
    prm[P_EPS], prm[P_BAND], prm[P_STRIDE] = model.eps, model.band, model.stride
    prm[P_ESTAR], prm[P_ZETA], prm[P_MEFF] = mat.E_star, model.damping_ratio, model.m_eff
    prm[P_CREEP], prm[P_G], prm[P_MU], prm[P_NX] = float(bool(model.creep)), mat.G, mat.mu, model.cells_x
    prm[P_R0] = model.wheel.nominal_radius
    prm[P_RISE] = float(bool(model.rail_rate) and not rail.is_constant)
    prm[P_SLO], prm[P_SHI] = rail.s_range
    prm[P_OUTLINE] = float(bool(outline))
    m = wheel_arrays[0].size
    chunks = wheel_chunks(wheel_arrays)
    work = (np.zeros(n_grid), np.zeros((CURVE_ROWS, m)), np.zeros((MAX_REGIONS, N_REGION)),
            np.zeros((N_WORK, max(n_grid, int(model.cells_x) + 1))),
            np.zeros((MAX_PATCHES, 2 * n_grid + 1 if outline else 1, 2)),
            np.zeros(MAX_PATCHES, dtype=np.int64), np.zeros((2, chunks[1].size + 1)), np.zeros((FB_ROWS, n_grid)))
    return arena((prm, wheel_arrays, track, kptab, kal, work, chunks))


@numba.njit(cache=True)
def creep_strips(pose, R0, u_r, z_w, slope, dx, n, xi, eta, phi):  # pragma: no cover - compiled
    """Local creepages of the wheel surface points ``(dx, u_r, z_w)`` above n strips (rail slopes ``slope``)."""
    trig = pose_trig(pose)
    for j in range(n):
        cg = 1.0 / math.sqrt(1.0 + slope[j] * slope[j])
        xi[j], eta[j], phi[j], _ = point_slip(pose, trig, R0, dx[j], u_r[j] - pose[LATERAL], z_w[j] - pose[VERTICAL],
                                              cg, slope[j] * cg)


@numba.njit(cache=True)
def fastsim_cells(y, w, L, xm, pmax, xi, eta, phi, n, L1, L2, L3, mu, nx, N, shape, fb):  # pragma: no cover
    """FASTSIM on the cells of n strips (see :func:`~.model.cell_fastsim`); (Fx, Fy, Mz, adhesion fraction).

    ``shape``: work array of at least nx values (the bound's shape at the cell centres, filled here); ``fb``:
    a ``(FB_ROWS, >= n)`` work array of :func:`~contact_models.tangential.fastsim.fastsim_batch`, which marches
    the live strips element by element (the same floating-point operations as one
    :func:`~contact_models.tangential.fastsim.fastsim_strip` per strip; the sums below in strip order)."""
    # the cell-centre pressures sum to slightly more than the exact semi-ellipses (midpoint rule on a concave
    # function): rescale so that the discrete pressure carries exactly N (then |F| <= mu N)
    bound_shape(nx, False, shape)
    acc = 0.0
    for i in range(nx):
        acc += shape[i]
    P = 0.0
    for j in range(n):
        if L[j] > 0.0:
            P += pmax[j] * acc * (2.0 * L[j] / nx) * w
    fac = N / P if (N > 0.0 and P > 0.0) else 1.0
    nm = 0
    for j in range(n):
        h = L[j]
        if h <= 0.0:
            continue
        fb[FB_XLE, nm] = xm[j] + h
        fb[FB_H, nm] = h
        fb[FB_G0, nm] = mu * pmax[j] * fac
        fb[FB_WX, nm] = xi[j] / L1
        fb[FB_WY, nm] = eta[j] / L2
        fb[FB_SP, nm] = phi[j] / L3
        nm += 1
    fastsim_batch(fb, nm, nx, shape)
    Fx = 0.0
    Fy = 0.0
    Mz = 0.0
    n_adh = 0.0
    k = 0
    for j in range(n):
        if L[j] <= 0.0:
            continue
        spx = fb[FB_SX, k]
        Fx += spx * w
        Fy += fb[FB_SY, k] * w
        Mz += (fb[FB_SXY, k] - y[j] * spx) * w
        n_adh += fb[FB_ADH, k]
        k += 1
    n_tot = nm * nx
    return Fx, Fy, Mz, (n_adh / n_tot if n_tot > 0 else 1.0)


@numba.njit(cache=True)
def _rise(track, prm, pose, u_r, gamma):  # pragma: no cover - compiled
    """V dz_r/ds cos(g) at rail point u_r: forward difference over 1 mm of the sections' linear heights."""
    s = pose[S]
    if not (prm[P_SLO] - _RISE_H <= s <= prm[P_SHI]):
        return 0.0
    za = rail_height_at(track, s, u_r, False)
    zb = rail_height_at(track, s + _RISE_H, u_r, False)
    if not (math.isfinite(za) and math.isfinite(zb)):
        return 0.0
    return pose[SPEED] * (zb - za) / _RISE_H * math.cos(gamma)


@numba.njit(cache=True)
def _region(reg, g, u, zr, slope, curve, m, pose, trig, prm, kptab, kal, extra_rate, out, k0, work,
            ol, ol_n, fb):  # pragma: no cover - compiled
    """KP patches of one region, damping-ratio force, FASTSIM on the cells: rows ``out[k0:]``; their number."""
    eps, band, stride = prm[P_EPS], prm[P_BAND], int(prm[P_STRIDE])
    a = int(reg[R_START])
    b = int(reg[R_STOP])
    ur = reg[R_U]
    pen = reg[R_PEN]
    g0 = reg[R_ANGLE]
    cg = math.cos(g0)
    delta0 = pen * cg
    if not delta0 > 0.0 or b <= a:
        return 0
    n = b - a
    h_, L, y, wt = work[W_H], work[W_L], work[W_Y], work[W_WT]
    uc = curve[C_U]
    du = u[1] - u[0]
    w = du / cg
    ed = eps * delta0
    any_on = False
    Rs = work[W_PM]   # (the strips' rolling radii, until the pressure amplitudes replace them below)
    curve_on_grid(uc, curve[C_R], m, u, a, b, Rs)
    for j in range(n):
        hj = (g[a + j] + pen) * cg
        if hj < 0.0:
            hj = 0.0
        h_[j] = hj
        f = ed - hj
        if f > 0.0:
            any_on = True
            L[j] = math.sqrt(2.0 * Rs[j] / cg * f)
        else:
            L[j] = 0.0
        y[j] = (u[a + j] - ur) / cg
    if not any_on:
        return 0
    L0 = math.sqrt(2.0 * reg[R_RADIUS] / cg * ed)
    # displacement condition over the weighted top band (kik_piotrowski's band condition)
    nt = 0
    jmax = 0
    for j in range(n):
        fn = (ed - h_[j]) / ed
        if fn > (ed - h_[jmax]) / ed:
            jmax = j
        wv = fn - (1.0 - band)
        wt[j] = wv * wv if (band > 0.0 and wv > 0.0 and (j + a) % stride == 0) else 0.0
        if wt[j] > 0.0:
            nt += 1
    if nt == 0:
        for j in range(n):
            wt[j] = 0.0
        wt[jmax] = 1.0
    x0, hx, tab = kptab
    num = 0.0
    den = 0.0
    for t in range(n):
        if wt[t] <= 0.0:
            continue
        Ct = influence_at(y, L, n, w, t, x0, hx, tab) / (math.pi * prm[P_ESTAR] * L0)
        num += wt[t] * (delta0 - h_[t])
        den += wt[t] * Ct
    p0 = num / den
    NKP = 0.0
    for j in range(n):
        NKP += L[j] * L[j]
    NKP *= p0 * 0.5 * math.pi * w / L0
    if not NKP > 0.0:
        return 0
    # the damping-ratio term with the approach rate of the wheel point at the deepest point
    R0 = prm[P_R0]
    xi0, eta0, phi0, rate = point_slip(pose, trig, R0, reg[R_DX], ur - pose[LATERAL],
                                       reg[R_Z] - pen - pose[VERTICAL], cg, math.sin(g0))
    rate += extra_rate
    Nreg = NKP + 2.0 * prm[P_ZETA] * math.sqrt(1.5 * NKP / delta0 * prm[P_MEFF]) * rate
    if not Nreg > 0.0:
        return 0
    scale = Nreg / NKP
    xi_a, eta_a, phi_a, zw_a = work[W_XI], work[W_ETA], work[W_PHI], work[W_ZW]
    sl_a, dx_a, ur_a, xm_a, pm_a = work[W_SL], work[W_DX], work[W_UR], work[W_XM], work[W_PM]
    yaw = pose[YAW]
    if yaw != 0.0:
        curve_on_grid(uc, curve[C_DX], m, u, a, b, dx_a)
    for j in range(n):
        ur_a[j] = u[a + j]
        zw_a[j] = zr[a + j] + g[a + j]
        sl_a[j] = slope[a + j]
        if yaw == 0.0:
            dx_a[j] = 0.0
    creep_strips(pose, R0, ur_a, zw_a, sl_a, dx_a, n, xi_a, eta_a, phi_a)
    creep = prm[P_CREEP] > 0.0
    npt = 0
    j = 0
    while j < n:
        if not L[j] > 0.0:
            j += 1
            continue
        if k0 + npt >= out.shape[0]:
            return -1
        s0 = j
        while j < n and L[j] > 0.0:
            j += 1
        s1 = j
        sL2 = 0.0
        sL = 0.0
        Lmax = 0.0
        k = s0
        for q in range(s0, s1):
            sL2 += L[q] * L[q]
            sL += L[q]
            if L[q] > Lmax:
                Lmax = L[q]
            if h_[q] < h_[k]:
                k = q
        Np = p0 * 0.5 * math.pi * sL2 * w / L0 * scale
        area = 2.0 * sL * w
        main = (u[a + s0] - 0.5 * du <= ur) and (ur <= u[a + s1 - 1] + 0.5 * du)
        if main:  # the part holding the region's deepest point keeps the region's refined point
            umax, uwp, dxp, zp, gp, penp = ur, reg[R_UW], reg[R_DX], reg[R_Z], g0, delta0
            xip, etap, phip = xi0, eta0, phi0
        else:     # a split-off part: its own deepest strip
            umax = u[a + k]
            uwp = curve_interp(uc, curve[C_UW], m, umax)
            dxp = curve_interp(uc, curve[C_DX], m, umax) if yaw != 0.0 else 0.0
            zp, gp, penp = zr[a + k], math.atan(slope[a + k]), delta0 - h_[k]
            xip, etap, phip = xi_a[k], eta_a[k], phi_a[k]
        # width between the interpolated zero crossings of eps delta0 - h (as kik_piotrowski)
        wl = (ed - h_[s0]) / ((ed - h_[s0]) - (ed - h_[s0 - 1])) if s0 > 0 else 0.5
        wr = (ed - h_[s1 - 1]) / ((ed - h_[s1 - 1]) - (ed - h_[s1])) if s1 < n else 0.5
        bp = 0.5 * w * ((s1 - s0 - 1) + wl + wr)
        ap = area / (math.pi * bp)
        Fx = 0.0
        Fy = 0.0
        Mz = 0.0
        if creep and Np > 0.0:
            L1, L2, L3 = tabulated_flexibilities(ap, bp, prm[P_G], kal)
            yref = (umax - ur) / cg
            for q in range(s0, s1):
                pm_a[q] = p0 * scale / L0 * L[q]
                xm_a[q] = dx_a[q] - dxp
                y[q] = y[q] - yref
            Fx, Fy, Mz, _ = fastsim_cells(y[s0:s1], w, L[s0:s1], xm_a[s0:s1], pm_a[s0:s1], xi_a[s0:s1],
                                          eta_a[s0:s1], phi_a[s0:s1], s1 - s0, L1, L2, L3, prm[P_MU],
                                          int(prm[P_NX]), Np, work[W_SHAPE], fb)
            for q in range(s0, s1):
                y[q] = y[q] + yref
        o = out[k0 + npt]
        o[Y_RAIL] = umax
        o[Y_WHEEL] = uwp
        o[Z_RAIL] = zp
        o[DX] = dxp
        o[ANGLE] = gp
        o[PEN] = penp
        o[PEN_RATE] = rate
        o[AREA] = area
        o[N] = Np
        o[XI] = xip
        o[ETA] = etap
        o[PHI] = phip
        o[FX] = Fx
        o[FY] = Fy
        o[MZ] = Mz
        o[A] = ap
        o[B] = bp
        o[PMAX] = p0 * scale * Lmax / L0
        # outline (x, u_r): leading edges x_mid + L along u, trailing edges x_mid - L back, closed
        kk = s1 - s0
        if ol.shape[1] >= 2 * kk + 1:
            op = ol[k0 + npt]
            for q in range(kk):
                op[q, 0] = dx_a[s0 + q] + L[s0 + q]
                op[q, 1] = u[a + s0 + q]
                op[2 * kk - 1 - q, 0] = dx_a[s0 + q] - L[s0 + q]
                op[2 * kk - 1 - q, 1] = u[a + s0 + q]
            op[2 * kk, 0] = op[0, 0]
            op[2 * kk, 1] = op[0, 1]
            ol_n[k0 + npt] = 2 * kk + 1
        npt += 1
    return npt


@numba.njit(cache=True, inline="always")
def unpack(data):  # pragma: no cover - compiled
    """The tuple of :func:`pack` from the kernel's arena ``data`` (:mod:`contact_models.arena`)."""
    F, I, H, prm, wheel, track, k = online_view(data)
    kptab, k = kernel_table_view(F, H, k)
    kal, k = table_view(F, H, k)
    work = (f1(F, H, k), f2(F, H, k + 1), f2(F, H, k + 2), f2(F, H, k + 3), f3(F, H, k + 4), i1(I, H, k + 5),
            f2(F, H, k + 6), f2(F, H, k + 7))
    chunks, _ = chunks_view(F, I, H, k + 8)
    return prm, wheel, track, kptab, kal, work, chunks


@numba.njit(cache=True)
def kp_fastsim_kernel(pose, data, out):  # pragma: no cover - compiled
    """n = kernel(pose, data, out): kp-fastsim for one wheel (contract of :mod:`contact_models.kernel`)."""
    prm, wheel, track, kptab, kal, work, chunks = unpack(data)
    g, curve, regs, strips, ol, ol_n, bound, fb = work
    sec, _, _, m, nr = detect_window(pose, wheel, chunks, track, g, curve, regs, bound)
    if nr < 0:
        return ERR_REGIONS
    u, zr, slope = sec[0], sec[1], sec[2]
    trig = pose_trig(pose)
    total = 0
    for r in range(nr):
        reg = regs[r]
        extra = _rise(track, prm, pose, reg[R_U], reg[R_ANGLE]) if prm[P_RISE] > 0.0 else 0.0
        k = _region(reg, g, u, zr, slope, curve, m, pose, trig, prm, kptab, kal, extra, out, total, strips, ol,
                    ol_n, fb)
        if k < 0:
            return ERR_PATCHES
        total += k
    return total
