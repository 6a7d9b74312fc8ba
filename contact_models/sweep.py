"""Static contact sweeps: a wheelset on a track, lateral shift by lateral shift.

Track geometry (track frame of DESIGN.md: y to the left, z up). The left and
right rail-profile origins lie at ``y = +-D/2`` (``rail_distance``), the two
wheel-profile origins at ``+-W/2`` from the wheelset centre
(``wheel_distance``); each profile lives in its own frame (u towards the field
side), so a wheelset shift ``y`` places

* the left wheel at ``pose.lateral = (W - D)/2 + y`` on the left rail
  (``u = +y`` there: a positive shift moves it towards the rail's field side,
  its flange towards the gauge face: the left wheel flanges), and
* the right wheel at ``pose.lateral = (W - D)/2 - y`` on the right rail
  (``u = -y``: a positive shift moves it towards the gauge side; it runs on
  the field side of its tread).

The wheelset yaw ``psi`` (positive turning the running direction to the left)
is ``pose.yaw = +psi`` on the left wheel and ``-psi`` on the right one (the
lateral shift of the wheel centres by the yaw, second order, is neglected).

Vertical equilibrium is solved **for each wheel independently**: its
``pose.vertical`` is found (Brent's method) so that the vertical component of
its normal forces, ``sum(N_i cos(gamma_i))``, equals the wheel load; creep
forces (pure rolling at the nominal radius, ``spin = V / R0``) are left out of
that balance and the wheelset roll this implies is not imposed (roll = 0).

``--preset mbench`` (Manchester contact benchmark, case A-2.2,
contact_models/data/mbench/README.md): gauge 1435 mm measured 14 mm below the rail top,
flange-back distance 1360 mm with the flange back at u_w = -70 mm (so
``W = 1.360 + 2 x 0.070 = 1.500 m``), nominal radius 0.46 m, G = 82 GPa and
nu = 0.28 (E = 2 G (1 + nu)), mu = 0.3, V = 2 m/s, load 10 kN, yaw growing
2.4 mrad per mm of shift. The rail distance D follows from the gauge:
``D = gauge - 2 u_g`` with ``u_g`` the rail-profile point 14 mm below the top on
the gauge side. The paper's Runs use ``D = W = 1.5 m`` and no inclination.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .base import ContactModel
from .geometry.profiles import ConstantRail, Profile, RailSurface, WheelProfile
from .types import Material, PoseError, WheelRailPose

__all__ = ["TrackSetup", "MBENCH", "SWEEP_COLUMNS", "static_sweep", "solve_wheel", "setup_from_files",
           "shift_values", "compare_models", "gauge_point", "incline"]

#: Columns of :func:`static_sweep` (one row per wheel and patch). The creepages are those of pure rolling
#: at the nominal radius at each patch's contact point; the creep forces each model's own (0 for a model
#: without creep forces).
SWEEP_COLUMNS = ["shift_m", "yaw_rad", "side", "patch", "y_wheel_m", "y_rail_m", "contact_angle_rad", "area_m2",
                 "normal_force_N", "max_pressure_Pa", "penetration_m", "creepage_x", "creepage_y", "spin_1pm",
                 "creep_force_x_N", "creep_force_y_N", "spin_moment_Nm"]


@dataclass(frozen=True)
class _Preset:
    gauge: float
    gauge_depth: float
    flange_back: float
    flange_back_u: float
    radius: float
    material: Material
    speed: float
    load: float
    yaw_per_shift: float


#: Manchester contact benchmark A-2.2 values (module docstring).
MBENCH = _Preset(gauge=1.435, gauge_depth=0.014, flange_back=1.360, flange_back_u=-0.070, radius=0.46,
                 material=Material(E=2 * 82e9 * 1.28, nu=0.28, mu=0.3), speed=2.0, load=10e3, yaw_per_shift=2.4)


@dataclass(frozen=True)
class TrackSetup:
    """A wheelset on a track for static sweeps.

    Attributes
    ----------
    wheel : WheelProfile
        Wheel profile (same for both wheels, each in its own frame).
    rail_left, rail_right : RailSurface
        Rail surfaces in their own frames.
    rail_distance : float
        D, distance between the two rail-profile origins [m].
    wheel_distance : float
        W, distance between the two wheel-profile origins [m].
    material : Material
    speed : float
        Rolling speed [m/s] (pure rolling at the nominal radius).
    s : float
        Track coordinate of the rail sections used [m].
    name : str
    """

    wheel: WheelProfile
    rail_left: RailSurface
    rail_right: RailSurface
    rail_distance: float = 1.5
    wheel_distance: float = 1.5
    material: Material = Material()
    speed: float = 100 / 3.6
    s: float = 0.0
    name: str = ""

    def with_options(self, *, gauge: float | None = None, flange_back: float | None = None,
                     rail_distance: float | None = None, inclination: float | None = None,
                     radius: float | None = None, material: Material | None = None,
                     flange_back_u: float = MBENCH.flange_back_u, gauge_depth: float = MBENCH.gauge_depth
                     ) -> "TrackSetup":
        """A copy with some geometry replaced (None keeps the current value).

        ``gauge`` [m] sets D from the gauge point ``gauge_depth`` below the rail top;
        ``flange_back`` [m] sets W from the flange back at ``u_w = flange_back_u``;
        ``inclination`` [rad] rotates both rail profiles (field side up, towards the
        track centre); ``radius`` [m] replaces the wheel's nominal radius.
        """
        new = self
        if radius is not None:
            w = self.wheel
            new = dataclasses.replace(new, wheel=WheelProfile(u=w.u, z=w.z, nominal_radius=radius, name=w.name))
        if inclination:
            new = dataclasses.replace(new, rail_left=ConstantRail(incline(new.rail_left.section(new.s), inclination)),
                                      rail_right=ConstantRail(incline(new.rail_right.section(new.s), inclination)))
        if rail_distance is not None:
            new = dataclasses.replace(new, rail_distance=float(rail_distance))
        if gauge is not None:
            u_g = gauge_point(new.rail_left.section(new.s), gauge_depth)
            u_g_r = gauge_point(new.rail_right.section(new.s), gauge_depth)
            new = dataclasses.replace(new, rail_distance=float(gauge - u_g - u_g_r))
        if flange_back is not None:
            new = dataclasses.replace(new, wheel_distance=float(flange_back - 2 * flange_back_u))
        if material is not None:
            new = dataclasses.replace(new, material=material)
        return new


def incline(profile: Profile, angle: float) -> Profile:
    """Rail profile rotated by ``angle`` [rad] about its origin (positive: field side up)."""
    c, s = math.cos(angle), math.sin(angle)
    u = c * profile.u - s * profile.z
    z = s * profile.u + c * profile.z
    keep = np.concatenate([[True], np.diff(np.maximum.accumulate(u)) > 0])
    return Profile(u=u[keep], z=z[keep], name=f"{profile.name} inclined {angle:.4g} rad")


def gauge_point(rail: Profile, depth: float = 0.014) -> float:
    """Lateral position u [m] of the gauge-side rail point ``depth`` [m] below the rail top."""
    u = np.linspace(rail.u_min, rail.u_max, 20001)
    z = rail.z_at(u)
    top = float(np.nanmax(z))
    i_top = int(np.nanargmax(z))
    below = np.flatnonzero(z[: i_top + 1] < top - depth)
    if below.size == 0:
        raise ValueError(f"rail {rail.name!r}: no gauge-side point {depth * 1e3:.1f} mm below its top")
    i = int(below[-1])
    # linear interpolation between i and i + 1 for the crossing of top - depth
    z0, z1 = z[i], z[i + 1]
    t = (top - depth - z0) / (z1 - z0)
    return float(u[i] + t * (u[i + 1] - u[i]))


def shift_values(start: float, stop: float, step: float) -> np.ndarray:
    """``start, start + step, ...`` up to and including ``stop`` (rounding-safe) [m]."""
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(max(n, 0))


def setup_from_files(wheel_file, rail_file, preset: str | None = None, radius: float | None = None) -> TrackSetup:
    """Wheel and rail from SIMPACK files (same profile both sides); ``preset="mbench"`` sets A-2.2's track."""
    from .geometry.simpack import read_simpack_profile

    R0 = radius or MBENCH.radius
    wheel = read_simpack_profile(wheel_file, nominal_radius=R0, expect="wheel")
    rail = read_simpack_profile(rail_file, expect="rail")
    if not isinstance(wheel, WheelProfile):
        raise ValueError(f"{wheel_file}: not a wheel profile file")
    setup = TrackSetup(wheel=wheel, rail_left=ConstantRail(rail), rail_right=ConstantRail(rail),
                       name=f"{Path(wheel_file).stem}/{Path(rail_file).stem}")
    if preset == "mbench":
        setup = dataclasses.replace(setup, material=MBENCH.material, speed=MBENCH.speed)
        setup = setup.with_options(gauge=MBENCH.gauge, flange_back=MBENCH.flange_back)
    elif preset is not None:
        raise ValueError(f"unknown preset {preset!r}; known: mbench")
    return setup


