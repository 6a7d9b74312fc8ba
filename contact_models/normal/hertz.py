"""Hertz point contact: coefficients m, n, r, semi-axes, approach, pressure and stiffness.

Geometry (Kalker 1990; CONTACT ``m_hertz.f90``): near the initial contact point the
undeformed distance between the surfaces is ``h(x, y) = A x^2 + B y^2 - delta`` with
``x`` the rolling direction and ``y`` the lateral direction; ``A`` and ``B`` [1/m] are
the curvature sums ``A = (1/R1x + 1/R2x)/2``, ``B = (1/R1y + 1/R2y)/2`` with every
radius **positive when convex, negative when concave**. Hertz needs ``A > 0`` and
``B > 0``.

With ``Q = 3 N / (4 E* (A + B))`` (E* of :attr:`Material.E_star`) the semi-axis along
the direction of the smaller curvature sum (the major axis) is ``m Q^(1/3)``, the
other ``n Q^(1/3)``; the approach is ``delta = r [(3N/(4E*))^2 (A+B)]^(1/3)`` and the
maximum pressure ``p0 = 3N / (2 pi a b)``. With ``g = n/m <= 1``, ``e^2 = 1 - g^2``
and the complete elliptic integrals ``K(e), E(e)``::

    min(A,B)/max(A,B) = (K - E) / (E/g^2 - K)
    m = (2E / (pi g^2))^(1/3),  n = (2 E g / pi)^(1/3),  r = 2K / (pi m)

(scipy's ``ellipk``/``ellipe`` take the *parameter* ``e^2``, not the modulus ``e``.)

The normal stiffness of eq. (7) of the benchmark paper, ``N = K delta^1.5``, follows by
eliminating ``N``: ``K = (4 E*/3) (A+B)^(-1/2) r^(-3/2)``. (The paper prints
``(2/3) r^(2/3) E/(1-nu^2) / sqrt(A+B)``; ``E/(1-nu^2) = 2E*`` so the prefactor is the
same, and the exponent of r must be -3/2 for consistency with the Hertz approach;
the two differ by < 2 % for r > 0.99, i.e. for typical tread contact.)

All functions take SI units (m, N, Pa) and return SI units.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numba
from scipy.special import ellipe, ellipk

from contact_models.types import Material, PoseError
from contact_models.arena import f1
from contact_models.uniform_table import bracket

__all__ = [
    "HertzSolution",
    "hertz_coefficients",
    "hertz_coefficients_fast",
    "hertz_table",
    "hertz_table_view",
    "hertz_mnr_tabulated",
    "hertz_shape_ratio",
    "hertz_contact",
    "hertz_from_approach",
    "hertz_stiffness",
    "hertz_angle",
    "curvature_sums",
    "wheel_rail_curvatures",
]

_LN_G_MIN = math.log(1e-9)  # smallest semi-axis ratio b_min/a_maj the solver brackets


def _ratio_of_g(g):
    """Curvature ratio min(A,B)/max(A,B) for a semi-axis ratio g = b_min/a_maj in (0, 1].

    Near g = 1 (e^2 < 1e-4) the difference K - E cancels; there the series
    ``(1 + 3m/8 + 15m^2/64) / (1 + 9m/8 + 75m^2/64)`` (m = e^2, error O(m^3)) is used.
    """
    g = np.asarray(g, dtype=float)
    e2 = 1.0 - g * g
    K = ellipk(e2)
    E = ellipe(e2)
    with np.errstate(invalid="ignore", divide="ignore"):
        y = (K - E) / (E / (g * g) - K)
    ys = (1.0 + 3.0 * e2 / 8.0 + 15.0 * e2**2 / 64.0) / (1.0 + 9.0 * e2 / 8.0 + 75.0 * e2**2 / 64.0)
    return np.where(e2 < 1e-4, ys, y)


def _bisect_ln_g(y):
    """Plain bisection on ln g in [ln 1e-9, 0] (used beyond the bracket table, a/b > 1e6)."""
    lo = np.full(y.shape, _LN_G_MIN)
    hi = np.zeros(y.shape)
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        too_round = _ratio_of_g(np.exp(mid)) > y
        hi = np.where(too_round, mid, hi)
        lo = np.where(too_round, lo, mid)
    return 0.5 * (lo + hi)


def hertz_shape_ratio(A, B):
    """Semi-axis ratio g = b_min / a_maj in (0, 1] of the Hertz ellipse (exact).

    Parameters
    ----------
    A, B : float or array_like
        Curvature sums [1/m], both > 0. Only their ratio matters.

    Returns
    -------
    g : float or ndarray
        Minor over major semi-axis [-]; the major axis lies along the direction of
        the smaller curvature sum.

    Notes
    -----
    Solved on ln g (the curvature ratio is monotone in g): a bracket from a table of
    exact nodes, then Illinois false position to |ln ratio error| < 1e-14 (machine
    precision in practice), vectorised.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if np.any(~(A > 0)) or np.any(~(B > 0)):
        raise PoseError("Hertz contact needs positive curvature sums A, B [1/m] "
                        f"(convex surfaces), got A={A!r}, B={B!r}")
    y = np.minimum(A, B) / np.maximum(A, B)
    ly_tab, lg_tab = _bracket_table()
    ly = np.log(y)
    # bracket from the exact table (ln y increases with ln g), then Illinois false position
    i = np.clip(np.searchsorted(ly_tab, ly) - 1, 0, ly_tab.size - 2)
    lo, hi = lg_tab[i], lg_tab[i + 1]
    flo, fhi = ly_tab[i] - ly, ly_tab[i + 1] - ly
    side = np.zeros(y.shape)
    for _ in range(40):
        den = fhi - flo
        x = np.where(den != 0, hi - fhi * (hi - lo) / np.where(den != 0, den, 1.0), 0.5 * (lo + hi))
        x = np.where((x > lo) & (x < hi), x, 0.5 * (lo + hi))
        fx = np.log(_ratio_of_g(np.exp(x))) - ly
        right = fx * fhi < 0  # root between x and hi
        lo = np.where(right, x, lo)
        flo = np.where(right, fx, np.where(side > 0, 0.5 * flo, flo))
        hi = np.where(right, hi, x)
        fhi = np.where(right, fhi * np.where(side < 0, 0.5, 1.0), fx)
        side = np.where(right, -1.0, 1.0)
        done = np.abs(fx) < 1e-14  # converged: collapse the bracket onto x
        lo = np.where(done, x, lo)
        hi = np.where(done, x, hi)
        if np.all(np.abs(fx) < 1e-14) or np.all(hi - lo < 1e-15):
            break
    below = ly < ly_tab[0]  # a/b beyond 1e6: plain bisection on the wide bracket
    if np.any(below):
        x = np.where(below, _bisect_ln_g(np.where(below, y, 0.5)), x)
    g = np.exp(x)
    g = np.where(y >= 1.0, 1.0, g)
    return g if g.ndim else float(g)


