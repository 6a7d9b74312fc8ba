"""``hertz-simple``: the cheap contact model (2-D vertical gap + Hertz + Kalker linear creep).

Meant for testing the dynamics and as a baseline, not for accuracy in S&C.

Pipeline per ``evaluate(pose)``
-------------------------------
1. **Gap.** :class:`contact_models.geometry.interference.InterferenceGeometry`
   (C's module): the wheel profile rolled about its origin by ``pose.roll``,
   placed at ``(pose.lateral, pose.vertical)`` in the rail-profile frame, with
   the yawed wheel's effective curve (lowest points of the yawed wheel circles,
   lead ``dx``); vertical gap ``g(u) = z_wheel(u) - z_rail(u)`` on a uniform
   lateral grid of step ``grid_step`` (rail sampled once for constant rails,
   re-sampled when ``pose.s`` changes on variable ones).
2. **Patches.** Every connected run of grid points with ``g < 0`` is one patch
   (tread, flange, wing rail, nose). Its reference point is the maximum
   vertical penetration ``delta_v`` (parabolic refinement around the minimum,
   exact for a locally quadratic gap).
3. **Normal force.** Contact angle ``gamma = atan(dz_r/du_r)`` at the rail point
   (positive on the gauge side). Normal approach ``delta = delta_v cos(gamma)``
   (planar interference tilted by gamma). Curvature sums (Hertz, convex > 0):
   ``A = cos(gamma) / (2 R(u_w))`` (Meusnier: longitudinal normal curvature of
   the wheel, a surface of revolution, at rolling radius ``R(u_w) = R0 - z_w``;
   reduces to the usual ``1/(2R)`` at gamma = 0), ``B = (k_w(u_w) - k_r(u_r))/2``
   with ``k = z''/(1+z'^2)^1.5`` the signed profile curvatures (wheel convex
   towards the rail means ``k_w > 0``, a rail crown has ``k_r < 0``).
   **Conformal guard:** ``B`` is floored at ``b_floor`` [1/m] (default 0.05, an
   equivalent lateral radius of 10 m); below it (conformal or concave-on-concave
   gaps) Hertz has no solution, and the floor gives a long, narrow ellipse.
   ``N = K_H delta^1.5 + damping * delta_rate`` (clipped at 0), with
   ``K_H = (4 E*/3) (A+B)^-1/2 r^-3/2`` (facts §1).
4. **Creep.** Kalker's linear theory with coefficients C11, C22, C23, C33 for
   the ellipse's a/b (:func:`contact_models.tangential.kalker.kalker_table`),
   saturated with Shen-Hedrick-Elkins (``|F| <= mu N``; the spin moment is
   scaled by the same factor).

The compiled kernel (:meth:`HertzSimple.kernel`, module ``._kernel``) runs all of it; the
``backend="python"`` path composes :class:`~contact_models.geometry.interference.InterferenceGeometry`
on ``rail.section(s)`` and the same formulas in Python (the reference the kernel is tested against).

Creepages (derived for our frames, see :mod:`contact_models.types`)
------------------------------------------------------------------
The wheel rolls forwards along +x at ``V = pose.speed`` with angular velocity
``Omega = pose.spin`` about its axle. The velocity of the wheel material at the
contact point relative to the rail (rigid-body kinematics about the wheel-profile
origin ``(lateral, vertical)``; ``(du, dz)`` the contact point minus that origin):

* ``v_x = V - Omega R(u_w) cos(yaw)``
* ``v_u = lateral_rate - Omega R(u_w) sin(yaw) - roll_rate * dz``
* ``v_z = vertical_rate + roll_rate * du``

Creepages are slip velocities over V: ``xi = v_x / V``, lateral
``eta = (v_u cos(gamma) + v_z sin(gamma)) / V`` (along the tangent
``t = (cos g, sin g)`` of :class:`~contact_models.types.ContactPatch`), spin
``phi = (yaw_rate cos(gamma) - Omega sin(gamma)) / V`` [1/m] (wheel angular
velocity about the contact normal ``n = (-sin g, cos g)``, right-hand rule in
the left rail's right-handed frame; the right rail's frame is its mirror image,
so the same formula holds on both sides by construction). The penetration rate
is ``-(v . n) = v_u sin(gamma) - v_z cos(gamma)`` (positive approaching).
Forces on the wheel oppose the slip (Kalker's signs):
``Fx = -G a b C11 xi``, ``Fy = -G a b (C22 eta + sqrt(ab) C23 phi)``,
``Mz = G (ab)^1.5 C23 eta - G (ab)^2 C33 phi``.
"""

from __future__ import annotations

import math

import numpy as np

