"""Lateral resolution of a sharp curvature under a patch (Run 2's gauge corner).

The ``cells`` rule of :func:`~contact_models.normal.halfspace.solve_pose` puts a fixed number of cells
across each patch. That resolves a patch whose separation is smooth on the patch's own scale, not one
that carries load over a curvature much sharper than the patch: on Run 2 at s_r = 0 the wheel tread
(patch 16 x 2.3 mm) is cut at the rail's gauge corner, whose radius on the profile as sampled (points
every 0.1 mm across the thin gauge ellipse of vertex radius 0.048 mm, cubic spline) is 0.083 mm at its
sharpest. The load the corner carries is locally a 2-D Hertz contact of that radius (contact on the
rounded part 46 um wide; the 2-D Hertz width of its line load, 0.53 MN/m, is 45-53 um and the Hertz
peak 12.8-15.1 GPa for the corner's radii 0.085 mm at its sharpest loaded row and 0.12 mm at the peak),
and the patch's peak pressure lies there. With 64 cells across the patch (35 um) the peak came out
anywhere in 10.0-14.5 GPa, depending on where the cells fell against the corner.

The rule: a curvature ``kappa`` of the separation carrying pressure ``p`` is locally a 2-D Hertz contact
of radius ``1/kappa``, of width ``2 b = 4 p / (E* kappa)`` (2-D Hertz: ``b = 2 p0 R / E*``). With the
patch's largest lateral curvature of the separation ``|kappa_wheel - kappa_rail|`` and its maximum
pressure, the lateral cell is at most that width over :data:`EDGE_CELLS`. The cell nearest a
semi-elliptic peak then lies within ``1/N`` of its half-width, at ``p0 sqrt(1 - 1/N^2)``: the peak is
resolved within ``1/(2 N^2)`` = 1.4 % at N = 6. Grid study (the three models' stored poses at s_r = 0,
grids shifted by fractions of a cell): converged 13.51 GPa (+-0.01 at 2 um cells); at 6.5 um (N = 6)
13.44-13.58; the rule's own solves 13.43-13.54 GPa on 352-359 x 68 grids. On a smooth patch that width
is about the patch's own and the ``cells`` rule is finer: the rule changes nothing there (Run 1's
patches; Run 2's flange-on-corner patch at s_r = 25 m, itself a Hertz contact of the corner, 0.17 mm
wide, already on 2.6 um cells, its peak within 0.1 % from 32 to 512 cells across).

In a sweep (:func:`warm_caps`), the first refining pass takes its cell from the rule applied to the previous
shift's refined solution (under this pose's curvature) and starts from that solution's pressure: one pass
instead of the halvings (Run 2's tread, 6.5 um cells: 0.3 s instead of 1.1 s), further passes only where
the rule still asks for finer cells.
"""

from __future__ import annotations

import math

import numpy as np

from .transfer import in_frame, matching_grid

__all__ = ["EDGE_CELLS", "EDGE_MAX_CELLS", "EDGE_STEP", "EDGE_PASSES", "edge_cell_size", "edge_caps", "warm_caps"]

#: Lateral cells across the local contact width of the sharpest curvature under a patch.
EDGE_CELLS = 6
#: Lateral cells across a patch the rule may ask for at most (beyond, ``info["edge_resolution_capped"]``).
EDGE_MAX_CELLS = 1024
#: Largest refinement of the lateral cell per pass: each pass starts from a solution that resolves the sharp
#: zone half as well (Run 2's s_r = 0 patch: three passes in 0.7 s instead of one in 3 s).
EDGE_STEP = 2.0
#: Refining passes per level at most (from 64 cells across to the cap of 1024 takes 4 halvings).
EDGE_PASSES = 6


def edge_cell_size(geom, g, p, E_star: float, edge_cells: int) -> float:
    """Lateral cell size [m] that puts ``edge_cells`` cells across the local contact width of the sharpest
    lateral curvature of the separation under a patch (inf: no constraint).

    Parameters
    ----------
    geom : PoseGeometry
    g : GroupGrid
        The grid the patch was solved on.
    p : numpy.ndarray
        Its pressure [Pa]; the curvature is sampled at 801 points over the loaded rows and one cell beyond.
    E_star : float
        Contact modulus [Pa].
    edge_cells : int
    """
    rows = np.flatnonzero(p.any(axis=1))
    if rows.size == 0:
        return math.inf
    du = g.ds * g.cos
    u = np.linspace(g.u[rows[0]] - du, g.u[rows[-1]] + du, 801)
    kappa = float(np.max(geom.separation_curvature(u)))
    if not kappa > 0:
        return math.inf
    return 4.0 * float(p.max()) / (E_star * kappa) / edge_cells


def edge_caps(geom, live, grids, pressures, boxes, n: int, E_star: float, edge_cells: int):
    """Lateral cell sizes [m] per group ``k`` of ``live`` where :func:`edge_cell_size` asks for finer cells than
    ``grids`` have (at most halving the cell per pass, :data:`EDGE_STEP`; no finer than :data:`EDGE_MAX_CELLS`
    across the patch box ``boxes[k]``), and whether that limit cut what it asked for."""
    finer = {}
    capped = False
    for j, k in enumerate(live):
        need = edge_cell_size(geom, grids[j], pressures[j], E_star, edge_cells)
        floor = (boxes[k][1][1] - boxes[k][1][0]) / max(EDGE_MAX_CELLS, n)
        if need < floor:
            capped = True
            need = floor
        if need < 0.98 * grids[j].ds:
            finer[k] = max(need, grids[j].ds / EDGE_STEP)
    return finer, capped


def warm_caps(geom, live, grids, pressures, boxes, n, finer, warm, E_star, edge_cells):
    """Lateral cell sizes (updating ``finer`` in place) and start pressures of the first refinement pass from a
    neighbouring solution ``warm``: for each group of ``finer`` whose plane and lateral span match a refined grid
    of ``warm`` (within 0.05 rad and overlapping), the cell :func:`edge_cell_size` gives on
    ``warm``'s pressure under this pose's curvature (no finer than the :data:`EDGE_MAX_CELLS`
    floor), and ``warm``'s pressure carried over in rail coordinates ``(x, u_r)``. Returns the ``src`` of the
    pass: ``(grids, pressures)`` pairs to interpolate from, per group."""
    src_g, src_p = list(grids), list(pressures)
    for j, k in enumerate(live):
        if k not in finer:
            continue
        g = grids[j]
        i = matching_grid(warm.grids, g)
        if i is None or not (warm.grids[i].ds < 0.98 * g.ds and warm.pressures[i].any()):
            continue
        gw, pw = warm.grids[i], warm.pressures[i]
        need = edge_cell_size(geom, gw, pw, E_star, edge_cells)
        floor = (boxes[k][1][1] - boxes[k][1][0]) / max(EDGE_MAX_CELLS, n)
        if math.isfinite(need):
            finer[k] = min(max(need, floor), g.ds)
        src_g[j] = in_frame(gw, g)
        src_p[j] = pw
    return src_g, src_p
