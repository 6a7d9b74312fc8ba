"""Johnson's shakedown map for a Hertzian line contact in tractive rolling, computed from its elastic stress field.

The limits are the load factors p0/k (k: shear yield strength, Tresca) below which a material
element's stress cycle, as the Hertzian pressure p0 sqrt(1 - x^2/a^2) with the full-slip traction
mu p(x) rolls over it, satisfies

* **elastic limit** (first yield): the stresses themselves stay inside the yield surface;
* **elastic shakedown limit** (elastic-perfectly plastic, Melan's theorem): a residual stress can
  bring them inside. In steady rolling of a line contact the only residual stresses are the
  longitudinal and transverse direct stresses, functions of depth alone; a longitudinal residual
  stress shifts the Mohr-circle centre of every element at one depth by the same amount;
* **plastic shakedown limit** (kinematic hardening): a back stress may shift the yield surface in
  any deviatoric direction, so the cycle at each depth only needs to fit in a yield circle
  (its smallest enclosing circle has a radius <= k). Above it the material ratchets.

Stresses: McEwen's closed form for a line contact under normal and tangential Hertzian loading
(Johnson, Contact Mechanics, 1985, section 7.?; the same as in Johnson 1989, "The strength of
surfaces in rolling contact", Proc IMechE C 203:151-163, whose shakedown map this reproduces). In the
(s, t) plane, s = (sigma_x - sigma_z)/2, t = tau_xz, the Tresca condition is s^2 + t^2 <= k^2 (plane
strain, sigma_y the intermediate principal stress). Classic checks (tests/reports/test_shakedown.py):
first yield at p0 = 3.33 k (0.300 p0 at z = 0.786 a), both shakedown limits 4.0 at mu = 0
(tau_xz = +-0.25 p0 at z = 0.5 a), the elastic shakedown limit 1/mu once the surface governs.
Computed once per process (cached); nothing is done at import.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["line_contact_stresses", "shakedown_limits", "LIMIT_LABELS"]

LIMIT_LABELS = {"elastic": "elastic limit (first yield)",
                "elastic_shakedown": "elastic shakedown limit (perfectly plastic)",
                "plastic_shakedown": "plastic shakedown limit (kinematic hardening); ratchetting above"}


def line_contact_stresses(x: np.ndarray, z: np.ndarray, mu: float):
    """(sigma_x, sigma_z, tau_xz) / p0 at (x, z) / a under p0 sqrt(1 - x^2) and the traction mu p (McEwen)."""
    x, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
    r = 1.0 - x ** 2 + z ** 2
    root = np.sqrt(r ** 2 + 4 * x ** 2 * z ** 2)
    m = np.sqrt(np.maximum(0.5 * (root + r), 0.0)) * np.where(z < 0, -1.0, 1.0)
    n = np.sqrt(np.maximum(0.5 * (root - r), 0.0)) * np.where(x < 0, -1.0, 1.0)
    d = m ** 2 + n ** 2
    d = np.where(d > 0, d, 1e-300)
    f1 = (z ** 2 + n ** 2) / d
    f2 = (m ** 2 - z ** 2) / d
    sx = -(m * (1 + f1) - 2 * z) + mu * (n * (2 + f2) - 2 * x)
    sz = -m * (1 - f1) - mu * n * f2
    txz = n * f2 - mu * (m * (1 + f1) - 2 * z)
    return sx, sz, txz


_GOLD = (np.sqrt(5.0) - 1.0) / 2.0


def _golden_min(f, lo: np.ndarray, hi: np.ndarray, iters: int) -> np.ndarray:
    """Per row: the argument of the minimum of the convex ``f`` (row-wise) on ``[lo, hi]``, by golden-section
    search (one new evaluation per iteration; the bracket shrinks by 0.618 each time)."""
    c1 = hi - _GOLD * (hi - lo)
    c2 = lo + _GOLD * (hi - lo)
    f1, f2 = f(c1), f(c2)
    for _ in range(iters):
        left = f1 < f2                           # the minimum lies in [lo, c2]
        hi = np.where(left, c2, hi)
        lo = np.where(left, lo, c1)
        c_new = np.where(left, hi - _GOLD * (hi - lo), lo + _GOLD * (hi - lo))
        f_new = f(c_new)
        c2, f2, c1, f1 = (np.where(left, c1, c_new), np.where(left, f1, f_new),
                          np.where(left, c_new, c2), np.where(left, f_new, f2))
    return (lo + hi) / 2


def _min_over_shift(s: np.ndarray, t: np.ndarray, iters: int = 32) -> np.ndarray:
    """Per row: min over c of max over the row of sqrt((s - c)^2 + t^2) (convex in c)."""
    def f(c):
        return np.max((s - c[:, None]) ** 2 + t ** 2, axis=1)
    c = _golden_min(f, s.min(axis=1), s.max(axis=1), iters)
    return np.sqrt(f(c))


def _enclosing_radius(s: np.ndarray, t: np.ndarray, iters: int = 32) -> np.ndarray:
    """Per row: radius of the smallest circle enclosing the points (s, t) (nested golden sections, convex:
    the radius for a centre height ct is the min over the centre's s of the farthest point)."""
    def inner(ct):
        return _min_over_shift(s, t - ct[:, None], iters)
    ct = _golden_min(inner, t.min(axis=1), t.max(axis=1), iters)
    return inner(ct)


@lru_cache(maxsize=4)
def shakedown_limits(mu_max: float = 0.6, n_mu: int = 31, nx: int = 161, nz: int = 61) -> dict[str, np.ndarray]:
    """The three limits p0/k against the traction coefficient mu = 0..mu_max (arrays, key "mu" and LIMIT_LABELS keys).

    Grid: x in [-2a, 2a] (the stresses beyond decay and bound nothing), z in [0, 1.2a] (every maximum of
    the classic cases lies above z = 0.8a).
    """
    x = np.linspace(-2.0, 2.0, nx)
    z = np.linspace(0.0, 1.2, nz)
    zz, xx = np.meshgrid(z, x, indexing="ij")            # rows: depth, columns: position along the rolling
    mus = np.linspace(0.0, mu_max, n_mu)
    out = {"mu": mus, "elastic": np.empty(n_mu), "elastic_shakedown": np.empty(n_mu),
           "plastic_shakedown": np.empty(n_mu)}
    for i, mu in enumerate(mus):
        sx, sz, t = line_contact_stresses(xx, zz, float(mu))
        s = (sx - sz) / 2
        out["elastic"][i] = 1.0 / float(np.sqrt(np.max(s ** 2 + t ** 2)))
        out["elastic_shakedown"][i] = 1.0 / float(np.max(_min_over_shift(s, t)))
        out["plastic_shakedown"][i] = 1.0 / float(np.max(_enclosing_radius(s, t)))
    return out
