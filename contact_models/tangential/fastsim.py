"""FASTSIM (Kalker 1982) on elliptic and strip-wise arbitrary patches (its strip closed form:
:mod:`contact_models.tangential.strip_closed_form`).

Simplified (Winkler) theory: the tangential surface displacement is proportional to
the local traction, ``u_i = L_i p_i``. In steady rolling, material points enter the
patch at the leading edge with zero traction and travel towards the trailing edge
while the rigid slip ``w = (xi - phi y, eta + phi x)`` loads them; where
``|p| > mu p_n`` (the traction bound) they slip with the traction scaled back onto
the bound, parallel to itself (Kalker 1982, VSD 11:1-13; the same update as CONTACT
``modif_fastsim``).

Conventions
-----------
* ``x`` rolling direction, the leading edge is at the **largest** x of each strip
  (material flows towards -x); ``y`` lateral; spin ``phi`` [1/m] about +z.
* Creepages ``xi, eta`` [-] and ``phi`` [1/m] are those of the body the forces act on
  relative to the other body, and the forces oppose them (Kalker's convention):
  at small creepage ``Fx = -G a b C11 xi`` (see :mod:`contact_models.tangential.kalker`).
* Forces [N], moment ``Mz = sum (x p_y - y p_x) dA`` [N m] about the patch origin.

Discretisation
--------------
Each strip of width ``dy`` is cut into ``nx`` equal elements between its leading and
trailing edge; tractions live at the element centres (Kalker's layout). Going from
one centre to the next (a half step from the leading edge, where p = 0, to the first
centre) over a length ``ds`` adds ``-ds (xi/L1 - phi y/L3)`` to p_x and
``-ds (eta/L2 + phi x_m/L3)`` to p_y, ``x_m`` the midpoint of the step (so the adhesion
traction is exact at the centres), then applies the bound at the centre. Both spin
terms use L3, as Kalker's FASTSIM and CONTACT (``M=3``: the spin rigid slip is
scaled by L1/L3 and L2/L3) do. Forces are midpoint sums along x (exact for full
adhesion without spin) and across the strips.

Flexibilities (``flexibility=``)
  * ``"three"``  ``L1 = 8a/(3 C11 G)``, ``L2 = 8a/(3 C22 G)``, ``L3 = pi a sqrt(a/b)/(4 C23 G)``
    (Kalker; exact linear theory for Fx, Fy at vanishing creepage; the default),
  * ``"single"`` Kalker's weighted ``L = (|xi| L1 + |eta| L2 + sqrt(ab)|phi| L3) / sqrt(xi^2+eta^2+ab phi^2)``,
  * ``"blended"`` Vollebregt & Voltr (2023) as coded in CONTACT ``simpflex``: each
    ``L_i`` moves towards ``L_crss`` with weight ``min(1, f/3)``; ``f`` is evaluated in
    CONTACT's units (phi in rad/mm), as CONTACT does.

Traction bound (``bound=``): ``"parabolic"`` (original FASTSIM,
``p_n = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)``) or ``"elliptic"`` (Hertz,
``p_n = 3N/(2 pi a b) sqrt(...)``, the option CONTACT advises).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from contact_models.tangential.kalker import kalker_coefficients
from contact_models.types import Material

__all__ = [
    "FastsimResult",
    "fastsim_ellipse",
    "fastsim_strips",
    "fastsim_strips_numpy",
    "kalker_flexibilities",
    "ellipse_strips",
    "fastsim_strip",
    "fastsim_batch",
    "FB_ROWS", "FB_XLE", "FB_H", "FB_G0", "FB_WX", "FB_WY", "FB_SP", "FB_SX", "FB_SY", "FB_SXY", "FB_ADH",
    "semi_ellipse_midpoint_sum",
    "bound_shape",
    "tabulated_flexibilities",
]

_BOUNDS = {"elliptic": 0, "parabolic": 1}


@dataclass(frozen=True, eq=False)
class FastsimResult:
    """Result of a FASTSIM evaluation.

    Attributes
    ----------
    Fx, Fy : float
        Tangential force on the body [N] (Kalker's convention, opposing the creepage).
    Mz : float
        Spin moment about the patch origin [N m].
    adhesion_fraction : float
        Area fraction of the patch in adhesion [-].
    slip : ndarray of bool, shape (ny, nx)
        True where element (strip j, element i counted from the leading edge) slips.
    y : ndarray, shape (ny,)
        Strip centres [m].
    x : ndarray (ny, nx) or None
        x of each element centre [m] (``return_field=True``).
    px, py : ndarray (ny, nx) or None
        Tractions at those centres [Pa] (``return_field=True``).
    flexibility : tuple of float or ndarray
        (L1, L2, L3) used [m/Pa].
    """

    Fx: float
    Fy: float
    Mz: float
    adhesion_fraction: float
    slip: np.ndarray
    y: np.ndarray
    x: np.ndarray | None = None
    px: np.ndarray | None = None
    py: np.ndarray | None = None
    flexibility: tuple = ()


# --------------------------------------------------------------------------------------------
# Flexibilities


def kalker_flexibilities(a, b, material: Material, xi=0.0, eta=0.0, phi=0.0, *, N=None, mu=None,
                         flexibility: str = "three"):
    """FASTSIM flexibilities (L1, L2, L3) for an ellipse with semi-axes a (rolling), b [m].

    Parameters
    ----------
    a, b : float
        Semi-axes [m].
    material : Material
        Uses ``G`` [Pa] and ``nu``.
    xi, eta, phi : float
        Creepages [-, -, 1/m]; needed by ``"single"`` and ``"blended"``.
    N, mu : float, optional
        Normal force [N] and friction coefficient, needed by ``"blended"``.
    flexibility : {"three", "single", "blended"}

    Returns
    -------
    L1, L2, L3 : float
        Flexibilities [m/Pa] (displacement per traction); the spin term of the
        update is ``phi x / L3``.
    """
    G = material.G
    c11, c22, c23, _ = kalker_coefficients(a / b, material.nu)
    L1 = 8.0 * a / (3.0 * c11 * G)
    L2 = 8.0 * a / (3.0 * c22 * G)
    L3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * G)
    if flexibility == "three":
        return L1, L2, L3
    if flexibility == "single":
        c = math.sqrt(a * b)
        den = math.sqrt(xi**2 + eta**2 + c**2 * phi**2)
        if den == 0.0:
            return L1, L2, L3
        L = (abs(xi) * L1 + abs(eta) * L2 + c * abs(phi) * L3) / den
        return L, L, L
    if flexibility == "blended":
        if N is None or mu is None:
            raise ValueError("flexibility='blended' needs the normal force N [N] and mu")
        c = math.sqrt(a * b)
        ch_xi = mu * N / (c**2 * G * c11)
        ch_eta = mu * N / (c**2 * G * c22)
        ch_phi = mu * N / (c**3 * G * c23)  # [1/m]
        # CONTACT (simpflex) forms f in its own units, with phi and ch_phi in rad/mm
        f_crp = math.sqrt((xi**2 + eta**2 + (phi * 1e-3) ** 2)
                          / (ch_xi**2 + ch_eta**2 + (ch_phi * 1e-3) ** 2))
        w = min(1.0, max(0.0, f_crp / 3.0))
        sp = phi * (math.pi * a**2 / 4.0) / (8.0 * a / 3.0)  # phi f4/f3 [-]
        num = xi**2 + eta**2 + sp**2
        if num == 0.0 or w == 0.0:
            return L1, L2, L3
        L_crss = num / (xi**2 / L1 + eta**2 / L2 + sp**2 / L3)
        return ((1 - w) * L1 + w * L_crss, (1 - w) * L2 + w * L_crss, (1 - w) * L3 + w * L_crss)
    raise ValueError(f"flexibility must be 'three', 'single' or 'blended', got {flexibility!r}")


# --------------------------------------------------------------------------------------------
# Strip kernels (the same algorithm twice: Numba for speed, NumPy as the readable reference)


@numba.njit(cache=True)
def tabulated_flexibilities(a, b, G, kal):  # pragma: no cover - compiled
    """FASTSIM flexibilities L1, L2, L3 [m/Pa] of an a x b ellipse (a rolling, b lateral semi-axis [m]).

    Kalker's C11, C22, C23 are read linearly in ln(a/b) from ``kal``, the packed
    :func:`contact_models.tangential.kalker.kalker_table` (``UniformTable.packed``, clamped at both
    ends); for use inside other Numba kernels.
    """
    x0, inv_dx, rows = kal
    t = (math.log(a / b) - x0) / (1.0 / inv_dx)
    nk = rows.shape[1]
    t = min(max(t, 0.0), nk - 1.000001)   # beyond the table: its end values (within its last interval)
    j = int(t)
    w = t - j
    C11 = rows[0, j] + w * (rows[0, j + 1] - rows[0, j])
    C22 = rows[1, j] + w * (rows[1, j + 1] - rows[1, j])
    C23 = rows[2, j] + w * (rows[2, j + 1] - rows[2, j])
    return (8.0 * a / (3.0 * C11 * G), 8.0 * a / (3.0 * C22 * G),
            math.pi * a * math.sqrt(a / b) / (4.0 * C23 * G))


@numba.njit(cache=True)
def semi_ellipse_midpoint_sum(nx):  # pragma: no cover - compiled
    """Sum over the ``nx`` element centres of a strip of the unit semi-ellipse sqrt(1 - s^2) (s from -1 to 1).

    ``g0 sum dx`` is then the discrete pressure of a strip whose bound amplitude is g0 (FASTSIM's
    elements): pipelines scale g0 by it so that the element pressures carry the strip force exactly.
    """
    acc = 0.0
    for i in range(1, nx + 1):
        s = 1.0 - (i - 0.5) * 2.0 / nx
        acc += math.sqrt(max(1.0 - s * s, 0.0))
    return acc


@numba.njit(cache=True)
def bound_shape(nx, parabolic, shape):  # pragma: no cover - compiled
    """The traction bound's shape at the ``nx`` element centres of a strip (``1 - s^2`` or ``sqrt(1 - s^2)``)
    into ``shape[:nx]``: the same for every strip, so a kernel computes it once per call for
    :func:`fastsim_strip`."""
    for i in range(1, nx + 1):
        s = 1.0 - (i - 0.5) * 2.0 / nx
        r = max(1.0 - s * s, 0.0)
        shape[i - 1] = r if parabolic else math.sqrt(r)


@numba.njit(cache=True)
def fastsim_strip(x_le, h, g0, wx, wy, sp, nx, parabolic, slip, px_f, py_f, x_f,
                  want_field, shape=None):  # pragma: no cover - compiled
    """Kalker's FASTSIM march along one strip: the one compiled implementation (every pipeline calls it).

    The strip spans ``[x_le - 2h, x_le]`` (leading edge at the largest x); ``nx`` elements, tractions at
    their centres (module docstring). Rigid slip over flexibility: ``wx`` [Pa/m] along x (constant),
    ``wy + sp x`` [Pa/m] along y (``sp = phi/L3``, x absolute); traction bound ``g0 (1 - s^2)``
    (``parabolic``) or ``g0 sqrt(1 - s^2)``, ``s = (x - x_mid)/h``. ``slip`` (bool), ``px_f``, ``py_f``,
    ``x_f`` receive per-element values when ``want_field`` (else they may be empty). ``shape``: the bound's
    shape at the element centres from :func:`bound_shape` (computed here when None).

    Returns
    -------
    sx, sy, sxy : float
        Integrals along the strip of p_x, p_y and x p_y [N/m, N/m, N] (multiply by the strip width).
    n_adh : int
        Number of adhering elements.
    """
    dx = 2.0 * h / nx
    xc = x_le - h
    px = 0.0
    py = 0.0
    spx = 0.0
    spy = 0.0
    sxpy = 0.0
    n_adh = 0
    for i in range(1, nx + 1):
        xe = x_le - (i - 0.5) * dx          # element centre
        if i == 1:
            ds = 0.5 * dx                   # leading edge -> first centre
            xm = x_le - 0.25 * dx
        else:
            ds = dx
            xm = x_le - (i - 1.0) * dx      # midway between two centres
        qx = px - ds * wx
        qy = py - ds * (wy + sp * xm)
        if shape is None:
            s = (xe - xc) / h
            r = 1.0 - s * s
            if r < 0.0:
                r = 0.0
            g = g0 * r if parabolic else g0 * math.sqrt(r)
        else:
            g = g0 * shape[i - 1]
        t2 = qx * qx + qy * qy
        sl = t2 > g * g
        if sl:
            f = g / math.sqrt(t2)
            qx *= f
            qy *= f
        else:
            n_adh += 1
        if want_field:
            slip[i - 1] = sl
            px_f[i - 1] = qx
            py_f[i - 1] = qy
            x_f[i - 1] = xe
        spx += qx * dx
        spy += qy * dx
        sxpy += xe * qy * dx
        px = qx
        py = qy
    return spx, spy, sxpy, n_adh


#: Rows of the work array of :func:`fastsim_batch`: inputs (leading edge, half-length, bound amplitude, the
#: rigid slips wx, wy and the spin slope sp of :func:`fastsim_strip`), then its own state and the results.
(FB_XLE, FB_H, FB_G0, FB_WX, FB_WY, FB_SP, FB_DX, FB_PX, FB_PY, FB_SX, FB_SY, FB_SXY, FB_ADH) = range(13)
FB_ROWS = 13


@numba.njit(cache=True, error_model="numpy")
def fastsim_batch(fb, n, nx, shape):  # pragma: no cover - compiled
    """:func:`fastsim_strip` (with ``shape``) on the n strips ``fb[:, :n]`` at once: the kernels' hot path.

    ``fb`` is a ``(FB_ROWS, >= n)`` array: per strip the inputs ``fb[FB_XLE]`` ... ``fb[FB_SP]`` (the
    arguments ``x_le, h, g0, wx, wy, sp`` of :func:`fastsim_strip`, every h > 0); on return
    ``fb[FB_SX], fb[FB_SY], fb[FB_SXY]`` hold its three integrals and ``fb[FB_ADH]`` its number of adhering
    elements. ``shape``: :func:`bound_shape` of the nx elements.

    The same floating-point operations as :func:`fastsim_strip`, strip by strip (bit-identical results), but
    the march runs element by element over all strips, and the slip test is a select instead of a branch:
    the inner loop over strips has no data-dependent branch, so it vectorises (the branch of the strip-wise
    march mispredicts on the strips that alternate between adhesion and slip).
    """
    dxa, px, py = fb[FB_DX], fb[FB_PX], fb[FB_PY]
    xle, g0a, wxa, wya, spa = fb[FB_XLE], fb[FB_G0], fb[FB_WX], fb[FB_WY], fb[FB_SP]
    spx, spy, sxpy, nad = fb[FB_SX], fb[FB_SY], fb[FB_SXY], fb[FB_ADH]
    ha = fb[FB_H]
    for j in range(n):
        dxa[j] = 2.0 * ha[j] / nx
        px[j] = 0.0
        py[j] = 0.0
        spx[j] = 0.0
        spy[j] = 0.0
        sxpy[j] = 0.0
        nad[j] = 0.0
    for i in range(1, nx + 1):
        sh = shape[i - 1]
        c1 = i - 0.5
        first = i == 1
        c2 = i - 1.0
        for j in range(n):
            dx = dxa[j]
            xe = xle[j] - c1 * dx           # element centre
            if first:
                ds = 0.5 * dx               # leading edge -> first centre
                xm = xle[j] - 0.25 * dx
            else:
                ds = dx
                xm = xle[j] - c2 * dx       # midway between two centres
            qx = px[j] - ds * wxa[j]
            qy = py[j] - ds * (wya[j] + spa[j] * xm)
            g = g0a[j] * sh
            t2 = qx * qx + qy * qy
            sl = t2 > g * g
            f = g / math.sqrt(t2)
            f = f if sl else 1.0
            qx *= f
            qy *= f
            nad[j] += 0.0 if sl else 1.0
            spx[j] += qx * dx
            spy[j] += qy * dx
            sxpy[j] += xe * qy * dx
            px[j] = qx
            py[j] = qy


@numba.njit(cache=True)
def _fastsim_kernel(y, dy, x_le, h, pmax, xi, eta, phi, L1, L2, L3, mu, nx, parabolic,
                    slip, px_f, py_f, x_f, want_field):  # pragma: no cover - compiled
    ny = y.shape[0]
    Fx = 0.0
    Fy = 0.0
    Mz = 0.0
    a_adh = 0.0
    a_tot = 0.0
    for j in range(ny):
        hj = h[j]
        if hj <= 0.0:
            for i in range(nx):
                slip[j, i] = False
            continue
        wx = xi[j] / L1[j] - phi[j] * y[j] / L3[j]
        spx, spy, sxpy, n_adh = fastsim_strip(x_le[j], hj, mu[j] * pmax[j], wx, eta[j] / L2[j], phi[j] / L3[j],
                                              nx, parabolic, slip[j], px_f[j], py_f[j], x_f[j], True)
        Fx += spx * dy[j]
        Fy += spy * dy[j]
        Mz += (sxpy - y[j] * spx) * dy[j]
        a_adh += n_adh * (2.0 * hj / nx) * dy[j]
        a_tot += 2.0 * hj * dy[j]
    return Fx, Fy, Mz, a_adh, a_tot


def _strip_arrays(y, dy, x_le, half_length, p_max, xi, eta, phi, L, mu):
    y = np.ascontiguousarray(np.atleast_1d(np.asarray(y, dtype=np.float64)))
    n = y.shape[0]

    def col(v):
        if isinstance(v, np.ndarray) and v.dtype == np.float64 and v.shape == (n,) and v.flags.c_contiguous:
            return v
        if np.ndim(v) == 0:
            return np.full(n, float(v))
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)))

    L1, L2, L3 = L
    arrs = [y] + [col(v) for v in (dy, x_le, half_length, p_max, xi, eta, phi, L1, L2, L3, mu)]
    if n and min(arrs[1].min(), arrs[3].min(), arrs[4].min()) < 0:
        raise ValueError("fastsim_strips: dy, half_length and p_max must be >= 0")
    if n and not (min(arrs[8].min(), arrs[9].min(), arrs[10].min()) > 0):
        raise ValueError("fastsim_strips: flexibilities L1, L2, L3 must be > 0 [m/Pa]")
    return arrs


def _bound_code(bound):
    try:
        return _BOUNDS[bound]
    except KeyError:
        raise ValueError(f"bound must be 'elliptic' or 'parabolic', got {bound!r}") from None


def fastsim_strips(y, dy, x_le, half_length, p_max, xi, eta, phi, L, mu, *, nx: int = 40,
                   bound: str = "elliptic", return_field: bool = False) -> FastsimResult:
    """FASTSIM on a strip-wise patch of arbitrary shape (Numba kernel).

    Every argument except ``y`` may be a scalar or a per-strip array of length ny.

    Parameters
    ----------
    y : array_like (ny,)
        Lateral strip centres [m] (also the lever arm of the spin term -phi y).
    dy : float or array_like
        Strip widths [m].
    x_le : float or array_like
        x of each strip's leading edge [m] (largest x; material moves towards -x).
    half_length : float or array_like
        Half of each strip's length [m]; the strip spans ``[x_le - 2 h, x_le]``. 0 = empty strip.
    p_max : float or array_like
        Amplitude of the traction-bound pressure along the strip [Pa]: the bound is
        ``mu p_max sqrt(1 - s^2)`` (elliptic) or ``mu p_max (1 - s^2)`` (parabolic) with
        ``s = (x - x_mid)/h``.
    xi, eta : float or array_like
        Longitudinal and lateral creepages [-] (local per strip if arrays).
    phi : float or array_like
        Spin creepage [1/m]; enters as ``-phi y / L3`` in x and ``+phi x / L3`` in y.
    L : tuple (L1, L2, L3)
        Flexibilities [m/Pa], scalars or per strip (see :func:`kalker_flexibilities`).
    mu : float or array_like
        Friction coefficient [-].
    nx : int
        Elements per strip.
    bound : {"elliptic", "parabolic"}
    return_field : bool
        Also return the element tractions and their x positions.

    Returns
    -------
    FastsimResult
    """
    arrs = _strip_arrays(y, dy, x_le, half_length, p_max, xi, eta, phi, L, mu)
    ny = arrs[0].shape[0]
    nx = int(nx)
    if nx < 1:
        raise ValueError("nx must be >= 1")
    slip = np.zeros((ny, nx), dtype=np.bool_)
    px_f, py_f, x_f = np.zeros((ny, nx)), np.zeros((ny, nx)), np.zeros((ny, nx))
    Fx, Fy, Mz, a_adh, a_tot = _fastsim_kernel(*arrs, nx, _bound_code(bound) == 1, slip, px_f, py_f, x_f, True)
    frac = a_adh / a_tot if a_tot > 0 else 1.0
    return FastsimResult(Fx=float(Fx), Fy=float(Fy), Mz=float(Mz), adhesion_fraction=float(frac), slip=slip,
                         y=arrs[0], x=x_f if return_field else None, px=px_f if return_field else None,
                         py=py_f if return_field else None, flexibility=(arrs[8], arrs[9], arrs[10]))


def fastsim_strips_numpy(y, dy, x_le, half_length, p_max, xi, eta, phi, L, mu, *, nx: int = 40,
                         bound: str = "elliptic", return_field: bool = False) -> FastsimResult:
    """Plain NumPy version of :func:`fastsim_strips` (same algorithm, vectorised over strips).

    Kept as the readable reference the Numba kernel is tested against; same arguments.
    """
    y, dy, x_le, h, pmax, xi, eta, phi, L1, L2, L3, mu = _strip_arrays(
        y, dy, x_le, half_length, p_max, xi, eta, phi, L, mu)
    parabolic = _bound_code(bound) == 1
    ny = y.shape[0]
    nx = int(nx)
    live = h > 0
    hs = np.where(live, h, 1.0)
    dx = 2.0 * hs / nx
    wx = xi / L1 - phi * y / L3
    wy = eta / L2
    sp = phi / L3
    g0 = mu * pmax
    xc = x_le - hs
    px = np.zeros(ny)
    py = np.zeros(ny)
    spx = np.zeros(ny)
    spy = np.zeros(ny)
    sxpy = np.zeros(ny)
    n_adh = np.zeros(ny)
    slip = np.zeros((ny, nx), dtype=bool)
    fields = [np.zeros((ny, nx)) for _ in range(3)] if return_field else None
    for i in range(1, nx + 1):
        xe = x_le - (i - 0.5) * dx
        if i == 1:
            ds = 0.5 * dx
            xm = x_le - 0.25 * dx
        else:
            ds = dx
            xm = x_le - (i - 1.0) * dx
        qx = px - ds * wx
        qy = py - ds * (wy + sp * xm)
        s = (xe - xc) / hs
        r = np.maximum(1.0 - s * s, 0.0)
        g = g0 * r if parabolic else g0 * np.sqrt(r)
        t = np.sqrt(qx * qx + qy * qy)
        sl = t > g
        f = np.where(sl & (t > 0), g / np.where(t > 0, t, 1.0), 1.0)
        qx = qx * f
        qy = qy * f
        n_adh += ~sl
        slip[:, i - 1] = sl & live
        spx += qx * dx
        spy += qy * dx
        sxpy += xe * qy * dx
        if return_field:
            fields[0][:, i - 1] = np.where(live, qx, 0.0)
            fields[1][:, i - 1] = np.where(live, qy, 0.0)
            fields[2][:, i - 1] = np.where(live, xe, 0.0)
        px, py = qx, qy
    w = np.where(live, dy, 0.0)
    Fx = float(np.sum(spx * w))
    Fy = float(np.sum(spy * w))
    Mz = float(np.sum((sxpy - y * spx) * w))
    a_tot = float(np.sum(2.0 * h * w))
    a_adh = float(np.sum(n_adh * dx * w))
    frac = a_adh / a_tot if a_tot > 0 else 1.0
    return FastsimResult(Fx=Fx, Fy=Fy, Mz=Mz, adhesion_fraction=frac, slip=slip, y=y,
                         x=fields[2] if return_field else None, px=fields[0] if return_field else None,
                         py=fields[1] if return_field else None, flexibility=(L1, L2, L3))


# --------------------------------------------------------------------------------------------
# Elliptic patch


def ellipse_strips(a, b, N, ny: int, bound: str = "parabolic"):
    """Strip description of a Hertz ellipse: (y, dy, x_le, half_length, p_max).

    ``ny`` strips of equal width ``2b/ny`` centred at ``y_j``; half-length
    ``a sqrt(1 - y_j^2/b^2)``, leading edge at ``+half_length``; ``p_max`` the strip
    amplitude of the chosen bound: ``3N/(2 pi a b) sqrt(1 - y^2/b^2)`` (elliptic) or
    ``2N/(pi a b) (1 - y^2/b^2)`` (parabolic). Units m, m, m, m, Pa.
    """
    ny = int(ny)
    dy = 2.0 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy
    q = np.maximum(1.0 - (y / b) ** 2, 0.0)
    h = a * np.sqrt(q)
    if _bound_code(bound) == 1:
        pmax = 2.0 * N / (math.pi * a * b) * q
    else:
        pmax = 1.5 * N / (math.pi * a * b) * np.sqrt(q)
    return y, np.full(ny, dy), h.copy(), h, pmax


def fastsim_ellipse(a, b, N, xi, eta, phi, material: Material, *, mu=None, nx: int = 40, ny: int = 40,
                    bound: str = "parabolic", flexibility: str = "three", return_field: bool = False,
                    backend: str = "numba") -> FastsimResult:
    """FASTSIM on a Hertz ellipse.

    Parameters
    ----------
    a, b : float
        Semi-axes [m], a along the rolling direction.
    N : float
        Normal force [N] (>= 0).
    xi, eta : float
        Longitudinal and lateral creepage [-].
    phi : float
        Spin creepage [1/m].
    material : Material
        G, nu for the flexibilities; ``mu`` defaults to ``material.mu``.
    mu : float, optional
        Friction coefficient [-].
    nx, ny : int
        Elements per strip and number of strips.
    bound : {"parabolic", "elliptic"}
        Traction bound (parabolic = Kalker's original FASTSIM).
    flexibility : {"three", "single", "blended"}
        See :func:`kalker_flexibilities`.
    return_field : bool
        Also return the element tractions.
    backend : {"numba", "numpy"}

    Returns
    -------
    FastsimResult
        Forces on the body, ``Fx -> -G a b C11 xi`` at small creepage and
        ``|F| -> mu N`` at large creepage.
    """
    mu = material.mu if mu is None else mu
    if N <= 0 or a <= 0 or b <= 0:
        return FastsimResult(0.0, 0.0, 0.0, 1.0, np.zeros((int(ny), int(nx)), dtype=bool), np.zeros(int(ny)))
    L = kalker_flexibilities(a, b, material, xi, eta, phi, N=N, mu=mu, flexibility=flexibility)
    y, dy, x_le, h, pmax = ellipse_strips(a, b, N, ny, bound)
    fn = fastsim_strips if backend == "numba" else fastsim_strips_numpy
    return fn(y, dy, x_le, h, pmax, xi, eta, phi, L, mu, nx=nx, bound=bound, return_field=return_field)
