"""The bogie + co-running-track system: parameters, state, equations of motion, static equilibrium, energy.

Model (issue 5; DESIGN.md "Track and vehicle", readings 4-6)
------------------------------------------------------------
* Bogie frame: 6 DOF (x, y, z, roll, pitch, yaw) in the track-following frame at ``s_b``.
* Two wheelsets, each 6 DOF (x, y, z, roll, yaw and the free spin rate) in the frame at
  ``s_b +- L_w/2``; the spin equation ``I_y dw/dt = M . e_axle`` lets the longitudinal creep
  forces set the spin; gyroscopic coupling ``I_y w (yaw rate + Omega)`` in roll and
  ``-I_y w roll rate`` in yaw.
* A co-running track under each wheelset, moving with it: left and right rail (lateral,
  vertical) on pads, a sleeper-ballast mass (lateral, vertical, roll) on the ballast.
  Reading (not in the paper): the Table 3 pad *and* ballast values are per rail seat, the
  ballast springs sit under the rail seats at +-D/2 (so the sleeper roll stiffness is
  k_sz D^2/2 and the lateral ballast stiffness 2 k_sy); the track masses carry no frame
  inertial terms (they stand for track that does not travel with the vehicle).
* Primary suspension (reading 5): per axlebox a longitudinal, a lateral and a vertical
  point-to-point spring-damper (force along the line joining the attachment points, so
  the vertical preload gives its geometric lateral stiffness -P/L_z). Attachment points:
  every spring starts at the axlebox centre (x_i, +-L_a, z_w); its frame end is displaced
  from it by the spring's length along its axis: longitudinal towards the bogie centre
  (L_x), lateral towards the track centre line (L_y), vertical upwards (L_z mounted, so
  the frame end is at z_w + L_z = 0.88 m, i.e. 0.28 m above the frame centre of mass at
  z_b). Undeformed lengths L_x, L_y, L_z0 (preload only in the vertical springs).
* Gravity on every body. Frame inertial terms (centripetal, Coriolis, Euler) of each
  body's own moving frame.
* Wheel-rail contact: the exact pose of each wheel profile relative to its rail profile
  (rotation matrices, see :func:`benchmark.dynamics._kernels.wheel_poses`), one contact
  model instance per rail, forces and moments applied to the wheelset, the reaction
  (lateral, vertical) to the rail.

Pose conventions passed to the contact models (besides contact_models/types.py):
``yaw_rate`` is the wheelset's angular velocity about z relative to the rail *material*,
i.e. ``sign * (d yaw/dt + kappa V)`` (what the spin creepage needs); ``speed`` is the ground
velocity of the wheel centre along the rail, ``V (1 - kappa y_c) + dx_c/dt``.
"""

from __future__ import annotations

import copy
import math
import operator
import time
from dataclasses import dataclass

import numpy as np

from contact_models import ContactResult, PoseError, WheelRailPose
from contact_models import kernel as KL

from . import _compiled as CC
from . import _kernels as K
from .base import STATIC_WHEEL_LOAD_N, WHEELS, G, SimulationDiverged, state_names  # noqa: F401 (re-exported)

__all__ = ["BogieTrackSystem", "SimulationDiverged", "WHEELS", "state_names", "STATIC_WHEEL_LOAD_N",
           "CONTACT_PATHS"]

#: How the contact models are called: "auto" (compiled when every model has a kernel, else the
#: object path), "compiled" (every model must have a kernel), "object" (``evaluate``, the reference).
CONTACT_PATHS = ("auto", "compiled", "object")

