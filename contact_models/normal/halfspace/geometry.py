"""Wheel-rail separation of a pose, and the tangent-plane grids the half-space problem is solved on.

Separation function
-------------------
For a pose, the wheel profile is rolled about its origin and placed at ``(lateral, vertical)``;
with yaw ``psi`` a track point ``(x, u)`` lies on the wheel circle at lateral offset
``d = -x sin psi + (u - lateral) cos psi`` and angle position ``xi = x cos psi + (u - lateral) sin psi``,
so the wheel surface height there is ``Z(d) + R(d) - sqrt(R(d)^2 - xi^2)`` exactly (``Z``, ``R``:
height and rolling radius of the rolled profile at offset ``d``). The vertical separation is that
minus the rail height ``z_r(u)``; without yaw it reduces to ``g(u) + x^2 / (2 R)`` to second order.

Groups and tangent planes
-------------------------
The interference regions of the pose (:class:`contact_models.geometry.interference.InterferenceGeometry`)
that lie closer than their own widths are solved together ("a group"), each group on its own grid
in the tangent plane at its deepest point (contact angle ``gamma``): lateral plane coordinate
``s = (u - u0) / cos(gamma)``, normal separation ``h_n = h_v cos(gamma)`` (README reading 20). A
sharp edge (Run 2's gauge corner) enters through the rail heights: beyond it the separation rises
steeply and the patch is cut there. A common vertical approach ``dz`` of the wheel closes every
group's normal gap by ``dz cos(gamma)``.

Grids are placed by explicit extents and cell sizes (:class:`GroupGrid`): the solver first sizes a
coarse grid from the rigid overlap, then a fine one around the coarse patch
(:mod:`contact_models.normal.halfspace.snapshot`).
"""

from __future__ import annotations

import math

import numpy as np

from ...geometry.profiles import Profile, RailSurface, WheelProfile
from ...types import WheelRailPose

__all__ = ["PoseGeometry", "wheel_rail_separation", "group_regions", "GroupGrid", "overlap_window", "MAX_TILT"]

#: Inclination [rad] of the rail against a group's tangent plane beyond which the plane no longer stands for the
#: rail: a hump of the separation there ends the plane's window (:func:`overlap_window`), and a patch under which
#: the rail's inclination spans more than twice this keeps its first plane (``snapshot._recentre``).
MAX_TILT = 0.35


class PoseGeometry:
    """Rolled, shifted (and yawed) wheel over one rail section: the exact vertical separation."""

    def __init__(self, wheel: WheelProfile, rail: Profile, pose: WheelRailPose, du: float):
        n = max(int(math.ceil((wheel.u_max - wheel.u_min) / du)) + 1, 4)
        uw = np.linspace(wheel.u_min, wheel.u_max, n)
        zw = np.asarray(wheel.z_at(uw), dtype=float)
        c, s = math.cos(pose.roll), math.sin(pose.roll)
        d = c * uw - s * zw
        keep = np.concatenate([[True], np.diff(np.maximum.accumulate(d)) > 0])
        self.d, self.Z = d[keep], (s * uw + c * zw)[keep]
        self.R = (wheel.nominal_radius - zw)[keep]
        self.uw = uw[keep]
        self.wheel = wheel
        self.rail = rail
        self.pose = pose

    def vertical_gap(self, x, u, vertical: float | None = None):
        """Vertical separation [m] at track points (x, u) (broadcast); +inf off either profile.

        ``vertical`` replaces the pose's wheel height [m] (the gap shifts by the difference).
        """
        p = self.pose
        x, u = np.broadcast_arrays(np.asarray(x, float), np.asarray(u, float))
        cp, sp = math.cos(p.yaw), math.sin(p.yaw)
        rel = u - p.lateral
        dd = -x * sp + rel * cp
        xi = x * cp + rel * sp
        Z = np.interp(dd, self.d, self.Z, left=np.nan, right=np.nan)
        R = np.interp(dd, self.d, self.R)
        zw = (p.vertical if vertical is None else vertical) + Z + R - np.sqrt(np.maximum(R * R - xi * xi, 0.0))
        h = zw - self.rail.z_at(u)
        return np.where(np.isfinite(h), h, np.inf)

    def wheel_u(self, u_r: float) -> float:
        """Wheel-profile coordinate above rail point u_r at x = 0 (no yaw correction) [m]."""
        return float(np.interp((u_r - self.pose.lateral) / math.cos(self.pose.yaw), self.d, self.uw))

    def separation_curvature(self, u_r) -> np.ndarray:
        """Curvature of the lateral separation [1/m], ``|kappa_wheel - kappa_rail|``, at rail points u_r (x = 0).

        The curvature sum of Hertz's theory across the rolling direction (twice its B); the wheel point is the
        one above u_r (:meth:`wheel_u`).
        """
        u_r = np.asarray(u_r, dtype=float)
        u_w = np.interp((u_r - self.pose.lateral) / math.cos(self.pose.yaw), self.d, self.uw)
        return np.abs(np.asarray(self.wheel.curvature_at(u_w), float) - np.asarray(self.rail.curvature_at(u_r), float))


