"""Half-space (Boussinesq) reference solution of the normal contact problem.

The role CONTACT plays in the paper's Figs 16, 19, 20 and 21: given a separation function and a
normal force (or an approach), the exact elastic half-space pressure and contact area, on a
boundary-element grid of piecewise-constant pressures.

* :mod:`.influence`: Love's rectangle influence coefficients (and Cerruti's for the tangential
  problem), applied by zero-padded FFT, spectra cached per grid;
* :mod:`.solver`: Polonsky & Keer's constrained conjugate gradients at a prescribed load
  (or approach), on one or several grids sharing one rigid approach;
* :mod:`.geometry`: the wheel-rail separation of a pose and the tangent-plane grids;
* :mod:`.snapshot`: the solve of a pose (coarse locating solve, one fine grid per group sized
  from it), its patches (:class:`ReferencePatch`) and the wheel position that carries the load.
* :mod:`.resolution`: the lateral refinement of a sharp curvature under a patch (Run 2's gauge
  corner), sized from a neighbouring pose's solution in a sweep; :mod:`.transfer`: fields carried
  between grids (levels of one solve; warm starts from a neighbouring pose).

Boundary conventions: ``h`` is the undeformed separation [m] (positive = open gap), the pressure
is positive compressive [Pa], ``E* = E / (2 (1 - nu^2))`` is the contact modulus of the two
identical bodies (:attr:`contact_models.types.Material.E_star`). Arrays are indexed
``[i_lateral, i_x]`` (rows = lateral coordinate), like
:attr:`contact_models.types.ContactPatch.pressure`.

ContactMechanics (Pastewka's FFT half-space with the same Polonsky-Keer method) is kept as an
independent oracle in the tests, not used here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...types import Material
from .geometry import wheel_rail_separation
from .snapshot import HalfspaceError, PoseSolution, ReferencePatch, halfspace_snapshot, solve_pose
from .solver import Block, solve_normal

__all__ = ["HalfspaceSolution", "ReferencePatch", "PoseSolution", "solve_separation", "solve_pose",
           "halfspace_snapshot", "wheel_rail_separation", "HalfspaceError"]


@dataclass(frozen=True, eq=False)
class HalfspaceSolution:
    """Solution of one half-space normal contact problem on a grid.

    Attributes
    ----------
    pressure : numpy.ndarray
        Normal pressure [Pa], shape of the separation grid (rows lateral, columns x).
    mask : numpy.ndarray
        Contact cells (``pressure > 0``), bool.
    approach : float
        Rigid-body approach [m]: the separation ``h`` is reduced by it before contact.
    normal_force : float
        Total normal force [N].
    area : float
        Contact area [m^2] (cell count times cell area).
    max_pressure : float
        Maximum pressure [Pa].
    n_iterations : int
        Conjugate-gradient iterations.
    converged : bool
        Solver's own convergence flag.
    """

    pressure: np.ndarray
    mask: np.ndarray
    approach: float
    normal_force: float
    area: float
    max_pressure: float
    n_iterations: int
    converged: bool


def solve_separation(h, dx: float, dy: float, normal_force: float | None = None, approach: float | None = None,
                     material: Material = Material(), *, tol: float = 1e-9, maxiter: int = 2000) -> HalfspaceSolution:
    """Half-space normal contact for a separation function on a uniform grid.

    Parameters
    ----------
    h : array_like, shape (ny, nx)
        Undeformed separation [m] between the two bodies (positive = open;
        negative values are rigid overlap). Rows are the lateral coordinate
        (spacing ``dy``), columns the rolling direction x (spacing ``dx``).
    dx, dy : float
        Cell sizes [m].
    normal_force : float, optional
        Prescribed total normal force [N] (> 0).
    approach : float, optional
        Prescribed rigid approach [m] added to the overlap of ``h`` (default 0 when no force is
        given: the separation as it is).
    material : Material
        Both bodies (contact modulus ``E*``).
    tol : float
        Relative pressure change that stops the iterations.
    maxiter : int
        Maximum conjugate-gradient iterations.

    Returns
    -------
    HalfspaceSolution
    """
    h = np.asarray(h, dtype=float)
    if h.ndim != 2 or min(h.shape) < 2 or not np.all(np.isfinite(h)):
        raise ValueError(f"solve_separation: h must be a finite 2-D array (ny, nx), got shape {h.shape}")
    if not (dx > 0 and dy > 0):
        raise ValueError(f"solve_separation: dx and dy must be > 0 m, got {dx!r}, {dy!r}")
    if normal_force is not None and approach is not None:
        raise ValueError("solve_separation: give normal_force or approach, not both")
    if normal_force is not None and not normal_force > 0:
        raise ValueError(f"solve_separation: normal_force must be > 0 N, got {normal_force!r}")
    if normal_force is None:
        approach = float(approach or 0.0)
    sol = solve_normal([Block(h, dx, dy)], material.E_star, load=normal_force, approach=approach, tol=tol,
                       maxiter=maxiter)
    p = sol.pressures[0]
    mask = p > 0
    return HalfspaceSolution(pressure=p, mask=mask, approach=sol.approach, normal_force=sol.forces[0],
                             area=float(np.count_nonzero(mask) * dx * dy), max_pressure=float(p.max()),
                             n_iterations=sol.n_iterations, converged=sol.converged)
