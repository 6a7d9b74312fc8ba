"""Half-space reference solution of a wheel-rail pose: patches, pressures and the wheel's vertical position.

One solve per pose, at the prescribed load directly (:func:`solve_pose`):

1. the interference of the pose, its groups and their tangent planes (:mod:`.geometry`);
2. a **coarse** solve (``coarse_cells`` cells across each group's rigid overlap at about twice the
   expected approach) locates every patch and the common approach;
3. a **fine** grid per group, sized once from the coarse patch (``cells`` cells across the patch
   in x and across it in s, the margin one coarse cell), solved from the coarse solution
   interpolated onto it. A fine patch that reaches its grid's edge enlarges that grid; one that
   came out much smaller than the coarse box re-sizes it once, so the patch always spans about
   ``cells`` cells each way;
4. where the patch carries load over a lateral curvature much sharper than itself (Run 2's gauge
   corner), finer lateral cells until ``edge_cells`` span the local contact width of that curvature
   (:mod:`.resolution`: the peak pressure within 1.4 %), from the solution at the ``cells`` rule (which
   also decides the tangent planes, 3.): halving the lateral cell per pass, or, given a neighbouring
   pose's solution (``warm``: the previous shift of a sweep), sized at once from its pressure and started
   from it (one pass instead of three on Run 2);
5. optionally ``max_refinements`` doublings of ``cells`` while the area changes by more than
   ``refine_tol`` (a convergence check; the sizing makes it unnecessary in production).

Load modes: a total normal force (``normal_force``: the report's snapshots, fed with a model's
force), a vertical load ``sum N cos(gamma)`` (``vertical_load``: static sweeps) or none (the
pose's interference as it is: the model's ``evaluate``). The solver is the Polonsky-Keer CG of
:mod:`.solver` on the Boussinesq influence coefficients of :mod:`.influence`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ...geometry.profiles import Profile, RailSurface, WheelProfile
from ...types import Material, PoseError, WheelRailPose
from .geometry import MAX_TILT, GroupGrid, PoseGeometry, group_regions, overlap_window
from .resolution import EDGE_CELLS, EDGE_PASSES, edge_caps, warm_caps
from .solver import Block, solve_normal
from .transfer import interp_onto

__all__ = ["ReferencePatch", "PoseSolution", "solve_pose", "halfspace_snapshot", "HalfspaceError"]


class HalfspaceError(RuntimeError):
    """The half-space solver did not converge or the grid could not contain the patch."""


@dataclass(frozen=True)
class _Resolution:
    cells: int
    coarse_cells: int
    max_refinements: int
    refine_tol: float
    edge_cells: int
    tol: float


@dataclass(frozen=True, eq=False)
class ReferencePatch:
    """One connected contact patch of a half-space reference solution.

    Attributes
    ----------
    x : numpy.ndarray
        Longitudinal cell centres [m] (nx,), relative to the wheel centre.
    u_r : numpy.ndarray
        Lateral cell centres on the rail profile [m] (ny,) (tangent-plane cells
        projected back onto u_r).
    pressure : numpy.ndarray
        Normal pressure [Pa], shape (ny, nx); zero outside this patch.
    mask : numpy.ndarray
        Contact cells of this patch, bool (ny, nx).
    area : float
        Patch area in the tangent plane [m^2].
    max_pressure : float
        [Pa].
    normal_force : float
        [N].
    outline : numpy.ndarray
        Closed boundary polygon, (N, 2) array of ``(x, u_r)`` [m].
    contact_angle : float
        Tangent-plane angle gamma used for this patch [rad].
    approach : float
        Normal approach (overlap depth reached) of the patch's group [m].
    y_rail : float
        Pressure-weighted lateral centre on the rail profile [m].
    x_centre : float
        Pressure-weighted longitudinal centre [m].
    a, b : float
        Half extents of the patch along x and along the tangent-plane lateral
        direction [m].
    separation : numpy.ndarray
        The normal separation the solver saw [m] (ny, nx) (whole group grid).
    dx, ds : float
        Cell sizes [m] along x and along the tangent-plane lateral coordinate.
    area_change : float
        Relative change of the group's contact area at the last grid doubling
        (NaN when the grid was not refined: ``max_refinements = 0``).
    s : numpy.ndarray
        Tangent-plane lateral cell centres [m] (ny,), from the group's deepest point.
    s_centre : float
        Pressure-weighted centre in s [m].
    group : int
        Index of the group grid the patch lies on (patches of one group share a grid).
    """

    x: np.ndarray
    u_r: np.ndarray
    pressure: np.ndarray
    mask: np.ndarray
    area: float
    max_pressure: float
    normal_force: float
    outline: np.ndarray
    contact_angle: float
    approach: float
    y_rail: float
    x_centre: float
    a: float
    b: float
    separation: np.ndarray = field(repr=False)
    dx: float = float("nan")
    ds: float = float("nan")
    area_change: float = float("nan")
    s: np.ndarray | None = field(default=None, repr=False)
    s_centre: float = 0.0
    group: int = 0


@dataclass(frozen=True, eq=False)
class PoseSolution:
    """Everything one half-space solve of a pose produced.

    Attributes
    ----------
    patches : list of ReferencePatch
        Ordered by lateral position (empty: no contact).
    pose : WheelRailPose
        The pose with the wheel height that carries the load (the input pose when no load is
        prescribed).
    grids : list of GroupGrid
        The fine grid of every group in contact (``ReferencePatch.group`` indexes it).
    pressures : list of numpy.ndarray
        Pressure [Pa] on each grid (all patches of the group).
    info : dict
        ``iterations`` (coarse + fine CG iterations), ``solves``, ``grid_cells``;
        ``edge_resolution_capped`` when the sharp-curvature rule wanted more than
        :data:`~.resolution.EDGE_MAX_CELLS` lateral cells.
    base : PoseSolution or None
        The solution at the ``cells`` rule before the lateral refinement of a sharp curvature
        (None when none was needed): the tangential problem's grids
        (:func:`contact_models.pipelines.halfspace.creep.rolling_on_solution`; creep forces are
        integrals over the patch, converged there).
    """

    patches: list
    pose: WheelRailPose
    grids: list = field(default_factory=list)
    pressures: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    base: "PoseSolution | None" = field(default=None, repr=False)

    @property
    def vertical_force(self) -> float:
        """``sum N cos(gamma)`` over the patches [N]."""
        return float(sum(p.normal_force * math.cos(p.contact_angle) for p in self.patches))


def _hertz_approach_estimate(grp, wheel: WheelProfile, rail: Profile, N: float, material: Material) -> float:
    """Approach [m] of a Hertz contact with the group's deepest-point curvatures (grid sizing only)."""
    from ..hertz import hertz_contact
    r = grp["deep"]
    A = math.cos(r.contact_angle) / (2.0 * r.rolling_radius)
    B = max(0.5 * (float(wheel.curvature_at(r.u_wheel)) - float(rail.curvature_at(r.u_rail))), 0.05)
    return hertz_contact(A, B, N, material).delta