def wheel_rail_separation(wheel: WheelProfile, rail: Profile | RailSurface, pose: WheelRailPose, x, u,
                          du: float = 5e-5) -> np.ndarray:
    """Vertical separation h_v(x, u) [m] of a wheel over a rail for a pose (module docstring).

    Parameters
    ----------
    x, u : array_like
        Track points (broadcast): x along the rail from the wheel centre [m], u lateral on
        the rail profile [m].
    du : float
        Resampling step of the wheel profile [m].
    """
    section = rail.section(pose.s) if isinstance(rail, RailSurface) else rail
    return PoseGeometry(wheel, section, pose, du).vertical_gap(x, u)


def group_regions(regions, u) -> list[dict]:
    """Merge interference regions whose lateral spans (each widened by its own width) overlap.

    Returns dicts with ``regions``, ``span`` (u_r interval [m]) and ``deep`` (the deepest region).
    """
    groups = []
    for r in regions:
        lo, hi = u[r.start], u[max(r.stop - 1, r.start)]
        w = max(hi - lo, 2 * (u[1] - u[0]))
        span = (lo - w, hi + w)
        if groups and span[0] <= groups[-1]["span"][1]:
            g = groups[-1]
            g["regions"].append(r)
            g["span"] = (g["span"][0], max(g["span"][1], span[1]))
        else:
            groups.append({"regions": [r], "span": span})
    for g in groups:
        g["deep"] = max(g["regions"], key=lambda r: r.penetration)
    return groups


class GroupGrid:
    """Tangent-plane grid of one group: cell centres, the normal separation and the frame.

    Parameters
    ----------
    geom : PoseGeometry
    grp : dict
        A group of :func:`group_regions` (its deepest region fixes ``u0``, ``x0``, ``gamma``).
    x_range, s_range : tuple of float
        Grid extents [m]: x along the rail (from the wheel centre), s in the tangent plane
        (from ``u0``).
    dx, ds : float
        Cell sizes [m] (the extents are rounded up to whole cells around their centres).
    """

    def __init__(self, geom: PoseGeometry, grp, x_range, s_range, dx: float, ds: float):
        r = grp["deep"]
        self.group = grp
        self.gamma = g = float(r.contact_angle)
        self.cos = cg = math.cos(g)
        self.u0 = float(r.u_rail)
        self.x0 = float(r.dx)
        self.radius = float(r.rolling_radius)
        self.nx = max(int(math.ceil((x_range[1] - x_range[0]) / dx - 1e-9)), 8)
        self.ns = max(int(math.ceil((s_range[1] - s_range[0]) / ds - 1e-9)), 8)
        self.dx, self.ds = float(dx), float(ds)
        cx, cs = 0.5 * (x_range[0] + x_range[1]), 0.5 * (s_range[0] + s_range[1])
        self.x = cx + (np.arange(self.nx) - self.nx / 2 + 0.5) * dx
        self.s = cs + (np.arange(self.ns) - self.ns / 2 + 0.5) * ds
        self.u = self.u0 + self.s * cg
        hn = geom.vertical_gap(self.x[None, :], self.u[:, None]) * cg
        finite = np.isfinite(hn)
        big = float(np.max(hn[finite])) if finite.any() else 0.0
        self.h = np.where(finite, hn, max(big, 0.0) + 1.0)   # off-profile: far away (no contact)

    @property
    def shape(self):
        return self.h.shape

    def touches_edge(self, mask) -> bool:
        """Whether a contact mask reaches the outermost cells."""
        return bool(mask[0, :].any() or mask[-1, :].any() or mask[:, 0].any() or mask[:, -1].any())

    def box(self, mask):
        """Bounding box ``((x_lo, x_hi), (s_lo, s_hi))`` [m] of a mask's cells (cell edges)."""
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        return ((self.x[cols[0]] - 0.5 * self.dx, self.x[cols[-1]] + 0.5 * self.dx),
                (self.s[rows[0]] - 0.5 * self.ds, self.s[rows[-1]] + 0.5 * self.ds))


