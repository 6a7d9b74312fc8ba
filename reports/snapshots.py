"""Reference snapshots at stored instants (no simulation).

For a stored case and a wheel at a given s_r, the report asks ``contact_models`` for:

* the model's own patch at the stored pose (outline, pressure if the model has one),
  by re-evaluating the model (same parameters, same geometry) at that one pose;
* the half-space (Boussinesq) reference, ``contact_models.normal.halfspace.solve_pose``
  fed with that model's pose (hence its separation function) and its stored normal force;
* the reference's exact steady rolling on that normal solution at the pose's own creepages
  (``contact_models.pipelines.halfspace.RollingContact.creep_at_pose``): tangential tractions,
  adhesion and slip areas, creep forces (:class:`CreepSnapshot`).

Every function returns a :class:`Snapshot` whose ``error`` says why it is missing rather
than raising, so the report always renders.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Snapshot", "PatchShape", "SnapshotCache", "CreepSnapshot", "TractionPatch"]


@dataclass
class PatchShape:
    """A patch drawn in the (x, u_r) plane [m]; ``pressure`` is (x (nx,), u (ny,), p (ny, nx) [Pa]) or None."""

    outline: np.ndarray | None
    area_m2: float = float("nan")
    max_pressure_Pa: float = float("nan")
    pressure: tuple | None = None
    normal_force_N: float = float("nan")


@dataclass
class Snapshot:
    label: str
    s_m: float = float("nan")
    t_s: float = float("nan")
    patches: list[PatchShape] = field(default_factory=list)
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None and bool(self.patches)

    @property
    def area_m2(self) -> float:
        return float(np.nansum([p.area_m2 for p in self.patches])) if self.patches else float("nan")

    @property
    def max_pressure_Pa(self) -> float:
        vals = [p.max_pressure_Pa for p in self.patches if np.isfinite(p.max_pressure_Pa)]
        return max(vals) if vals else float("nan")


@dataclass
class TractionPatch:
    """The reference's tangential solution on one patch: grids ``x`` (nx,), ``u_r`` (ny,) [m]; ``traction`` |p_t|
    [Pa] (ny, nx); ``mask`` (contact), ``adhesion`` (bool); forces on the wheel [N], spin moment [N m],
    creepages at the patch's reference point (xi, eta [-], phi [1/m])."""

    x: np.ndarray
    u_r: np.ndarray
    traction: np.ndarray
    mask: np.ndarray
    adhesion: np.ndarray
    normal_force_N: float
    area_m2: float
    adhesion_area_m2: float
    Fx_N: float
    Fy_N: float
    Mz_Nm: float
    creepages: tuple


@dataclass
class CreepSnapshot:
    label: str
    s_m: float = float("nan")
    t_s: float = float("nan")
    patches: list[TractionPatch] = field(default_factory=list)
    mu: float = float("nan")
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None and bool(self.patches)

    def text(self) -> str:
        """Per patch: creepages, Fx and Fy in mu N, adhesion fraction."""
        lines = []
        for p in self.patches:
            muN = self.mu * p.normal_force_N
            xi, eta, phi = p.creepages
            lines.append(f"xi {xi * 1e3:+.2f}e-3, eta {eta * 1e3:+.2f}e-3, phi {phi:+.3f}/m\nFx/muN {p.Fx_N / muN:+.3f}, "
                         f"Fy/muN {p.Fy_N / muN:+.3f}, adhesion {p.adhesion_area_m2 / p.area_m2:.0%} of "
                         f"{p.area_m2 * 1e6:.0f} mm$^2$")
        return "\n".join(lines)


def _get(obj, name, default=None):
    if isinstance(obj, dict):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _ellipse(cx: float, cu: float, a: float, b: float, n: int = 72) -> np.ndarray:
    th = np.linspace(0, 2 * np.pi, n)
    return np.column_stack([cx + a * np.cos(th), cu + b * np.sin(th)])


def _outline_from_mask(x, u, mask) -> np.ndarray | None:
    """Boundary points of a boolean grid (row/column extremes), ordered around the centroid."""
    mask = np.asarray(mask, bool)
    if not mask.any():
        return None
    x, u = np.asarray(x, float), np.asarray(u, float)
    pts = []
    for j in range(mask.shape[0]):
        idx = np.flatnonzero(mask[j])
        if idx.size:
            pts += [(x[idx[0]], u[j]), (x[idx[-1]], u[j])]
    for i in range(mask.shape[1]):
        idx = np.flatnonzero(mask[:, i])
        if idx.size:
            pts += [(x[i], u[idx[0]]), (x[i], u[idx[-1]])]
    p = np.array(pts)
    c = p.mean(axis=0)
    order = np.argsort(np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]))
    p = p[order]
    return np.vstack([p, p[:1]])