def _blocks(grids, vertical_load: bool):
    return [Block(g.h, g.dx, g.ds, weight=g.cos, load_weight=g.cos if vertical_load else 1.0) for g in grids]


def solve_pose(wheel: WheelProfile, rail: Profile | RailSurface, pose: WheelRailPose, material: Material = Material(),
               *, normal_force: float | None = None, vertical_load: float | None = None, cells: int = 64,
               coarse_cells: int = 24, refine_tol: float = 0.01, max_refinements: int = 0, edge_cells: int = EDGE_CELLS,
               du: float = 2e-5, depth_hint: float | None = None, warm: "PoseSolution | None" = None,
               tol: float = 1e-8) -> PoseSolution:
    """Half-space solution of a wheel-rail pose at a prescribed load (or as the pose stands).

    Parameters
    ----------
    wheel : WheelProfile
    rail : Profile or RailSurface
        Rail section (or surface, sectioned at ``pose.s``).
    pose : WheelRailPose
        Relative position. With a load, only its lateral position, roll and yaw matter: the
        wheel is moved vertically (one common approach for all patches) to carry the load.
    material : Material
    normal_force : float, optional
        Total normal force ``sum N`` [N] (> 0).
    vertical_load : float, optional
        Vertical load ``sum N cos(gamma)`` [N] (> 0); at most one of the two.
    cells : int
        Cells across each patch, along x and along s (the fine grid's resolution).
    coarse_cells : int
        Cells across the rigid overlap of the coarse (locating) solve.
    refine_tol, max_refinements
        Optional doublings of ``cells`` while the total area changes by more than ``refine_tol``.
    edge_cells : int
        Lateral cells across the local contact width of the sharpest curvature under a patch
        (:mod:`.resolution`; 0: the ``cells`` rule alone).
    du : float
        Lateral sampling of the profiles for the interference search [m].
    depth_hint : float, optional
        Expected normal approach [m] (e.g. a neighbouring shift's): sizes the coarse grid.
    warm : PoseSolution, optional
        A neighbouring pose's solution (the previous shift of a sweep). Where a patch needs the lateral
        refinement of a sharp curvature and ``warm`` has a refined grid there, the refined grid is sized at
        once from ``warm`` (the rule of :mod:`.resolution` on its pressure) and its first CG solve starts from
        ``warm``'s pressure instead of passing through the halvings of the lateral cell. Everything up to
        the ``cells`` rule (``base``) is solved exactly as without it.
    tol : float
        Relative pressure change that stops the CG iterations.

    Returns
    -------
    PoseSolution
    """
    from ...geometry.interference import InterferenceGeometry

    pose.validate()
    section = rail.section(pose.s) if isinstance(rail, RailSurface) else rail
    if not isinstance(section, Profile) or not isinstance(wheel, WheelProfile):
        raise TypeError("the half-space solver needs a WheelProfile and a rail Profile or RailSurface")
    if normal_force is not None and vertical_load is not None:
        raise ValueError("solve_pose: give normal_force or vertical_load, not both")
    load = normal_force if normal_force is not None else vertical_load
    if load is not None and not load > 0:
        name = "normal_force" if normal_force is not None else "vertical_load"
        raise ValueError(f"half-space solve: {name} must be > 0 N, got {load!r}")
    if not (cells >= 8 and coarse_cells >= 8):
        raise ValueError(f"half-space solve: cells and coarse_cells must be >= 8, got {cells!r}, {coarse_cells!r}")
    if not (isinstance(edge_cells, (int, np.integer)) and edge_cells >= 0):
        raise ValueError(f"half-space solve: edge_cells must be an integer >= 0, got {edge_cells!r}")
    res = _Resolution(cells, coarse_cells, max_refinements, refine_tol, int(edge_cells), tol)
    ig = InterferenceGeometry(wheel, section, du=du)
    solver_kw = dict(load=load, approach=None if load is not None else 0.0)
    vload = vertical_load is not None
    info = {"iterations": 0, "solves": 0}
    vertical = pose.vertical
    # With a load, the groups and their tangent planes must be those of the loaded pose: when the coarse
    # solve moves the wheel by more than a fraction of the final approach, it is repeated at the new height.
    for _ in range(4):
        loc = _locate(ig, wheel, section, pose, vertical, material, load, vload, depth_hint, coarse_cells, du,
                      solver_kw, info)
        if loc is None:
            return PoseSolution([], pose, info=info)
        pose_c, geom, groups, depth0, grids_c, sol_c = loc
        if load is None:
            break
        alpha = sol_c.approach
        final = max(alpha * g.cos + max(d0, -float(g.h.min())) for g, d0 in zip(grids_c, depth0))
        if abs(alpha) <= 0.3 * final:
            break
        vertical = pose_c.vertical - alpha
        depth_hint = final
    live = [k for k, p in enumerate(sol_c.pressures) if p.any()]
    if not live:
        return PoseSolution([], pose_c, info=info)

    # -- 2. fine grids sized from the coarse patches (through one intermediate resolution), at the ``cells`` rule
    fine_in = (list(live), grids_c, sol_c)
    grids, sol, change, base = _fine(geom, groups, live, grids_c, sol_c, res, material, vload, solver_kw, info,
                                     edge=False)
    # -- 3. a patch whose centre lies where the rail is inclined differently from its tangent plane (a yawed
    #       flange: the patch runs down the flange) is solved again in the plane at its centre (decided at the
    #       ``cells`` rule: the pressure centre does not need the lateral refinement of step 4)
    for _ in range(2):
        if not _recentre(groups, live, grids, sol.pressures, wheel, section, geom):
            break
        alpha = sol.approach if load is not None else 0.0
        windows = {k: 1.5 * (alpha * math.cos(groups[k]["deep"].contact_angle)
                             + max(depth0[k], -float(np.min(g.h)))) for k, g in zip(live, grids)}
        grids_c, sol_c = _coarse_solve(geom, [groups[k] for k in live], [windows[k] for k in live], coarse_cells,
                                       material, vload, solver_kw, info)
        depth0 = [d if k not in live else max(d, -float(np.min(grids_c[live.index(k)].h))) for k, d in
                  enumerate(depth0)]
        keep = [j for j, p in enumerate(sol_c.pressures) if p.any()]
        grids_c = {live[j]: grids_c[j] for j in keep}
        pres_c = {live[j]: sol_c.pressures[j] for j in keep}
        live = [live[j] for j in keep]
        if not live:
            return PoseSolution([], pose_c, info=info)
        fine_in = (list(live), grids_c, _Sol(pres_c))
        grids, sol, change, base = _fine(geom, groups, live, grids_c, _Sol(pres_c), res, material, vload, solver_kw,
                                         info, edge=False)
    # -- 4. the lateral refinement of a sharp curvature, where the rule asks for it, from the solution at the
    #       ``cells`` rule (with resolution doublings, again from the coarse solution: each level is refined)
    if res.edge_cells and _edge_needed(geom, live, grids, sol.pressures, res, material.E_star):
        done = (grids, sol) if res.max_refinements == 0 else None
        grids, sol, change, base = _fine(geom, groups, *fine_in, res, material, vload, solver_kw, info, warm,
                                         done=done)
    info["grid_cells"] = [g.shape for g in grids]
    info["converged"] = sol.converged
    alpha = sol.approach if load is not None else 0.0
    pose_f = dataclasses.replace(pose_c, vertical=pose_c.vertical - alpha) if load is not None else pose

    def solution(grids, sol, info, base=None):
        patches = []
        for j, (g, p) in enumerate(zip(grids, sol.pressures)):
            # normal overlap depth reached: alpha plus the deepest overlap of the pose, the larger of the
            # interference's (parabolic refinement at the region's point) and the grid's (cell centres)
            approach = alpha * g.cos + max(depth0[live[j]], -float(np.min(g.h)))
            patches += [dataclasses.replace(rp, area_change=change) for rp in _patches_from(g, p, approach, j)]
        patches.sort(key=lambda rp: rp.y_rail)
        return PoseSolution(patches, pose_f, list(grids), list(sol.pressures), info, base)

    return solution(grids, sol, info, None if base is None else solution(*base, {}))