def _param_vector(scn) -> np.ndarray:
    b, tr = scn.bogie, scn.track
    P = np.zeros(K.N_PARAMS)
    vals = {
        K.P_MW: b.m_w, K.P_IWX: b.I_w_roll, K.P_IWY: b.I_w_pitch, K.P_IWZ: b.I_w_yaw, K.P_R0: b.z_w,
        K.P_MB: b.m_b, K.P_IBX: b.I_b_roll, K.P_IBY: b.I_b_pitch, K.P_IBZ: b.I_b_yaw, K.P_ZB: b.z_b,
        K.P_LW: b.L_w, K.P_LA: b.L_a, K.P_KX: b.k_x, K.P_CX: b.c_x, K.P_LX: b.L_x, K.P_KY: b.k_y,
        K.P_CY: b.c_y, K.P_LY: b.L_y, K.P_KZ: b.k_z, K.P_CZ: b.c_z, K.P_LZ: b.L_z, K.P_LZ0: b.L_z0,
        K.P_V: b.speed, K.P_MR: tr.m_r, K.P_MS: tr.m_s, K.P_IS: tr.I_s_roll, K.P_D: tr.D,
        K.P_KPY: tr.k_py, K.P_CPY: tr.c_py, K.P_KPZ: tr.k_pz, K.P_CPZ: tr.c_pz, K.P_KSY: tr.k_sy,
        K.P_CSY: tr.c_sy, K.P_KSZ: tr.k_sz, K.P_CSZ: tr.c_sz, K.P_G: G,
    }
    for k, v in vals.items():
        P[k] = float(v)
    return P


@dataclass
class CurveTable:
    """Curvature on a uniform grid (breakpoints of the layout on grid points) and the exact heading.

    Attributes
    ----------
    s0 : float
        First grid point [m].
    h : float
        Grid spacing [m].
    kappa : numpy.ndarray
        Curvature at the grid points [1/m].
    theta : numpy.ndarray
        Heading at the grid points [rad] (exact for piecewise-linear curvature).
    """

    s0: float
    h: float
    kappa: np.ndarray
    theta: np.ndarray

    @classmethod
    def from_layout(cls, layout, s_min: float, s_max: float, h: float = 0.05) -> "CurveTable":
        from scenarios.geometry import curvature

        k0 = math.floor(s_min / h) - 2
        k1 = math.ceil(s_max / h) + 2
        s = np.arange(k0, k1 + 1) * h
        kap = np.asarray(curvature(layout, s), dtype=float) * np.ones_like(s)
        th = np.concatenate([[0.0], np.cumsum(0.5 * h * (kap[1:] + kap[:-1]))])
        return cls(float(s[0]), float(h), np.ascontiguousarray(kap), np.ascontiguousarray(th))

    def scaled(self, f: float) -> "CurveTable":
        return CurveTable(self.s0, self.h, self.kappa * f, self.theta * f)


_MAXP = 6
_SIDES = ("left", "right", "left", "right")
_POSE_KEYS = ("s", "lateral", "vertical", "roll", "yaw", "lateral_rate", "vertical_rate", "roll_rate", "yaw_rate",
              "speed", "spin", "radius")
_new_object = object.__new__


def _make_pose(values, side) -> WheelRailPose:
    """A WheelRailPose from the kernel's row, filled without the frozen dataclass's per-field
    ``object.__setattr__`` calls (a third of the dynamics' own cost per evaluation); the
    contact model's ``evaluate`` validates it as usual."""
    p = _new_object(WheelRailPose)
    d = p.__dict__
    d.update(zip(_POSE_KEYS, values))
    d["side"] = side
    return p


#: repairs of a kernel error (CompiledKernel.recover) tried for one evaluation before it is an error
_RETRIES = 3

#: every scalar ContactPatch field in the patch-row order of contact_models.kernel
_patch_values = operator.attrgetter(*KL.PATCH_COLUMNS)


def _c(y) -> np.ndarray:
    """y as the C-contiguous float64 vector the compiled entries were compiled for (they do not check)."""
    return y if (type(y) is np.ndarray and y.dtype == np.float64 and y.flags.c_contiguous) else \
        np.ascontiguousarray(y, dtype=np.float64)


def _kernels_of(models: dict):
    """(left, right) CompiledKernel when both prepared models offer one, else None."""
    ks = (models["left"].kernel(), models["right"].kernel())
    return None if any(k is None for k in ks) else ks