from ...base import ContactModel, HertzLimit, ModelTags
from ...geometry.detection import wheel_arrays
from ...geometry.rail_track import pack_rail
from ...kernel import N_PATCH, N_POSE, CompiledKernel, patches_from_rows, pose_row
from ...normal.hertz import hertz_coefficients_fast, hertz_table
from ...params import Param
from ...registry import builtin_model
from ...tangential.kalker import kalker_table
from ...types import ContactPatch, ContactResult, PoseError, WheelRailPose
from ...uniform_table import UniformTable
from ._kernel import ERRORS, MAX_PATCHES, hertz_simple_kernel, pack

__all__ = ["HertzSimple"]


@builtin_model
class HertzSimple(ContactModel):
    """Cheap model: 2-D vertical gap, one Hertz ellipse per interference region, Kalker linear creep.

    Parameters
    ----------
    grid_step : float or None
        Lateral grid step of the gap computation [m]; None picks half the finer of
        the two profiles' median point spacings, clipped to [0.02, 0.25] mm.
    b_floor : float
        Floor of the lateral curvature sum B [1/m] (conformal contact guard).
    damping : float
        Linear normal damping coefficient [N s/m] (0: purely elastic).
    creep : bool
        Compute creep forces (False: normal forces only).
    backend : {"numba", "python"}
        The compiled kernel, or the Python reference it is tested against.

    See the module docstring for the equations and sign conventions.
    """

    name = "hertz-simple"
    description = ("Cheap baseline: vertical gap (yawed wheel curve), one Hertz ellipse per interference region, "
                   "Kalker linear creep (SHE-saturated).")

    parameters = {
        "grid_step": Param.number("m", ge=1e-6, le=2e-3, none_ok=True,
                                  doc="lateral grid step; none: half the finer profile spacing"),
        "b_floor": Param.number("1/m", gt=0, le=1e3, doc="floor of the lateral curvature sum B"),
        "damping": Param.number("N s/m", ge=0, le=1e7, doc="linear normal damping"),
        "creep": Param.flag("compute creep forces"),
        "backend": Param.choice("numba", "python", doc="compiled kernel or the Python reference path"),
    }

    def __init__(self, grid_step: float | None = None, b_floor: float = 0.05, damping: float = 0.0, creep: bool = True,
                 backend: str = "numba"):
        self.grid_step = grid_step
        self.b_floor = b_floor
        self.damping = damping
        self.creep = creep
        self.backend = backend

    def tags(self) -> ModelTags:
        return ModelTags(creep_forces=bool(self.creep), spin=bool(self.creep), variable_rail=True,
                         multiple_patches=True, kernel=self.backend == "numba")

    def hertz_limit(self, A: float, B: float, approach: float, material) -> HertzLimit:
        """Hertz itself. Margins 0.1 %: the tabulated Hertz coefficients (1e-5 of the exact ones,
        tests/contact_models/test_hertz.py) and the cubic-spline curvatures of sampled profiles (on a
        circle sampled every 0.25 mm, relative error ~1e-7); the deepest point is refined parabolically,
        exact on a quadratic gap."""
        return HertzLimit(force_rtol=0.001, area_rtol=0.001, source="Hertz (tabulated coefficients)")

    # -- preparation -------------------------------------------------------------------------------
    def _prepare(self) -> None:
        step = self.grid_step
        if step is None:
            rail0 = self.rail.section(self.rail.s_range[0])
            spacing = min(float(np.median(np.diff(self.wheel.u))), float(np.median(np.diff(rail0.u))))
            step = min(max(0.5 * spacing, 2e-5), 2.5e-4)
        from ...geometry.interference import InterferenceGeometry
        self._step = step
        self._ig = InterferenceGeometry(self.wheel, self.rail.section(self.rail.s_range[0]), du=step)
        self._ig_s = None if self.rail.is_constant else self.rail.s_range[0]
        self._rail_k = UniformTable(self._ig.u, self._ig.rail.curvature_at(self._ig.u)[None, :])
        self._E_star = self.material.E_star
        self._G = self.material.G
        self._mu = self.material.mu
        self._kalker_tab = kalker_table(self.material.nu)
        uw = np.linspace(self.wheel.u_min, self.wheel.u_max,
                         max(int(math.ceil((self.wheel.u_max - self.wheel.u_min) / step)) + 1, 4))
        self._wheel_tab = UniformTable(uw, np.array([self.wheel.nominal_radius - self.wheel.z_at(uw),
                                                     self.wheel.curvature_at(uw)]))
        track = pack_rail(self.rail, step)
        n_grid = max(int(track[10][1].shape[1]), int(track[2][0].size), self._ig.u.size)
        self._packed = pack(self, wheel_arrays(self._ig), track, hertz_table(), self._kalker_tab.packed,
                            self._wheel_tab.packed, self._rail_k.packed, n_grid)
        self._data = self._packed.data
        self._row = np.zeros(N_POSE)
        self._buf = np.zeros((MAX_PATCHES, N_PATCH))
        self._evaluate_compiled(WheelRailPose(s=self.rail.s_range[0], vertical=-1e-5))  # compile or load now

    def kernel(self) -> CompiledKernel:
        super().kernel()
        return CompiledKernel(fn=hertz_simple_kernel, data=self._data, max_patches=MAX_PATCHES, errors=ERRORS)

    def _evaluate_compiled(self, pose: WheelRailPose) -> ContactResult:
        n = hertz_simple_kernel(pose_row(pose, self._row), self._data, self._buf)
        if n < 0:
            raise PoseError(ERRORS.get(n, f"hertz-simple: kernel error {n}"))
        return ContactResult(patches=patches_from_rows(self._buf, n))

    def _geometry_at(self, s: float):
        """Interference geometry of the rail section at s (cached; re-sampled only when s changes)."""
        if self._ig_s is not None and s != self._ig_s:
            section = self.rail.section(s)
            if section is not self._ig.rail:
                self._ig = self._ig.with_rail(section)
            self._ig_s = s
        return self._ig

    # -- evaluation --------------------------------------------------------------------------------
    def _evaluate(self, pose: WheelRailPose) -> ContactResult:
        if self.backend == "numba":
            return self._evaluate_compiled(pose)
        ig = self._geometry_at(pose.s)
        sep, regions = ig.interference(pose.lateral, pose.vertical, pose.roll, pose.yaw)
        if not regions:
            return ContactResult(patches=())
        patches = []
        for r in regions:
            p = self._patch(pose, ig, r)
            if p is not None:
                patches.append(p)
        return ContactResult(patches=tuple(patches))

    def _patch(self, pose, ig, reg):
        delta_v = reg.penetration
        if not delta_v > 0.0:
            return None
        u_r, u_w, z_r, gamma = reg.u_rail, reg.u_wheel, reg.z_rail, reg.contact_angle
        cg, sg = math.cos(gamma), math.sin(gamma)
        k_r = self._rail_k(u_r)[0] if self.rail.is_constant else float(ig.rail.curvature_at(u_r))
        R, k_w = self._wheel_tab(u_w)
        A = cg / (2.0 * R)
        B = max(0.5 * (k_w - k_r), self.b_floor)
        m, n, r = hertz_coefficients_fast(A, B)
        delta = delta_v * cg
        K_H = (4.0 * self._E_star / 3.0) / math.sqrt(A + B) / r**1.5

        # kinematics of the wheel material at the contact point (module docstring)
        V, Om = pose.speed, pose.spin
        du, dz = u_r - pose.lateral, z_r - pose.vertical
        cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
        v_x = V - Om * R * cy
        v_u = pose.lateral_rate - Om * R * sy - pose.roll_rate * dz
        v_z = pose.vertical_rate + pose.roll_rate * du
        delta_rate = v_u * sg - v_z * cg

        N = K_H * delta**1.5 + self.damping * delta_rate
        if not N > 0.0:
            return None
        Q = 3.0 * N / (4.0 * self._E_star * (A + B))
        q3 = Q ** (1.0 / 3.0)
        if A <= B:
            a, b = m * q3, n * q3
        else:
            a, b = n * q3, m * q3
        area = math.pi * a * b
        p0 = 1.5 * N / area

        xi = v_x / V
        eta = (v_u * cg + v_z * sg) / V
        phi = (pose.yaw_rate * cg - Om * sg) / V
        Fx = Fy = Mz = 0.0
        if self.creep:
            C11, C22, C23, C33 = self._kalker(a / b)
            Gab = self._G * a * b
            sab = math.sqrt(a * b)
            Fx = -Gab * C11 * xi
            Fy = -Gab * (C22 * eta + sab * C23 * phi)
            Mz = Gab * sab * (C23 * eta - sab * C33 * phi)
            F = math.hypot(Fx, Fy)
            muN = self._mu * N
            if F > 0.0:
                beta = F / muN if muN > 0 else math.inf
                Fs = muN * (beta - beta * beta / 3.0 + beta**3 / 27.0) if beta <= 3.0 else muN
                eps = Fs / F
                Fx, Fy, Mz = Fx * eps, Fy * eps, Mz * eps
        return ContactPatch(
            y_wheel=u_w, y_rail=u_r, z_rail=z_r, dx=reg.dx, contact_angle=gamma, penetration=delta,
            penetration_rate=delta_rate, area=area, normal_force=N, creepage_x=xi, creepage_y=eta,
            spin_creepage=phi, creep_force_x=Fx, creep_force_y=Fy, spin_moment=Mz, a=a, b=b, max_pressure=p0)

    def _kalker(self, a_over_b: float):
        """C11, C22, C23, C33 for the ellipse shape a/b (tabulated in ``_prepare``)."""
        return tuple(self._kalker_tab(math.log(a_over_b)))