def model_patch_shape(p) -> PatchShape:
    """A ContactPatch (model) as a drawable shape."""
    outline = _get(p, "outline")
    if outline is None:
        a, b = float(_get(p, "a", np.nan)), float(_get(p, "b", np.nan))
        if np.isfinite(a) and np.isfinite(b) and a > 0 and b > 0:
            outline = _ellipse(float(_get(p, "dx", 0.0)), float(_get(p, "y_rail", 0.0)), a, b)
    return PatchShape(outline=None if outline is None else np.asarray(outline, float),
                      area_m2=float(_get(p, "area", np.nan)), max_pressure_Pa=float(_get(p, "max_pressure", np.nan)),
                      pressure=_get(p, "pressure"), normal_force_N=float(_get(p, "normal_force", np.nan)))


def reference_patch_shape(p) -> PatchShape:
    """A half-space reference patch (x, u_r, pressure, mask, outline, area, max_pressure) as a drawable shape."""
    x, u, pr, mask = _get(p, "x"), _get(p, "u_r"), _get(p, "pressure"), _get(p, "mask")
    outline = _get(p, "outline")
    if outline is None and mask is not None and x is not None:
        outline = _outline_from_mask(x, u, mask)
    pressure = None
    if pr is not None and x is not None and u is not None:
        pr = np.asarray(pr, float)
        if pr.ndim == 2:
            pressure = (np.asarray(x, float), np.asarray(u, float), pr)
    maxp = _get(p, "max_pressure")
    if maxp is None and pressure is not None:
        maxp = float(np.nanmax(pressure[2]))
    area = _get(p, "area")
    return PatchShape(outline=None if outline is None else np.asarray(outline, float),
                      area_m2=float(area) if area is not None else float("nan"),
                      max_pressure_Pa=float(maxp) if maxp is not None else float("nan"), pressure=pressure)