class _Sol:
    """Pressures keyed like the groups (the coarse solution handed to :func:`_fine`)."""

    def __init__(self, pressures):
        self.pressures = pressures


def _fine(geom, groups, live, grids_c, sol_c, res: "_Resolution", material, vload, solver_kw, info, warm=None,
          edge=True, done=None):
    """The fine levels (an intermediate resolution, ``cells``, optional doublings), each from the previous one;
    at ``cells`` and above, a level is solved again with finer lateral cells while the sharp-curvature rule
    (:mod:`.resolution`) asks for them (the first such pass sized from ``warm`` and started from its pressure
    where it has a refined grid for the group: :func:`~.resolution.warm_caps`). Returns ``(grids, solution, area
    change, base)``, ``base`` the ``(grids, solution)`` of the last level before that refinement (None without
    one). ``edge=False`` leaves the refinement out; ``done``, the ``(grids, solution)`` this function returned
    with ``edge=False`` and ``max_refinements = 0``, is the ``cells`` level's first solve (not solved again)."""
    boxes = {k: grids_c[k].box(sol_c.pressures[k] > 0) for k in live}
    margins = {k: (grids_c[k].dx, grids_c[k].ds) for k in live}
    src = ([grids_c[k] for k in live], [sol_c.pressures[k] for k in live])
    cells = res.cells
    levels = ([cells // 2] if cells // 2 >= 2 * res.coarse_cells // 3 else []) + [cells * 2**i for i in
                                                                                range(res.max_refinements + 1)]
    if done is not None:
        levels = [cells]
    caps: dict = {}
    prev_area = None
    change = float("nan")
    fine = base = None
    for n in levels:
        # the intermediate level only starts the next one: a looser tolerance
        level_tol = res.tol if n >= cells else max(res.tol, 1e-6)
        for attempt in range(EDGE_PASSES + 1):
            if attempt == 0 and done is not None:
                grids, sol = done
            else:
                grids, sol = _solve_level(geom, groups, live, boxes, margins, n, caps, src, material, vload,
                                          solver_kw, level_tol, info)
            src = (grids, sol.pressures)
            for j, k in enumerate(live):
                mask = sol.pressures[j] > 0
                if mask.any():
                    boxes[k] = grids[j].box(mask)
                    margins[k] = (2 * grids[j].dx, 2 * grids[j].ds)
            if n < cells or not res.edge_cells or not edge:
                break
            finer, capped = edge_caps(geom, live, grids, sol.pressures, boxes, n, material.E_star, res.edge_cells)
            if capped or (finer and attempt == EDGE_PASSES):
                info["edge_resolution_capped"] = True       # the grid is the finest the rule may ask for
            if not finer or attempt == EDGE_PASSES:
                break
            if attempt == 0:
                base = (grids, sol)
                if warm is not None and n == cells:
                    src = warm_caps(geom, live, grids, sol.pressures, boxes, n, finer, warm, material.E_star,
                                    res.edge_cells)
            caps.update(finer)
        area = sum(g.dx * g.ds * np.count_nonzero(p > 0) for g, p in zip(grids, sol.pressures))
        fine = (grids, sol)
        if n < cells:
            continue
        if prev_area is not None:
            change = abs(area - prev_area) / area
            if change <= res.refine_tol:
                break
        prev_area = area
    grids, sol = fine
    return grids, sol, change, base


def _edge_needed(geom, live, grids, pressures, res: "_Resolution", E_star) -> bool:
    """Whether the sharp-curvature rule (:func:`~.resolution.edge_caps`) asks for finer lateral cells on a
    solution at the ``cells`` rule."""
    boxes = {k: g.box(p > 0) if p.any() else ((g.x[0], g.x[-1]), (g.s[0], g.s[-1]))
             for k, g, p in zip(live, grids, pressures)}
    finer, _ = edge_caps(geom, live, grids, pressures, boxes, res.cells, E_star, res.edge_cells)
    return bool(finer)


def _locate(ig, wheel, section, pose, vertical, material, load, vload, depth_hint, coarse_cells, du, solver_kw,
            info):
    """Interference at ``vertical``, its groups and the coarse solve that locates the patches (or None)."""
    sep, regions = ig.interference(pose.lateral, vertical, pose.roll, pose.yaw)
    if not regions:
        if load is None:
            return None
        if not math.isfinite(sep.min_gap):
            raise PoseError("half-space solve: wheel and rail do not overlap laterally for this pose")
        vertical -= sep.min_gap + 1e-7  # lower the wheel until it touches
        sep, regions = ig.interference(pose.lateral, vertical, pose.roll, pose.yaw)
        if not regions:
            raise PoseError("half-space solve: wheel and rail do not overlap laterally for this pose")
    pose_c = dataclasses.replace(pose, vertical=vertical)
    geom = PoseGeometry(wheel, section, pose_c, du)
    groups = group_regions(regions, sep.u)
    depth0 = [grp["deep"].penetration * math.cos(grp["deep"].contact_angle) for grp in groups]
    if load is None:
        windows = [1.25 * d for d in depth0]
    else:
        est = depth_hint if depth_hint else max(_hertz_approach_estimate(g, wheel, section, load, material)
                                                for g in groups)
        # common vertical approach dz putting the deepest group 2 est deep; the others follow from it
        dz = max((2.0 * est - d0) / math.cos(g["deep"].contact_angle) for g, d0 in zip(groups, depth0))
        windows = [max(d0 + dz * math.cos(g["deep"].contact_angle), 0.3 * est) for g, d0 in zip(groups, depth0)]
    grids, sol = _coarse_solve(geom, groups, windows, coarse_cells, material, vload, solver_kw, info)
    return pose_c, geom, groups, depth0, grids, sol


def _coarse_solve(geom, groups, windows, coarse_cells, material, vload, solver_kw, info):
    """``coarse_cells`` cells across each group's rigid overlap ``windows`` [m] deep, enlarged until no patch
    reaches its grid's edge."""
    for _ in range(6):
        grids = []
        for grp, D in zip(groups, windows):
            xr, sr = overlap_window(geom, grp, D)
            xr, sr = _widen(xr, 0.1), _widen(sr, 0.1)
            grids.append(GroupGrid(geom, grp, xr, sr, (xr[1] - xr[0]) / coarse_cells, (sr[1] - sr[0]) / coarse_cells))
        sol = solve_normal(_blocks(grids, vload), material.E_star, **solver_kw, tol=1e-5)
        info["iterations"] += sol.n_iterations
        info["solves"] += 1
        edge = [g.touches_edge(p > 0) for g, p in zip(grids, sol.pressures)]
        if not any(edge):
            return grids, sol
        windows = [D * (2.0 if e else 1.0) for D, e in zip(windows, edge)]
    raise HalfspaceError("half-space solve: the contact still reaches the coarse grid's edge after enlarging it")


def _recentre(groups, live, grids, pressures, wheel: WheelProfile, section: Profile, geom: PoseGeometry) -> bool:
    """Move a group's tangent plane to its fine patch's pressure centre where the rail there is inclined by
    more than 0.02 rad differently (returns whether any moved).

    The plane starts at the interference's deepest point; on a yawed flange the patch runs down the flange
    (S1002 on UIC60 at 15.6 mrad: from the deepest point at 1.01 rad to a centre 8 mm ahead at 1.22 rad), and
    the plane at the centre represents it better. Without yaw the two coincide on the paper's profiles.
    A patch that wraps a sharp rail corner (the rail's inclination under it spans more than ``2 MAX_TILT``:
    Run 2's gauge corner at s_r = 25 m, 0 to 1 rad within 0.15 mm) keeps the deepest point's plane, the
    wheel's tangent there (the smooth body: it turns 0.004 rad across the patch): no plane represents the
    rail there, and the rail's slope at the centre moves by 0.1 rad with a 5 um shift of the centre.
    """
    moved = False
    for k, g, p in zip(live, grids, pressures):
        if not p.any():
            continue
        w = float(p.sum())
        rows = p.sum(axis=1)
        u_c = float(rows @ g.u) / w
        x_c = float(p.sum(axis=0) @ g.x) / w
        gam = math.atan(float(section.slope_at(u_c)))
        if abs(gam - g.gamma) <= 0.02:
            continue
        under = np.arctan(section.slope_at(g.u[rows > 0]))
        if float(np.ptp(under)) > 2 * MAX_TILT:
            continue
        u_w = min(max(geom.wheel_u(u_c), wheel.u_min), wheel.u_max)
        groups[k]["deep"] = dataclasses.replace(groups[k]["deep"], u_rail=u_c, dx=x_c, contact_angle=gam,
                                                u_wheel=u_w, z_rail=float(section.z_at(u_c)),
                                                rolling_radius=float(wheel.nominal_radius - wheel.z_at(u_w)))
        moved = True
    return moved


def _widen(r, f):
    w = f * (r[1] - r[0])
    return r[0] - w, r[1] + w


def _smaller(box, ref, f):
    return (box[0][1] - box[0][0] < f * (ref[0][1] - ref[0][0])) or (box[1][1] - box[1][0] < f * (ref[1][1] - ref[1][0]))


def _level_grids(geom, groups, live, boxes, margins, n, caps):
    grids = []
    for k in live:
        (x0, x1), (s0, s1) = boxes[k]
        mx, ms = margins[k]
        ds = min((s1 - s0) / n, caps.get(k, math.inf))
        grids.append(GroupGrid(geom, groups[k], (x0 - mx, x1 + mx), (s0 - ms, s1 + ms), (x1 - x0) / n, ds))
    return grids


def _solve_level(geom, groups, live, boxes, margins, n, caps, src, material, vload, solver_kw, tol, info):
    """Grids with ``n`` cells across each patch box (lateral cells no larger than ``caps[k]``), solved from
    ``src = (grids, pressures)``; enlarged while a patch reaches its grid's edge, re-sized once when it came
    out much smaller than its box."""
    grids = _level_grids(geom, groups, live, boxes, margins, n, caps)
    start = [interp_onto(go, po, gn) for go, po, gn in zip(*src, grids)]
    for attempt in range(5):
        sol = solve_normal(_blocks(grids, vload), material.E_star, **solver_kw, initial=start, tol=tol)
        info["iterations"] += sol.n_iterations
        info["solves"] += 1
        redo = False
        for j, k in enumerate(live):
            mask = sol.pressures[j] > 0
            if not mask.any():
                continue
            box = grids[j].box(mask)
            if grids[j].touches_edge(mask):
                margins[k] = (2 * margins[k][0], 2 * margins[k][1])
                redo = True
            elif attempt == 0 and _smaller(box, boxes[k], 0.75):
                boxes[k] = box
                margins[k] = (3 * grids[j].dx, 3 * grids[j].ds)
                redo = True
        if not redo:
            return grids, sol
        old = (grids, sol.pressures)
        grids = _level_grids(geom, groups, live, boxes, margins, n, caps)
        start = [interp_onto(go, po, gn) for go, po, gn in zip(*old, grids)]
    raise HalfspaceError("half-space solve: the contact still reaches the fine grid's edge after enlarging it")


def halfspace_snapshot(wheel: WheelProfile, rail: Profile | RailSurface, pose: WheelRailPose,
                       normal_force: float | None = None, material: Material = Material(), *,
                       cells: int = 64, refine_tol: float = 0.01, max_refinements: int = 0,
                       edge_cells: int = EDGE_CELLS, du: float = 2e-5) -> list[ReferencePatch]:
    """Half-space reference patches (shape and pressure) of a wheel on a rail for a pose.

    Parameters
    ----------
    wheel : WheelProfile
    rail : Profile or RailSurface
        Rail section (or surface, sectioned at ``pose.s``).
    pose : WheelRailPose
        Relative position; its interference is used as is when ``normal_force`` is None.
    normal_force : float, optional
        Total normal force of the wheel [N] (sum over patches). When given, the
        wheel's vertical position is adjusted (common vertical approach for all
        patches) to carry it.
    material : Material
    cells : int
        Cells across each patch along x and across it (:func:`solve_pose`).
    refine_tol, max_refinements
        Optional resolution doublings while the area changes by more than ``refine_tol``.
    edge_cells : int
        Lateral cells across the local contact width of a sharp curvature (:func:`solve_pose`).
    du : float
        Lateral sampling of the profiles for the interference search [m].

    Returns
    -------
    list of ReferencePatch
        One per connected contact patch, ordered by lateral position (empty: no contact).
    """
    return solve_pose(wheel, rail, pose, material, normal_force=normal_force, cells=cells, refine_tol=refine_tol,
                      max_refinements=max_refinements, edge_cells=edge_cells, du=du).patches


def _patches_from(gr: GroupGrid, pressure, approach: float, group: int) -> list[ReferencePatch]:
    from scipy import ndimage
    labels, count = ndimage.label(pressure > 0)
    cell = gr.dx * gr.ds
    out = []
    for k in range(1, count + 1):
        m = labels == k
        p = np.where(m, pressure, 0.0)
        F = float(p.sum() * cell)
        if F <= 0:
            continue
        w = p.sum(axis=1)
        y_rail = float(np.dot(w, gr.u) / w.sum())
        s_c = float(np.dot(w, gr.s) / w.sum())
        x_c = float(np.dot(p.sum(axis=0), gr.x) / w.sum())
        rows = np.flatnonzero(m.any(axis=1))
        cols = np.flatnonzero(m.any(axis=0))
        a = 0.5 * (cols[-1] - cols[0] + 1) * gr.dx
        b = 0.5 * (rows[-1] - rows[0] + 1) * gr.ds
        out.append(ReferencePatch(
            x=gr.x, u_r=gr.u, pressure=p, mask=m, area=float(np.count_nonzero(m) * cell),
            max_pressure=float(p.max()), normal_force=F, outline=_outline(gr.x, gr.u, m),
            contact_angle=gr.gamma, approach=float(approach), y_rail=y_rail, x_centre=x_c, a=a, b=b,
            separation=gr.h, dx=gr.dx, ds=gr.ds, s=gr.s, s_centre=s_c, group=group))
    return out


def _outline(x, u, mask) -> np.ndarray:
    """Longest closed contour of the mask at level 1/2, as (x, u_r) points [m]."""
    import contourpy
    z = np.pad(mask.astype(float), 1)
    dx = x[1] - x[0]
    du = u[1] - u[0]
    xp = np.concatenate([[x[0] - dx], x, [x[-1] + dx]])
    up = np.concatenate([[u[0] - du], u, [u[-1] + du]])
    lines = contourpy.contour_generator(xp, up, z).lines(0.5)
    if not lines:
        return np.empty((0, 2))
    best = max(lines, key=len)
    return np.asarray(best, dtype=float)
