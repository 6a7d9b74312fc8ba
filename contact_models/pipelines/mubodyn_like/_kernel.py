"""The compiled mubodyn-like kernel, end to end: online detection, normal overlap, KP patches per maximum with
split/merge, equivalent ellipse, eq. (2), Polach (method: :mod:`.model`; contract: :mod:`contact_models.kernel`).
Composed from :mod:`contact_models.geometry.detection`, :mod:`~contact_models.geometry.normal_overlap`,
:mod:`~contact_models.geometry.rail_track`,
:mod:`~contact_models.geometry.kinematics`, :func:`contact_models.normal.kp_per_maximum.kp_per_maximum`,
:func:`contact_models.normal.hertz.hertz_mnr_tabulated`, :func:`contact_models.normal.dissipation.restitution_force_nb`
and :func:`contact_models.tangential.polach.polach_forces_nb`.

``data`` (built by :func:`pack` as an arena of :mod:`contact_models.arena`;
:func:`unpack` rebuilds it): ``(prm, wheel, track, hertz, wheel_spline, work)``; ``prm`` indexed by
``P_*``, ``wheel_spline`` the wheel profile's natural spline (a section tuple, for the local stiffness),
``work`` the buffers of :func:`pack` (the patches' point data in rows ``PT_*``; after a call, each patch's
outline and the pressure amplitude ``c w_j`` of its strips, for the host's optional pressure field).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...arena import arena, f1, f2, f3, i1
from ...geometry.detection import (C_DX, C_R, C_U, C_UW, CURVE_ROWS, N_REGION, R_START, R_STOP, curve_interp,
                                   curve_on_grid, detect, grid_lerp, online_view)
from ...geometry.normal_overlap import interp_grid, normal_overlap, parabolic_max, root_near
from ...geometry.kinematics import point_slip, pose_trig
from ...geometry.rail_track import rail_height_at, section_view, spline_point
from ...kernel import (A, ANGLE, AREA, B, DX, ETA, FX, FY, LATERAL, MZ, N, PEN, PEN_RATE, PHI, PMAX, S, SPEED,
                       VERTICAL, XI, Y_RAIL, Y_WHEEL, YAW, Z_RAIL)
from ...normal.dissipation import restitution_force_nb
from ...normal.hertz import hertz_mnr_tabulated, hertz_table_view
from ...normal.kp_per_maximum import (MAX_PEAKS, MP_AREA, MP_BASIN, MP_OWN_AREA, MP_OWN_WIDTH, MP_PARENT, MP_PEAK,
                                      MP_THRESHOLD, MP_WEIGHT, MP_WIDTH, N_MP, kp_per_maximum)
from ...tangential.polach import polach_forces_nb

__all__ = ["pack", "unpack", "mubodyn_kernel", "MAX_PATCHES", "ERRORS"]

MAX_PATCHES = MAX_PEAKS
MAX_REGIONS = 16
ERR_PATCHES = -2
ERR_REGIONS = -3
ERRORS = {ERR_PATCHES: "mubodyn-like: more contact patches than the patch buffer has rows",
          ERR_REGIONS: f"mubodyn-like: more than {MAX_REGIONS} interference regions on one wheel"}
(P_EPS, P_CE, P_N, P_V0, P_LOCAL, P_BFLOOR, P_CREEP, P_MU0, P_KA, P_KS, P_PA, P_PB, P_PSPIN, P_RISE, P_SLO, P_SHI,
 P_ESTAR, P_G, P_NU, P_R0) = range(20)
N_PRM = 20
(PT_DELTA, PT_RATE, PT_VP, PT_UR, PT_ZR, PT_G, PT_UW, PT_DX, PT_XI, PT_ETA, PT_SPIN, PT_RC) = range(12)
N_PT = 12
_RISE_H = 1e-3


def pack(model, wheel_arrays, track, hertz, wheel_spline, n_grid: int) -> tuple:
    """The kernel's ``data`` for a prepared :class:`~.model.MubodynLike`:
    an :class:`~contact_models.arena.Arena` of the tuple returned (``.tree``; ``.data`` for the kernel)."""
    mat = model.material
    prm = np.zeros(N_PRM)
    prm[P_EPS], prm[P_CE], prm[P_N], prm[P_V0] = model.eps, model.c_e, model.n, model.v0
    prm[P_LOCAL], prm[P_BFLOOR], prm[P_CREEP] = float(model.stiffness == "local"), model.b_floor, float(model.creep)
    prm[P_MU0] = mat.mu if model.mu is None else float(model.mu)
    prm[P_KA], prm[P_KS], prm[P_PA], prm[P_PB] = model.polach_kA, model.polach_kS, model.polach_A, model.polach_B
    prm[P_PSPIN] = float(bool(model.polach_spin))
    prm[P_RISE] = float(bool(model.rail_rate) and not model.rail.is_constant)
    prm[P_SLO], prm[P_SHI] = model.rail.s_range
    prm[P_ESTAR], prm[P_G], prm[P_NU], prm[P_R0] = mat.E_star, mat.G, mat.nu, model.wheel.nominal_radius
    m = wheel_arrays[0].size
    f = lambda: np.zeros(n_grid)  # noqa: E731
    work = (f(), np.zeros((CURVE_ROWS, m)), np.zeros((MAX_REGIONS, N_REGION)),
            f(), f(), f(), f(), f(), f(), f(), f(), f(),                      # d, u_hit, F, W, dW, R, gamma, Rg, dxg
            np.zeros((MAX_PATCHES, N_MP)), np.zeros((MAX_PATCHES, n_grid)),    # mp, member
            f(), f(), f(), f(),                                                # L, cw, La2, t_strip
            np.zeros((MAX_PATCHES, N_PT)), np.zeros(MAX_PATCHES), np.zeros(MAX_PATCHES),  # points, n_sep, total
            np.zeros((MAX_PATCHES, 2 * n_grid + 1, 2)), np.zeros(MAX_PATCHES, dtype=np.int64),
            np.zeros((MAX_PATCHES, n_grid)))     # outline, its length, pressure amplitude c w of its strips
    return arena((prm, wheel_arrays, track, hertz, wheel_spline, work))


@numba.njit(cache=True)
def _force(prm, hertz, wheel_spline, sec, pt, area, width):  # pragma: no cover - compiled
    """Eq. (2) for a patch of (area, width) at the point pt (delta, rate, vp, and the local geometry)."""
    delta = pt[PT_DELTA]
    if not (area > 0.0 and width > 0.0 and delta > 0.0):
        return 0.0
    vp = pt[PT_VP]
    if prm[P_LOCAL] > 0.0:
        Ac = math.cos(pt[PT_G]) / (2.0 * pt[PT_RC])
        k_w = spline_point(wheel_spline, pt[PT_UW])[2]
        k_r = spline_point(sec, pt[PT_UR])[2]
        Bc = max(0.5 * (k_w - k_r), prm[P_BFLOOR])
    else:
        b = 0.5 * width
        a = area / (math.pi * b)
        Ac, Bc = vp / (a * a), vp / (b * b)
    ly, lm, ln_, lr = hertz
    _, _, r = hertz_mnr_tabulated(Ac, Bc, ly, lm, ln_, lr)
    K = 4.0 * prm[P_ESTAR] / 3.0 / math.sqrt(Ac + Bc) / r ** 1.5
    # penetration consistent with the patch: (delta - t)/eps (= delta for a separate patch)
    return restitution_force_nb(K, min(delta, vp / prm[P_EPS]), pt[PT_RATE], prm[P_CE], prm[P_N], prm[P_V0])


@numba.njit(cache=True)
def _point(mp, u, zr, slope, a0, d, F, n, curve, m, pose, trig, prm, track, pt):  # pragma: no cover - compiled
    """The contact pair of a maximum (collinear normals next to its peak) into pt."""
    k = int(mp[MP_PEAK])
    ua = u[a0:a0 + n]
    found, u_r, delta = root_near(ua, F, d, k, n)
    if not found:
        u_r, delta = parabolic_max(ua, d, k, n)
    delta = max(delta, d[k])
    u0, h = u[0], u[1] - u[0]
    g = math.atan(grid_lerp(slope, u0, h, u_r))
    z_r = grid_lerp(zr, u0, h, u_r)
    cg, sg = math.cos(g), math.sin(g)
    uc = curve[C_U]
    uw_at = u_r + delta * sg
    u_w = curve_interp(uc, curve[C_UW], m, uw_at)
    R_c = curve_interp(uc, curve[C_R], m, uw_at)
    dx = curve_interp(uc, curve[C_DX], m, uw_at) if pose[YAW] != 0.0 else 0.0
    xi, eta, spin, rate = point_slip(pose, trig, prm[P_R0], dx, u_r + delta * sg - pose[LATERAL],
                                     z_r - delta * cg - pose[VERTICAL], cg, sg)
    if prm[P_RISE] > 0.0:
        s = pose[S]
        if prm[P_SLO] - _RISE_H <= s <= prm[P_SHI]:
            z1 = rail_height_at(track, s + _RISE_H, u_r, True)
            if math.isfinite(z1):
                rate += pose[SPEED] * (z1 - z_r) / _RISE_H * cg
    pt[PT_DELTA], pt[PT_RATE], pt[PT_VP] = delta, rate, max(delta - mp[MP_THRESHOLD], 1e-12)
    pt[PT_UR], pt[PT_ZR], pt[PT_G], pt[PT_UW], pt[PT_DX] = u_r, z_r, g, u_w, dx
    pt[PT_XI], pt[PT_ETA], pt[PT_SPIN], pt[PT_RC] = xi, eta, spin, R_c


@numba.njit(cache=True, inline="always")
def unpack(data):  # pragma: no cover - compiled
    """The tuple of :func:`pack` from the kernel's arena ``data`` (:mod:`contact_models.arena`)."""
    F, I, H, prm, wheel, track, k = online_view(data)
    hertz, k = hertz_table_view(F, H, k)
    wheel_spline, k = section_view(F, I, H, k)
    work = (f1(F, H, k), f2(F, H, k + 1), f2(F, H, k + 2),
            f1(F, H, k + 3), f1(F, H, k + 4), f1(F, H, k + 5), f1(F, H, k + 6), f1(F, H, k + 7), f1(F, H, k + 8),
            f1(F, H, k + 9), f1(F, H, k + 10), f1(F, H, k + 11),
            f2(F, H, k + 12), f2(F, H, k + 13), f1(F, H, k + 14), f1(F, H, k + 15), f1(F, H, k + 16), f1(F, H, k + 17),
            f2(F, H, k + 18), f1(F, H, k + 19), f1(F, H, k + 20), f3(F, H, k + 21), i1(I, H, k + 22), f2(F, H, k + 23))
    return prm, wheel, track, hertz, wheel_spline, work


