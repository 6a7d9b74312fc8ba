"""Normal contact on the elastic half-space: Polonsky & Keer's constrained conjugate gradients.

The discrete problem (Kalker's variational form) on one or several grids ("blocks") that share
one rigid approach ``alpha``: element pressures ``p >= 0`` [Pa] with the deformed gap

    g = h + K p - alpha c >= 0,      g = 0 where p > 0,

``h`` the undeformed separation [m], ``K`` the Boussinesq influence operator of the block
(:mod:`.influence`), ``c`` the block's rigid-mode weight (1 for a single grid; ``cos(gamma)`` for a
group solved in a tangent plane tilted by ``gamma`` under a common vertical approach). Either the
approach ``alpha`` is prescribed, or a load ``sum_blocks l A sum(p) = W`` (``l`` the block's load
weight, ``A`` its cell area): ``l = 1`` prescribes the total normal force, ``l = c = cos(gamma)``
its vertical component.

The iteration is Polonsky & Keer's (Wear 231, 1999, 206-219): conjugate gradients on the
current contact set, the rigid approach eliminated by projecting the gap (and the search
direction's response) onto the load constraint, negative pressures cut to zero, elements that
penetrate reactivated (and the conjugacy reset), then the pressures scaled to the load. It
solves at the prescribed load directly: no outer iteration over the approach. With a
prescribed approach the projection and the scaling are left out (their displacement-controlled
variant). With several blocks the inner products are sums over all of them, weighted by the
cell area (the energy norm of forces), so blocks of different cell sizes are consistent.

Cost: one application of ``K`` (zero-padded FFT) per iteration for the search direction. The
displacements of the new pressures follow from the step's (``K (p - tau t) = K p - tau K t``) plus,
for the few elements cut to zero or reactivated, their coefficients added directly
(:meth:`~.influence.InfluenceOperator.add_elements`; ``K`` applied afresh when more than
:data:`SPARSE_UPDATE` of them changed). The element-wise work of an iteration runs in the compiled
passes of :mod:`.cg_passes`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import cg_passes as cg
from .influence import InfluenceOperator, normal_operator

__all__ = ["Block", "NormalSolution", "solve_normal"]

#: Most elements cut to zero or reactivated in one CG step whose displacements are added directly
#: (:meth:`~.influence.InfluenceOperator.add_elements`) instead of applying the operator afresh.
SPARSE_UPDATE = 64


@dataclass(eq=False)
class Block:
    """One grid of the normal problem.

    Attributes
    ----------
    h : numpy.ndarray
        Undeformed separation [m] (ny, nx): rows lateral (spacing ``dy``), columns x (``dx``).
    dx, dy : float
        Cell sizes [m].
    weight : float
        Rigid-mode weight ``c``: normal approach of this block per unit common approach [-].
    load_weight : float
        Weight ``l`` of this block's force in the load constraint [-].
    """

    h: np.ndarray
    dx: float
    dy: float
    weight: float = 1.0
    load_weight: float = 1.0
    op: InfluenceOperator | None = field(default=None, repr=False)

    @property
    def cell(self) -> float:
        return self.dx * self.dy


@dataclass(frozen=True, eq=False)
class NormalSolution:
    """Pressures per block, the rigid approach and the iteration record.

    Attributes
    ----------
    pressures : list of numpy.ndarray
        Pressure [Pa] per block (>= 0).
    approach : float
        Common rigid approach ``alpha`` [m].
    forces : list of float
        Normal force per block [N].
    n_iterations : int
    converged : bool
    gap_error : float
        Largest ``|g|`` over the contact elements and largest penetration ``-g`` outside [m].
    """

    pressures: list
    approach: float
    forces: list
    n_iterations: int
    converged: bool
    gap_error: float


def _approach_estimate(blocks, E_star: float, load: float) -> float:
    """Approach [m] at which a sphere-like estimate ``N ~ 0.75 E* d sqrt(overlap area)`` carries the load.

    ``0.75 = (4/3)/sqrt(pi)`` is exact for Hertz's sphere (overlap area ``pi R d``). Only the
    starting overlap of the iteration depends on it.
    """
    lo = min(float(bl.h.min()) / bl.weight for bl in blocks)
    hi_span = max(float(np.ptp(bl.h)) for bl in blocks) + abs(lo) + 1e-12

    def est(a):
        tot = 0.0
        for bl in blocks:
            d = a * bl.weight - bl.h
            m = d > 0
            if m.any():
                tot += 0.75 * E_star * float(d.max()) * math.sqrt(np.count_nonzero(m) * bl.cell) * bl.load_weight
        return tot

    a_lo, a_hi = lo, lo + hi_span
    for _ in range(60):
        mid = 0.5 * (a_lo + a_hi)
        if est(mid) < load:
            a_lo = mid
        else:
            a_hi = mid
        if a_hi - a_lo < 1e-4 * (a_hi - lo):
            break
    return a_hi


def solve_normal(blocks, E_star: float, *, load: float | None = None, approach: float | None = None,
                 initial=None, approach_guess: float | None = None, tol: float = 1e-9,
                 maxiter: int = 2000) -> NormalSolution:
    """Solve the normal contact problem on ``blocks`` at a prescribed load or approach.

    Parameters
    ----------
    blocks : sequence of Block
    E_star : float
        Contact modulus of the two bodies [Pa].
    load : float, optional
        ``W`` of the load constraint [N] (> 0).
    approach : float, optional
        Prescribed rigid approach ``alpha`` [m] (exactly one of ``load`` and ``approach``).
    initial : sequence of numpy.ndarray, optional
        Starting pressures per block [Pa] (a neighbouring solution); otherwise a Hertz-like
        ``sqrt`` of the rigid overlap at ``approach_guess`` (or at ``approach``).
    approach_guess : float, optional
        Approach [m] of the starting overlap (load control); default: the overlap of the
        deepest 30 % of the lowest block's separation range.
    tol : float
        Stop when the relative change of the pressures, ``sum A |dp| / sum A p``, is below it.
    maxiter : int

    Returns
    -------
    NormalSolution
    """
    if (load is None) == (approach is None):
        raise ValueError("solve_normal: give load or approach, not both and not neither")
    if load is not None and not load > 0:
        raise ValueError(f"solve_normal: load must be > 0 N, got {load!r}")
    blocks = list(blocks)
    for bl in blocks:
        if bl.op is None:
            ny, nx = bl.h.shape
            bl.op = normal_operator(nx, ny, bl.dx, bl.dy, E_star)
    c = [bl.weight for bl in blocks]
    lw = [bl.load_weight for bl in blocks]
    hs = [bl.h for bl in blocks]

    # -- start
    p = None
    if initial is not None:
        p = [np.maximum(np.asarray(q, float), 0.0).copy() for q in initial]
        if not any(q.any() for q in p):
            p = None
    scale_start = p is None
    if p is None:
        a0 = approach if approach is not None else approach_guess
        if a0 is None:
            a0 = _approach_estimate(blocks, E_star, load)
        p = [np.sqrt(np.maximum(a0 * ci - h, 0.0)) for h, ci in zip(hs, c)]
        if not any(q.any() for q in p):           # nothing overlaps at a0: start at the deepest elements
            k = int(np.argmin([float(h.min()) / ci for h, ci in zip(hs, c)]))
            p[k][np.unravel_index(np.argmin(hs[k]), hs[k].shape)] = 1.0
    if load is not None:
        P = sum(bl.cell * l * float(q.sum()) for bl, l, q in zip(blocks, lw, p))
        p = [q * (load / P) for q in p]
    else:
        k_self = [bl.op.diag[0] for bl in blocks]
        s = max(float(np.max(approach * ci - h)) / ks for h, ci, ks in zip(hs, c, k_self))
        if not s > 0:                             # no overlap anywhere: no contact
            z = [np.zeros_like(h) for h in hs]
            return NormalSolution(z, float(approach), [0.0] * len(blocks), 0, True, 0.0)
        if scale_start:
            # scale the overlap shape to the stiffness: a fraction of the pressure closing the deepest element
            pm = max(float(q.max()) for q in p)
            p = [q * (0.3 * s / pm) for q in p]

    # the iteration's element-wise work runs in the compiled passes of .cg_passes, one block at a time; the
    # sums over the blocks (weighted by the cell area: the energy norm of forces) and K t are taken here
    hs = [np.ascontiguousarray(h, float) for h in hs]
    p = [np.ascontiguousarray(q, float) for q in p]
    cells = [bl.cell for bl in blocks]
    g = [np.empty_like(h) for h in hs]
    t = [np.zeros_like(h) for h in hs]
    moved = [(np.empty(SPARSE_UPDATE, np.int64), np.empty(SPARSE_UPDATE, np.int64), np.empty(SPARSE_UPDATE))
             for _ in blocks]
    no_u = np.empty((0, 0))
    G_old = 1.0
    delta = 0.0
    alpha = float(approach) if approach is not None else 0.0
    converged = False
    it = 0
    u = None
    for it in range(1, maxiter + 1):
        if u is None:
            u = [bl.op.apply(q) for bl, q in zip(blocks, p)]
        sums = [cg.gap(h, ui, q, gi) for h, ui, q, gi in zip(hs, u, p, g)]
        if not any(n for _, n in sums):
            break
        if load is not None:
            num = sum(A * l * sg for A, l, (sg, _) in zip(cells, lw, sums))
            den = sum(A * l * ci * n for A, l, ci, (_, n) in zip(cells, lw, c, sums))
            alpha = num / den
        G = sum(A * cg.shift_gap(gi, q, alpha * ci) for A, gi, q, ci in zip(cells, g, p, c))
        beta = delta * G / G_old if G_old > 0 else 0.0
        for gi, q, ti in zip(g, p, t):
            cg.direction(gi, q, ti, beta)
        G_old = G
        r = [bl.op.apply(ti) for bl, ti in zip(blocks, t)]
        rbar = 0.0
        if load is not None:
            rbar = sum(A * l * cg.masked_sum(ri, q) for A, l, ri, q in zip(cells, lw, r, p)) / den
        # r is K t projected in place (the step's displacements are u - tau r + the rigid part removed by alpha,
        # which the next iteration's gap takes out again)
        rt = gt = 0.0
        for A, ri, ti, gi, ci in zip(cells, r, t, g, c):
            a_, b_ = cg.project(ri, ti, gi, rbar * ci)
            rt += A * a_
            gt += A * b_
        if not rt > 0:
            converged = G == 0
            break
        tau = gt / rt
        p_old = p
        p = [np.empty_like(q) for q in p_old]
        # K p of the new pressures: K (p - tau t) = u - tau K t, plus K of the few elements cut to zero or
        # reactivated, added directly; applied afresh (next iteration) when they are many
        steps = [cg.step(qo, ti, gi, ui, ri, tau, q, *mv)
                 for qo, ti, gi, ui, ri, q, mv in zip(p_old, t, g, u, r, p, moved)]
        delta = 0.0 if any(react for _, react, _ in steps) else 1.0   # reactivated elements: conjugacy reset
        if sum(n for n, _, _ in steps) > SPARSE_UPDATE:
            u = None
        else:
            for bl, ui, (n, _, _), (rows, cols, vals) in zip(blocks, u, steps, moved):
                if n:
                    bl.op.add_elements(ui, rows[:n], cols[:n], vals[:n])
        sums = [sq for _, _, sq in steps]
        f = 1.0
        if load is not None:
            f = load / sum(A * l * sq for A, l, sq in zip(cells, lw, sums))
            sums = [sq * f for sq in sums]
        change = sum(A * cg.scale_change(q, no_u if u is None else ui, qo, f)
                     for A, q, ui, qo in zip(cells, p, u or [None] * len(p), p_old))
        tot = sum(A * sq for A, sq in zip(cells, sums))
        if tot > 0 and change <= tol * tot:
            converged = True
            break
        if tot == 0:
            break

    # final gap (and approach) for the solution returned
    u = [bl.op.apply(q) for bl, q in zip(blocks, p)]
    g0 = [h + ui for h, ui in zip(hs, u)]
    Ic = [q > 0 for q in p]
    if load is not None and any(m.any() for m in Ic):
        num = sum(bl.cell * l * float(gi[m].sum()) for bl, l, gi, m in zip(blocks, lw, g0, Ic))
        den = sum(bl.cell * l * ci * float(np.count_nonzero(m)) for bl, l, ci, m in zip(blocks, lw, c, Ic))
        alpha = num / den
    err = 0.0
    for gi, ci, m in zip(g0, c, Ic):
        gg = gi - alpha * ci
        if m.any():
            err = max(err, float(np.abs(gg[m]).max()))
        if (~m).any():
            err = max(err, float(max(-gg[~m].min(), 0.0)))
    forces = [bl.cell * float(q.sum()) for bl, q in zip(blocks, p)]
    return NormalSolution(p, float(alpha), forces, it, converged, err)
