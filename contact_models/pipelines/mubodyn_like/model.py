"""``mubodyn-like``: the MUBODyn pipeline of the paper (Section 2), rebuilt from its description.

Per ``evaluate(pose)``
----------------------
1. **Rail at s** (Fig. 2a): ``rail.section(pose.s)``, the rail surface's own
   interpolation (cubic splines per segment for the crossing). The section is treated
   as locally straight.
2. **Online 3-D detection** (:mod:`contact_models.geometry.interference`): the wheel
   profile is rolled and shifted, and the yawed wheel circles give the exact
   min-over-x gap and the lead ``dx`` (Fig. 2b). Over the span of all interference
   intervals, each rail grid point gets its overlap ``d`` along its own normal, measured to the
   wheel curve (Fig. 3a).
3. **One patch per local maximum** of d, each with its collinear-normal point pair
   and its penetration ``delta`` (the refined maximum). The patch is the KP virtual
   penetration ``d > (1 - eps) delta`` (eps = 0.55) within the maximum's basin.
   Merging and splitting follow the continuous scheme of
   :func:`contact_models.normal.kp_per_maximum.kp_patches_per_maximum` (our stand-in
   for the seed's extended KP [53]). A maximum sinking into a higher one hands its strips
   over smoothly. Separate maxima stay separate patches when they touch. The fusion of two
   interference intervals changes nothing, because the gaps are part of d.
4. **Equivalent ellipse** (Fig. 5a) per patch: ``b = W/2``, ``a = Area/(pi b)`` (membership-
   weighted KP area and width).
5. **Normal force**, eq. (2): ``F = K delta^n f(delta_rate)`` with the restitution
   coefficient ``c_e`` and the velocity tolerance ``v0`` (here delta_rate > 0 is
   approaching, i.e. the seed's delta-dot). Choice of K (``stiffness``):
   * ``"ellipse"`` (default): Hertz's K from the curvatures of the equivalent ellipse,
     ``A_eq = (delta - t)/a^2`` and ``B_eq = (delta - t)/b^2``, where ``t`` is the patch's threshold
     (``delta - t = eps delta`` for a separate patch), then ``K = hertz_stiffness(A_eq, B_eq)``.
     For Hertzian geometry the KP patch is the ellipse ``A x^2 + B y^2 = eps delta``, so
     A_eq = A, B_eq = B and Hertz is exact. For non-elliptic patches it is the Hertz
     contact with the same area and width. The penetration in eq. (2) is
     ``min(delta, (delta - t)/eps)``: that is delta for a separate patch, and it goes to 0 with
     the patch of a maximum that merges into a higher one.
   * For a merging maximum (weight w < 1) the forces blend, total =
     ``w (N_child + N_parent) + (1 - w) N_union``. Here N_union is eq. (2) on the parent's and
     the child's strips together. The child patch carries ``w N_child``.
   * ``"local"``: ``hertz_stiffness(A, B)`` with the local curvatures at the maximum
     penetration, ``A = cos(g)/(2R)`` and ``B = (k_w - k_r)/2`` (floored at ``b_floor``).
   ``max_pressure`` and the optional pressure field use KP's semi-elliptic shape (amplitude
   proportional to the strip half-length), scaled to carry the eq. (2) force. KP's own
   Boussinesq p0 is not needed here.
6. **Creep forces**: Polach (:func:`contact_models.tangential.polach.polach_forces`) on
   each patch's equivalent ellipse, with the global creepages at its maximum-penetration
   point (Fig. 6a). Kalker's sign convention applies: forces on the wheel oppose the slip.
   Polach gives no spin moment (0).

Creepages (exact rigid-body kinematics in the contact frame (x, u, z))
----------------------------------------------------------------------
The wheel-profile origin O moves with ``(V, lateral_rate, vertical_rate)``. The wheel
turns with ``w_b = (roll_rate, 0, yaw_rate)`` plus its spin ``Omega a`` about the axle
``a = (-sin(psi) cos(phi), cos(psi) cos(phi), sin(phi))``, which passes through
``A_c = O + R0 (0, -sin(phi), cos(phi))``. Here phi is the roll, psi the yaw, and
``Omega = pose.spin`` is positive rolling forwards. At the contact point
``P = (dx, u_r, z_r)`` the slip velocity of the wheel relative to the (fixed) rail is::

    v = (V, lateral_rate, vertical_rate) + w_b x (P - O) + Omega a x (P - A_c)

With ``t = (0, cos g, sin g)`` and ``n = (0, -sin g, cos g)`` (rail outward normal):

* ``xi = v_x / V``, ``eta = v . t / V``;
* ``phi_s = (w_b + Omega a) . n / V`` [1/m]. At zero roll this is
  ``(yaw_rate cos g - Omega sin g)/V``; roll enters as ``-Omega sin(g - phi)``;
* the penetration rate is ``-(v . n)`` (positive when approaching).

For small angles these reduce to the textbook forms ``xi = (V - Omega R)/V`` and
``eta = (lateral_rate - V psi)/(V cos g)``. The ``1/cos g`` comes from the lead dx of the
contact point on a yawed flange. On a variable rail the rail's own rise under the
moving wheel, ``V dz_r/ds cos g``, is added to the penetration rate (difference
of the section heights, forward difference over 1 mm, ``rail_rate=True``).

The frames mirror (each rail in its own profile frame), so identical poses on the left
and right give identical results; the dynamics maps u to track y.
"""

