"""``halfspace``: the half-space reference (normal and exact steady-rolling tangential) as a contact model.

For static sweeps, creep curves and reference snapshots, not for time integration (tens of ms
for the normal problem, a fraction of a second to a few seconds with the creep forces).

* ``evaluate(pose)``: the pose's geometric interference solved as it is
  (:func:`contact_models.normal.halfspace.solve_pose` without a load), one :class:`ContactPatch`
  per connected contact patch with its pressure field and outline; with ``creep=True`` the exact
  steady-rolling creep forces (:mod:`.creep`) at the creepages of the pose's rigid-body
  kinematics at each patch's reference point
  (:func:`contact_models.geometry.kinematics.point_slip_python`, the wheel surface point below the
  rail point, as every pipeline uses).
* :meth:`HalfspaceModel.solve_vertical_load`: the wheel height that carries a vertical load,
  solved by the half-space solver itself (one solve at the prescribed load, no outer iteration);
  :func:`contact_models.sweep.solve_wheel` uses it. The previous call's approach sizes the next
  solve's first grid, and its solution sizes and starts the next one's lateral refinement of a sharp
  curvature (neighbouring shifts of a sweep: ``solve_pose(..., warm=...)``).

Resolution: ``cells`` cells across each patch, and finer lateral cells where a patch carries load over a
much sharper curvature (Run 2's gauge corner: :mod:`contact_models.normal.halfspace.resolution`).

Reported per patch: ``y_rail`` = pressure-weighted lateral centre on the rail, ``y_wheel`` the
wheel-profile point above it, ``contact_angle`` = the tangent plane of the patch's group (rail
slope at the deepest point), ``penetration`` = normal overlap depth, ``a, b`` = half extents along
x and across, ``dx`` = pressure-weighted longitudinal centre (non-zero with yaw). The normal
damping of the dynamics does not apply (``penetration_rate`` is the normal approach rate at the
patch point, for information). ``info`` carries ``adhesion_area`` per patch [m^2] and the solver
counts.
"""

from __future__ import annotations

import dataclasses
import math

from ...base import ContactModel, HertzLimit, ModelTags
from ...params import Param
from ...registry import builtin_model
from ...types import ContactPatch, ContactResult, WheelRailPose

__all__ = ["HalfspaceModel"]


