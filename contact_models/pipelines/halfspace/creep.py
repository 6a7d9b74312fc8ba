"""Creep forces of the half-space reference: exact steady rolling on the normal solution's grids.

The library entry points of the creep characterisation (``wrbench contact creep``, the report's
creep section):

* :func:`halfspace_creep` - one call: the normal solution of a pose at a load, then the exact
  steady-rolling tractions (:mod:`contact_models.tangential.exact_rolling`) at prescribed
  creepages ``(xi, eta, phi)``;
* :class:`RollingContact` - the normal solution kept, so a creep curve costs one tangential solve
  per point (each started from the previous point's tractions)::

      rc = RollingContact.from_pose(wheel, rail, pose, material, vertical_load=54.5e3)
      for xi in np.linspace(-3e-3, 3e-3, 13):
          r = rc.creep(xi, 0.0, 0.0)
          print(xi, r.Fx / (r.mu * r.normal_force), r.adhesion_area)

* :meth:`RollingContact.creep_at_pose` - the creepages of the pose's own kinematics (what the
  ``halfspace`` model reports): the traction and adhesion/slip arrays of a report snapshot
  (``CreepPatch.px, py, adhesion, slip`` on ``patch.x`` x ``patch.s``).

Frames and signs (as :class:`contact_models.types.ContactPatch`): creepages of the wheel relative
to the rail at each patch's reference point (its pressure-weighted centre), ``xi`` along x,
``eta`` along the patch's tangent ``(cos g, sin g)`` in the (u, z) plane, ``phi`` [1/m] about the
normal; forces and moment act on the wheel and oppose the creepage (``Fx = -G a b C11 xi`` at small
creepage). The rigid slip of an element of patch ``k`` at ``(x, s)`` is
``(xi_k - phi_k (s - s_k), eta_k + phi_k (x - x_k))``; patches on one grid are solved together
(their elastic interaction included).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...geometry.profiles import Profile, RailSurface, WheelProfile
from ...normal.halfspace import PoseSolution, ReferencePatch, solve_pose
from ...tangential.exact_rolling import solve_steady_rolling
from ...types import Material, WheelRailPose

__all__ = ["CreepPatch", "CreepResult", "RollingContact", "halfspace_creep", "rolling_on_solution",
           "tangential_solution", "warm_tractions",
           "pose_creepages"]


def pose_creepages(pose: WheelRailPose, section: Profile, patches) -> list:
    """``(xi, eta, phi)`` of the pose's rigid-body kinematics at each patch's reference point.

    The kinematics every pipeline uses (:func:`contact_models.geometry.kinematics.point_slip_python`:
    the wheel surface point below the rail point ``(x_centre, y_rail)``, depth ``approach``).
    """
    from ...geometry.kinematics import point_slip_python
    out = []
    for ref in patches:
        z_r = float(section.z_at(ref.y_rail))
        xi, eta, phi, _ = point_slip_python(pose, ref.x_centre, ref.y_rail, z_r, ref.contact_angle, pose.radius,
                                            ref.approach)
        out.append((xi, eta, phi))
    return out


@dataclass(frozen=True, eq=False)
class CreepPatch:
    """Exact steady-rolling result of one contact patch.

    Attributes
    ----------
    patch : ReferencePatch
        The normal solution of the patch (grid, pressure, mask, area, ...).
    creepage_x, creepage_y : float
        Creepages at the reference point [-].
    spin : float
        Spin creepage [1/m].
    Fx, Fy : float
        Creep forces on the wheel [N] (``Fy`` along the patch tangent).
    Mz : float
        Spin moment about the reference point (``x_centre``, ``s_centre``) [N m].
    adhesion_area, slip_area : float
        [m^2].
    px, py : numpy.ndarray
        Tangential tractions [Pa] on the patch's grid (``patch.x`` columns, ``patch.s`` rows),
        zero outside the patch.
    adhesion, slip : numpy.ndarray
        Element masks (bool) of the patch.
    """

    patch: ReferencePatch
    creepage_x: float
    creepage_y: float
    spin: float
    Fx: float
    Fy: float
    Mz: float
    adhesion_area: float
    slip_area: float
    px: np.ndarray = field(repr=False)
    py: np.ndarray = field(repr=False)
    adhesion: np.ndarray = field(repr=False)
    slip: np.ndarray = field(repr=False)

    @property
    def normal_force(self) -> float:
        return self.patch.normal_force


@dataclass(frozen=True, eq=False)
class CreepResult:
    """Exact steady-rolling result of a pose: every patch and the totals.

    Attributes
    ----------
    patches : list of CreepPatch
    pose : WheelRailPose
        The pose with the wheel height that carries the load.
    normal : PoseSolution
        The normal solution the tangential problem was solved on.
    mu : float
        Friction coefficient [-].
    info : dict
        ``newton``, ``gmres`` (iterations summed over grids), ``converged``.
    """

    patches: list
    pose: WheelRailPose
    normal: PoseSolution
    mu: float
    info: dict = field(default_factory=dict)

    @property
    def Fx(self) -> float:
        """Sum of the patches' longitudinal creep forces [N]."""
        return float(sum(p.Fx for p in self.patches))

    @property
    def Fy(self) -> float:
        """Sum of the patches' lateral creep forces [N] (each along its own tangent)."""
        return float(sum(p.Fy for p in self.patches))

    @property
    def Mz(self) -> float:
        """Sum of the patches' spin moments [N m] (each about its own reference point)."""
        return float(sum(p.Mz for p in self.patches))

    @property
    def normal_force(self) -> float:
        return float(sum(p.normal_force for p in self.patches))

    @property
    def area(self) -> float:
        return float(sum(p.patch.area for p in self.patches))

    @property
    def adhesion_area(self) -> float:
        return float(sum(p.adhesion_area for p in self.patches))

    @property
    def slip_area(self) -> float:
        return float(sum(p.slip_area for p in self.patches))