def _vertical_force(res) -> float:
    return float(sum(p.normal_force * math.cos(p.contact_angle) for p in res.patches))


def solve_wheel(model: ContactModel, pose: WheelRailPose, load: float, xtol: float = 1e-10):
    """Pose and result with ``vertical`` such that the vertical normal-force component equals ``load`` [N].

    A model that solves the vertical balance itself offers ``solve_vertical_load(pose, load) ->
    (pose, result)`` (the ``halfspace`` reference: one solve at the prescribed load instead of an
    iteration over the wheel height, warm-started from its previous call: :func:`static_sweep`'s
    neighbouring shift); otherwise Brent's method on ``pose.vertical``.
    """
    from scipy.optimize import brentq

    direct = getattr(model, "solve_vertical_load", None)
    if direct is not None:
        return direct(pose, load)

    def F(v):
        return _vertical_force(model.evaluate(dataclasses.replace(pose, vertical=v)))

    # upper end: no force (raise the wheel until it is free)
    hi, step = 0.0, 1e-5
    while F(hi) > 0.0:
        hi += step
        step *= 2
        if hi > 0.1:
            raise PoseError(f"{model.name}: cannot lift the wheel clear of the rail at lateral {pose.lateral!r} m")
    lo, step = hi - 1e-5, 1e-5
    while F(lo) < load:
        step *= 2
        lo = hi - step
        if step > 0.05:
            raise PoseError(f"{model.name}: load {load!r} N not reached within 50 mm of penetration")
    v = brentq(lambda x: F(x) - load, lo, hi, xtol=xtol, rtol=1e-12, maxiter=200)
    p = dataclasses.replace(pose, vertical=v)
    return p, model.evaluate(p)