@builtin_model
class HalfspaceModel(ContactModel):
    """Half-space reference: Boussinesq normal contact (FFT + Polonsky-Keer CG), exact steady rolling.

    Parameters
    ----------
    cells : int
        Cells across each patch, along x and across it.
    refine_tol : float
        Relative area change below which the grid is not refined further.
    max_refinements : int
        Resolution doublings (a convergence check; 0: the grid is sized once).
    creep : bool
        Compute the exact steady-rolling creep forces (else normal contact only).
    """

    name = "halfspace"
    description = ("Reference: elastic half-space normal contact (FFT + Polonsky-Keer CG) and Kalker's exact "
                   "steady rolling on the same grid; slow (static use).")

    parameters = {
        "cells": Param.integer(ge=8, le=1024, doc="grid cells across each patch (along x and across)"),
        "refine_tol": Param.number(gt=0, lt=1, doc="relative area change below which the grid is not refined"),
        "max_refinements": Param.integer(ge=0, le=4, doc="resolution doublings (0: grid sized once)"),
        "creep": Param.flag("exact steady-rolling creep forces (else normal contact only)"),
    }

    def __init__(self, cells: int = 64, refine_tol: float = 0.01, max_refinements: int = 0, creep: bool = True):
        self.cells = cells
        self.refine_tol = refine_tol
        self.max_refinements = max_refinements
        self.creep = creep

    def tags(self) -> ModelTags:
        on = bool(self.creep)
        return ModelTags(creep_forces=on, spin=on, variable_rail=True, multiple_patches=True)

    def hertz_limit(self, A: float, B: float, approach: float, material) -> HertzLimit:
        """Exact half-space theory, discretised with ``n = cells`` cells across each semi-axis pair (the fine
        grid is sized from the patch: n across 2a and across 2b, within 10 %). In coordinates scaled by the
        semi-axes the patch is the unit circle on square cells of ``2/n``.

        Area (count of loaded cells): the discrete contact edge lies within half a cell of the exact one,
        a radius error of ``1/n``, so the area is within ``2/n`` (x 1.1 for the grid sizing): 3.4 % at
        the default 64. Force at the prescribed approach: piecewise-constant pressure elements
        collocated at the cell centres are a midpoint rule, second order: ``0.25 (2/n)^2``, the bound of
        a midpoint strip sum of the same semi-ellipsoid (:data:`~contact_models.normal.kp_closed_form.
        STRIP_FORCE_ERROR`), + 1e-4 for the CG tolerance and the profiles' splines. The grid study in
        tests/contact_models/test_halfspace.py holds the solver inside both bounds."""
        n = self.cells
        return HertzLimit(force_rtol=0.25 * (2.0 / n) ** 2 + 1e-4, area_rtol=2.2 / n,
                          source=f"half-space, {n} cells across the patch (area: half a cell at the edge)")

    def _prepare(self) -> None:
        self._depth_hint = None
        self._warm = None
        self._warm_creep = None

    def _solve(self, pose: WheelRailPose, vertical_load: float | None = None):
        from ...normal.halfspace import solve_pose
        section = self.rail.section(pose.s)
        sol = solve_pose(self.wheel, section, pose, self.material, vertical_load=vertical_load, cells=self.cells,
                         refine_tol=self.refine_tol, max_refinements=self.max_refinements,
                         depth_hint=self._depth_hint if vertical_load is not None else None,
                         warm=self._warm if vertical_load is not None else None)
        if vertical_load is not None and sol.patches:
            self._depth_hint = max(p.approach for p in sol.patches)
            self._warm = sol
        return section, sol

    def _evaluate(self, pose: WheelRailPose) -> ContactResult:
        section, sol = self._solve(pose)
        return self._result(pose, section, sol)

    def solve_vertical_load(self, pose: WheelRailPose, load: float) -> tuple[WheelRailPose, ContactResult]:
        """The pose with the wheel height at which ``sum N cos(gamma)`` equals ``load`` [N], and its result.

        Only ``pose``'s lateral position, roll, yaw and rates matter; the half-space solver finds the
        common vertical approach at the prescribed load directly.
        """
        if not self.__dict__.get("_prepared", False):
            from ...base import NotPreparedError
            raise NotPreparedError(f"{self.name}: call prepare(wheel, rail, material) before solve_vertical_load()")
        pose.validate()
        section, sol = self._solve(pose, vertical_load=load)
        final = dataclasses.replace(pose, vertical=sol.pose.vertical)
        return final, self._result(final, section, sol, warm=True)

    def rolling_contact(self, pose: WheelRailPose, load: float):
        """The normal solution at the wheel height that carries ``load`` [N], kept for creep curves.

        Returns ``(section, RollingContact)``; ``RollingContact.normal.pose`` is the loaded pose. Each
        ``creep(...)`` call then costs one tangential solve, started from the previous call's
        tractions (:func:`contact_models.creep_curves.creep_curve` uses it instead of ``evaluate``).
        """
        from .creep import RollingContact
        if not self.__dict__.get("_prepared", False):
            from ...base import NotPreparedError
            raise NotPreparedError(f"{self.name}: call prepare(wheel, rail, material) before rolling_contact()")
        pose.validate()
        section, sol = self._solve(pose, vertical_load=load)
        return section, RollingContact(sol, self.material)

    def _result(self, pose: WheelRailPose, section, sol, warm: bool = False) -> ContactResult:
        """The result of a solved pose; ``warm``: the tangential problem starts from the previous warm call's
        tractions (the previous shift of a sweep, :func:`.creep.warm_tractions`)."""
        from .creep import pose_creepages, rolling_on_solution, tangential_solution, warm_tractions
        refs = sol.patches
        triples = pose_creepages(pose, section, refs)
        creep = None
        info = {"n_patches": len(refs), "iterations": sol.info.get("iterations", 0)}
        if self.creep and refs:
            start = warm_tractions(sol, self._warm_creep) if warm else None
            creep, rsols = rolling_on_solution(sol, triples, self.material, initial=start)
            if warm:
                self._warm_creep = (tangential_solution(sol), [(r.px, r.py) for r in rsols])
            info["adhesion_area"] = [c.adhesion_area for c in creep]
            info["tangential_newton"] = sum(r.n_newton for r in rsols)
            info["tangential_converged"] = all(r.converged for r in rsols)
        patches = []
        for k, ref in enumerate(refs):
            g = ref.contact_angle
            u_r = ref.y_rail
            z_r = float(section.z_at(u_r))
            u_w = _wheel_point(self.wheel, pose, u_r)  # wheel point above u_r (rolled profile; yaw ignored)
            v_z = pose.vertical_rate + pose.roll_rate * (u_r - pose.lateral)
            rate = pose.lateral_rate * math.sin(g) - v_z * math.cos(g)
            xi, eta, phi = triples[k]
            c = creep[k] if creep is not None else None
            patches.append(ContactPatch(
                y_wheel=u_w, y_rail=u_r, z_rail=z_r, dx=ref.x_centre, contact_angle=g, penetration=ref.approach,
                penetration_rate=rate, area=ref.area, normal_force=ref.normal_force, creepage_x=xi, creepage_y=eta,
                spin_creepage=phi, creep_force_x=c.Fx if c else 0.0, creep_force_y=c.Fy if c else 0.0,
                spin_moment=c.Mz if c else 0.0, a=ref.a, b=ref.b, max_pressure=ref.max_pressure,
                outline=ref.outline, pressure=(ref.x, ref.u_r, ref.pressure)))
        return ContactResult(patches=tuple(patches), info=info)


def _wheel_point(wheel, pose: WheelRailPose, u_r: float) -> float:
    """Wheel-profile coordinate u_w whose rolled image lies above rail point u_r [m] (fixed point, 3 steps)."""
    c, s = math.cos(pose.roll), math.sin(pose.roll)
    u_w = (u_r - pose.lateral) / c
    for _ in range(3):
        z_w = float(wheel.z_at(min(max(u_w, wheel.u_min), wheel.u_max)))
        u_w = (u_r - pose.lateral + s * z_w) / c
    return float(u_w)
