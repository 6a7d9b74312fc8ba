"""``kp-fastsim``: the VI-Rail pipeline of the paper (Sections 2.1-2.5), rebuilt from its description.

VI-Rail's documentation is the paper's only source ([52]); where it is silent the
choices below are ours and are said so.

Per ``evaluate(pose)``
----------------------
1. **Rail at s** (Fig. 1a): ``rail.section(pose.s)``, the rail surface's own
   interpolation (cubic splines per segment on the crossing: pass the spline surface).
   The section is treated as locally straight.
2. **Online detection, 2-D + yaw correction** (:mod:`contact_models.geometry.interference`):
   the wheel profile is rolled and shifted; the yawed wheel circles give the min-over-x
   vertical gap and the lead ``dx`` of every lateral point (Fig. 2b). Each ``g < 0``
   interval is **one** interference region, used whole (Fig. 5b; no split at local
   maxima, unlike MUBODyn). Its penetration is ``delta0 = -min(g) cos(g0)`` (vertical
   overlap projected on the normal of the deepest point).
3. **Patch**: Kik-Piotrowski (:func:`contact_models.normal.kik_piotrowski.kik_piotrowski`)
   on the whole region, virtual penetration ``eps delta0`` (eps = 0.55), strips one grid
   step ``grid_step`` wide; the connected parts of the virtual penetration are the patches.
   Each strip is cut into ``cells_x`` cells along x: the patch is discretised into
   cells (Fig. 6b).
4. **Normal force**: the KP force ``N_KP`` (Boussinesq displacement condition) plus the
   "Hertzian damping ratio" term. VI-Rail does not disclose that law; our reading (B's
   :func:`contact_models.normal.dissipation.damping_ratio_force`): the KP region behaves
   like a Hertz spring ``K delta^1.5`` with ``K = N_KP / delta0^1.5``, whose linearised
   stiffness is ``k = 1.5 N_KP / delta0``, damped at ``damping_ratio`` of its critical
   damping with the mass ``m_eff``::

       N = max(0, N_KP + 2 zeta sqrt(1.5 N_KP / delta0 * m_eff) d(delta0)/dt)

   ``d(delta0)/dt`` is the approach rate of the wheel point at the region's deepest point
   (rigid-body kinematics of the wheel surface point; plus the rail's rise ``V dz_r/ds cos g`` on variable rails,
   a forward difference over 1 mm of the sections' heights). The
   region's patches share N in proportion to their KP forces; the KP pressure of each is
   scaled by the same ratio.
5. **Creep forces**: FASTSIM (Kalker's strip-wise algorithm, elliptic traction bound = the
   KP pressure itself, semi-elliptic along each strip) on the cells, with the creepages
   at each cell (Fig. 6b): per strip the *local* longitudinal creepage from the local
   rolling radius R(u_w) of the wheel point above it, the local lateral creepage and the
   local spin from the local contact angle ``g_j = atan(dz_r/du_r)``; along the strip the
   spin adds ``phi_j x`` to the lateral rigid slip. (The lateral variation of the
   longitudinal slip that spin causes in an elliptic patch, ``-phi y``, is already in the
   local rolling radii, so it is not added again.) Flexibilities
   ``L1 = 8a/(3 C11 G)``, ``L2 = 8a/(3 C22 G)``, ``L3 = pi a sqrt(a/b)/(4 C23 G)`` of the
   patch's equivalent ellipse (area and width kept: ``b = W/2``, ``a = area/(pi b)``). The
   cell forces are summed in the patch's tangent plane (the KP patch is planar). The spin
   moment is taken about the patch's reference point (deepest point, x = dx).

Kinematics: as :func:`contact_models.pipelines.mubodyn_like.creepages` (exact rigid-body
slip relative to the fixed rail of the wheel surface point vertically above/below each rail
grid point, so that pure rolling at the local radius R(u_w) gives xi = 0), evaluated per
strip in a compiled loop; the reported creepages are those of the deepest point.

Frames and signs: :mod:`contact_models.types`; forces on the wheel oppose the slip.
"""

from __future__ import annotations

import math

import numpy as np