def static_sweep(model: ContactModel | str, setup: TrackSetup, shifts: Iterable[float], load: float,
                 yaw: float | Sequence[float] = 0.0, sides: Sequence[str] = ("left", "right"),
                 registry=None):
    """Static lateral-shift sweep; one row per wheel and patch (columns :data:`SWEEP_COLUMNS`).

    Parameters
    ----------
    model : ContactModel or str
        A model instance (prepared here, once per rail) or a registry name.
    setup : TrackSetup
    shifts : iterable of float
        Wheelset lateral shifts y [m] (track frame, positive to the left).
    load : float
        Vertical load per wheel [N].
    yaw : float or sequence of float
        Wheelset yaw [rad], one value or one per shift.
    sides : sequence of {"left", "right"}

    Returns
    -------
    pandas.DataFrame
        A wheel without contact (cannot happen with load > 0) would get one row with patch = -1.
    """
    import pandas as pd

    if isinstance(model, str):
        from .registry import default_registry
        model = (registry or default_registry()).create(model)
    shifts = [float(s) for s in shifts]
    yaws = [float(yaw)] * len(shifts) if np.ndim(yaw) == 0 else [float(v) for v in yaw]
    if len(yaws) != len(shifts):
        raise ValueError(f"yaw: {len(yaws)} values for {len(shifts)} shifts")
    if not load > 0:
        raise ValueError(f"load must be > 0 N, got {load!r}")
    off = 0.5 * (setup.wheel_distance - setup.rail_distance)
    R0 = setup.wheel.nominal_radius
    rows = []
    for side in sides:
        rail = setup.rail_left if side == "left" else setup.rail_right
        m = type(model)(**model.get_params()).prepare(setup.wheel, rail, setup.material)
        sign = 1.0 if side == "left" else -1.0
        for y, psi in zip(shifts, yaws):
            pose = WheelRailPose(s=setup.s, lateral=off + sign * y, yaw=sign * psi, speed=setup.speed,
                                 spin=setup.speed / R0, radius=R0, side=side)
            pose, res = solve_wheel(m, pose, load)
            patches = sorted(res.patches, key=lambda p: p.y_rail)
            if not patches:
                rows.append([y, psi, side, -1] + [math.nan] * 3 + [0.0, 0.0, math.nan, 0.0] + [math.nan] * 3
                            + [0.0] * 3)
            for k, p in enumerate(patches):
                rows.append([y, psi, side, k, p.y_wheel, p.y_rail, p.contact_angle, p.area, p.normal_force,
                             p.max_pressure, p.penetration, p.creepage_x, p.creepage_y, p.spin_creepage,
                             p.creep_force_x, p.creep_force_y, p.spin_moment])
    return pd.DataFrame(rows, columns=SWEEP_COLUMNS)