from __future__ import annotations

import math

import numpy as np

from ...base import ContactModel, HertzLimit, ModelTags
from ...geometry.detection import wheel_arrays
from ...geometry.interference import SectionGeometry, _parabolic_max, _root_near
from ...geometry.kinematics import point_slip_python
from ...geometry.rail_track import pack_rail, profile_section
from ...kernel import N_PATCH, N_POSE, CompiledKernel, patches_from_rows, pose_row
from ...normal.dissipation import restitution_force
from ...normal.hertz import hertz_stiffness, hertz_table
from ...normal.kp_per_maximum import kp_patches_per_maximum
from ...normal.kp_closed_form import kp_vs_hertz, strip_area_error
from ...params import Param
from ...registry import builtin_model
from ...tangential.polach import polach_forces
from ...types import ContactPatch, ContactResult, PoseError, WheelRailPose
from ._kernel import ERRORS, MAX_PATCHES, mubodyn_kernel, pack

__all__ = ["MubodynLike", "restitution_force_eq2", "creepages"]


def restitution_force_eq2(K: float, delta: float, delta_rate: float, c_e: float, n: float = 1.5,
                          v0: float = 0.1) -> float:
    """Normal force of eq. (2) [N] (restitution-coefficient contact law, MUBODyn): the law of
    :func:`contact_models.normal.dissipation.restitution_force` (K [N/m^n], delta [m], delta_rate [m/s]
    positive approaching, restitution coefficient c_e, exponent n, velocity tolerance v0 [m/s])."""
    return float(restitution_force(float(K), float(delta), float(delta_rate), c_e, n, v0))


def creepages(pose: WheelRailPose, dx: float, u_r: float, z_r: float, gamma: float, R0: float,
              delta: float = 0.0):
    """(xi, eta, phi_s [1/m], penetration rate [m/s]) at a contact point; see module docstring.

    :func:`contact_models.geometry.kinematics.point_slip_python`: the kinematics are taken at the
    wheel's own (undeformed) surface point ``P_r - delta n`` below the rail point
    ``P_r = (dx, u_r, z_r)``, so pure rolling at R(u_w) gives xi = 0 whatever the penetration.
    """
    return point_slip_python(pose, dx, u_r, z_r, gamma, R0, delta)


