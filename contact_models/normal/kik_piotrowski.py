"""Kik-Piotrowski non-Hertzian normal contact (Piotrowski & Kik 2008, VSD 46:27-48).

Method (per interference region of :mod:`contact_models.geometry.interference`)
------------------------------------------------------------------------------
Planar patch in the tangent plane of the region's deepest point (contact angle
``g0``). With ``delta0`` the maximum penetration (normal to the surfaces), the
normal separation of the undeformed surfaces relative to that point is::

    h(x, y) = h(y) + x^2 / (2 R_x(y)),   h(y) = (g(u) - g_min) cos(g0),
    y = (u - u0) / cos(g0),              R_x(y) = R(u_w(y)) / cos(g0)

(``R_x`` is the wheel's normal radius in the rolling direction, Meusnier: a
surface of revolution of rolling radius R whose normal is tilted by g0 has the
circumferential normal curvature cos(g0)/R.) The patch is the virtual
penetration region ``h(x, y) <= eps delta0`` (eps = 0.55, KP): strip y extends
over ``|x - x_mid(y)| <= L(y) = sqrt(2 R_x(y) (eps delta0 - h(y)))``, ``x_mid``
the yaw lead dx of Fig. 2b. The pressure is semi-elliptic along x,
``p(x, y) = p0 sqrt(L(y)^2 - (x - x_mid)^2) / L0`` (L0 = L at the deepest strip),
so the strip line load is ``q(y) = p0 pi L(y)^2 / (2 L0)``.

Normal force: p0 from the Boussinesq displacement condition (not KP's closed-form
approximation). The displacement of strip j produced by unit p0 is
``C_j = 1/(pi E* L0) sum_k int_strip_k J(L_k, y - y_j) dy`` with the exact line
integral ``J(L, d) = int sqrt(L^2 - x^2) / sqrt(x^2 + d^2) dx = 2 sqrt(L^2 + d^2)
(K(m) - E(m))``, ``m = L^2/(L^2 + d^2)`` (complete elliptic integrals), a 2-point
Gauss rule over neighbouring strips and ``2 L w ln(8 L / w)`` for the strip's own
log-singular integral (w = strip width). The yaw shift x_mid is ignored in the kernel.

Split and merge (the "extended KP" of the seed's ref. [53] could not be verified).
We use a documented continuous scheme instead. 1) All strips of one interference region share
one ``delta0`` and one ``p0``. When the eps-threshold splits the region's virtual
penetration into several patches, or two patches merge, strips enter and leave
with ``L -> 0``, so area and force change continuously. Each connected part is
reported as its own patch, with its own share of the force. 2) KP imposes the
displacement condition at the single deepest point, which jumps when two lobes of
a region swap depth. Here the condition is imposed in a weighted least-squares
sense over the strips near the top: ``p0 = sum w_j (delta0 - h_j) / sum w_j C_j``,
with ``w_j = max(0, f_j/(eps delta0) - (1 - band))^2`` and ``f_j = eps delta0 - h_j``.
The weights are continuous in the pose. ``band -> 0`` recovers KP's single point.
The default ``band = 0.05`` changes the Hertz-limit force by < 0.5 %. Separate
regions (``g < 0`` intervals) are independent. When two regions fuse, the
shallower patch's threshold switches to the common delta0; that switch is a known,
unmitigated jump.

Accuracy on Hertzian geometry: the method's closed forms, :mod:`contact_models.normal.kp_closed_form`
(``kp_vs_hertz``; tested in tests/contact_models/test_kik_piotrowski.py). At the same approach: length
``sqrt(eps/eps_x)``, width ``sqrt(eps/eps_y)``, area ``eps/sqrt(eps_x eps_y)``, force
``sqrt(eps/eps_maj) K(e_H)/K(e_v)``; for eps = 0.55 force +3 to +5 % and area +10 to +14 % at
A/B = 0.17-1, but area +32 % at A/B = 0.006 (a flange on a gauge corner).

Two ways to cut an interference into patches
--------------------------------------------
* :func:`kik_piotrowski`: one KP problem per ``g < 0`` interval (the whole interference,
  VI-Rail-like). The patches inside share delta0 and p0, as described above.
* :func:`contact_models.normal.kp_per_maximum.kp_patches_per_maximum`: one KP patch per local maximum of
  the *normal* overlap
  (MUBODyn-like, Fig. 3a). Merging maxima are handed over by prominence weights, and the
  fusion of intervals is seamless. Only the geometry is computed; the pipeline applies
  its force law to each patch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numba
import numpy as np
from scipy.special import ellipe, ellipkm1

from ..arena import f1, fs
from ..geometry.interference import InterferenceRegion, Separation
from ..types import Material

__all__ = ["KPPatch", "KPSolution", "kik_piotrowski", "strip_influence", "strip_influence_fast", "line_kernel",
           "influence_at", "influence_J", "kernel_table", "kernel_table_view"]


def line_kernel(L, d):
    """J(L, d) = int_{-L}^{L} sqrt(L^2 - x^2) / sqrt(x^2 + d^2) dx [m] (exact, elliptic integrals).

    Parameters
    ----------
    L : array_like
        Half-length of the semi-ellipse [m], >= 0.
    d : array_like
        Lateral distance of the field point from the line [m], != 0 where L > 0.
    """
    L = np.asarray(L, dtype=float)
    d = np.abs(np.asarray(d, dtype=float))
    s2 = L * L + d * d
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(s2 > 0, d * d / np.where(s2 > 0, s2, 1.0), 1.0)
        m = 1.0 - p
        out = 2.0 * np.sqrt(s2) * (ellipkm1(p) - ellipe(m))
    return np.where(L > 0, out, 0.0)


@functools.lru_cache(maxsize=1)
def _kernel_table():
    """ln(d/L) grid and J(L, d)/L on it, for fast interpolation (built on first use)."""
    x = np.linspace(math.log(1e-4), math.log(1e3), 2801)
    j = line_kernel(1.0, np.exp(x))
    return x, j


def _kernel_fast(L, d):
    """J(L, d) by interpolation of the tabulated J/L over ln(d/L) (rel. error < 1e-5); L, d > 0."""
    x, j = _kernel_table()
    with np.errstate(divide="ignore"):
        q = np.log(np.abs(d) / L)
    out = L * np.interp(q, x, j)
    # beyond the table: far field J ~ pi L^2 / (2 d), near field J ~ 2 L (ln(4L/d) - 1)
    out = np.where(q > x[-1], 0.5 * math.pi * L * L / np.abs(d), out)
    out = np.where(q < x[0], 2.0 * L * (math.log(4.0) - q - 1.0), out)
    return out


_G2 = np.array([-0.5 / math.sqrt(3.0), 0.5 / math.sqrt(3.0)])


@numba.njit(cache=True)
def influence_J(L, d, x0, hx, tab):  # pragma: no cover - compiled
    """J(L, d) of :func:`strip_influence` from the table of J/L over ln(d/L) (uniform grid: start x0,
    step hx), with the far/near-field asymptotes outside it; for use inside Numba kernels."""
    ad = abs(d)
    q = math.log(ad / L)
    n = tab.size
    t = (q - x0) / hx
    if t >= n - 1:
        return 0.5 * math.pi * L * L / ad
    if t < 0.0:
        return 2.0 * L * (math.log(4.0) - q - 1.0)
    i = int(t)
    f = t - i
    return L * (tab[i] + f * (tab[i + 1] - tab[i]))


_GAUSS2 = 0.5 / math.sqrt(3.0)


@numba.njit(cache=True)
def influence_at(y, L, n, w, t, x0, hx, tab):  # pragma: no cover - compiled
    """The compiled influence sum of :func:`strip_influence` for one target strip ``t``: the
    displacement [m * pi E*] at the centre of strip t from the first ``n`` semi-elliptic strips
    (centres y, half-lengths L, width w; unit amplitude). The one implementation every KP kernel calls.
    ``x0, hx, tab``: the J/L table of :func:`_kernel_table` (see :func:`influence_J`)."""
    yt = y[t]
    acc = 0.0
    for k in range(n):
        Lk = L[k]
        if Lk <= 0.0:
            continue
        d = y[k] - yt
        if k == t:
            if Lk > w:
                acc += 2.0 * Lk * w * math.log(8.0 * Lk / w)
            else:
                acc += w * influence_J(Lk, 0.25 * w, x0, hx, tab)
        elif abs(d) < 3.5 * w:
            acc += 0.5 * w * (influence_J(Lk, d - _GAUSS2 * w, x0, hx, tab) + influence_J(Lk, d + _GAUSS2 * w, x0, hx, tab))
        else:
            acc += w * influence_J(Lk, d, x0, hx, tab)
    return acc


@numba.njit(cache=True)
def _influence_many(y, L, w, targets, x0, hx, tab):  # pragma: no cover - compiled
    out = np.zeros(targets.size)
    for it in range(targets.size):
        out[it] = influence_at(y, L, y.size, w, targets[it], x0, hx, tab)
    return out


def kernel_table():
    """``(x0, hx, tab)``: the J/L table over ln(d/L) as :func:`influence_at` reads it."""
    x, j = _kernel_table()
    return float(x[0]), float(x[1] - x[0]), np.ascontiguousarray(j, dtype=float)


@numba.njit(cache=True, inline="always")
def kernel_table_view(F, H, k):  # pragma: no cover - compiled
    """(the :func:`kernel_table` tuple packed in a kernel's arena from leaf k on, the next leaf)."""
    return (fs(F, H, k), fs(F, H, k + 1), f1(F, H, k + 2)), k + 3


def strip_influence_fast(y, L, w, targets):
    """Same as :func:`strip_influence`, compiled loop (Numba); tested against it."""
    x0, hx, tab = kernel_table()
    return _influence_many(np.ascontiguousarray(y, dtype=float), np.ascontiguousarray(L, dtype=float), float(w),
                           np.ascontiguousarray(targets, dtype=np.int64), x0, hx, tab)


def strip_influence(y, L, w, targets):
    """Displacement [m * pi E*] at strips ``targets`` from semi-elliptic strips of unit amplitude.

    Computes ``sum_k int_{y_k - w/2}^{y_k + w/2} J(L_k, y - y_t) dy`` for every target
    index t (the field point at the centre of strip t, x = 0).

    Parameters
    ----------
    y : numpy.ndarray
        Strip centres [m] (uniform spacing w).
    L : numpy.ndarray
        Semi-ellipse half-lengths [m] (pressure amplitude proportional to L).
    w : float
        Strip width [m].
    targets : numpy.ndarray of int
        Indices of the field strips.
    """
    t = np.asarray(targets, dtype=int)
    act = np.flatnonzero(L > 0)
    if act.size == 0 or t.size == 0:
        return np.zeros(t.size)
    ya, La = y[act], L[act]
    d = ya[None, :] - y[t][:, None]
    own = act[None, :] == t[:, None]
    near = (np.abs(d) < 3.5 * w) & ~own
    # far field: midpoint rule
    Lb = np.broadcast_to(La, d.shape)
    dd = np.where(own, w, d)  # placeholder distance for own strip (replaced below)
    val = w * _kernel_fast(Lb, dd)
    # near field: 2-point Gauss
    if near.any():
        ii, kk = np.nonzero(near)
        dn = d[ii, kk][:, None] + w * _G2[None, :]
        Ln = La[kk][:, None]
        val[ii, kk] = 0.5 * w * _kernel_fast(np.broadcast_to(Ln, dn.shape), dn).sum(axis=1)
    # own strip: int_{-w/2}^{w/2} 2L(ln(4L/|d|) - 1) dd = 2 L w ln(8L/w)  (w << L)
    if own.any():
        ii, kk = np.nonzero(own)
        Lo = La[kk]
        val[ii, kk] = np.where(Lo > w, 2.0 * Lo * w * np.log(8.0 * Lo / w),
                               w * _kernel_fast(Lo, 0.25 * w))  # thin strip: crude, tiny weight
    return val.sum(axis=1)


@dataclass(frozen=True, eq=False)
class KPPatch:
    """One Kik-Piotrowski contact patch (a connected set of strips).

    Attributes
    ----------
    u_rail : numpy.ndarray
        Rail lateral coordinate of each strip centre [m].
    y : numpy.ndarray
        Tangent-plane lateral coordinate of each strip centre from the region's
        deepest point [m].
    half_length : numpy.ndarray
        L(y): strip half-length in the rolling direction [m].
    x_mid : numpy.ndarray
        Longitudinal centre of each strip (yaw lead, Fig. 2b) [m].
    strip_width : float
        Strip width in the tangent plane [m].
    p0 : float
        Pressure amplitude [Pa]; the pressure is ``p0 sqrt(L^2 - (x - x_mid)^2) / L0``.
    L0 : float
        Normalising half-length (deepest strip of the region) [m].
    normal_force : float
        Force of this patch [N].
    area : float
        Patch area [m^2].
    delta0 : float
        Region's maximum (normal) penetration [m].
    eps : float
        Virtual-penetration factor used.
    u_wheel, z_rail, contact_angle, rolling_radius, dx : float
        At the deepest point of this patch (u_rail of that point is ``u_max``) [m, m, rad, m, m].
    u_max : float
        Rail lateral coordinate of the deepest point of this patch [m].
    penetration : float
        Normal overlap at the deepest point of this patch [m] (<= delta0).
    width : float
        Lateral width in the tangent plane [m], between the points where
        ``eps delta0 - h`` crosses zero (linear interpolation between strip centres).
    """

    u_rail: np.ndarray
    y: np.ndarray
    half_length: np.ndarray
    x_mid: np.ndarray
    strip_width: float
    p0: float
    L0: float
    normal_force: float
    area: float
    delta0: float
    eps: float
    u_max: float
    u_wheel: float
    z_rail: float
    contact_angle: float
    rolling_radius: float
    dx: float
    penetration: float
    width: float

    @property
    def length(self) -> float:
        """Longest strip, 2 max L [m]."""
        return 2.0 * float(np.max(self.half_length))

    @property
    def equivalent_ellipse(self) -> tuple[float, float]:
        """Semi-axes (a, b) [m] of the ellipse with the patch's area and width (Fig. 5a): b = W/2, a = A/(pi b)."""
        b = 0.5 * self.width
        return self.area / (math.pi * b), b

    @property
    def max_pressure(self) -> float:
        """Largest pressure of the patch [Pa]: p0 max(L) / L0."""
        return self.p0 * float(np.max(self.half_length)) / self.L0

    @property
    def centroid_u(self) -> float:
        """Normal-force-weighted rail lateral position [m]."""
        q = self.half_length**2
        return float(np.sum(q * self.u_rail) / np.sum(q))

    def outline(self) -> np.ndarray:
        """Closed boundary as an (N, 2) array of (x, u_r) [m]: leading edges then trailing edges."""
        lead = np.column_stack((self.x_mid + self.half_length, self.u_rail))
        trail = np.column_stack((self.x_mid - self.half_length, self.u_rail))[::-1]
        return np.vstack((lead, trail, lead[:1]))

    def pressure_field(self, nx: int = 41):
        """(x [m] (nx,), u_r [m] (ny,), p [Pa] (ny, nx)) on a grid covering the patch."""
        xm = float(np.max(np.abs(self.x_mid) + self.half_length))
        x = np.linspace(-xm, xm, nx)
        r = self.half_length[:, None] ** 2 - (x[None, :] - self.x_mid[:, None]) ** 2
        return x, self.u_rail.copy(), self.p0 * np.sqrt(np.maximum(r, 0.0)) / self.L0


@dataclass(frozen=True, eq=False)
class KPSolution:
    """All KP patches of one interference region.

    Attributes
    ----------
    patches : tuple of KPPatch
        Connected parts of the virtual penetration, ordered by u.
    p0, L0, delta0, eps : float
        Shared pressure amplitude [Pa], normalising half-length [m], maximum normal
        penetration [m] and eps [-].
    region : InterferenceRegion
    """

    patches: tuple
    p0: float
    L0: float
    delta0: float
    eps: float
    region: InterferenceRegion

    @property
    def normal_force(self) -> float:
        return float(sum(p.normal_force for p in self.patches))

    @property
    def area(self) -> float:
        return float(sum(p.area for p in self.patches))


def kik_piotrowski(sep: Separation, region: InterferenceRegion, material: Material, eps: float = 0.55,
                   delta0: float | None = None, band: float = 0.05, stride: int = 3) -> KPSolution:
    """Kik-Piotrowski patch(es) and normal force for one interference region.

    Parameters
    ----------
    sep : Separation
        Vertical separation for the pose.
    region : InterferenceRegion
        The region (usually ``split="intervals"``: one g < 0 interval).
    material : Material
        ``E_star`` [Pa] is used.
    eps : float
        Virtual-penetration factor, 0 < eps <= 1 (KP: 0.55).
    delta0 : float, optional
        Maximum penetration normal to the surfaces [m]; default
        ``region.normal_penetration`` if finite, else ``penetration cos(g0)``.
    band : float
        Width of the weighted top band for the displacement condition (see module
        docstring), 0 <= band <= 1; 0 is KP's single-point condition.
    stride : int
        Only every ``stride``-th rail grid point (counted from the grid origin, so the
        set does not move with the pose and the weights stay continuous) is used as a
        field point of the band condition; if none falls in the band, the deepest strip is used.

    Returns
    -------
    KPSolution
        Empty ``patches`` when nothing penetrates.
    """
    if not 0.0 < eps <= 1.0:
        raise ValueError(f"eps must be in (0, 1], got {eps!r}")
    if not 0.0 <= band <= 1.0:
        raise ValueError(f"band must be in [0, 1], got {band!r}")
    a, b = region.start, region.stop
    g0 = region.contact_angle
    cg = math.cos(g0)
    if delta0 is None:
        delta0 = region.normal_penetration if math.isfinite(region.normal_penetration) else region.penetration * cg
    delta0 = float(delta0)
    if not delta0 > 0.0 or b <= a:
        return KPSolution(patches=(), p0=0.0, L0=0.0, delta0=max(delta0, 0.0), eps=eps, region=region)
    g = sep.g[a:b]
    h = (g + region.penetration) * cg        # normal separation relative to the deepest point, >= ~0
    h = np.maximum(h, 0.0)
    f = eps * delta0 - h
    on = f > 0.0
    if not on.any():
        return KPSolution(patches=(), p0=0.0, L0=0.0, delta0=delta0, eps=eps, region=region)
    du = sep.du
    w = du / cg
    R = sep.radius[a:b]
    Rx = R / cg
    L = np.sqrt(2.0 * Rx * np.maximum(f, 0.0))
    u = sep.u[a:b]
    y = (u - region.u_rail) / cg
    L0 = math.sqrt(2.0 * region.rolling_radius / cg * eps * delta0)
    # displacement condition, weighted over the top band
    fn = f / (eps * delta0)
    if band > 0.0:
        wt = np.maximum(fn - (1.0 - band), 0.0) ** 2
        tgt = np.flatnonzero(wt > 0.0)
        if stride > 1:
            tgt = tgt[(tgt + a) % stride == 0]
    else:
        tgt = np.array([], dtype=int)
    if tgt.size == 0:
        tgt = np.array([int(np.argmax(fn))])
        wt = np.zeros_like(fn)
        wt[tgt] = 1.0
    C = strip_influence_fast(y, L, w, tgt) / (math.pi * material.E_star * L0)
    overlap = delta0 - h[tgt]
    ww = wt[tgt]
    p0 = float(np.sum(ww * overlap) / np.sum(ww * C))
    # connected parts
    nb = on.view(np.int8)
    edges = np.flatnonzero(nb[1:] != nb[:-1]) + 1
    if nb[0]:
        edges = np.concatenate(([0], edges))
    if nb[-1]:
        edges = np.concatenate((edges, [nb.size]))
    dxg = sep.dx
    patches = []
    for s0, s1 in zip(edges[0::2], edges[1::2]):
        s0, s1 = int(s0), int(s1)
        Lp = L[s0:s1]
        k = s0 + int(np.argmin(h[s0:s1]))
        u_k = float(u[k])
        u_w, Rk, dx = sep.wheel_at(u_k)
        slope = float(sep.slope_rail[a + k])
        # edges where f crosses zero, interpolated between strip centres
        wl = f[s0] / (f[s0] - f[s0 - 1]) if s0 > 0 else 0.5
        wr = f[s1 - 1] / (f[s1 - 1] - f[s1]) if s1 < f.size else 0.5
        width = w * ((s1 - s0 - 1) + wl + wr)
        patches.append(KPPatch(
            u_rail=u[s0:s1].copy(), y=y[s0:s1].copy(), half_length=Lp.copy(),
            x_mid=(dxg[a + s0:a + s1].copy() if dxg is not None else np.zeros(s1 - s0)),
            strip_width=w, p0=p0, L0=L0, normal_force=p0 * 0.5 * math.pi * float(np.sum(Lp * Lp)) * w / L0,
            area=2.0 * float(np.sum(Lp)) * w, delta0=delta0, eps=eps, u_max=u_k, u_wheel=u_w,
            z_rail=float(sep.z_rail[a + k]), contact_angle=math.atan(slope), rolling_radius=Rk, dx=dx,
            penetration=float(delta0 - h[k]), width=float(width)))
    # the patch holding the region's deepest point keeps the region's refined point
    for i, p in enumerate(patches):
        if p.u_rail[0] - 0.5 * du <= region.u_rail <= p.u_rail[-1] + 0.5 * du:
            patches[i] = replace(p, u_max=region.u_rail, u_wheel=region.u_wheel, z_rail=region.z_rail,
                                 contact_angle=region.contact_angle, rolling_radius=region.rolling_radius,
                                 dx=region.dx, penetration=delta0)
    return KPSolution(patches=tuple(patches), p0=p0, L0=L0, delta0=delta0, eps=eps, region=region)