def tangential_solution(normal: PoseSolution) -> PoseSolution:
    """The normal solution whose grids the tangential problem is solved on: ``normal.base`` where the lateral
    refinement of a sharp curvature made one with the same patches (:func:`rolling_on_solution`), else ``normal``."""
    if normal.base is not None and len(normal.base.patches) == len(normal.patches):
        return normal.base
    return normal


def warm_tractions(normal: PoseSolution, previous) -> list | None:
    """Starting tractions per grid of :func:`tangential_solution` ``(normal)`` from a neighbouring pose's
    ``previous = (PoseSolution, [(px, py) per grid])`` (the previous shift of a sweep), carried over in rail
    coordinates onto the grid holding the same contact (:func:`~contact_models.normal.halfspace.transfer.
    matching_grid`; None where none does)."""
    from ...normal.halfspace.transfer import carry_over, matching_grid
    if previous is None:
        return None
    prev, tractions = previous
    out = []
    for g in tangential_solution(normal).grids:
        i = matching_grid(prev.grids, g)
        out.append(None if i is None else tuple(carry_over(prev.grids[i], t, g) for t in tractions[i]))
    return out


def rolling_on_solution(normal: PoseSolution, creepages, material: Material, *, mu: float | None = None,
                        tol: float = 1e-6, initial=None) -> tuple[list, list]:
    """Exact steady rolling on every grid of a normal solution.

    Parameters
    ----------
    normal : PoseSolution
    creepages : tuple or sequence of tuple
        ``(xi, eta, phi)`` for every patch, or one such triple per patch of ``normal.patches``.
    material : Material
    mu : float, optional
        Friction coefficient (default ``material.mu``).
    tol : float
        Tolerance of the tangential solver.
    initial : list of tuple, optional
        Starting tractions per grid (the second return value of an earlier call on the same solution, or
        :func:`warm_tractions` from a neighbouring pose's); an entry may be None.

    Returns
    -------
    (list of CreepPatch, list of RollingSolution)
        Patches in the order of ``normal.patches``; one rolling solution per grid.

    Where the normal solution refined its lateral cells for a sharp curvature (``normal.base``: Run 2's
    gauge corner), the tangential problem is solved on the ``cells``-rule solution before that
    refinement (same patches): the creep forces are integrals over the patch and converged there (Run 2
    at s_r = 0, xi 1e-3, eta 5e-4, phi 0.5 1/m: Fx, Fy within 1e-4, Mz 0.4 %, adhesion area 1 % of the
    refined grid's; 0.3 s instead of 5 s). ``CreepPatch.patch`` is then the base solution's patch.
    """
    pats = normal.patches
    if len(creepages) == 3 and np.ndim(creepages[0]) == 0:
        creepages = [tuple(float(c) for c in creepages)] * len(pats)
    if len(creepages) != len(pats):
        raise ValueError(f"rolling_on_solution: {len(creepages)} creepage triples for {len(pats)} patches")
    normal = tangential_solution(normal)
    pats = normal.patches
    mu = material.mu if mu is None else float(mu)
    out: list = [None] * len(pats)
    sols = []
    for j, (grid, pn) in enumerate(zip(normal.grids, normal.pressures)):
        members = [k for k, p in enumerate(pats) if p.group == j]
        wx = np.zeros(grid.shape)
        wy = np.zeros(grid.shape)
        X = grid.x[None, :]
        S = grid.s[:, None]
        for k in members:
            p = pats[k]
            xi, eta, phi = creepages[k]
            wx = np.where(p.mask, xi - phi * (S - p.s_centre), wx)
            wy = np.where(p.mask, eta + phi * (X - p.x_centre), wy)
        start = None if initial is None else initial[j]
        sol = solve_steady_rolling(pn > 0, pn, grid.dx, grid.ds, wx, wy, material, mu=mu, x=grid.x, y=grid.s,
                                   tol=tol, initial=start)
        sols.append(sol)
        cell = grid.dx * grid.ds
        for k in members:
            p = pats[k]
            m = p.mask
            px, py = np.where(m, sol.px, 0.0), np.where(m, sol.py, 0.0)
            Mz = float(np.sum((X - p.x_centre) * py - (S - p.s_centre) * px) * cell)
            slip = sol.slip & m
            adh = sol.adhesion & m
            xi, eta, phi = creepages[k]
            out[k] = CreepPatch(patch=p, creepage_x=float(xi), creepage_y=float(eta), spin=float(phi),
                                Fx=float(px.sum() * cell), Fy=float(py.sum() * cell), Mz=Mz,
                                adhesion_area=float(np.count_nonzero(adh) * cell),
                                slip_area=float(np.count_nonzero(slip) * cell), px=px, py=py, adhesion=adh, slip=slip)
    return out, sols


