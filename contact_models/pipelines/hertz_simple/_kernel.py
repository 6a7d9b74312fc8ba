"""The compiled hertz-simple kernel: one Hertz ellipse per interference interval, Kalker's linear creep
saturated by Shen-Hedrick-Elkins (method: :mod:`.model`). Composed from
:mod:`contact_models.geometry.detection`, :mod:`~contact_models.geometry.rail_track`, the Hertz table of
:mod:`contact_models.normal.hertz` and the Kalker table of :mod:`contact_models.tangential.kalker`.

``data`` (built by :func:`pack` as an arena of :mod:`contact_models.arena`;
:func:`unpack` rebuilds it): ``(prm, wheel, track, hertz, kal, wheel_tab, rail_k, work, chunks)``: ``prm``
indexed by ``P_*``, ``hertz`` = :func:`~contact_models.normal.hertz.hertz_table`, ``kal``, ``wheel_tab``
(rows R(u_w), k_w(u_w)) and ``rail_k`` (rail curvature on the constant rail's grid) packed
:class:`~contact_models.uniform_table.UniformTable` s, ``work = (g, curve, regs, bound)``, ``chunks`` the
wheel's :func:`~contact_models.geometry.detection.wheel_chunks` (the detection works on the wheel samples
that can reach the rail only: :func:`~contact_models.geometry.detection.detect_window`).

Compiled with ``error_model="numpy"`` as the detection (its module docstring): the divisors are non-zero (the
pose's speed > 0, radii, curvature sums >= ``b_floor``, a force or area tested ``> 0`` first).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...arena import arena, f1, f2
from ...geometry.detection import (CURVE_ROWS, N_REGION, R_ANGLE, R_DX, R_PEN, R_U, R_UW, R_Z, chunks_view,
                                   detect_window, online_view, wheel_chunks)
from ...geometry.rail_track import spline_point
from ...kernel import (A, ANGLE, AREA, B, DX, ETA, FX, FY, LATERAL, LATERAL_RATE, MZ, N, PEN, PEN_RATE, PHI, PMAX,
                       ROLL_RATE, SPEED, SPIN, VERTICAL, VERTICAL_RATE, XI, Y_RAIL, Y_WHEEL, YAW, YAW_RATE, Z_RAIL)
from ...normal.hertz import hertz_mnr_tabulated, hertz_table_view
from ...uniform_table import table_lookup, table_view

__all__ = ["pack", "unpack", "hertz_simple_kernel", "MAX_PATCHES", "ERRORS"]

MAX_PATCHES = 8
ERR_PATCHES = -2
ERR_REGIONS = -3
_NAME = "hertz-simple"
MAX_REGIONS = MAX_PATCHES
ERRORS = {ERR_PATCHES: f"hertz-simple: more than {MAX_PATCHES} contact patches on one wheel",
          ERR_REGIONS: f"{_NAME}: more than {MAX_REGIONS} interference regions on one wheel"}
P_BFLOOR, P_DAMP, P_CREEP, P_ESTAR, P_G, P_MU, P_VARIABLE = range(7)
N_PRM = 7


def pack(model, wheel_arrays, track, hertz, kal, wheel_tab, rail_k, n_grid: int) -> tuple:
    """The kernel's ``data`` for a prepared :class:`~.model.HertzSimple`:
    an :class:`~contact_models.arena.Arena` of the tuple returned (``.tree``; ``.data`` for the kernel)."""
    mat = model.material
    prm = np.zeros(N_PRM)
    prm[P_BFLOOR], prm[P_DAMP], prm[P_CREEP] = model.b_floor, model.damping, float(bool(model.creep))
    prm[P_ESTAR], prm[P_G], prm[P_MU] = mat.E_star, mat.G, mat.mu
    prm[P_VARIABLE] = float(not model.rail.is_constant)
    chunks = wheel_chunks(wheel_arrays)
    work = (np.zeros(n_grid), np.zeros((CURVE_ROWS, wheel_arrays[0].size)), np.zeros((MAX_PATCHES, N_REGION)),
            np.zeros((2, chunks[1].size + 1)))
    return arena((prm, wheel_arrays, track, hertz, kal, wheel_tab, rail_k, work, chunks))


@numba.njit(cache=True, error_model="numpy")
def _patch(reg, pose, sec, prm, hertz, kal, wheel_tab, rail_k, o):  # pragma: no cover - compiled
    """Hertz patch of one region into row o; False if it carries no force."""
    delta_v = reg[R_PEN]
    if not delta_v > 0.0:
        return False
    u_r, u_w, z_r, gamma = reg[R_U], reg[R_UW], reg[R_Z], reg[R_ANGLE]
    cg, sg = math.cos(gamma), math.sin(gamma)
    if prm[P_VARIABLE] > 0.0:
        k_r = spline_point(sec, u_r)[2]
    else:
        k_r = table_lookup(rail_k[0], rail_k[1], rail_k[2], 0, u_r)
    R = table_lookup(wheel_tab[0], wheel_tab[1], wheel_tab[2], 0, u_w)
    k_w = table_lookup(wheel_tab[0], wheel_tab[1], wheel_tab[2], 1, u_w)
    Ac = cg / (2.0 * R)
    Bc = max(0.5 * (k_w - k_r), prm[P_BFLOOR])
    ly, lm, ln_, lr = hertz
    m, n, r = hertz_mnr_tabulated(Ac, Bc, ly, lm, ln_, lr)
    delta = delta_v * cg
    E_star = prm[P_ESTAR]
    K_H = (4.0 * E_star / 3.0) / math.sqrt(Ac + Bc) / r ** 1.5
    # kinematics of the wheel material at the contact point (the model's simplified small-angle forms)
    V, Om = pose[SPEED], pose[SPIN]
    du, dz = u_r - pose[LATERAL], z_r - pose[VERTICAL]
    cy, sy = math.cos(pose[YAW]), math.sin(pose[YAW])
    v_x = V - Om * R * cy
    v_u = pose[LATERAL_RATE] - Om * R * sy - pose[ROLL_RATE] * dz
    v_z = pose[VERTICAL_RATE] + pose[ROLL_RATE] * du
    delta_rate = v_u * sg - v_z * cg
    Nf = K_H * delta ** 1.5 + prm[P_DAMP] * delta_rate
    if not Nf > 0.0:
        return False
    Q = 3.0 * Nf / (4.0 * E_star * (Ac + Bc))
    q3 = Q ** (1.0 / 3.0)
    if Ac <= Bc:
        a, b = m * q3, n * q3
    else:
        a, b = n * q3, m * q3
    area = math.pi * a * b
    xi = v_x / V
    eta = (v_u * cg + v_z * sg) / V
    phi = (pose[YAW_RATE] * cg - Om * sg) / V
    Fx = 0.0
    Fy = 0.0
    Mz = 0.0
    if prm[P_CREEP] > 0.0:
        x = math.log(a / b)
        k0, k1, kr = kal
        C11 = table_lookup(k0, k1, kr, 0, x)
        C22 = table_lookup(k0, k1, kr, 1, x)
        C23 = table_lookup(k0, k1, kr, 2, x)
        C33 = table_lookup(k0, k1, kr, 3, x)
        Gab = prm[P_G] * a * b
        sab = math.sqrt(a * b)
        Fx = -Gab * C11 * xi
        Fy = -Gab * (C22 * eta + sab * C23 * phi)
        Mz = Gab * sab * (C23 * eta - sab * C33 * phi)
        F = math.hypot(Fx, Fy)
        muN = prm[P_MU] * Nf
        if F > 0.0:
            beta = F / muN if muN > 0.0 else math.inf
            Fs = muN * (beta - beta * beta / 3.0 + beta ** 3 / 27.0) if beta <= 3.0 else muN
            e = Fs / F
            Fx *= e
            Fy *= e
            Mz *= e
    o[Y_WHEEL] = u_w
    o[Y_RAIL] = u_r
    o[Z_RAIL] = z_r
    o[DX] = reg[R_DX]
    o[ANGLE] = gamma
    o[PEN] = delta
    o[PEN_RATE] = delta_rate
    o[AREA] = area
    o[N] = Nf
    o[XI] = xi
    o[ETA] = eta
    o[PHI] = phi
    o[FX] = Fx
    o[FY] = Fy
    o[MZ] = Mz
    o[A] = a
    o[B] = b
    o[PMAX] = 1.5 * Nf / area
    return True


@numba.njit(cache=True, inline="always")
def unpack(data):  # pragma: no cover - compiled
    """The tuple of :func:`pack` from the kernel's arena ``data`` (:mod:`contact_models.arena`)."""
    F, I, H, prm, wheel, track, k = online_view(data)
    hertz, k = hertz_table_view(F, H, k)
    kal, k = table_view(F, H, k)
    wheel_tab, k = table_view(F, H, k)
    rail_k, k = table_view(F, H, k)
    work = (f1(F, H, k), f2(F, H, k + 1), f2(F, H, k + 2), f2(F, H, k + 3))
    chunks, _ = chunks_view(F, I, H, k + 4)
    return prm, wheel, track, hertz, kal, wheel_tab, rail_k, work, chunks


@numba.njit(cache=True, error_model="numpy")
def hertz_simple_kernel(pose, data, out):  # pragma: no cover - compiled
    """n = kernel(pose, data, out): hertz-simple for one wheel (contract of :mod:`contact_models.kernel`)."""
    prm, wheel, track, hertz, kal, wheel_tab, rail_k, work, chunks = unpack(data)
    g, curve, regs, bound = work
    sec, _, _, _, nr = detect_window(pose, wheel, chunks, track, g, curve, regs, bound)
    if nr < 0:
        return ERR_REGIONS
    k = 0
    for r in range(nr):
        if k >= out.shape[0]:
            return ERR_PATCHES
        if _patch(regs[r], pose, sec, prm, hertz, kal, wheel_tab, rail_k, out[k]):
            k += 1
    return k