class BogieTrackSystem:
    """Equations of motion of the bogie on its two co-running tracks with four contact calls each.

    Parameters
    ----------
    scenario : scenarios.model.Scenario
        Parameters (SI).
    models : dict
        ``{"left": ContactModel, "right": ContactModel}``, prepared on that rail.
    s_b0 : float
        Track coordinate of the bogie centre at t = 0 [m].
    curve : CurveTable, optional
        Curvature table; built from ``scenario.layout`` over the run when omitted.
    t_end : float
        Expected end time [s] (sizes the curvature table).
    contact_path : {"auto", "compiled", "object"}
        ``auto``: the compiled path when both models offer a kernel (each evaluation is one
        compiled call: poses, four kernels, loads, derivatives), else the object path
        (``evaluate`` per wheel, the reference, and the only path for models without a kernel).
    """

    def __init__(self, scenario, models: dict, s_b0: float, curve: CurveTable | None = None, t_end: float = 10.0,
                 contact_path: str = "auto"):
        self.scenario = scenario
        self.P = _param_vector(scenario)
        self.V = float(scenario.bogie.speed)
        self.R0 = float(scenario.bogie.z_w)
        self.s_b0 = float(s_b0)
        self.models = models
        self._side_models = (models["left"], models["right"], models["left"], models["right"])
        if contact_path not in CONTACT_PATHS:
            raise ValueError(f"contact_path must be one of {', '.join(CONTACT_PATHS)}, got {contact_path!r}")
        kernels = None if contact_path == "object" else _kernels_of(models)
        if contact_path == "compiled" and kernels is None:
            missing = sorted({m.name for m in models.values() if m.kernel() is None})
            raise ValueError(f"contact_path 'compiled': model {', '.join(missing)} has no compiled kernel")
        self.poses = np.zeros((4, K.N_POSE))
        self.frames = np.zeros((4, K.N_FRAME))
        self.npat = np.zeros(4, dtype=np.int64)
        self.fw = np.zeros((4, 6))
        self.susp = np.zeros((4, 3))
        self._dy = np.zeros(K.NSTATE)
        #: compiled-path counters: equations-of-motion evaluations, kernel calls (see _compiled)
        self.counters = np.zeros(2, dtype=np.int64)
        self.err = np.zeros(4, dtype=np.int64)
        self._last_results: list[ContactResult] = [ContactResult()] * 4
        self.last_pose_objects: list[WheelRailPose | None] = [None] * 4
        self._n_rhs = 0
        self.last_t, self.last_y = None, None
        self.max_penetration = 0.0
        #: kernels a model replaced during the run (``CompiledKernel.recover``, e.g. extended tables)
        self.n_kernel_recoveries = 0
        if curve is None:
            L = scenario.bogie.L_w
            curve = CurveTable.from_layout(scenario.layout, s_b0 - L - 1.0, s_b0 + self.V * t_end + L + 1.0)
        self.compile_time_s = 0.0           # the dynamics' compiled entries (compiled or loaded from cache)
        self.kernel_compile_time_s = 0.0    # the models' kernels for their signatures (idem)
        t_c = time.perf_counter()
        self.kernels = None
        self.pat = np.zeros((4, _MAXP, KL.N_PATCH))
        self._bufs = (self.poses, self.frames, self.pat, self.npat, self.fw, self.susp, self.counters)
        self.curve = curve
        self._cargs = (curve.s0, curve.h, curve.kappa, curve.theta)
        if kernels is not None:
            self._install_kernels(kernels)
        self.compile_time_s = time.perf_counter() - t_c - self.kernel_compile_time_s if self.compiled else 0.0

    def _install_kernels(self, kernels) -> None:
        """Use ``(left, right)`` CompiledKernel: first-class function values, patch buffer rows,
        compiled entries (compiled now, or found in memory or in Numba's cache)."""
        #: per wheel (leading-left, leading-right, trailing-left, trailing-right): CompiledKernel, or None
        self.kernels = (kernels[0], kernels[1], kernels[0], kernels[1])
        maxp = max(k.max_patches for k in kernels)
        if self.pat.shape[1] != maxp:
            self.pat = np.zeros((4, maxp, KL.N_PATCH))
        self._bufs = (self.poses, self.frames, self.pat, self.npat, self.fw, self.susp, self.counters)
        t_k = time.perf_counter()
        # the trailing wheels get their own copy of their side's data (tables and work buffers), as if each
        # wheel had its own model instance: a kernel's warm starts (voco-like's depth, the held rail section)
        # then follow one wheel instead of alternating between two; the results do not depend on them
        self._ka = (CC.kernel_function(kernels[0], self.poses[0], self.pat[0]), kernels[0].data,
                    CC.kernel_function(kernels[1], self.poses[1], self.pat[1]), kernels[1].data,
                    copy.deepcopy(kernels[0].data), copy.deepcopy(kernels[1].data))
        self.kernel_compile_time_s += time.perf_counter() - t_k
        self._contact_all = None
        self.set_curve(self.curve)
        # compiled entry for calls from Python (static equilibrium, the scipy loop, diagnostics)
        self._eom = CC.entry_point(CC.eom, (0.0, self._dy, self._sysa, self._ka, self._bufs, self.err, self._dy))

    def recover(self) -> bool:
        """After a kernel error (``self.err``): ask the wheel's model to repair it
        (``CompiledKernel.recover(code, pose_row)``, e.g. voco-like extends its tables) and use
        the kernel it returns from now on. Returns whether there is a new kernel to retry with."""
        if not self.compiled or int(self.err[0]) != CC.E_KERNEL:
            return False
        w, code = int(self.err[1]), int(self.err[2])
        hook = self.kernels[w].recover
        if hook is None:
            return False
        new = hook(code, self.poses[w].copy())
        if new is None:
            return False
        side = w % 2
        kernels = [self.kernels[0], self.kernels[1]]
        kernels[side] = new
        self._install_kernels(kernels)
        self.n_kernel_recoveries += 1
        return True

    @property
    def compiled(self) -> bool:
        """Whether the contact runs through the models' compiled kernels (else through ``evaluate``)."""
        return self.kernels is not None

    @property
    def n_rhs(self) -> int:
        """Equations-of-motion evaluations since the last reset (``system.n_rhs = 0``)."""
        return self._n_rhs + int(self.counters[CC.C_RHS])

    @n_rhs.setter
    def n_rhs(self, value: int) -> None:
        self._n_rhs = int(value)
        self.counters[CC.C_RHS] = 0

    @property
    def n_contact_calls(self) -> int:
        """Contact evaluations (``evaluate`` calls of the models plus kernel calls) since the models'
        stats and :meth:`reset_counters` were last reset."""
        return sum(m.stats.n_calls for m in self.models.values()) + int(self.counters[CC.C_CONTACT])

    def reset_counters(self) -> None:
        """Zero every call counter (the models' stats, the kernel calls, the evaluations)."""
        for m in self.models.values():
            m.reset_stats()
        self.counters[:] = 0
        self._n_rhs = 0

    @property
    def last_results(self) -> list[ContactResult]:
        """The contact of each wheel at the last evaluation (built from the patch buffer on the compiled path)."""
        if self.compiled:
            return [ContactResult(patches=KL.patches_from_rows(self.pat[w], self.npat[w])) for w in range(4)]
        return self._last_results

    @last_results.setter
    def last_results(self, value) -> None:
        self._last_results = value

    # -- configuration ---------------------------------------------------------------------------
    def set_curve(self, curve: CurveTable) -> None:
        self.curve = curve
        self._cargs = (curve.s0, curve.h, curve.kappa, curve.theta)
        if self.compiled:
            base = (self.P, self.s_b0) + self._cargs
            self._sysa = base + (CC.dynamics_functions(base, self._bufs, self._dy),)

    def s_bogie(self, t: float) -> float:
        """Track coordinate of the bogie frame origin at time t [m]."""
        return self.s_b0 + self.V * t

    # -- contact ----------------------------------------------------------------------------------
    def compute_poses(self, t: float, y: np.ndarray) -> np.ndarray:
        """Fill and return ``self.poses`` (4 x N_POSE, the kernel pose rows) for state y at time t."""
        K.wheel_poses(t, y, self.P, self.s_b0, *self._cargs, self.poses, self.frames)
        return self.poses

    def contact(self, t: float, y: np.ndarray, wheels=(0, 1, 2, 3)) -> list[ContactResult]:
        """Evaluate the contact models for the wheels in ``wheels`` and fill the patch buffer."""
        if self.compiled:
            return self._contact_compiled(t, y, wheels)
        K.wheel_poses(t, y, self.P, self.s_b0, *self._cargs, self.poses, self.frames)
        rows = self.poses.tolist()
        res = self._last_results = list(self._last_results)
        pobj = self.last_pose_objects = list(self.last_pose_objects)
        pat = self.pat
        for w in wheels:
            pose = _make_pose(rows[w], _SIDES[w])
            try:
                out = self._side_models[w].evaluate(pose)
            except PoseError as exc:
                raise PoseError(f"{' '.join(WHEELS[w])} wheel: {exc}") from exc
            pobj[w] = pose
            res[w] = out
            patches = out.patches
            n = len(patches)
            if n > pat.shape[1]:
                self.pat = pat = np.concatenate([pat, np.zeros((4, n, KL.N_PATCH))], axis=1)
                self._bufs = (self.poses, self.frames, self.pat, self.npat, self.fw, self.susp, self.counters)
            pw = pat[w]
            for k, p in enumerate(patches):
                pw[k] = _patch_values(p)
            self.npat[w] = n
        return res

    def _retry(self) -> bool:
        ok = self.recover()
        if ok and self._contact_all is None:
            self._contact_all = CC.entry_point(CC.contact_all, (0.0, self._dy, self._sysa, self._ka, self._bufs, 0,
                                                                self.err))
        return ok

    def _contact_compiled(self, t, y, wheels):
        if self._contact_all is None:
            self._contact_all = CC.entry_point(CC.contact_all, (0.0, self._dy, self._sysa, self._ka, self._bufs, 0,
                                                                self.err))
        for w in ((-1,) if tuple(wheels) == (0, 1, 2, 3) else wheels):     # -1: all four in one call
            for attempt in range(_RETRIES + 1):
                if self._contact_all(float(t), _c(y), self._sysa, self._ka, self._bufs, w, self.err) >= 0:
                    break
                if attempt == _RETRIES or not self._retry():
                    raise PoseError(CC.describe_error(self.err, self.kernels, self.poses))
        rows = self.poses.tolist()
        self.last_pose_objects = [_make_pose(rows[w], _SIDES[w]) for w in range(4)]
        return self.last_results

    # -- equations of motion ----------------------------------------------------------------------
    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt at (t, y) [SI]; four contact-model calls (one compiled call on the compiled path)."""
        self.last_t, self.last_y = t, y
        if self.compiled:
            for attempt in range(_RETRIES + 1):
                if self._eom(float(t), _c(y), self._sysa, self._ka, self._bufs, self.err, self._dy) >= 0:
                    break
                if attempt == _RETRIES or not self._retry():
                    raise PoseError(CC.describe_error(self.err, self.kernels, self.poses))
            return self._dy.copy()
        self._n_rhs += 1
        self.contact(t, y)
        K.contact_loads(self.frames, self.pat, self.npat, self.fw)
        K.derivatives(t, y, self.P, self.s_b0, *self._cargs, self.fw, self._dy, self.susp)
        return self._dy.copy()

    # -- static equilibrium -----------------------------------------------------------------------
    def nominal_state(self) -> np.ndarray:
        """Zero displacements and velocities, spin V/R0."""
        y = np.zeros(K.NSTATE)
        for i in range(2):
            y[K.VW[i] + 5] = self.V / self.R0
        return y

    def static_equilibrium(self, t0: float = 0.0, y0: np.ndarray | None = None, solve_spin: bool | None = None,
                           tol: float = 1e-6, accept: float | None = None,
                           continuation: int = 4) -> tuple[np.ndarray, dict]:
        """State at rest in the moving frame at time t0 (:func:`benchmark.dynamics.static.static_equilibrium`)."""
        from .static import static_equilibrium

        return static_equilibrium(self, t0, y0=y0, solve_spin=solve_spin, tol=tol, accept=accept,
                                  continuation=continuation)


    # -- diagnostics ------------------------------------------------------------------------------
    def suspension_forces(self, t: float, y: np.ndarray) -> np.ndarray:
        """Spring-damper force magnitudes (tension positive) [N], shape (4 axleboxes, 3 = x, y, z)."""
        self.rhs(t, y)
        return self.susp.copy()

    def wheel_loads(self, t: float, y: np.ndarray) -> np.ndarray:
        """Total contact force on each wheel in its wheelset frame (Fx, Fy, Fz) [N], shape (4, 3)."""
        self.rhs(t, y)
        return self.fw[:, :3].copy()

    def energy(self, t: float, y: np.ndarray, contact_potential=None) -> dict:
        """Mechanical energy [J] relative to the moving frame (meaningful on tangent track).

        Kinetic energy of every body (diagonal inertia, spin included), gravity, suspension and
        track springs, and the contact potential: ``contact_potential(pose, result)`` if given,
        else ``2/5 N delta`` per patch (exact for Hertzian laws ``N = K delta^1.5``).
        """
        scn = self.scenario
        b, tr = scn.bogie, scn.track
        g = G
        q, v = y[:K.NQ], y[K.NQ:]
        T = 0.5 * b.m_b * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
        T += 0.5 * (b.I_b_roll * v[3] ** 2 + b.I_b_pitch * v[4] ** 2 + b.I_b_yaw * v[5] ** 2)
        Ug = b.m_b * g * (b.z_b + q[2])
        for i in range(2):
            vw = v[6 + 6 * i: 12 + 6 * i]
            T += 0.5 * b.m_w * (vw[0] ** 2 + vw[1] ** 2 + vw[2] ** 2)
            T += 0.5 * (b.I_w_roll * vw[3] ** 2 + b.I_w_yaw * vw[4] ** 2 + b.I_w_pitch * vw[5] ** 2)
            Ug += b.m_w * g * (b.z_w + q[K.QW[i] + 2])
        Utr = 0.0
        hD = 0.5 * tr.D
        for i in range(2):
            qt = K.QT[i]
            vt = v[18 + 7 * i: 25 + 7 * i]
            T += 0.5 * tr.m_r * float(np.sum(vt[:4] ** 2)) + 0.5 * tr.m_s * (vt[4] ** 2 + vt[5] ** 2)
            T += 0.5 * tr.I_s_roll * vt[6] ** 2
            ys, zs, phs = q[qt + 4], q[qt + 5], q[qt + 6]
            Ug += tr.m_r * g * (q[qt + 1] + q[qt + 3]) + tr.m_s * g * zs
            for j, sg in ((0, 1.0), (1, -1.0)):
                zseat = zs + sg * hD * phs
                Utr += 0.5 * tr.k_py * (q[qt + 2 * j] - ys) ** 2 + 0.5 * tr.k_pz * (q[qt + 2 * j + 1] - zseat) ** 2
                Utr += 0.5 * tr.k_sy * ys ** 2 + 0.5 * tr.k_sz * zseat ** 2
        Us = self._suspension_energy(t, y)
        res = self.contact(t, y)
        Uc = 0.0
        for w in range(4):
            if contact_potential is not None:
                Uc += contact_potential(self.last_pose_objects[w], res[w])
            else:
                Uc += sum(0.4 * p.normal_force * p.penetration for p in res[w].patches)
        return {"kinetic": T, "gravity": Ug, "track_springs": Utr, "suspension": Us, "contact": Uc,
                "total": T + Ug + Utr + Us + Uc}

    def _suspension_energy(self, t: float, y: np.ndarray) -> float:
        """Elastic energy of the 12 primary springs [J] (from the spring forces with dampers off)."""
        b = self.scenario.bogie
        P0 = self.P.copy()
        try:
            self.P[K.P_CX] = self.P[K.P_CY] = self.P[K.P_CZ] = 0.0
            yz = y.copy()
            yz[K.NQ:] = 0.0
            self.fw[:] = 0.0
            K.derivatives(t, yz, self.P, self.s_b0, *self._cargs, self.fw, self._dy, self.susp)
        finally:
            self.P[:] = P0
        ks = np.array([b.k_x, b.k_y, b.k_z])
        # f = k (l - l0)  =>  U = f^2 / (2 k)
        return float(np.sum(self.susp ** 2 / (2.0 * ks[None, :])))
