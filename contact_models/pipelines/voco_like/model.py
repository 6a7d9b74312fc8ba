"""``voco-like``: the VOCO pipeline of the paper (Sections 2.1-2.5), rebuilt from its description.

Everything the contact needs is tabulated before the run (``_prepare``, :mod:`.tables`), and
``evaluate`` (the compiled kernel, :mod:`._kernel`) only interpolates the tables and does per-strip
arithmetic (no profile search). Tables are cached on disk.

Tabulation (``_prepare``)
-------------------------
* **Grid.** Lateral positions ``y`` of the wheel-profile origin relative to the rail on the
  lattice ``k lateral_step`` (``lateral_range`` is the range tabulated first; a pose outside the
  tables tabulates the nodes it needs, 5 mm beyond it, and the cache keeps them: so any sweep or
  run gets the range it asks for, and :meth:`VocoLike.run_info` records what was covered) and, on a
  variable rail (crossing), the
  rail's sampled sections ``rail.sampled_s`` (VOCO's resampled profiles, Fig. 1b), plus
  the sections just outside ``rail.s_range``. Linear interpolation in y and in s
  (Section 2.2: "a second linear interpolation of the wheel-rail vertical distance is
  carried out according to the lateral wheel position"). Strips are the points of a
  uniform rail grid of step ``strip_width`` (common to all sections).
* **2-D vertical interference, yaw ignored** (Fig. 3b): for each node the vertical gap
  ``g(u) = z_w(u - y) - z_r(u)`` at zero roll, the lift ``z0 = -min g`` (the wheel
  origin's height at geometric contact) and the lifted gap ``z_i = g_i + z0`` of every
  strip with ``z_i <= gap_window``.
* **STRIPES strips** (:mod:`contact_models.normal.stripes`, C's module): curvatures
  ``A_i = cos g_i / (2 R_i)``, ``B_i = g''_i cos^3 g_i / 2`` with the Gaussian
  **B-curvature smoothing** (``smoothing=True``, st. dev. ``smoothing_length``; switch
  it off with ``smoothing=False``), clipped at ``B_min``; strip stiffness, eq. (5),
  ``k_i = E/(2(1-nu^2)) (1 + A_i/B_i)/n_i^3 dy_i`` with ``dy_i = du/cos g_i``, and the
  half-length factor ``c_i = (a/b)_i / sqrt(B_i)`` (local Hertz: ``a_i = c_i sqrt(delta_i)``).
* For the lateral spring: ``tau = tan`` of the angle of the resultant strip normal force
  at the reference load ``reference_load`` (54.5 kN, the static wheel load), and the
  height of the wheel profile at the mean contact point (for the roll correction).

Roll: VOCO tabulates vs lateral position only; we do the same and add the pose's roll
at run time to first order, as the rigid rotation of the strips' wheel points: the
wheel origin is shifted laterally by ``-sin(roll) z_wc`` (``z_wc`` the tabulated wheel
height at the contact) and each strip's gap by ``sin(roll) u_w,i``, after which the
strips are lifted again to geometric contact (a min over the window's strips).

Normal force: our reading of eq. (6)
------------------------------------
"The wheel dynamics is conditioned considering the spring stiffness K_y,z and the damping
coefficients C_y,z ... at the mean contact level". We read the mean contact level as a
massless point between the wheel and the rail, in series with the contact:

* **Vertical.** ``z_delta = z0(y_c) - z_w`` is the wheel's vertical interference below its
  geometric contact level (``z_w = pose.vertical``; lift at the contact level's lateral
  position ``y_c``). Eq. (6): ``Q = K_z z_delta^{3/2} + C_z dz_delta/dt``, clipped at 0, with
  ``dz_delta/dt = z0'(y_c) dy_c/dt + dz0/ds V - dz_w/dt`` (a linear damper, as the paper says
  VOCO uses). ``K_z = 70 GN/m^1.5`` by default (``K_z=None``: eq. (7), Hertz's K of the
  tabulated vertex curvatures ``A_i, B_i`` at the deepest strip).
* **Lateral.** The wheel is linked to the contact level by ``K_y`` and ``C_y``:
  ``-K_y (y_w - y_c) - C_y (dy_w/dt - dy_c/dt) = Y_n(y_c)``, with ``Y_n = -Q tau(y_c)`` the
  lateral component of the strip normal forces (creep forces left out of this balance).
  ``y_c`` is solved by Newton's method on table lookups; ``dy_c/dt`` from the sensitivities
  of the elastic balance. Without flange contact ``tau ~ 0`` and ``y_c = y_w``; on the
  flange the lateral spring (500 kN/mm) softens the stiff rigid-geometry constraint.
  The force on the wheel is the contact force (springs in series).
* **Strips.** Q is distributed over the strips by STRIPES (force-driven, as
  :func:`contact_models.normal.stripes.stripes_for_force`): find the depth ``z_d`` with
  ``sum_i k_i cos^2 g_i max(z_d - z_i, 0) = Q``, then eq. (1) ``delta_i = (z_d - z_i) cos g_i``
  and eq. (4) ``f_ni = k_i delta_i``. Stiffer strips (smoothed B at a sharp edge) carry Q
  with less depth, hence a smaller patch (Fig. 20).

``K_z=None`` makes the vertical law Hertz-exact on Hertzian geometry (the conformance
suite's circular profiles); the paper's 70 GN/m^1.5 is the default.

Creep forces, eq. (3), positions
--------------------------------
Per strip (Fig. 6c), with the strip's local creepages (rigid-body kinematics of the wheel
surface point above the strip, :mod:`contact_models.geometry.kinematics`: the local rolling
radius gives the local longitudinal creepage, the local angle the local spin; yaw enters the
creepages, not the geometry, dx = 0), on the strip's local Hertz length ``2 a_i`` with the
elliptic bound ``mu p_i sqrt(1 - x^2/a_i^2)``, ``p_i = 2 f_ni/(pi a_i dy_i)``, and the three
flexibilities of the patch's equivalent ellipse (``a`` the longest half-length, ``b`` half the width
between the interpolated patch edges, so that it does not step when a strip enters).
``creep_method`` chooses how each strip is solved:

* ``"strip-closed-form"`` (default; the paper's Section 2.5: VOCO uses "a functional approximation
  of FASTSIM adapted for non-elliptical contact patches by using the local properties of each strip"
  [38, 57]): FASTSIM's strip solution in closed form
  (:func:`contact_models.tangential.strip_closed_form.fastsim_strip_closed`): the traction grows linearly
  from the leading edge until it meets the bound, then slips on it; spin enters as the constant
  equivalent slips of :func:`~contact_models.tangential.strip_closed_form.strip_spin_slip` (exact in full
  adhesion, Kalker's C23 coupling included, and at saturation). A constant slip cannot follow a
  rigid slip that the spin turns along the strip (on a flange the lateral slip can even reverse
  within a strip), so a strip whose spin share ``|phi/L3| a_i / |w|`` exceeds
  ``_kernel.SPIN_SHARE_LIMIT`` (0.1; within it the closed form is within 3 % of mu f_ni of FASTSIM's
  continuum solution) is marched by FASTSIM on ``cells_x`` cells instead. The formula of
  [38, 57] itself was not available to us: this is our reading, a functional form of FASTSIM per strip.
* ``"fastsim"``: Kalker's strip algorithm, ``cells_x`` cells along each strip (the cell pressures
  carry f_ni exactly): the full FASTSIM the approximation is tested against.

The patch total is clipped to ``mu N`` (strip normals are not parallel, so the strip bounds
allow ~1e-5 more). Each strip's tangential force acts along its own tangent
``(cos g_i, sin g_i)``; the patch totals are eq. (3):
``Y = sum f_ti cos g_i - f_ni sin g_i``, ``Q = sum f_ni cos g_i + f_ti sin g_i`` (and
``info["Y"], info["Q"]``). A patch (a connected run of strips in contact) is reported
with the angle ``g_p`` of its resultant normal force, ``normal_force`` and
``creep_force_y`` the components of its total (u, z) force along ``n(g_p)`` and
``t(g_p)``, so that ``ContactPatch.force`` reproduces eq. (3) exactly. Contact position:
the normal-force-weighted mean over the strips (Section 4.1).

``backend="python"`` evaluates the same algorithm in NumPy (:mod:`.reference`): the oracle the
kernel is tested against.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from ...base import ContactModel, HertzLimit, ModelTags
from ...normal.hertz import hertz_from_approach, hertz_stiffness
from ...normal.kp_closed_form import strip_area_error, strip_force_error
from ...kernel import LATERAL, N_PATCH, N_POSE, CompiledKernel, patches_from_rows, pose_row
from ...params import Param
from ...registry import builtin_model
from ...tangential.kalker import kalker_table
from ...types import ContactResult, PoseError, WheelRailPose
from ._kernel import (CREEP_METHODS, ERR_PATCHES, ERR_RANGE, ERR_WIDTH, MAX_PATCHES, T_DEPTH, T_Q, T_Y, T_YC, T_ZD,
                      pack, voco_kernel)
from .tables import TABLE_VERSION, VocoTables, build_tables, geometry_key

__all__ = ["VocoLike", "VocoTables", "TABLE_VERSION"]

#: How far beyond a pose outside the tables they are extended [m].
EXTENSION_MARGIN = 5e-3
_ERRORS = {ERR_PATCHES: "voco-like: more contact patches than the patch buffer has rows",
           ERR_WIDTH: "voco-like: a table window is wider than the strip buffer (a table bug)"}


@builtin_model
class VocoLike(ContactModel):
    """VOCO-like: tabulated 2-D contact (STRIPES strips), eq. (6) springs, creep per strip.

    Parameters
    ----------
    K_z : float or None
        Vertical Hertzian stiffness of eq. (6) [N/m^1.5] (paper: 70 GN/m^1.5); None: eq. (7),
        Hertz's K of the tabulated curvatures at the deepest strip.
    K_y : float
        Lateral stiffness of eq. (6) [N/m] (paper: 500 kN/mm); 0 disables the lateral spring.
    C_y, C_z : float
        Lateral and vertical damping of eq. (6) [N s/m] (paper: 20 kN s/m).
    smoothing : bool
        STRIPES B-curvature smoothing (Gaussian; see :mod:`contact_models.normal.stripes`).
    smoothing_length : float
        Standard deviation of the smoothing kernel [m].
    B_min : float
        Lower clip of the lateral curvature B [1/m].
    lateral_range : tuple of float
        Range of the wheel's lateral position [m] tabulated in ``prepare``; a pose outside the tables
        extends them (``extend_tables``).
    extend_tables : bool
        Tabulate on demand the lateral positions a pose needs (5 mm beyond it); False: such a pose
        raises PoseError.
    lateral_step : float
        Table step in lateral position [m] (the lattice ``k lateral_step``).
    strip_width : float
        Strip width = rail grid step [m].
    gap_window : float
        Strips with a lifted gap above this [m] are not tabulated.
    reference_load : float
        Vertical load [N] of the reference solution used for the lateral-spring angle.
    creep_method : {"strip-closed-form", "fastsim"}
        FASTSIM's closed form per strip (the paper's functional approximation) or Kalker's strip
        algorithm on ``cells_x`` cells (module docstring).
    closed_form_spin_limit : float
        Spin share ``|phi/L3| a_i / |w|`` up to which a strip is solved in closed form (module docstring).
    cells_x : int
        FASTSIM cells per strip [-] (``creep_method="fastsim"``, and the closed form's spin-dominated strips).
    cache_dir : str or None
        Directory of the table cache; None: ``$WRBENCH_CACHE_DIR`` or ``./.wrbench_cache``;
        "" disables the disk cache.
    outline : bool
        Attach the patch outline (strip half-lengths vs u_r) to every patch.
    backend : {"numba", "python"}
        The compiled kernel, or the NumPy statement of the same algorithm it is tested against.

    Notes
    -----
    ``ContactResult.info`` carries ``cache_hit`` (tables loaded from disk), ``Y``/``Q`` (eq. (3)
    totals on the wheel [N]), ``y_contact`` (lateral position of the contact level [m]),
    ``z_delta`` (vertical interference [m]), ``depth`` (STRIPES depth carrying Q [m]) and the
    flag ``depth_near_window`` when strips approach the tabulated gap window.
    After ``prepare``: ``cache_hit``, ``cache_key``, ``cache_path``, ``tables``
    (:class:`VocoTables`); ``stats.prepare_time_s`` is the tabulation (or loading) time;
    :meth:`run_info` the tabulated range and its extensions. Instances hold work buffers: use one
    instance per thread.
    """

    name = "voco-like"
    #: The dynamics builds the crossing with this interpolation along s (VOCO: resampled profiles, linear).
    rail_interpolation = "linear"
    description = ("VOCO-like: tables vs lateral position (and s) of the 2-D vertical interference and STRIPES strips "
                   "(B smoothing), eq. (6) springs K_z/K_y with dampers, FASTSIM's closed form per strip.")

    parameters = {
        "K_z": Param.number("N/m^1.5", ge=1e8, le=1e13, none_ok=True,
                            doc="vertical Hertzian stiffness of eq. (6); none: eq. (7) from the tables"),
        "K_y": Param.number("N/m", ge=0, le=1e11, doc="lateral stiffness of eq. (6); 0 disables the spring"),
        "C_y": Param.number("N s/m", ge=0, le=1e7, doc="lateral damping of eq. (6)"),
        "C_z": Param.number("N s/m", ge=0, le=1e7, doc="vertical damping of eq. (6)"),
        "smoothing": Param.flag("STRIPES B-curvature smoothing"),
        "smoothing_length": Param.number("m", gt=0, le=1e-2, doc="st. dev. of the smoothing kernel"),
        "B_min": Param.number("1/m", gt=0, le=1e3, doc="lower clip of the lateral curvature B"),
        "lateral_range": Param.numbers("m", size=2, increasing=True, ge=-0.2, le=0.2,
                                       doc="lateral positions tabulated in prepare (extended on demand)"),
        "extend_tables": Param.flag("tabulate on demand the lateral positions a pose needs"),
        "lateral_step": Param.number("m", ge=1e-6, le=2e-3, doc="table step in lateral position"),
        "strip_width": Param.number("m", ge=1e-6, le=1e-3, doc="strip width = rail grid step"),
        "gap_window": Param.number("m", gt=0, le=1e-2, doc="strips with a lifted gap above this are not tabulated"),
        "reference_load": Param.number("N", gt=0, le=1e7, doc="load of the reference solution (lateral-spring angle)"),
        "creep_method": Param.choice(*CREEP_METHODS, doc="creep per strip: FASTSIM's closed form or its cells"),
        "closed_form_spin_limit": Param.number(ge=0, le=1e9, doc="spin share up to which a strip is in closed form"),
        "cells_x": Param.integer(ge=1, le=1000, doc="FASTSIM cells per strip (fastsim, spin-dominated strips)"),
        "cache_dir": Param.text(none_ok=True, doc="table cache folder; none: $WRBENCH_CACHE_DIR or ./.wrbench_cache"),
        "outline": Param.flag("attach the patch outline"),
        "backend": Param.choice("numba", "python", doc="compiled kernel or the NumPy reference"),
    }

    def __init__(self, K_z: float | None = 70e9, K_y: float = 5e8, C_y: float = 2e4, C_z: float = 2e4,
                 smoothing: bool = True, smoothing_length: float = 1e-3, B_min: float = 1e-3,
                 lateral_range: tuple = (-0.015, 0.015), extend_tables: bool = True, lateral_step: float = 2e-4,
                 strip_width: float = 1e-4, gap_window: float = 1e-3, reference_load: float = 54.5e3,
                 creep_method: str = "strip-closed-form", closed_form_spin_limit: float = 0.1, cells_x: int = 10,
                 cache_dir: str | None = None, outline: bool = True, backend: str = "numba"):
        self.K_z = K_z
        self.K_y = K_y
        self.C_y = C_y
        self.C_z = C_z
        self.smoothing = smoothing
        self.smoothing_length = smoothing_length
        self.B_min = B_min
        self.lateral_range = lateral_range
        self.extend_tables = extend_tables
        self.lateral_step = lateral_step
        self.strip_width = strip_width
        self.gap_window = gap_window
        self.reference_load = reference_load
        self.creep_method = creep_method
        self.closed_form_spin_limit = closed_form_spin_limit
        self.cells_x = cells_x
        self.cache_dir = cache_dir
        self.outline = outline
        self.backend = backend

    def tags(self) -> ModelTags:
        return ModelTags(creep_forces=True, spin=True, variable_rail=True, multiple_patches=True,
                         kernel=self.backend == "numba")

    def hertz_limit(self, A: float, B: float, approach: float, material) -> HertzLimit:
        """Eq. (6) at rest: ``Q = K_z delta^1.5``, so N/N_H = K_z/K_H (K_H of eq. (7); ``K_z=None`` uses K_H
        itself: 1). On the conformance case the paper's K_z = 70 GN/m^1.5 is 0.744 K_H. STRIPES carries Q
        with the Hertz ellipse of that force (facts section 6: the strip stiffness is Hertz's), so the area
        is ``(K_z/K_H)^(2/3)`` of Hertz's at the approach.

        Margins: the strip sums over ``strip_width``-wide strips across the Hertz half-width at Q
        (:func:`~contact_models.normal.kp_closed_form.strip_area_error`, ``strip_force_error``: the strip
        loads set the patch's normal force and angle), each + 0.1 % for the tabulated curvatures and the
        table interpolation in lateral position."""
        ratio = 1.0 if self.K_z is None else self.K_z / hertz_stiffness(A, B, material)
        b = hertz_from_approach(A, B, approach, material).b * ratio ** (1.0 / 3.0)
        w = self.strip_width
        law = "eq. (7): Hertz's K" if self.K_z is None else f"eq. (6) with K_z = {self.K_z:.3g} N/m^1.5 = {ratio:.4f} K_H"
        return HertzLimit(force=ratio, area=ratio ** (2.0 / 3.0), force_rtol=strip_force_error(w, b) + 0.001,
                          area_rtol=strip_area_error(w, b) + 0.001,
                          source=f"{law}; STRIPES exact on Hertz at its force; strips {w:g} m")

    # -- preparation -----------------------------------------------------------------------------
    def _table_params(self) -> dict:
        return dict(lateral_step=float(self.lateral_step), strip_width=float(self.strip_width),
                    smoothing=bool(self.smoothing), smoothing_length=float(self.smoothing_length),
                    B_min=float(self.B_min), gap_window=float(self.gap_window),
                    reference_load=float(self.reference_load))

    def _cache_path(self, key: str) -> Path | None:
        d = self.cache_dir
        if d is None:
            d = os.environ.get("WRBENCH_CACHE_DIR") or os.path.join(os.getcwd(), ".wrbench_cache")
        if d == "":
            return None
        return Path(d) / f"voco-like-{key}.npz"

    def _prepare(self) -> None:
        params = self._table_params()
        key = geometry_key(self.wheel, self.rail, self.material, params)
        path = self._cache_path(key)
        lo, hi = (float(v) for v in self.lateral_range)
        tab = None
        self.cache_hit = False
        if path is not None and path.exists():
            try:
                tab = VocoTables.load(path)
                self.cache_hit = True
            except Exception:  # noqa: BLE001 - a corrupt cache file is rebuilt
                tab = None
        if tab is None:
            tab = build_tables(self.wheel, self.rail, self.material, lateral_range=(lo, hi), **params)
            if path is not None:
                tab.save(path)
        elif not tab.covers(lo, hi):
            tab = tab.extended(self.wheel, self.rail, self.material, lo, hi, **params)
            if path is not None:
                tab.save(path)
        self.cache_key = key
        self.cache_path = str(path) if path is not None else None
        self._extensions = []
        self._kal = kalker_table(self.material.nu).packed
        self._row = np.zeros(N_POSE)
        self._buf = np.zeros((MAX_PATCHES, N_PATCH))
        self._set_tables(tab)
        # compile (or load from Numba's disk cache) now, so that the first evaluate is not charged for it
        self._evaluate(WheelRailPose(s=float(tab.s[0]), vertical=-1e-5,
                                     lateral=min(max(0.0, tab.y[0]), tab.y[-1])))

    def _set_tables(self, tab: VocoTables) -> None:
        self.tables = tab
        self._packed = pack(self, tab, self._kal)
        self._data = self._packed.data

    def extend(self, lateral: float) -> bool:
        """Tabulate the lateral positions up to ``lateral`` [m] (and 5 mm beyond); False if not allowed.

        The new nodes join the lattice (the old ones are kept as they are) and the grown table
        replaces the cached one.
        """
        if not self.extend_tables or not abs(lateral) <= 0.2:
            return False
        t0 = time.perf_counter()
        tab = self.tables
        lo = min(tab.y[0], max(lateral - EXTENSION_MARGIN, -0.2))
        hi = max(tab.y[-1], min(lateral + EXTENSION_MARGIN, 0.2))
        new = tab.extended(self.wheel, self.rail, self.material, lo, hi, **self._table_params())
        if self.cache_path is not None:
            new.save(Path(self.cache_path))
        self._set_tables(new)
        self._extensions.append(dict(lateral_range_m=new.lateral_range, time_s=time.perf_counter() - t0))
        return True

    @property
    def table_range(self) -> tuple[float, float]:
        """The lateral positions the tables cover now [m]."""
        return self.tables.lateral_range

    def run_info(self) -> dict:
        info = {"lateral_range_m": list(self.table_range), "table_extensions": len(self._extensions),
                "table_extension_time_s": float(sum(e["time_s"] for e in self._extensions)),
                "cache_hit": bool(self.cache_hit)}
        return info

    def kernel(self) -> CompiledKernel:
        super().kernel()
        return CompiledKernel(fn=voco_kernel, data=self._data, max_patches=MAX_PATCHES,
                              errors={ERR_RANGE: self._range_message(), **_ERRORS}, recover=self._recover)

    def _range_message(self) -> str:
        lo, hi = self.table_range
        return (f"voco-like: the pose is outside the tabulated lateral_range [{lo:.6g}, {hi:.6g}] m and "
                f"extend_tables is off; widen lateral_range")

    def _recover(self, code: int, pose: np.ndarray):
        """The kernel's recovery hook: a pose outside the tables extends them (a new kernel), else None."""
        if code == ERR_RANGE and self.extend(float(pose[LATERAL])):
            return self.kernel()
        return None

    # -- evaluation ------------------------------------------------------------------------------
    def _evaluate(self, pose: WheelRailPose) -> ContactResult:
        if self.backend == "python":
            from .reference import evaluate_reference
            return evaluate_reference(self, pose)
        row, buf = pose_row(pose, self._row), self._buf
        n = voco_kernel(row, self._data, buf)
        if n == ERR_RANGE:
            if not self.extend(pose.lateral):
                raise PoseError(f"voco-like: WheelRailPose.lateral = {pose.lateral:.6g} m is outside the tabulated "
                                f"lateral_range [{self.table_range[0]:.6g}, {self.table_range[1]:.6g}] m and "
                                f"extend_tables is off; widen lateral_range")
            n = voco_kernel(row, self._data, buf)
        if n < 0:
            raise PoseError(_ERRORS.get(n, f"voco-like: kernel error {n}"))
        info = {"cache_hit": self.cache_hit}
        if n == 0:
            return ContactResult(patches=(), info=info)
        work = self._packed.tree[2]
        tot = work[3]
        if self.outline:
            ol, ol_n = work[1], work[2]
            patches = patches_from_rows(buf, n, outline=[ol[k, :ol_n[k]].copy() for k in range(n)])
        else:
            patches = patches_from_rows(buf, n)
        depth = float(tot[T_DEPTH])
        info.update(Y=float(tot[T_Y]), Q=float(tot[T_Q]), y_contact=float(tot[T_YC]), z_delta=float(tot[T_ZD]),
                    depth=depth)
        if depth > 0.5 * self.gap_window:
            info["depth_near_window"] = True  # strips beyond gap_window are not tabulated: raise gap_window
        return ContactResult(patches=patches, info=info)
