"""Fields carried between grids: the levels of one solve (one group's grids in one frame) and neighbouring poses
(a sweep's warm starts: the grids of two poses' groups in rail coordinates ``(x, u_r)``)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from .geometry import GroupGrid

__all__ = ["interp", "interp_onto", "in_frame", "matching_grid", "carry_over"]


def interp(grid_from, field, grid_to):
    """Bilinear interpolation of a field between two grids of one group (``grid_from``: anything with the cell
    centres ``s`` and ``x`` in ``grid_to``'s frame; 0 outside)."""
    from scipy.interpolate import RegularGridInterpolator
    f = RegularGridInterpolator((grid_from.s, grid_from.x), field, bounds_error=False, fill_value=0.0)
    S, X = np.meshgrid(grid_to.s, grid_to.x, indexing="ij")
    return f((S, X))


def interp_onto(grid_from, p, grid_to: GroupGrid):
    """A pressure field interpolated between two grids of one group (:func:`interp`, cut at 0)."""
    return np.maximum(interp(grid_from, p, grid_to), 0.0)


def in_frame(grid_from: GroupGrid, grid_to: GroupGrid):
    """``grid_from``'s cell centres in ``grid_to``'s tangent-plane coordinate s (``u_r = u0 + s cos(gamma)``), for
    :func:`interp` between grids of two neighbouring poses (the x of both from the wheel centre)."""
    return SimpleNamespace(s=(grid_from.u - grid_to.u0) / grid_to.cos, x=grid_from.x)


def matching_grid(grids, g: GroupGrid) -> int | None:
    """Index of the grid among a neighbouring pose's ``grids`` that holds ``g``'s contact (tangent planes within
    0.05 rad, lateral spans on the rail overlapping), or None."""
    u_lo, u_hi = float(np.min(g.u)), float(np.max(g.u))
    for i, gw in enumerate(grids):
        if abs(gw.gamma - g.gamma) <= 0.05 and float(np.min(gw.u)) <= u_hi and float(np.max(gw.u)) >= u_lo:
            return i
    return None


def carry_over(grid_from: GroupGrid, field, grid_to: GroupGrid) -> np.ndarray:
    """A field on a neighbouring pose's grid (a warm start) interpolated onto ``grid_to`` in rail coordinates
    ``(x, u_r)`` (0 outside ``grid_from``)."""
    return interp(in_frame(grid_from, grid_to), field, grid_to)