# -- model comparison ------------------------------------------------------------------------------------
def compare_models(models=None, setups=None, shifts=None, load: float = 54.5e3, registry=None,
                   yaw_per_shift: float = 0.0):
    """Static sweeps of several models on several track setups: one table.

    Parameters
    ----------
    models : sequence of str or ContactModel, optional
        Default: every registered model except the slow ``halfspace`` reference.
    setups : mapping of str to TrackSetup
        The geometries, keyed by the name written in the ``run`` column (the paper's runs come
        from :func:`scenarios.sweep_setup.track_setup`; contact_models knows nothing of scenarios).
    shifts : array_like, optional
        Wheelset lateral shifts [m]; default -10 mm to +10 mm in 1 mm steps.
    load : float
        Wheel load [N] (default the paper's static 54.5 kN).
    yaw_per_shift : float
        Wheelset yaw per metre of shift [rad/m] (Manchester A-2.2: :data:`MBENCH` ``.yaw_per_shift``).

    Returns
    -------
    pandas.DataFrame
        :data:`SWEEP_COLUMNS` plus ``model`` and ``run`` (the report's ``fig_sweep`` draws it).
    """
    import pandas as pd

    from .registry import default_registry
    reg = registry or default_registry()
    if models is None:
        models = [n for n in reg.names() if n != "halfspace"]
    shifts = shift_values(-0.01, 0.01, 0.001) if shifts is None else np.asarray(shifts, dtype=float)
    if not setups:
        raise ValueError("compare_models needs setups: a mapping of name -> TrackSetup")
    frames = []
    for run, setup in dict(setups).items():
        for m in models:
            model = reg.create(m) if isinstance(m, str) else m
            yaw = yaw_per_shift * np.asarray(shifts, float) if yaw_per_shift else 0.0
            df = static_sweep(model, setup, shifts, load, yaw=yaw)
            df.insert(0, "run", run)
            df.insert(0, "model", model.name)
            frames.append(df)
    return pd.concat(frames, ignore_index=True)