@numba.njit(cache=True)
def mubodyn_kernel(pose, data, out):  # pragma: no cover - compiled
    """n = kernel(pose, data, out): mubodyn-like for one wheel (contract of :mod:`contact_models.kernel`)."""
    prm, wheel, track, hertz, wheel_spline, work = unpack(data)
    (g, curve, regs, d, uh, F, W, dW, R, gam, Rg, dxg, mp, member, L, cw, La2, t_strip, pts, n_sep, total,
     ol, ol_n, pamp) = work
    sec, lo, hi, m, nr = detect(pose, wheel, track, g, curve, regs)
    if nr < 0:
        return ERR_REGIONS
    if nr == 0:
        return 0
    u, zr, slope = sec[0], sec[1], sec[2]
    # normal overlap over the span of all interference intervals (gaps included, negative there)
    a0 = max(int(regs[0, R_START]) - 2, lo)
    b0 = min(int(regs[nr - 1, R_STOP]) + 2, hi)
    n = b0 - a0
    normal_overlap(g, zr, slope, u, lo, hi, a0, b0, d, uh, F, W, dW)
    uc = curve[C_U]
    curve_on_grid(uc, curve[C_R], m, u, lo, hi, Rg)        # rolling radius on the grid (Rg[0] at lo)
    if pose[YAW] != 0.0:
        curve_on_grid(uc, curve[C_DX], m, u, a0, b0, dxg)  # lead of the span's strips
    else:
        dxg[:n] = 0.0
    for j in range(n):
        d[j] = min(d[j], -g[a0 + j])   # never more than the vertical overlap
        R[j] = interp_grid(uh[j], u, lo, hi - lo, Rg)
        gam[j] = math.atan(slope[a0 + j])
    du = u[1] - u[0]
    npk = kp_per_maximum(d, R, gam, n, du, prm[P_EPS], mp, member, L, cw, La2, t_strip)
    if npk == 0:
        return 0
    trig = pose_trig(pose)
    for k in range(npk):
        _point(mp[k], u, zr, slope, a0, d, F, n, curve, m, pose, trig, prm, track, pts[k])
        n_sep[k] = _force(prm, hertz, wheel_spline, sec, pts[k], mp[k, MP_OWN_AREA], mp[k, MP_OWN_WIDTH])
        total[k] = n_sep[k]
    # a merging maximum blends its parent's force with eq. (2) on the union of their strips
    for k in range(npk):
        par = int(mp[k, MP_PARENT])
        w = mp[k, MP_WEIGHT]
        if par < 0 or w >= 1.0:
            continue
        q = -1
        for kk in range(npk):
            if int(mp[kk, MP_BASIN]) == par:
                q = kk
        if q < 0:
            continue
        n_union = _force(prm, hertz, wheel_spline, sec, pts[q], mp[q, MP_OWN_AREA] + mp[k, MP_OWN_AREA],
                         mp[q, MP_OWN_WIDTH] + mp[k, MP_OWN_WIDTH])
        total[q] += (1.0 - w) * (n_union - n_sep[q])
    creep = prm[P_CREEP] > 0.0
    pspin = prm[P_PSPIN] > 0.0
    npt = 0
    for k in range(npk):
        Nk = mp[k, MP_WEIGHT] * total[k]
        area, width = mp[k, MP_AREA], mp[k, MP_WIDTH]
        if not (Nk > 0.0 and area > 0.0 and width > 0.0):
            continue
        if npt >= out.shape[0]:
            return ERR_PATCHES
        pt = pts[k]
        b = 0.5 * width
        a = area / (math.pi * b)
        Fx = 0.0
        Fy = 0.0
        if creep:
            Fx, Fy = polach_forces_nb(a, b, Nk, pt[PT_XI], pt[PT_ETA], pt[PT_SPIN] if pspin else 0.0, prm[P_G],
                                      prm[P_NU], pose[SPEED], prm[P_MU0], prm[P_KA], prm[P_KS], prm[P_PA],
                                      prm[P_PB], pspin)
        # KP pressure shape (semi-elliptic along x, amplitude ~ L) carrying N
        acc = 0.0
        Lmax = 0.0
        nn = 0
        for j in range(n):
            wj = member[k, j]
            if wj > 0.0:
                acc += wj * 0.5 * math.pi * L[j] * L[j] * du / math.cos(gam[j])
                Lmax = max(Lmax, L[j])
                nn += 1
        c = Nk / acc
        o = out[npt]
        o[Y_WHEEL] = pt[PT_UW]
        o[Y_RAIL] = pt[PT_UR]
        o[Z_RAIL] = pt[PT_ZR]
        o[DX] = pt[PT_DX]
        o[ANGLE] = pt[PT_G]
        o[PEN] = pt[PT_DELTA]
        o[PEN_RATE] = pt[PT_RATE]
        o[AREA] = area
        o[N] = Nk
        o[XI] = pt[PT_XI]
        o[ETA] = pt[PT_ETA]
        o[PHI] = pt[PT_SPIN]
        o[FX] = Fx
        o[FY] = Fy
        o[MZ] = 0.0
        o[A] = a
        o[B] = b
        o[PMAX] = c * Lmax
        # outline (x, u_r): leading edges x_mid + L along u, trailing edges back, closed
        op = ol[npt]
        q = 0
        for j in range(n):
            if member[k, j] > 0.0:
                op[q, 0] = dxg[j] + L[j]
                op[q, 1] = u[a0 + j]
                op[2 * nn - 1 - q, 0] = dxg[j] - L[j]
                op[2 * nn - 1 - q, 1] = u[a0 + j]
                pamp[npt, q] = c * member[k, j]
                q += 1
        op[2 * nn, 0] = op[0, 0]
        op[2 * nn, 1] = op[0, 1]
        ol_n[npt] = 2 * nn + 1
        npt += 1
    return npt
