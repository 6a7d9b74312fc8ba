"""Exact steady-state rolling on the elastic half-space (Kalker's exact theory; the problem CONTACT solves).

The tangential problem of two quasi-identical bodies in steady rolling, on the grid and the
contact area of a normal solution: element tractions ``p = (p_x, p_y)`` [Pa], piecewise constant
on ``dx x dy`` rectangles, the displacement difference ``u = A p`` with Cerruti's half-space
influence coefficients (:func:`contact_models.normal.halfspace.influence.tangential_coefficients`,
applied by FFT), and Coulomb's law element by element with the bound ``g = mu p_n``.

Steady rolling (frames of :mod:`contact_models.tangential.fastsim`: rolling along +x, material
flowing from the leading edge at the largest x towards -x). The slip of the body the forces act
on, per unit rolling distance, is

    s = w - du/dx,    w = (xi - phi (y - y_c), eta + phi (x - x_c)),

``w`` the rigid slip of the creepages ``xi, eta`` [-] and the spin ``phi`` [1/m] about the
reference point ``(x_c, y_c)``, and ``du/dx`` taken upwind, with the grid step:
``(u(x + dx) - u(x)) / dx`` (Kalker's discretisation of the steady state: the transient
problem with the time step that rolls one element). The displacement ahead of the contact is
the half-space's own (the tractions there are zero, the displacements not). Then, in every
contact element,

    |p| <= g;    s = 0 where |p| < g (adhesion);    p = -g s/|s| where s != 0 (slip).

At small creepage this reproduces Kalker's linear theory (``Fx = -G a b C11 xi``), at large
creepage full sliding ``|F| = mu N``, and for a long strip Carter's solution.

Solver: the complementarity conditions as the fixed point ``p = P_g(p - rho s(p))`` (``P_g`` the
projection onto the friction disks, ``rho`` a positive scaling per element), solved by a
semismooth Newton method with a backtracking line search; each Newton step is a GMRES solve
with the influence operator applied by FFT and preconditioned by the same Jacobian with the
influence reduced to its self and upstream terms (a FASTSIM-like march from the leading edge,
compiled). Not FASTSIM, strips or flexibilities: those are what this measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..normal.halfspace.influence import rectangle_integrals, tangential_operator
from ..types import Material

__all__ = ["RollingSolution", "solve_steady_rolling", "rigid_slip"]


@dataclass(frozen=True, eq=False)
class RollingSolution:
    """Tangential tractions of steady rolling on a grid, and what follows from them.

    Attributes
    ----------
    px, py : numpy.ndarray
        Tangential tractions on the body [Pa], (ny, nx); zero outside the contact area.
    sx, sy : numpy.ndarray
        Slip per unit rolling distance [-] (zero in adhesion and outside the contact).
    slip : numpy.ndarray
        Slip elements (traction on the bound), bool (ny, nx).
    adhesion : numpy.ndarray
        Adhesion elements (contact minus slip), bool.
    Fx, Fy : float
        Tangential forces on the body [N] (Kalker's convention: opposing the creepage).
    Mz : float
        Spin moment ``sum (x - x_c) p_y - (y - y_c) p_x`` dA about the reference point [N m].
    adhesion_area, slip_area : float
        [m^2].
    normal_force : float
        ``sum p_n dA`` of the normal solution [N].
    mu : float
        Friction coefficient used [-].
    n_newton, n_gmres, n_apply : int
        Newton steps, GMRES iterations and influence-operator applications.
    residual : float
        Final ``max |p - P_g(p - rho s)|`` relative to the largest bound [-].
    converged : bool
    """

    px: np.ndarray
    py: np.ndarray
    sx: np.ndarray
    sy: np.ndarray
    slip: np.ndarray
    adhesion: np.ndarray
    Fx: float
    Fy: float
    Mz: float
    adhesion_area: float
    slip_area: float
    normal_force: float
    mu: float
    n_newton: int
    n_gmres: int
    n_apply: int
    residual: float
    converged: bool


def rigid_slip(x, y, xi: float, eta: float, phi: float, x_c: float = 0.0, y_c: float = 0.0):
    """Rigid slip ``(w_x, w_y)`` [-] on a grid of cell centres ``x`` (nx,), ``y`` (ny,) [m]."""
    X = np.asarray(x, float)[None, :] - x_c
    Y = np.asarray(y, float)[:, None] - y_c
    wx = np.broadcast_to(xi - phi * Y, (Y.shape[0], X.shape[1]))
    wy = np.broadcast_to(eta + phi * X, (Y.shape[0], X.shape[1]))
    return np.array(wx, float), np.array(wy, float)


@numba.njit(cache=True)
def _march(rx, ry, mask, up, inside, Qxx, Qxy, Qyy, rho, bx, by, vx, vy):  # pragma: no cover - compiled
    """Solve the local (self + upstream) Jacobian by a march from the leading edge, row by row."""
    ny, nx = mask.shape
    for i in range(ny):
        for j in range(nx - 1, -1, -1):
            if not mask[i, j]:
                vx[i, j] = 0.0
                vy[i, j] = 0.0
                continue
            ux = 0.0
            uy = 0.0
            if up[i, j]:
                ux = vx[i, j + 1]
                uy = vy[i, j + 1]
            r = rho[i, j]
            if inside[i, j]:
                # -rho b (v_U - v_I) = r_I
                vx[i, j] = rx[i, j] / (r * bx) + ux
                vy[i, j] = ry[i, j] / (r * by) + uy
            else:
                # (I - Q (I - rho B)) v_I - Q rho B v_U = r_I,  B = diag(bx, by)
                qxx, qxy, qyy = Qxx[i, j], Qxy[i, j], Qyy[i, j]
                m11 = 1.0 - qxx * (1.0 - r * bx)
                m12 = -qxy * (1.0 - r * by)
                m21 = -qxy * (1.0 - r * bx)
                m22 = 1.0 - qyy * (1.0 - r * by)
                fx = rx[i, j] + r * (qxx * bx * ux + qxy * by * uy)
                fy = ry[i, j] + r * (qxy * bx * ux + qyy * by * uy)
                det = m11 * m22 - m12 * m21
                vx[i, j] = (m22 * fx - m12 * fy) / det
                vy[i, j] = (m11 * fy - m21 * fx) / det


@numba.njit(cache=True)
def _jacobian(v, ux, uy, idx, inside, rho, Qxx, Qxy, Qyy, dx):  # pragma: no cover - compiled
    """The Newton Jacobian applied to ``v`` (contact elements ``idx``, x then y), given ``(ux, uy) = A v`` on the
    grid: ``-rho D u`` in adhesion, ``v - Q (v + rho D u)`` in slip, ``D u`` the upwind difference (the
    operations of :meth:`_Problem.Bv` and the expressions they replace, element by element: the same numbers)."""
    n = idx.size
    nx = ux.shape[1]
    out = np.empty(2 * n)
    for e in range(n):
        i, j = divmod(idx[e], nx)
        bx = 0.0
        by = 0.0
        if j < nx - 1:
            bx = (ux[i, j + 1] - ux[i, j]) / dx
            by = (uy[i, j + 1] - uy[i, j]) / dx
        r = rho[i, j]
        if inside[i, j]:
            out[e] = -r * bx
            out[n + e] = -r * by
        else:
            vx = v[e]
            vy = v[n + e]
            yx = vx + r * bx
            yy = vy + r * by
            out[e] = vx - (Qxx[i, j] * yx + Qxy[i, j] * yy)
            out[n + e] = vy - (Qxy[i, j] * yx + Qyy[i, j] * yy)
    return out


def _norm(v) -> float:
    return math.sqrt(float((v * v).sum()))


def _gmres(A, Minv, b, rtol: float, restart: int = 60, max_restarts: int = 8):
    """Right-preconditioned restarted GMRES (modified Gram-Schmidt, Givens rotations): ``x, iterations``.

    Solves ``A x = b`` to ``|b - A x| <= rtol |b|``; ``Minv`` approximates ``A^-1``. Inner products
    are element-wise sums, not BLAS calls: a multi-threaded BLAS on a busy machine made them the
    bottleneck (tens of ms per dot product).
    """
    n = b.size
    x = np.zeros(n)
    bn = _norm(b)
    if bn == 0:
        return x, 0
    its = 0
    r = b.copy()
    beta = bn
    for _ in range(max_restarts):
        V = np.empty((restart + 1, n))
        Z = np.empty((restart, n))
        H = np.zeros((restart + 1, restart))
        cs, sn = np.zeros(restart), np.zeros(restart)
        e = np.zeros(restart + 1)
        e[0] = beta
        V[0] = r / beta
        k_done = 0
        for k in range(restart):
            Z[k] = Minv(V[k])
            w = A(Z[k])
            for i in range(k + 1):
                H[i, k] = float((w * V[i]).sum())
                w -= H[i, k] * V[i]
            H[k + 1, k] = _norm(w)
            if H[k + 1, k] > 0:
                V[k + 1] = w / H[k + 1, k]
            for i in range(k):
                t = cs[i] * H[i, k] + sn[i] * H[i + 1, k]
                H[i + 1, k] = -sn[i] * H[i, k] + cs[i] * H[i + 1, k]
                H[i, k] = t
            den = math.hypot(H[k, k], H[k + 1, k])
            cs[k], sn[k] = (H[k, k] / den, H[k + 1, k] / den) if den > 0 else (1.0, 0.0)
            H[k, k] = cs[k] * H[k, k] + sn[k] * H[k + 1, k]
            H[k + 1, k] = 0.0
            e[k + 1] = -sn[k] * e[k]
            e[k] = cs[k] * e[k]
            its += 1
            k_done = k + 1
            if abs(e[k + 1]) <= rtol * bn or H[k, k] == 0:
                break
        yk = np.linalg.solve(np.triu(H[:k_done, :k_done]), e[:k_done]) if k_done else np.zeros(0)
        x += (Z[:k_done] * yk[:, None]).sum(axis=0)
        if abs(e[k_done]) <= rtol * bn:
            break
        r = b - A(x)
        beta = _norm(r)
        if beta <= rtol * bn:
            break
    return x, its


class _Problem:
    """The discrete steady-rolling problem on one grid (operators over the contact elements)."""

    def __init__(self, mask, bound, dx, dy, G, nu):
        ny, nx = mask.shape
        self.mask = mask
        self.g = np.where(mask, bound, 0.0)
        self.dx = dx
        self.op = tangential_operator(nx, ny, dx, dy, G, nu)
        f = 1.0 / (math.pi * G)
        I0 = rectangle_integrals(0.0, 0.0, dx, dy)
        I1 = rectangle_integrals(dx, 0.0, dx, dy)
        cxx = lambda I: f * ((1 - nu) * float(I[0]) + nu * float(I[1]))   # noqa: E731
        cyy = lambda I: f * ((1 - nu) * float(I[0]) + nu * float(I[2]))   # noqa: E731
        # self and upstream terms of D A: (B v)_I ~ b (v_U - v_I), b = (C(0) - C(dx)) / dx > 0
        self.bx = (cxx(I0) - cxx(I1)) / dx
        self.by = (cyy(I0) - cyy(I1)) / dx
        self.rho = np.full(mask.shape, 2.0 / (self.bx + self.by))
        self.up = np.zeros_like(mask)
        self.up[:, :-1] = mask[:, 1:] & mask[:, :-1]

    def Bv(self, vx, vy):
        """``D A v`` on the grid (zero outside the contact)."""
        ux, uy = self.op.apply_pair(vx, vy)
        dx = self.dx
        bx = np.zeros_like(ux)
        by = np.zeros_like(uy)
        bx[:, :-1] = (ux[:, 1:] - ux[:, :-1]) / dx
        by[:, :-1] = (uy[:, 1:] - uy[:, :-1]) / dx
        m = self.mask
        return np.where(m, bx, 0.0), np.where(m, by, 0.0)


def solve_steady_rolling(mask, pn, dx: float, dy: float, wx, wy, material: Material, *, mu: float | None = None,
                         x=None, y=None, x_c: float = 0.0, y_c: float = 0.0, tol: float = 1e-6,
                         max_newton: int = 60, initial=None) -> RollingSolution:
    """Exact steady-state rolling tractions on a contact grid (module docstring).

    Parameters
    ----------
    mask : numpy.ndarray of bool, (ny, nx)
        Contact elements (rows lateral y, columns x, x increasing towards the leading edge).
    pn : numpy.ndarray, (ny, nx)
        Normal pressure [Pa] (the bound is ``mu pn``).
    dx, dy : float
        Cell sizes [m].
    wx, wy : numpy.ndarray, (ny, nx)
        Rigid slip [-] per element (:func:`rigid_slip`).
    material : Material
        ``G``, ``nu`` and (unless ``mu`` is given) ``mu``.
    mu : float, optional
        Friction coefficient [-] (default ``material.mu``; ``math.inf`` for Kalker's no-slip
        linear theory).
    x, y : numpy.ndarray, optional
        Cell centres [m] (nx,), (ny,) for the spin moment; default centred on the grid.
    x_c, y_c : float
        Reference point of the spin moment [m].
    tol : float
        Stop when ``max |p - P_g(p - rho s)|`` falls below ``tol`` times the largest bound (or,
        without a bound, ``tol`` times the largest traction change of the linear solve).
    max_newton : int
    initial : tuple of numpy.ndarray, optional
        Starting tractions ``(px, py)`` [Pa] (e.g. a neighbouring creepage's solution).

    Returns
    -------
    RollingSolution
    """
    mask = np.asarray(mask, bool)
    pn = np.asarray(pn, float)
    ny, nx = mask.shape
    if pn.shape != mask.shape or np.shape(wx) != mask.shape or np.shape(wy) != mask.shape:
        raise ValueError(f"solve_steady_rolling: mask, pn, wx, wy must share one shape, got {mask.shape}, "
                         f"{pn.shape}, {np.shape(wx)}, {np.shape(wy)}")
    if mask.any() and mask[:, -1].any():
        # the upwind difference needs one element ahead of the leading edge: pad the grid
        pad = lambda a: np.pad(a, ((0, 0), (0, 1)))   # noqa: E731
        xs = None if x is None else np.append(x, x[-1] + dx)
        sol = solve_steady_rolling(pad(mask), pad(pn), dx, dy, pad(wx), pad(wy), material, mu=mu, x=xs, y=y,
                                   x_c=x_c, y_c=y_c, tol=tol, max_newton=max_newton,
                                   initial=None if initial is None else tuple(pad(a) for a in initial))
        cut = {k: getattr(sol, k)[:, :-1] for k in ("px", "py", "sx", "sy", "slip", "adhesion")}
        return RollingSolution(**{**sol.__dict__, **cut})
    mu = material.mu if mu is None else float(mu)
    bound = mu * np.maximum(pn, 0.0) if math.isfinite(mu) else np.full(mask.shape, np.inf)
    mask = mask & (pn > 0)
    prob = _Problem(mask, bound, dx, dy, material.G, material.nu)
    g = prob.g
    wx = np.where(mask, wx, 0.0)
    wy = np.where(mask, wy, 0.0)
    n_el = int(np.count_nonzero(mask))
    rho = prob.rho
    apply0 = prob.op.n_apply

    def slip_of(px, py):
        bx, by = prob.Bv(px, py)
        return wx - bx, wy - by

    def residual(px, py):
        sx, sy = slip_of(px, py)
        zx, zy = px - rho * sx, py - rho * sy
        zn = np.hypot(zx, zy)
        out = mask & (zn > g)
        f = np.where(out, g / np.where(out, zn, 1.0), 1.0)
        Fx = np.where(mask, px - f * zx, 0.0)
        Fy = np.where(mask, py - f * zy, 0.0)
        return Fx, Fy, (sx, sy, zx, zy, zn, out)

    idx = np.flatnonzero(mask.ravel())

    def to_vec(ax, ay):
        return np.concatenate([ax.ravel()[idx], ay.ravel()[idx]])

    def to_grid(v):
        ax = np.zeros(ny * nx)
        ay = np.zeros(ny * nx)
        ax[idx] = v[:n_el]
        ay[idx] = v[n_el:]
        return ax.reshape(ny, nx), ay.reshape(ny, nx)

    if initial is not None:
        px, py = (np.where(mask, np.asarray(a, float), 0.0) for a in initial)
    else:
        px, py = np.zeros((ny, nx)), np.zeros((ny, nx))
    finite_g = np.isfinite(g) & mask
    scale = float(np.max(g[finite_g])) if finite_g.any() else None

    Fx, Fy, state = residual(px, py)
    res = float(np.max(np.hypot(Fx, Fy))) if n_el else 0.0
    n_newton = n_gmres = 0
    converged = n_el == 0
    ref = scale
    for n_newton in range(1, max_newton + 1):
        if converged:
            break
        sx, sy, zx, zy, zn, out = state
        zs = np.where(out, zn, 1.0)
        ex, ey = zx / zs, zy / zs
        q = np.where(out, g / zs, 0.0)
        Qxx, Qxy, Qyy = q * (1 - ex * ex), -q * ex * ey, q * (1 - ey * ey)
        inside = mask & ~out

        def J(v):
            ux, uy = prob.op.apply_pair(*to_grid(v))
            return _jacobian(v, ux, uy, idx, inside, rho, Qxx, Qxy, Qyy, prob.dx)

        vxg, vyg = np.zeros((ny, nx)), np.zeros((ny, nx))

        def Minv(r):
            rx, ry = to_grid(r)
            _march(rx, ry, mask, prob.up, inside, Qxx, Qxy, Qyy, rho, prob.bx, prob.by, vxg, vyg)
            return to_vec(vxg, vyg)

        rhs = -to_vec(Fx, Fy)
        eta_k = min(0.1, max(res / (ref or res or 1.0), 1e-3))
        if ref is not None and res > 0:
            # no need to reduce the residual far below the stopping tolerance (small creepages)
            eta_k = max(eta_k, min(0.5, 0.3 * tol * ref / res))
        d, its = _gmres(J, Minv, rhs, eta_k, restart=60, max_restarts=8)
        n_gmres += its
        dxg, dyg = to_grid(d)
        if ref is None:      # no bound (linear theory): the first step's size sets the scale
            ref = float(np.max(np.hypot(dxg, dyg))) or 1.0
        t = 1.0
        phi0 = float(np.sum(Fx * Fx + Fy * Fy))
        for _ in range(10):
            nx_, ny_ = px + t * dxg, py + t * dyg
            Fx2, Fy2, state2 = residual(nx_, ny_)
            res2 = float(np.max(np.hypot(Fx2, Fy2)))
            if float(np.sum(Fx2 * Fx2 + Fy2 * Fy2)) <= (1 - 1e-4 * t) * phi0 or res2 <= tol * ref:
                break
            t *= 0.5
        px, py, Fx, Fy, state, res = nx_, ny_, Fx2, Fy2, state2, res2
        if res <= tol * ref:
            converged = True
            break

    sx, sy, zx, zy, zn, out = state
    slip = out & mask
    cell = dx * dy
    if x is None:
        x = (np.arange(nx) - (nx - 1) / 2) * dx
    if y is None:
        y = (np.arange(ny) - (ny - 1) / 2) * dy
    X = np.asarray(x, float)[None, :] - x_c
    Y = np.asarray(y, float)[:, None] - y_c
    Fxs, Fys = float(px.sum() * cell), float(py.sum() * cell)
    Mz = float(np.sum(X * py - Y * px) * cell)
    return RollingSolution(
        px=px, py=py, sx=np.where(slip, sx, 0.0), sy=np.where(slip, sy, 0.0), slip=slip, adhesion=mask & ~slip,
        Fx=Fxs, Fy=Fys, Mz=Mz, adhesion_area=float(np.count_nonzero(mask & ~slip) * cell),
        slip_area=float(np.count_nonzero(slip) * cell), normal_force=float(np.sum(np.where(mask, pn, 0.0)) * cell),
        mu=mu, n_newton=n_newton, n_gmres=n_gmres, n_apply=prob.op.n_apply - apply0,
        residual=res / (ref or 1.0), converged=bool(converged))