class SnapshotCache:
    """Prepared models and geometry per case, so each is built once per report."""

    def __init__(self, reference_options: dict | None = None):
        self._models: dict[Any, Any] = {}
        self._geom: dict[Any, Any] = {}
        self._snaps: dict[Any, Snapshot] = {}
        self._registry = None
        #: extra keyword arguments of halfspace_snapshot (cells, refine_tol, max_refinements, du)
        self.reference_options = dict(reference_options or {})

    @property
    def registry(self):
        if self._registry is None:
            from contact_models import default_registry
            self._registry = default_registry()
        return self._registry

    def geometry(self, case, side: str, model: str):
        """(wheel profile, rail surface, material) of the stored scenario for ``side``."""
        key = (case.model, case.run, side, model)
        if key not in self._geom:
            scn = case.scenario
            if scn is None:
                raise RuntimeError("the stored scenario copy cannot be loaded")
            from scenarios.geometry import rail_surface, wheel_profile
            # the rail the dynamics builds for this model (benchmark.dynamics: the class's rail_interpolation)
            cls = self.registry.get(model) if model in self.registry else None
            interp = getattr(cls, "rail_interpolation", "spline")
            self._geom[key] = (wheel_profile(scn), rail_surface(scn, side, interpolation=interp),
                               scn.material.to_material())
        return self._geom[key]

    def snapshots(self) -> dict:
        """The finished snapshots (model patches, reference patches and tractions) by key, for :meth:`add`
        (what a report built in another process computed; the prepared models and solutions stay here)."""
        return {k: v for k, v in self._snaps.items() if k[0] in ("model", "ref", "creep")}

    def add(self, snapshots: dict) -> None:
        """Take snapshots :meth:`snapshots` returned (a key computed here already is kept)."""
        for k, v in snapshots.items():
            self._snaps.setdefault(k, v)

    def model(self, case, side: str, model: str | None = None, params: dict | None = None):
        model = model or case.model
        params = dict(case.manifest.get("model_params") or {}) if params is None else dict(params)
        key = (case.model, case.run, side, model, tuple(sorted((k, repr(v)) for k, v in params.items())))
        if key not in self._models:
            wheel, rail, mat = self.geometry(case, side, model)
            defaults = self.registry.get(model).param_defaults()
            m = self.registry.create(model, **{k: v for k, v in params.items() if k in defaults})
            m.prepare(wheel, rail, mat)
            self._models[key] = m
        return self._models[key]

    # -- the two snapshots -------------------------------------------------------------------------
    def model_snapshot(self, case, wheelset: str, side: str, s: float, *, model: str | None = None,
                       params: dict | None = None, label: str | None = None) -> Snapshot:
        """The model's patch(es) re-evaluated at the stored pose nearest to s_r = s."""
        label = label or (model or case.model)
        key = ("model", case.model, case.run, wheelset, side, s, model, repr(sorted((params or {}).items())), label)
        if key not in self._snaps:
            self._snaps[key] = self._model_snapshot(case, wheelset, side, s, model, params, label)
        return self._snaps[key]

    def _model_snapshot(self, case, wheelset, side, s, model, params, label) -> Snapshot:
        got = case.pose_at(wheelset, side, s)
        if got is None:
            return Snapshot(label, s, error=f"no stored pose near s_r = {s:g} m (window)")
        pose, t, _ = got
        try:
            m = self.model(case, side, model, params)
            res = m.evaluate(pose)
        except Exception as exc:  # noqa: BLE001
            return Snapshot(label, float(pose.s), t, error=f"{type(exc).__name__}: {exc}")
        shapes = [model_patch_shape(p) for p in res.patches if p.normal_force > 0]
        return Snapshot(label, float(pose.s), t, shapes, None if shapes else "no contact at that pose")

    def reference_snapshot(self, case, wheelset: str, side: str, s: float, label: str = "halfspace") -> Snapshot:
        """Half-space reference from the case's pose and stored normal force at s_r = s."""
        key = ("ref", case.model, case.run, wheelset, side, s, label)
        if key not in self._snaps:
            self._snaps[key] = self._reference_snapshot(case, wheelset, side, s, label)
        return self._snaps[key]

    def _reference_solution(self, case, wheelset, side, s):
        """(PoseSolution, rail, material, pose, t) of the reference at s_r = s, or an error text (cached)."""
        key = ("refsol", case.model, case.run, wheelset, side, s)
        if key not in self._snaps:
            self._snaps[key] = self._solve_reference(case, wheelset, side, s)
        return self._snaps[key]

    def _solve_reference(self, case, wheelset, side, s):
        got = case.pose_at(wheelset, side, s)
        if got is None:
            return f"no stored pose near s_r = {s:g} m (window)", s, float("nan")
        pose, t, _ = got
        rows = case.row_at_time(wheelset, side, t)
        fn = float(rows["normal_force_N"].sum()) if not rows.empty else float("nan")
        if not np.isfinite(fn) or fn <= 0:
            return "no stored normal force at that instant", float(pose.s), t
        try:
            from contact_models.normal.halfspace import solve_pose
            wheel, rail, mat = self.geometry(case, side, case.model)
            opts = {"cells": 64, "refine_tol": 0.01, "max_refinements": 0, "du": 2e-5, **self.reference_options}
            sol = solve_pose(wheel, rail, pose, mat, normal_force=fn, **opts)
        except Exception as exc:  # noqa: BLE001
            return f"{type(exc).__name__}: {exc}", float(pose.s), t
        return sol, rail, mat, pose, t, fn

    def _reference_snapshot(self, case, wheelset, side, s, label) -> Snapshot:
        got = self._reference_solution(case, wheelset, side, s)
        if isinstance(got[0], str):
            return Snapshot(label, got[1], got[2], error=got[0])
        sol, _, _, pose, t, fn = got
        shapes = [reference_patch_shape(p) for p in (sol.patches or [])]
        for sh in shapes:
            sh.normal_force_N = fn if len(shapes) == 1 else float("nan")
        return Snapshot(label, float(pose.s), t, shapes, None if shapes else "the reference found no contact")

    def reference_creep(self, case, wheelset: str, side: str, s: float, label: str = "halfspace") -> CreepSnapshot:
        """The reference's exact steady rolling at the stored pose's creepages, on :meth:`reference_snapshot`'s
        normal solution (the same pose and normal force)."""
        key = ("creep", case.model, case.run, wheelset, side, s, label)
        if key not in self._snaps:
            self._snaps[key] = self._reference_creep(case, wheelset, side, s, label)
        return self._snaps[key]

    def _reference_creep(self, case, wheelset, side, s, label) -> CreepSnapshot:
        got = self._reference_solution(case, wheelset, side, s)
        if isinstance(got[0], str):
            return CreepSnapshot(label, got[1], got[2], error=got[0])
        sol, rail, mat, pose, t, _ = got
        if not sol.patches:
            return CreepSnapshot(label, float(pose.s), t, error="the reference found no contact")
        try:
            from contact_models.pipelines.halfspace import RollingContact
            res = RollingContact(sol, mat).creep_at_pose(rail)
        except Exception as exc:  # noqa: BLE001
            return CreepSnapshot(label, float(pose.s), t, error=f"{type(exc).__name__}: {exc}")
        pats = [TractionPatch(x=c.patch.x, u_r=c.patch.u_r, traction=np.hypot(c.px, c.py), mask=c.patch.mask,
                              adhesion=c.adhesion, normal_force_N=c.normal_force, area_m2=c.patch.area,
                              adhesion_area_m2=c.adhesion_area, Fx_N=c.Fx, Fy_N=c.Fy, Mz_Nm=c.Mz,
                              creepages=(c.creepage_x, c.creepage_y, c.spin)) for c in res.patches]
        err = None if res.info.get("converged", True) else "the tangential solve did not converge"
        return CreepSnapshot(label, float(pose.s), t, pats, res.mu, err)