@functools.lru_cache(maxsize=1)
def _bracket_table():
    """(ln ratio, ln g) at 2049 exact nodes, g = 1e-6 .. 1 (built once)."""
    lg = np.linspace(math.log(1e-6), 0.0, 2049)
    y = _ratio_of_g(np.exp(lg))
    y[-1] = 1.0
    return np.log(y), lg


def hertz_coefficients(A, B):
    """Hertz coefficients (m, n, r) for curvature sums A, B (exact, elliptic integrals).

    Parameters
    ----------
    A, B : float or array_like
        Curvature sums [1/m] in the rolling and lateral directions, both > 0.
        The coefficients depend on min(A,B)/max(A,B) only (symmetric in A, B).

    Returns
    -------
    m, n, r : float or ndarray
        Dimensionless. ``m`` multiplies Q^(1/3) for the **major** semi-axis (along the
        smaller curvature sum), ``n`` for the minor one, ``r`` the approach
        (see the module docstring). A circle gives m = n = r = 1.
    """
    g = np.asarray(hertz_shape_ratio(A, B), dtype=float)
    e2 = 1.0 - g * g
    K = ellipk(e2)
    E = ellipe(e2)
    m = np.cbrt(2.0 * E / (math.pi * g * g))
    n = np.cbrt(2.0 * E * g / math.pi)
    r = 2.0 * K / (math.pi * m)
    if m.ndim == 0:
        return float(m), float(n), float(r)
    return m, n, r


@functools.lru_cache(maxsize=1)
def _fast_table(n_points: int = 2049):
    """ln(ratio) grid and ln m, ln n, ln r on it (built once on first use)."""
    g = np.exp(np.linspace(math.log(1e-6), 0.0, n_points))
    y = _ratio_of_g(g)
    e2 = 1.0 - g * g
    K = ellipk(e2)
    E = ellipe(e2)
    m = np.cbrt(2.0 * E / (math.pi * g * g))
    n = np.cbrt(2.0 * E * g / math.pi)
    r = 2.0 * K / (math.pi * m)
    y[-1] = 1.0
    return np.log(y), np.log(m), np.log(n), np.log(r)


def hertz_table():
    """The interpolation table of :func:`hertz_coefficients_fast`: ``(ln ratio, ln m, ln n, ln r)``, four
    arrays of 2049 points (semi-axis ratios 1e-6..1), for :func:`hertz_mnr_tabulated` in compiled kernels."""
    return _fast_table()