class RollingContact:
    """A pose's normal half-space solution, reused for the tangential problem at any creepages.

    Parameters
    ----------
    normal : PoseSolution
    material : Material
    mu : float, optional
        Friction coefficient (default ``material.mu``).
    tol : float
        Tolerance of the tangential solver.
    """

    def __init__(self, normal: PoseSolution, material: Material, mu: float | None = None, tol: float = 1e-6):
        self.normal = normal
        self.material = material
        self.mu = material.mu if mu is None else float(mu)
        self.tol = tol
        self._last = None

    @classmethod
    def from_pose(cls, wheel: WheelProfile, rail: Profile | RailSurface, pose: WheelRailPose,
                  material: Material = Material(), *, normal_force: float | None = None,
                  vertical_load: float | None = None, cells: int = 64, mu: float | None = None,
                  tol: float = 1e-6) -> "RollingContact":
        """Solve the normal problem of ``pose`` (at ``normal_force`` or ``vertical_load`` [N], or as it stands)."""
        normal = solve_pose(wheel, rail, pose, material, normal_force=normal_force, vertical_load=vertical_load,
                            cells=cells)
        return cls(normal, material, mu=mu, tol=tol)

    def creep_at_pose(self, section: Profile | RailSurface, *, warm: bool = True) -> CreepResult:
        """Exact steady rolling at the creepages of the solved pose's own kinematics (:func:`pose_creepages`).

        ``section`` is the rail (section) the pose was solved on (a surface is sectioned at ``pose.s``).
        """
        pose = self.normal.pose
        sec = section.section(pose.s) if isinstance(section, RailSurface) else section
        xs, es, ps = zip(*pose_creepages(pose, sec, self.normal.patches)) if self.normal.patches else ((), (), ())
        return self.creep(list(xs), list(es), list(ps), warm=warm)

    def creep(self, xi, eta=0.0, phi=0.0, *, warm: bool = True) -> CreepResult:
        """Exact steady rolling at creepages ``xi`` [-], ``eta`` [-], ``phi`` [1/m] (each a number, or one per patch).

        ``warm`` starts from the previous call's tractions (a creep curve's neighbouring point).
        """
        n = len(self.normal.patches)
        if np.ndim(xi) == 0 and np.ndim(eta) == 0 and np.ndim(phi) == 0:
            triples = [(float(xi), float(eta), float(phi))] * n
        else:
            xs, es, ps = (np.broadcast_to(np.asarray(v, float), (n,)) for v in (xi, eta, phi))
            triples = list(zip(xs.tolist(), es.tolist(), ps.tolist()))
        start = self._last if warm else None
        patches, sols = rolling_on_solution(self.normal, triples, self.material, mu=self.mu, tol=self.tol,
                                            initial=start)
        self._last = [(s.px, s.py) for s in sols]
        info = {"newton": sum(s.n_newton for s in sols), "gmres": sum(s.n_gmres for s in sols),
                "converged": all(s.converged for s in sols)}
        return CreepResult(patches=patches, pose=self.normal.pose, normal=self.normal, mu=self.mu, info=info)