@builtin_model
class MubodynLike(ContactModel):
    """MUBODyn-like: online 3-D detection, normal-to-surface interference, KP patch, eq. (2), Polach.

    Parameters
    ----------
    eps : float
        KP virtual-penetration factor [-].
    c_e : float
        Restitution coefficient of eq. (2) [-] (not given by the paper; 0.8, typical of
        steel on steel at low impact speed).
    n : float
        Exponent of eq. (2) [-].
    v0 : float
        Penetration-velocity tolerance of eq. (2) [m/s].
    stiffness : {"ellipse", "local"}
        Source of K in eq. (2) (module docstring).
    b_floor : float
        Floor of the local lateral curvature sum [1/m] (``stiffness="local"`` only).
    grid_step : float
        Lateral grid step of the interference search [m].
    creep : bool
        Compute creep forces.
    mu : float or None
        Friction coefficient at zero slip; None uses ``material.mu``.
    polach_kA, polach_kS, polach_A, polach_B : float
        Polach (2005) reduction factors and falling-friction parameters (A = mu_inf/mu0,
        B [s/m]); the defaults 1, 1, 1, 0 are Polach (2000) with constant friction.
    polach_spin : bool
        Polach's spin extension.
    rail_rate : bool
        Add the rail's rise along s to the penetration rate on variable rails.
    keep_pressure : bool
        Store the KP pressure field (x, u_r, p) on each patch (slower).

    Notes
    -----
    Eq. (2) as printed blends between ``c_e K delta^n`` (separating faster than v0) and
    ``K delta^n`` (approaching faster than v0). At zero rate it gives ``(1 + c_e)/2 K delta^n``,
    so the quasi-static force is 10 % below Hertz for c_e = 0.8 (``c_e = 1`` recovers
    Hertz at every rate). :meth:`hertz_limit` says so to the conformance suite.
    """

    name = "mubodyn-like"
    description = ("MUBODyn-like: online 3-D (roll+yaw) detection, normal interference per local maximum, "
                   "Kik-Piotrowski patch (eps 0.55) -> equivalent ellipse, eq. (2) restitution law, Polach creep.")

    parameters = {
        "eps": Param.number(gt=0, le=1, doc="KP virtual-penetration factor"),
        "c_e": Param.number(gt=0, le=1, doc="restitution coefficient of eq. (2)"),
        "n": Param.number(gt=0, le=3, doc="exponent of eq. (2)"),
        "v0": Param.number("m/s", gt=0, le=10, doc="penetration-velocity tolerance of eq. (2)"),
        "stiffness": Param.choice("ellipse", "local", doc="source of K in eq. (2)"),
        "b_floor": Param.number("1/m", gt=0, le=1e3, doc="floor of the local lateral curvature sum"),
        "grid_step": Param.number("m", ge=1e-6, le=2e-3, doc="lateral grid step of the interference search"),
        "creep": Param.flag("compute creep forces"),
        "mu": Param.number(ge=0, le=1, none_ok=True, doc="friction coefficient at zero slip; none: the material's"),
        "polach_kA": Param.number(gt=0, le=1, doc="Polach (2005) reduction factor in the adhesion area"),
        "polach_kS": Param.number(gt=0, le=1, doc="Polach (2005) reduction factor in the slip area"),
        "polach_A": Param.number(gt=0, le=1, doc="Polach falling friction: mu_inf/mu0"),
        "polach_B": Param.number("s/m", ge=0, le=100, doc="Polach falling friction: exponential decrease rate"),
        "polach_spin": Param.flag("Polach's spin extension"),
        "rail_rate": Param.flag("add the rail's rise along s to the penetration rate"),
        "keep_pressure": Param.flag("store the KP pressure field on each patch"),
        "backend": Param.choice("numba", "python", doc="compiled kernel or the Python reference path"),
    }

    def __init__(self, eps: float = 0.55, c_e: float = 0.8, n: float = 1.5, v0: float = 0.1,
                 stiffness: str = "ellipse", b_floor: float = 0.05, grid_step: float = 1e-4,
                 creep: bool = True, mu: float | None = None, polach_kA: float = 1.0, polach_kS: float = 1.0,
                 polach_A: float = 1.0, polach_B: float = 0.0, polach_spin: bool = True, rail_rate: bool = True,
                 keep_pressure: bool = False, backend: str = "numba"):
        self.eps = eps
        self.c_e = c_e
        self.n = n
        self.v0 = v0
        self.stiffness = stiffness
        self.b_floor = b_floor
        self.grid_step = grid_step
        self.creep = creep
        self.mu = mu
        self.polach_kA = polach_kA
        self.polach_kS = polach_kS
        self.polach_A = polach_A
        self.polach_B = polach_B
        self.polach_spin = polach_spin
        self.rail_rate = rail_rate
        self.keep_pressure = keep_pressure
        self.backend = backend

    def tags(self) -> ModelTags:
        return ModelTags(creep_forces=bool(self.creep), spin=bool(self.creep and self.polach_spin),
                         variable_rail=True, multiple_patches=True, kernel=self.backend == "numba")

    def hertz_limit(self, A: float, B: float, approach: float, material) -> HertzLimit:
        """Eq. (2) at zero penetration rate, ``(1 + c_e)/2 K delta^n`` (class notes), on KP's patch.

        K is Hertz's: the equivalent ellipse of a Hertzian KP patch is the virtual ellipse, whose
        ``A_eq = eps delta/a_eq^2``, ``B_eq = eps delta/b_eq^2`` are A and B (module docstring); with
        n = 1.5, ``K delta^n`` is Hertz's force. The patch is KP's virtual ellipse
        (:func:`~contact_models.normal.kp_closed_form.kp_vs_hertz`: +10.3 % on the conformance case).
        Margins: the strip sum over ``grid_step``-wide strips across ``b_v = sqrt(eps delta/B)`` for the
        area (:func:`~contact_models.normal.kp_closed_form.strip_area_error`; + 0.1 % for the sampled
        profiles); the area error goes into a_eq (b_eq is the interpolated width), and K's sensitivity
        to a_eq is eps_x < 1, so the same bound holds for the force, + 0.1 % for the Hertz table
        (1e-5) and the width interpolation ((w/b)^2/8)."""
        r = kp_vs_hertz(A, B, self.eps)
        b_v = math.sqrt(self.eps * approach / B)
        strips = strip_area_error(self.grid_step, b_v)
        force = 0.5 * (1.0 + self.c_e) * approach ** (self.n - 1.5)   # K_H delta^n over Hertz's K_H delta^1.5
        return HertzLimit(force=force, area=r.area, force_rtol=strips + 0.001, area_rtol=strips + 0.001,
                          source=f"eq. (2) at rest, (1 + c_e)/2 = {0.5 * (1.0 + self.c_e):.3f} of Hertz's K delta^n; "
                                 f"KP patch, eps = {self.eps:g} (kp_closed_form.kp_vs_hertz); strips {self.grid_step:g} m")

    # -- preparation -----------------------------------------------------------------------------
    def _prepare(self) -> None:
        self._sections = SectionGeometry(self.wheel, self.rail, du=self.grid_step)
        self._geo0 = self._sections.base
        self._mu0 = self.material.mu if self.mu is None else float(self.mu)
        track = pack_rail(self.rail, self.grid_step)
        n_grid = max(int(track[10][1].shape[1]), int(track[2][0].size), self._geo0.u.size)
        wheel_spline = profile_section(self.wheel, self.grid_step)
        self._packed = pack(self, wheel_arrays(self._geo0), track, hertz_table(), wheel_spline, n_grid)
        self._data = self._packed.data
        self._row = np.zeros(N_POSE)
        self._buf = np.zeros((MAX_PATCHES, N_PATCH))
        self._evaluate_compiled(WheelRailPose(s=self.rail.s_range[0], vertical=-1e-5))  # compile or load now

    def kernel(self) -> CompiledKernel:
        super().kernel()
        return CompiledKernel(fn=mubodyn_kernel, data=self._data, max_patches=MAX_PATCHES, errors=ERRORS)

    # -- evaluation ------------------------------------------------------------------------------
    def _evaluate_compiled(self, pose: WheelRailPose) -> ContactResult:
        buf = self._buf
        n = mubodyn_kernel(pose_row(pose, self._row), self._data, buf)
        if n < 0:
            raise PoseError(ERRORS.get(n, f"mubodyn-like: kernel error {n}"))
        if n == 0:
            return ContactResult(patches=())
        work = self._packed.tree[5]
        ol, ol_n, pamp = work[-3], work[-2], work[-1]
        outlines = [ol[k, :ol_n[k]].copy() for k in range(n)]
        pressures = [None] * n
        if self.keep_pressure:
            for k in range(n):
                o = outlines[k]
                nn = (o.shape[0] - 1) // 2
                lead, trail = o[:nn, 0], o[nn:2 * nn, 0][::-1]
                x_mid, L, ur = 0.5 * (lead + trail), 0.5 * (lead - trail), o[:nn, 1]
                xm = float(np.max(np.abs(x_mid) + L))
                x = np.linspace(-xm, xm, 41)
                r2 = L[:, None] ** 2 - (x[None, :] - x_mid[:, None]) ** 2
                pressures[k] = (x, ur.copy(), pamp[k, :nn, None] * np.sqrt(np.maximum(r2, 0.0)))
        return ContactResult(patches=patches_from_rows(buf, n, outline=outlines, pressure=pressures))

    def _evaluate(self, pose: WheelRailPose) -> ContactResult:
        if self.backend == "numba":
            return self._evaluate_compiled(pose)
        geo = self._sections.at(pose.s)
        sep = geo.separation(pose.lateral, pose.vertical, pose.roll, pose.yaw)
        regions = geo.regions(sep)
        if not regions:
            return ContactResult(patches=())
        # normal overlap over the span of all interference intervals (gaps included, negative there)
        a0 = max(regions[0].start - 2, sep.lo)
        b0 = min(regions[-1].stop + 2, sep.hi)
        d, u_hit, F = geo.normal_overlap(sep, a0, b0)
        d = np.minimum(d, -sep.g[a0:b0])  # never more than the vertical overlap
        u = sep.u[a0:b0]
        lo, hi = sep.lo, sep.hi
        R = np.interp(u_hit, sep.u[lo:hi], sep.radius[lo:hi])
        gam = np.arctan(geo.slope_rail[a0:b0])
        kp = kp_patches_per_maximum(d, R, gam, sep.du, eps=self.eps)
        pts = {mp.basin: self._point(pose, geo, sep, mp, u, d, F) for mp in kp}
        # eq. (2) on whole patches: separate (own strips) and, for merging maxima, the union with the parent
        n_sep = {b: self._force(*pts[b][:3], mp.own_area, mp.own_width) for b, mp in zip(pts, kp)}
        by_basin = {mp.basin: mp for mp in kp}
        total = dict(n_sep)
        for mp in kp:
            par = by_basin.get(mp.parent) if mp.parent is not None else None
            if par is None or mp.separation_weight >= 1.0:
                continue
            n_union = self._force(*pts[par.basin][:3], par.own_area + mp.own_area, par.own_width + mp.own_width)
            total[par.basin] += (1.0 - mp.separation_weight) * (n_union - n_sep[par.basin])
        patches = []
        for mp in kp:
            N = mp.separation_weight * total[mp.basin]
            if N > 0.0 and mp.area > 0.0 and mp.width > 0.0:
                patches.append(self._patch(pose, sep, mp, pts[mp.basin], N, u, gam, a0))
        return ContactResult(patches=tuple(patches))

    def _point(self, pose, geo, sep, mp, u, d, F):
        """Contact pair of a maximum: (delta, rate, vp, u_r, z_r, g, u_w, dx, creepages)."""
        k = mp.i_peak
        u_r, delta = _root_near(u, F, d, k)
        if u_r is None:
            u_r, delta = _parabolic_max(u, d, k)
        delta = max(float(delta), float(d[k]))
        slope = geo._lerp(geo.slope_rail, u_r)
        g = math.atan(slope)
        z_r = geo._lerp(geo.z_rail, u_r)
        u_w, R_c, dx = sep.wheel_at(u_r + delta * math.sin(g))
        xi, eta, spin, rate = creepages(pose, dx, u_r, z_r, g, self.wheel.nominal_radius, delta)
        if self.rail_rate and not self.rail.is_constant:
            rate += self._rail_rise(pose, u_r, z_r, g)
        vp = max(delta - mp.threshold, 1e-12)
        local = (g, R_c, u_w, u_r, geo) if self.stiffness == "local" else None
        return delta, rate, (vp, local), float(u_r), z_r, g, u_w, dx, (xi, eta, spin)

    def _force(self, delta, rate, vp_local, area, width) -> float:
        """Eq. (2) for a patch of (area, width) at penetration delta and rate."""
        if not (area > 0.0 and width > 0.0 and delta > 0.0):
            return 0.0
        vp, local = vp_local
        if local is None:
            b = 0.5 * width
            a = area / (math.pi * b)
            A, B = vp / a**2, vp / b**2
        else:
            g, R_c, u_w, u_r, geo = local
            A = math.cos(g) / (2.0 * R_c)
            B = max(0.5 * (float(self.wheel.curvature_at(u_w)) - float(geo.rail.curvature_at(u_r))), self.b_floor)
        K = hertz_stiffness(A, B, self.material, fast=True)
        # penetration consistent with the patch: (delta - t)/eps (= delta for a separate patch; -> 0 for a
        # merged maximum whose threshold has risen to its peak)
        return restitution_force_eq2(K, min(delta, vp / self.eps), rate, self.c_e, self.n, self.v0)

    def _patch(self, pose, sep, mp, pt, N, u, gam, a0):
        delta, rate, _, u_r, z_r, g, u_w, dx, (xi, eta, spin) = pt
        a, b = mp.equivalent_ellipse
        Fx = Fy = 0.0
        if self.creep:
            Fx, Fy = polach_forces(a, b, N, xi, eta, spin if self.polach_spin else 0.0, self.material, pose.speed,
                                  mu0=self._mu0, kA=self.polach_kA, kS=self.polach_kS, A=self.polach_A,
                                  B=self.polach_B, spin=self.polach_spin)
        # KP pressure shape (semi-elliptic along x, amplitude ~ L) carrying N
        idx, L = mp.index, mp.half_length
        ws = sep.du / np.cos(gam[idx])
        c = N / float(np.sum(mp.weight * 0.5 * math.pi * L * L * ws))
        x_mid = sep.dx[a0 + idx] if sep.dx is not None else np.zeros(idx.size)
        ur = u[idx]
        nn = idx.size
        outline = np.empty((2 * nn + 1, 2))
        outline[:nn, 0], outline[:nn, 1] = x_mid + L, ur
        outline[nn:2 * nn, 0], outline[nn:2 * nn, 1] = (x_mid - L)[::-1], ur[::-1]
        outline[-1] = outline[0]
        pressure = None
        if self.keep_pressure:
            xm = float(np.max(np.abs(x_mid) + L))
            x = np.linspace(-xm, xm, 41)
            r2 = L[:, None] ** 2 - (x[None, :] - x_mid[:, None]) ** 2
            pressure = (x, ur.copy(), c * mp.weight[:, None] * np.sqrt(np.maximum(r2, 0.0)))
        return ContactPatch(
            y_wheel=u_w, y_rail=u_r, z_rail=z_r, dx=dx, contact_angle=g, penetration=delta,
            penetration_rate=rate, area=mp.area, normal_force=N, creepage_x=xi, creepage_y=eta, spin_creepage=spin,
            creep_force_x=float(Fx), creep_force_y=float(Fy), spin_moment=0.0, a=a, b=b,
            max_pressure=c * float(np.max(L)), outline=outline, pressure=pressure)

    def _rail_rise(self, pose, u_r: float, z_r: float, gamma: float, h: float = 1e-3) -> float:
        """V dz_r/ds cos(g) at the contact point [m/s] (forward difference over h, one extra section)."""
        lo, hi = self.rail.s_range
        if not (lo - h <= pose.s <= hi):
            return 0.0
        z1 = float(self.rail.section(pose.s + h).z_at(u_r))
        if not math.isfinite(z1):
            return 0.0
        return pose.speed * (z1 - z_r) / h * math.cos(gamma)