@numba.njit(cache=True, inline="always")
def hertz_table_view(F, H, k):  # pragma: no cover - compiled
    """(the :func:`hertz_table` tuple packed in a kernel's arena from leaf k on, the next leaf)."""
    return (f1(F, H, k), f1(F, H, k + 1), f1(F, H, k + 2), f1(F, H, k + 3)), k + 4


@numba.njit(cache=True)
def hertz_mnr_tabulated(A, B, ly, lm, ln_, lr):  # pragma: no cover - compiled
    """(m, n, r) of :func:`hertz_coefficients_fast` for scalar curvature sums A, B > 0, inside Numba
    kernels (``ly, lm, ln_, lr`` = :func:`hertz_table`); the same interpolation (``interp_sorted`` of each
    column, the interval found once for the three)."""
    x = math.log(min(A, B) / max(A, B))
    n = ly.size
    if x <= ly[0]:
        return math.exp(lm[0]), math.exp(ln_[0]), math.exp(lr[0])
    if x >= ly[n - 1]:
        return math.exp(lm[n - 1]), math.exp(ln_[n - 1]), math.exp(lr[n - 1])
    k = bracket(ly, 0, n, x)
    dx = ly[k + 1] - ly[k]
    t = x - ly[k]
    return (math.exp(lm[k] + (lm[k + 1] - lm[k]) / dx * t), math.exp(ln_[k] + (ln_[k + 1] - ln_[k]) / dx * t),
            math.exp(lr[k] + (lr[k + 1] - lr[k]) / dx * t))


def hertz_coefficients_fast(A, B):
    """Hertz coefficients (m, n, r) from a cached interpolant (for dynamics loops).

    Same meaning and arguments as :func:`hertz_coefficients`. A table of ln m, ln n,
    ln r over ln(min(A,B)/max(A,B)) (2049 points, semi-axis ratios 1e-6..1) is built
    on the first call and linearly interpolated; relative error < 1e-5 over the
    table (tested), ratios below the table are clamped to its end (a/b > 1e6).
    No validation beyond ``A, B > 0`` being assumed.
    """
    ly, lm, ln_, lr = _fast_table()
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    x = np.log(np.minimum(A, B) / np.maximum(A, B))
    m = np.exp(np.interp(x, ly, lm))
    n = np.exp(np.interp(x, ly, ln_))
    r = np.exp(np.interp(x, ly, lr))
    if m.ndim == 0:
        return float(m), float(n), float(r)
    return m, n, r