def halfspace_creep(wheel: WheelProfile, rail: Profile | RailSurface, pose: WheelRailPose,
                    normal_force: float | None, material: Material, xi: float, eta: float, phi: float, *,
                    vertical_load: float | None = None, cells: int = 64, mu: float | None = None,
                    tol: float = 1e-6) -> CreepResult:
    """Exact steady-rolling creep forces of a wheel on a rail at prescribed creepages and load.

    Parameters
    ----------
    wheel : WheelProfile
    rail : Profile or RailSurface
        Rail section (or surface, sectioned at ``pose.s``).
    pose : WheelRailPose
        Lateral position, roll and yaw of the wheel; its height is solved for the load.
    normal_force : float or None
        Total normal force ``sum N`` [N]; None with ``vertical_load`` (or for the pose as it stands).
    material : Material
        Elastic constants and (unless ``mu`` is given) the friction coefficient.
    xi, eta : float
        Longitudinal and lateral creepage at each patch's reference point [-].
    phi : float
        Spin creepage [1/m].
    vertical_load : float, optional
        Vertical load ``sum N cos(gamma)`` [N] instead of ``normal_force`` (``contact sweep``'s balance).
    cells : int
        Cells across each patch (normal and tangential problems share the grid).
    mu : float, optional
        Friction coefficient; ``math.inf`` gives Kalker's no-slip linear theory.
    tol : float
        Tolerance of the tangential solver (relative to the largest traction bound).

    Returns
    -------
    CreepResult
        ``Fx, Fy, Mz, adhesion_area, normal_force, area`` summed over patches; per patch the traction
        grids ``px, py`` and the adhesion/slip masks (``patches[k]``).
    """
    rc = RollingContact.from_pose(wheel, rail, pose, material, normal_force=normal_force, vertical_load=vertical_load,
                                  cells=cells, mu=mu, tol=tol)
    return rc.creep(xi, eta, phi)