from ...base import ContactModel, HertzLimit, ModelTags
from ...geometry.detection import wheel_arrays
from ...geometry.interference import SectionGeometry
from ...geometry.kinematics import point_slip_python
from ...geometry.rail_track import pack_rail
from ...kernel import N_PATCH, N_POSE, CompiledKernel, patches_from_rows, pose_row
from ...normal.dissipation import damping_ratio_force
from ...normal.kik_piotrowski import kernel_table, kik_piotrowski
from ...normal.kp_closed_form import kp_vs_hertz, strip_area_error, strip_force_error
from ...params import Param
from ...registry import builtin_model
from ...tangential.fastsim import FB_ROWS
from ...tangential.kalker import kalker_table
from ...types import ContactPatch, ContactResult, PoseError, WheelRailPose
from ._kernel import ERRORS, MAX_PATCHES, creep_strips, fastsim_cells, kp_fastsim_kernel, pack

__all__ = ["KPFastsim", "cell_fastsim", "strip_creepages"]


def strip_creepages(pose: WheelRailPose, u_r, z_r, slope, dx, R0: float):
    """Local creepages (xi [-], eta [-], phi [1/m]) at rail points ``u_r`` (compiled loop).

    The rigid-body kinematics of :mod:`contact_models.geometry.kinematics` (wheel surface point on the
    rail, zero penetration), one value per strip: ``u_r, z_r`` [m] the rail points, ``slope`` dz_r/du_r
    there, ``dx`` [m] their lead ahead of the wheel centre, ``R0`` [m] the nominal radius.
    """
    c = lambda a: np.ascontiguousarray(np.atleast_1d(a), dtype=float)  # noqa: E731
    u_r, z_r, slope, dx = c(u_r), c(z_r), c(slope), c(dx)
    n = u_r.size
    xi, eta, phi = np.empty(n), np.empty(n), np.empty(n)
    creep_strips(pose_row(pose), float(R0), u_r, z_r, slope, dx, n, xi, eta, phi)
    return xi, eta, phi


def cell_fastsim(y, w, half_length, x_mid, p_max, xi, eta, phi, L1, L2, L3, mu, nx: int = 20, N: float = 0.0):
    """FASTSIM on cells of a strip-wise patch with per-strip (local) creepages (compiled).

    Parameters
    ----------
    y : numpy.ndarray
        Lateral strip centres relative to the reference point [m] (lever arm of Mz).
    w : float
        Strip width [m].
    half_length, x_mid : numpy.ndarray
        Strip half-lengths and centres along x relative to the reference point [m].
    p_max : numpy.ndarray
        Amplitude of the semi-elliptic pressure along each strip [Pa]; the traction bound
        is ``mu p_max sqrt(1 - s^2)``.
    xi, eta : numpy.ndarray
        Local longitudinal and lateral creepage per strip [-].
    phi : numpy.ndarray
        Local spin creepage per strip [1/m] (adds ``phi x`` to the lateral rigid slip).
    L1, L2, L3 : float
        Flexibilities [m/Pa].
    mu : float
        Friction coefficient [-].
    nx : int
        Cells per strip.
    N : float
        Normal force of the patch [N]; if > 0 the cell pressures are rescaled to sum to N
        exactly (the midpoint rule over-integrates the semi-ellipses by ~0.3 % at nx = 20).

    Returns
    -------
    Fx, Fy, Mz, adhesion_fraction : float
        Forces on the wheel [N] (opposing the slip), moment about the reference point
        [N m], fraction of adhering cells [-].
    """
    c = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    y = c(y)
    return fastsim_cells(y, float(w), c(half_length), c(x_mid), c(p_max), c(xi), c(eta), c(phi), y.size,
                         float(L1), float(L2), float(L3), float(mu), int(nx), float(N), np.zeros(int(nx)),
                         np.zeros((FB_ROWS, y.size)))