def hertz_angle(A, B):
    """Hertz auxiliary angle theta [rad], cos(theta) = |B - A| / (A + B); pi/2 for a circle."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    th = np.arccos(np.abs(B - A) / (A + B))
    return th if th.ndim else float(th)


@dataclass(frozen=True)
class HertzSolution:
    """Solution of a Hertz point contact.

    Attributes
    ----------
    a : float
        Semi-axis in the rolling direction x [m].
    b : float
        Lateral semi-axis y [m].
    delta : float
        Approach (normal interpenetration of the undeformed surfaces) [m].
    p0 : float
        Maximum pressure [Pa]; ``p = p0 sqrt(1 - x^2/a^2 - y^2/b^2)``.
    N : float
        Normal force [N].
    A, B : float
        Curvature sums in x and y [1/m].
    m, n, r : float
        Hertz coefficients (m for the major, n for the minor semi-axis).
    """

    a: float
    b: float
    delta: float
    p0: float
    N: float
    A: float
    B: float
    m: float
    n: float
    r: float

    @property
    def area(self) -> float:
        """Contact area pi a b [m^2]."""
        return math.pi * self.a * self.b

    @property
    def a_over_b(self) -> float:
        """Ellipse shape a/b [-] (rolling over lateral)."""
        return self.a / self.b


def _solution(A, B, N, E_star, coeffs) -> HertzSolution:
    m, n, r = coeffs
    N = max(float(N), 0.0)
    q = (3.0 * N / (4.0 * E_star * (A + B))) ** (1.0 / 3.0)
    if A <= B:  # major axis along x (the smaller curvature sum)
        a, b = m * q, n * q
    else:
        a, b = n * q, m * q
    delta = r * ((3.0 * N / (4.0 * E_star)) ** 2 * (A + B)) ** (1.0 / 3.0)
    p0 = 3.0 * N / (2.0 * math.pi * a * b) if N > 0 else 0.0
    return HertzSolution(a=a, b=b, delta=delta, p0=p0, N=N, A=float(A), B=float(B), m=m, n=n, r=r)


def _check_curv(A, B):
    if not (A > 0 and B > 0 and math.isfinite(A) and math.isfinite(B)):
        raise PoseError(f"Hertz contact needs finite curvature sums A, B > 0 [1/m], got A={A!r}, B={B!r}")


def hertz_contact(A: float, B: float, N: float, material: Material, *, fast: bool = False) -> HertzSolution:
    """Hertz solution for a given normal force.

    Parameters
    ----------
    A, B : float
        Curvature sums in the rolling (x) and lateral (y) direction [1/m], > 0.
        ``A > B`` is allowed: the major axis is then lateral (b > a).
    N : float
        Normal force [N]; negative values are treated as 0 (no contact, zero axes).
    material : Material
        Uses ``material.E_star`` [Pa].
    fast : bool
        Use the interpolated coefficients (:func:`hertz_coefficients_fast`).

    Returns
    -------
    HertzSolution
    """
    A = float(A)
    B = float(B)
    _check_curv(A, B)
    coeffs = hertz_coefficients_fast(A, B) if fast else hertz_coefficients(A, B)
    return _solution(A, B, N, material.E_star, coeffs)


def hertz_stiffness(A, B, material: Material, *, fast: bool = False):
    """Hertz normal stiffness K [N/m^1.5] with N = K delta^1.5 (eq. 7 of the paper, corrected).

    ``K = (4 E*/3) (A + B)^(-1/2) r^(-3/2)``; a sphere of radius R on a plane
    (A = B = 1/(2R)) gives Johnson's ``(4/3) E* sqrt(R)``.

    Parameters
    ----------
    A, B : float or array_like
        Curvature sums [1/m], > 0.
    material : Material
        Uses ``material.E_star`` [Pa].
    fast : bool
        Use the interpolated r.
    """
    _, _, r = hertz_coefficients_fast(A, B) if fast else hertz_coefficients(A, B)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    K = 4.0 * material.E_star / 3.0 / np.sqrt(A + B) / np.asarray(r) ** 1.5
    return K if K.ndim else float(K)


def hertz_from_approach(A: float, B: float, delta: float, material: Material, *,
                        fast: bool = False) -> HertzSolution:
    """Hertz solution for a given approach ``delta`` [m] (N = K delta^1.5).

    Same arguments as :func:`hertz_contact` with the approach [m] instead of the force;
    ``delta <= 0`` gives the no-contact solution (N = 0, zero axes).
    """
    A = float(A)
    B = float(B)
    _check_curv(A, B)
    coeffs = hertz_coefficients_fast(A, B) if fast else hertz_coefficients(A, B)
    r = coeffs[2]
    K = 4.0 * material.E_star / 3.0 / math.sqrt(A + B) / r ** 1.5
    N = K * max(float(delta), 0.0) ** 1.5
    return _solution(A, B, N, material.E_star, coeffs)


def _inv(R):
    """1/R with R = +-inf (flat) giving 0; R in m, sign kept (concave negative)."""
    R = np.asarray(R, dtype=float)
    with np.errstate(divide="ignore"):
        k = np.where(np.isinf(R), 0.0, 1.0 / R)
    return k


def curvature_sums(R1x, R1y, R2x, R2y):
    """Curvature sums (A, B) [1/m] of two bodies from their principal radii [m].

    ``A = (1/R1x + 1/R2x)/2``, ``B = (1/R1y + 1/R2y)/2``; each radius is positive
    when the surface is convex, negative when concave, ``numpy.inf`` when flat.
    The principal directions of both bodies are assumed aligned (x rolling).
    """
    A = 0.5 * (_inv(R1x) + _inv(R2x))
    B = 0.5 * (_inv(R1y) + _inv(R2y))
    if A.ndim == 0:
        return float(A), float(B)
    return A, B


def wheel_rail_curvatures(R_w, R_w_lat, R_r, R_r_long=np.inf):
    """Curvature sums (A, B) [1/m] of a wheel on a rail.

    Parameters
    ----------
    R_w : float or array_like
        Wheel rolling radius [m] (> 0, convex).
    R_w_lat : float or array_like
        Transverse radius of the wheel profile R'_w [m]: positive convex,
        negative concave (a hollow tread or a flange root), ``inf`` for a cone.
    R_r : float or array_like
        Transverse radius of the rail head [m] (positive for a convex crown).
    R_r_long : float, optional
        Longitudinal rail radius [m]; ``inf`` (straight rail) by default.

    Returns
    -------
    A, B : float or ndarray
        ``A = 1/(2 R_w)`` (+ rail term), ``B = (1/R'_w + 1/R_r)/2``. Not validated:
        conformal contact can give B <= 0, which :func:`hertz_contact` rejects.
    """
    return curvature_sums(R_w, R_w_lat, R_r_long, R_r)