def _valley_bottom(hv, k: int) -> int:
    """Index of the local minimum of ``hv`` reached from ``k`` downhill."""
    while True:
        j = min((i for i in (k - 1, k + 1) if 0 <= i < hv.size), key=lambda i: hv[i])
        if not hv[j] < hv[k]:
            return k
        k = j


def _reach(inside, steep, hv, k: int, step: int) -> int:
    """Last index from ``k`` in direction ``step`` that stays ``inside``, stopping before the separation falls
    again where the rail is ``steep`` against the plane (a hump)."""
    i = k
    while 0 <= i + step < inside.size and inside[i + step]:
        if steep[i + step] and hv[i + step] < hv[i]:
            break
        i += step
    return i


def overlap_window(geom: PoseGeometry, grp, depth: float, n_lateral: int = 801):
    """Extents ``(x_range, s_range)`` [m] of the group's rigid overlap when pressed ``depth`` [m] deeper.

    The lateral extent is where the normal separation along ``x = x0`` stays within ``depth`` of the
    minimum of the group's own valley (connected around it), up to a hump of the separation where the rail is
    inclined more than :data:`MAX_TILT` against the plane: the valley beyond it (a nearly touching tread
    beside a flange) would be solved in the wrong plane. A sharp corner's flanks (Run 2's gauge corner,
    vertex radius 0.05 mm: the rail turns by more than MAX_TILT across the patch) rise monotonically and
    stay in. The longitudinal extent is the parabola of the rolling radius in the tangent plane,
    ``x0 +- sqrt(2 R depth / cos(gamma))``.
    """
    r = grp["deep"]
    cg = math.cos(r.contact_angle)
    lo, hi = grp["span"]
    half = max(hi - lo, 1e-3)
    rail = geom.rail
    for _ in range(12):    # widen the search until the overlap closes on both sides (or the rail ends)
        a, b = max(lo - half, rail.u_min), min(hi + half, rail.u_max)
        uu = np.linspace(a, b, n_lateral)
        hv = geom.vertical_gap(np.full_like(uu, r.dx), uu) * cg
        # from the group's own valley bottom (the range may hold deeper valleys of other groups: a wheel started
        # millimetres deep has its tread below its flange)
        k = _valley_bottom(hv, int(np.argmin(np.abs(uu - r.u_rail))))
        inside = hv <= float(hv[k]) + depth
        # a second valley of the separation, beyond a hump where the rail is inclined more than MAX_TILT
        # against the plane, belongs to another plane (a nearly touching tread beside a flange): cut at the hump.
        # The rising flanks of a sharp corner stay in (the patch wraps the corner: its own plane is the only one)
        steep = np.abs(np.arctan(rail.slope_at(uu)) - r.contact_angle) > MAX_TILT
        i0 = _reach(inside, steep, hv, k, -1)
        i1 = _reach(inside, steep, hv, k, +1)
        open_lo = i0 == 0 and a > rail.u_min
        open_hi = i1 == uu.size - 1 and b < rail.u_max
        if not (open_lo or open_hi):
            break
        half *= 2.0
    ds_min = (uu[1] - uu[0]) / cg
    s_lo = min((uu[i0] - r.u_rail) / cg, -ds_min)
    s_hi = max((uu[i1] - r.u_rail) / cg, ds_min)
    half_x = math.sqrt(2.0 * r.rolling_radius * depth / cg)
    return (r.dx - half_x, r.dx + half_x), (s_lo, s_hi)