@builtin_model
class KPFastsim(ContactModel):
    """VI-Rail-like: online 2-D + yaw detection, KP patch from the whole interference, FASTSIM on cells.

    Parameters
    ----------
    eps : float
        Kik-Piotrowski virtual-penetration factor [-], 0 < eps <= 1.
    damping_ratio : float
        "Hertzian damping ratio" zeta [-] of the normal force (our reading, module docstring).
    m_eff : float
        Mass [kg] in the critical damping ``2 sqrt(k m_eff)``; default 906.5 kg, half the
        wheelset mass of the paper's Table 2 (one wheel's share).
    grid_step : float
        Lateral grid step of the detection and strip width of the KP patch [m].
    cells_x : int
        Cells per strip along the rolling direction in FASTSIM [-].
    band : float
        Width of KP's weighted top band for the displacement condition [-]
        (see :mod:`contact_models.normal.kik_piotrowski`; 0 = KP's single point).
    creep : bool
        Compute creep forces.
    rail_rate : bool
        On variable rails add the rail's rise under the moving wheel to the approach rate.
    outline : bool
        Attach the patch outline (x, u_r) to every patch.
    stride : int
        Only every ``stride``-th grid point of the top band is a displacement target (as
        :func:`~contact_models.normal.kik_piotrowski.kik_piotrowski`; 1 = all).
    backend : {"numba", "python"}
        "numba": the compiled kernel (:meth:`kernel`, module ``._kernel``: detection, KP, damping and
        FASTSIM composed from the building blocks' compiled primitives); "python": composed from
        :mod:`contact_models.geometry.interference` and
        :func:`contact_models.normal.kik_piotrowski.kik_piotrowski` on ``rail.section(s)`` (the reference
        the kernel is tested against; several times slower).

    Notes
    -----
    The kernel handles up to 8 interference regions and 8 patches per wheel (far more than a wheel
    has; more patches raise PoseError). It holds the rail along s (:mod:`contact_models.geometry.rail_track`).
    Lateral cells are the detection grid's strips (``grid_step`` wide); ``cells_x`` cells along
    each strip. Instances hold work buffers: use one instance per thread.
    """

    name = "kp-fastsim"
    #: The dynamics builds the crossing with this interpolation along s (VI-Rail: cubic splines per segment).
    rail_interpolation = "spline"
    description = ("VI-Rail-like: online 2-D + yaw detection on the spline rail, Kik-Piotrowski patch from the whole "
                   "interference, KP normal force + Hertzian damping ratio, FASTSIM on the cells (local creepages).")

    parameters = {
        "eps": Param.number(gt=0, le=1, doc="Kik-Piotrowski virtual-penetration factor"),
        "damping_ratio": Param.number(ge=0, le=2, doc="'Hertzian damping ratio' zeta of the normal force"),
        "m_eff": Param.number("kg", gt=0, le=1e4, doc="mass in the critical damping 2 sqrt(k m_eff)"),
        "grid_step": Param.number("m", ge=1e-6, le=2e-3, doc="lateral grid step (strip width)"),
        "cells_x": Param.integer(ge=1, le=1000, doc="FASTSIM cells per strip along x"),
        "band": Param.number(ge=0, le=1, doc="width of KP's top band for the displacement condition"),
        "creep": Param.flag("compute creep forces"),
        "rail_rate": Param.flag("add the rail's rise along s to the approach rate"),
        "outline": Param.flag("attach the patch outline"),
        "stride": Param.integer(ge=1, le=100, doc="every stride-th top-band point is a displacement target"),
        "backend": Param.choice("numba", "python", doc="compiled kernels or the Python reference path"),
    }

    def __init__(self, eps: float = 0.55, damping_ratio: float = 0.1, m_eff: float = 906.5, grid_step: float = 2e-4,
                 cells_x: int = 20, band: float = 0.05, creep: bool = True, rail_rate: bool = True,
                 outline: bool = True, stride: int = 3, backend: str = "numba"):
        self.eps = eps
        self.damping_ratio = damping_ratio
        self.m_eff = m_eff
        self.grid_step = grid_step
        self.cells_x = cells_x
        self.band = band
        self.creep = creep
        self.rail_rate = rail_rate
        self.outline = outline
        self.stride = stride
        self.backend = backend

    def tags(self) -> ModelTags:
        return ModelTags(creep_forces=bool(self.creep), spin=bool(self.creep), variable_rail=True,
                         multiple_patches=True, kernel=self.backend == "numba")

    def hertz_limit(self, A: float, B: float, approach: float, material) -> HertzLimit:
        """KP's closed forms on the Hertzian gap (:func:`~contact_models.normal.kp_closed_form.kp_vs_hertz`:
        +4.8 % force, +10.3 % area on the conformance case); the damping term is 0 at rest.

        Margins: the strip sums over ``grid_step``-wide strips across KP's virtual half-width
        ``b_v = sqrt(eps delta/B)`` (:func:`~contact_models.normal.kp_closed_form.strip_area_error`,
        ``strip_force_error``); on the force 0.5 % more for the weighted top band (< 0.5 %,
        :mod:`~contact_models.normal.kik_piotrowski`) and the strip-influence quadrature, on the area
        0.1 % for the sampled profiles (a circle's quartic gap term over the patch is < 1e-4)."""
        r = kp_vs_hertz(A, B, self.eps)
        b_v = math.sqrt(self.eps * approach / B)
        return HertzLimit(force=r.force, area=r.area, force_rtol=strip_force_error(self.grid_step, b_v) + 0.005,
                          area_rtol=strip_area_error(self.grid_step, b_v) + 0.001,
                          source=f"Kik-Piotrowski with eps = {self.eps:g}, closed forms (kp_closed_form.kp_vs_hertz); "
                                 f"strips {self.grid_step:g} m")

    # -- preparation -----------------------------------------------------------------------------
    def _prepare(self) -> None:
        self._kalker = kalker_table(self.material.nu)
        self._R0 = self.wheel.nominal_radius
        self._sections = SectionGeometry(self.wheel, self.rail, du=self.grid_step)
        geo = self._sections.base
        track = pack_rail(self.rail, self.grid_step)
        n_grid = max(int(track[10][1].shape[1]), int(track[2][0].size), geo.u.size)
        self._packed = pack(self, wheel_arrays(geo), track, kernel_table(), self._kalker.packed, n_grid,
                            bool(self.outline))
        self._data = self._packed.data
        self._row = np.zeros(N_POSE)
        self._buf = np.zeros((MAX_PATCHES, N_PATCH))
        # compile (or load from Numba's disk cache) now, so that the first evaluate is not charged for it
        for v in (-1e-5, -1e-4, -1e-3, -1e-2):
            if self._evaluate_compiled(WheelRailPose(s=self.rail.s_range[0], vertical=v)).patches:
                break

    def kernel(self) -> CompiledKernel:
        super().kernel()
        return CompiledKernel(fn=kp_fastsim_kernel, data=self._data, max_patches=MAX_PATCHES, errors=ERRORS)

    # -- evaluation ------------------------------------------------------------------------------
    def _evaluate(self, pose: WheelRailPose) -> ContactResult:
        if self.backend == "numba":
            return self._evaluate_compiled(pose)
        geo = self._sections.at(pose.s)
        sep = geo.separation(pose.lateral, pose.vertical, pose.roll, pose.yaw)
        regions = geo.regions(sep, split="intervals")
        if not regions:
            return ContactResult(patches=())
        patches = []
        for reg in regions:
            patches.extend(self._region_patches(pose, geo, sep, reg))
        return ContactResult(patches=tuple(patches))

    def _evaluate_compiled(self, pose: WheelRailPose) -> ContactResult:
        row, buf = pose_row(pose, self._row), self._buf
        n = kp_fastsim_kernel(row, self._data, buf)
        if n < 0:
            raise PoseError(ERRORS.get(n, f"kp-fastsim: kernel error {n}"))
        if n == 0:
            return ContactResult(patches=())
        if self.outline:
            ol, ol_n = self._packed.tree[5][4], self._packed.tree[5][5]
            return ContactResult(patches=patches_from_rows(buf, n, outline=[ol[k, :ol_n[k]].copy() for k in range(n)]))
        return ContactResult(patches=patches_from_rows(buf, n))

    def _rise(self, pose, u_r: float, gamma: float, h: float = 1e-3) -> float:
        """V dz_r/ds cos(g) at rail point u_r [m/s].

        Forward difference over h of the section heights at s and s + h, each read by linear
        interpolation between the section's points (the in-u interpolation error largely cancels
        in the difference; no spline is built for the extra section).
        """
        lo, hi = self.rail.s_range
        if not (lo - h <= pose.s <= hi):
            return 0.0
        za = float(self.rail.section(pose.s).z_linear(u_r))
        zb = float(self.rail.section(pose.s + h).z_linear(u_r))
        if not (math.isfinite(za) and math.isfinite(zb)):
            return 0.0
        return pose.speed * (zb - za) / h * math.cos(gamma)

    def _region_patches(self, pose, geo, sep, reg):
        sol = kik_piotrowski(sep, reg, self.material, eps=self.eps, band=self.band, stride=self.stride)
        N_kp = sol.normal_force
        if not (sol.patches and N_kp > 0.0):
            return []
        delta0 = sol.delta0
        # the wheel surface point above the deepest rail point (vertical overlap removed)
        z_w0 = reg.z_rail - reg.penetration
        xi0, eta0, phi0 = self._point_creepages(pose, reg.u_rail, z_w0, reg.contact_angle, reg.dx)
        rate = self._approach_rate(pose, reg.u_rail, z_w0, reg.contact_angle, reg.dx)
        if self.rail_rate and not self.rail.is_constant:
            rate += self._rise(pose, reg.u_rail, reg.contact_angle)
        K_eq = N_kp / delta0**1.5
        N_region = damping_ratio_force(K_eq, delta0, rate, self.damping_ratio, self.m_eff)
        if not N_region > 0.0:
            return []
        scale = N_region / N_kp
        out = []
        for p in sol.patches:
            N = p.normal_force * scale
            if not N > 0.0:
                continue
            b = 0.5 * p.width
            a = p.area / (math.pi * b)
            Fx = Fy = Mz = 0.0
            xi, eta, phi = xi0, eta0, phi0
            if p.u_max != reg.u_rail:  # a split-off part: creepages at its own deepest point
                i = int(round((p.u_max - sep.u[0]) / sep.du))
                xi, eta, phi = self._point_creepages(pose, p.u_max, float(sep.wheel_height[i]), p.contact_angle, p.dx)
            if self.creep:
                Fx, Fy, Mz = self._creep(pose, sep, p, a, b, scale, N)
            out.append(ContactPatch(
                y_wheel=p.u_wheel, y_rail=p.u_max, z_rail=p.z_rail, dx=p.dx, contact_angle=p.contact_angle,
                penetration=p.penetration, penetration_rate=rate, area=p.area, normal_force=N,
                creepage_x=xi, creepage_y=eta, spin_creepage=phi, creep_force_x=Fx, creep_force_y=Fy,
                spin_moment=Mz, a=a, b=b, max_pressure=p.max_pressure * scale,
                outline=p.outline() if self.outline else None))
        return out

    def _point_creepages(self, pose, u, z, gamma, dx):
        """(xi, eta, phi) of the wheel point (dx, u, z) [m] for the contact angle gamma [rad]."""
        return point_slip_python(pose, dx, u, z, gamma, self._R0)[:3]

    def _approach_rate(self, pose, u, z, g, dx) -> float:
        """-(v . n) of the wheel point (dx, u, z) [m/s] for the normal at angle g, positive approaching."""
        return point_slip_python(pose, dx, u, z, g, self._R0)[3]

    def _creep(self, pose, sep, p, a, b, scale, N):
        """FASTSIM on the cells of KP patch ``p`` (module docstring, step 5): (Fx, Fy, Mz)."""
        C11, C22, C23, _ = self._kalker(math.log(a / b))
        G = self.material.G
        L1 = 8.0 * a / (3.0 * C11 * G)
        L2 = 8.0 * a / (3.0 * C22 * G)
        L3 = math.pi * a * math.sqrt(a / b) / (4.0 * C23 * G)
        h = sep.du
        i0 = int(round((p.u_rail[0] - sep.u[0]) / h))
        sl = slice(i0, i0 + p.u_rail.size)
        dxg = sep.dx
        dx = dxg[sl] if dxg is not None else np.zeros(p.u_rail.size)
        # the wheel surface points above the strips: pure rolling at their own radius R(u_w) gives xi = 0
        z_w = sep.g[sl] + sep.z_rail[sl]
        xi, eta, phi = strip_creepages(pose, p.u_rail, z_w, sep.slope_rail[sl], dx, self._R0)
        y_ref = float(np.interp(p.u_max, p.u_rail, p.y)) if p.u_rail.size > 1 else float(p.y[0])
        pmax = (p.p0 * scale / p.L0) * p.half_length
        Fx, Fy, Mz, _ = cell_fastsim(p.y - y_ref, p.strip_width, p.half_length, p.x_mid - p.dx, pmax, xi, eta, phi,
                                     L1, L2, L3, self.material.mu, int(self.cells_x), N)
        return float(Fx), float(Fy), float(Mz)
