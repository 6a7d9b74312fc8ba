"""Influence coefficients of the elastic half-space on a uniform grid, applied by zero-padded FFT.

Piecewise-constant surface tractions on rectangular elements ``dx x dy`` (Love 1929 for the
pressure; Cerruti's point-load solution integrated over the rectangle for the shear). Two bodies
of the same elastic material (quasi-identical: the normal and tangential problems decouple), so
every coefficient is the *difference* of the two bodies' surface displacements, twice the single
body's in-plane and normal terms, and the tangential-normal coupling terms cancel:

* normal, from a pressure ``p_z``:  ``u_z = (1 / (pi E*)) int p_z / r dA``  with ``E* = G / (1 - nu)``
  (Boussinesq; Johnson 1985, eq. 3.25 integrated over a rectangle);
* tangential, from tractions ``(p_x, p_y)`` (Cerruti; Johnson 1985, eq. 2.19 at the surface):

      u_x = (1/(pi G)) int [ ((1 - nu)/r + nu x^2/r^3) p_x + nu x y / r^3 p_y ] dA
      u_y = (1/(pi G)) int [ nu x y / r^3 p_x + ((1 - nu)/r + nu y^2/r^3) p_y ] dA

The rectangle integrals have closed antiderivatives (``d^2F/dx dy = f``):

    f = x^2/r^3:  F = y asinh(x/|y|)        f = y^2/r^3:  F = x asinh(y/|x|)
    f = 1/r = (x^2 + y^2)/r^3 (the sum)     f = x y / r^3:  F = -r

each evaluated at the four corners of the element relative to the field point.

Linear (not circular) convolution: the kernel is tabulated at every offset ``-(n-1)..(n-1)`` and
both it and the tractions are zero-padded to an FFT-friendly size ``>= 2n - 1`` (Hockney's method),
so a grid of any size is exact, with no periodic images. Spectra are cached per grid (sizes, cell
sizes, material), so a solver that calls the same grid again (iterations, the tangential problem on
the normal problem's grid, neighbouring sweeps with the same grid) reuses them.

Arrays are indexed ``[i_y, i_x]`` (rows lateral, columns rolling direction x).
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np
import scipy.fft as sfft

__all__ = ["rectangle_integrals", "normal_coefficients", "tangential_coefficients", "InfluenceOperator",
           "normal_operator", "tangential_operator"]


def _xx(x, y):
    """Antiderivative of x^2 / r^3 (in x and y): y asinh(x / |y|), 0 at y = 0."""
    ay = np.abs(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = y * np.arcsinh(x / ay)
    return np.where(ay > 0, v, 0.0)


def rectangle_integrals(X, Y, dx: float, dy: float):
    """Integrals of ``1/r``, ``x^2/r^3``, ``y^2/r^3`` and ``x y/r^3`` over a ``dx x dy`` rectangle.

    Parameters
    ----------
    X, Y : array_like
        Field point relative to the rectangle centre [m] (broadcast).
    dx, dy : float
        Rectangle sides [m].

    Returns
    -------
    tuple of numpy.ndarray
        ``(I1, Ixx, Iyy, Ixy)`` [m], with ``x = X - xi`` and ``y = Y - eta`` the field point
        minus the source point; ``I1 = Ixx + Iyy``.
    """
    X, Y = np.broadcast_arrays(np.asarray(X, float), np.asarray(Y, float))
    Ixx = np.zeros(X.shape)
    Iyy = np.zeros(X.shape)
    Ixy = np.zeros(X.shape)
    for sx, cx in ((1.0, 0.5 * dx), (-1.0, -0.5 * dx)):
        for sy, cy in ((1.0, 0.5 * dy), (-1.0, -0.5 * dy)):
            # source corner (cx, cy): x = X - cx, y = Y - cy; the upper source limits carry
            # the minus sign of (F(X - x1) - F(X - x2)) in both directions
            x, y = X - cx, Y - cy
            w = sx * sy
            Ixx += w * _xx(x, y)
            Iyy += w * _xx(y, x)
            Ixy -= w * np.hypot(x, y)
    return Ixx + Iyy, Ixx, Iyy, Ixy


def _offsets(nx: int, ny: int, dx: float, dy: float):
    kx = np.arange(-(nx - 1), nx)
    ky = np.arange(-(ny - 1), ny)
    return (kx * dx)[None, :], (ky * dy)[:, None], kx, ky


def normal_coefficients(nx: int, ny: int, dx: float, dy: float, E_star: float) -> np.ndarray:
    """Normal displacement [m/Pa] at offsets ``(ky dy, kx dx)``, shape ``(2ny-1, 2nx-1)``, centre at ``[ny-1, nx-1]``."""
    X, Y, _, _ = _offsets(nx, ny, dx, dy)
    I1 = rectangle_integrals(X, Y, dx, dy)[0]
    return I1 / (math.pi * E_star)


def tangential_coefficients(nx: int, ny: int, dx: float, dy: float, G: float, nu: float):
    """Tangential coefficients ``(Cxx, Cxy, Cyy)`` [m/Pa] at the offsets of :func:`normal_coefficients`."""
    X, Y, _, _ = _offsets(nx, ny, dx, dy)
    I1, Ixx, Iyy, Ixy = rectangle_integrals(X, Y, dx, dy)
    f = 1.0 / (math.pi * G)
    return f * ((1 - nu) * I1 + nu * Ixx), f * nu * Ixy, f * ((1 - nu) * I1 + nu * Iyy)


class InfluenceOperator:
    """Convolution of element tractions with tabulated influence coefficients (zero-padded FFT).

    Parameters
    ----------
    kernels : sequence of numpy.ndarray
        One ``(2ny-1, 2nx-1)`` array per coupling, centre at ``[ny-1, nx-1]``.
    shape : tuple
        Grid ``(ny, nx)``.

    ``apply(v)`` returns ``K v`` on the grid for a single kernel; :meth:`apply_pair` the
    2 x 2 tangential system with the symmetric coupling ``(Kxx, Kxy, Kyy)``.
    """

    def __init__(self, kernels, shape):
        ny, nx = shape
        self.shape = (ny, nx)
        self.fft_shape = (sfft.next_fast_len(2 * ny - 1, real=True), sfft.next_fast_len(2 * nx - 1, real=True))
        # the real transform along the rows (lateral), the complex one along x on half the rows: the refined
        # grids of a sharp corner are long laterally (Run 2: 370 x 68 cells), 14 % faster than the other way
        self.diag = tuple(float(k[ny - 1, nx - 1]) for k in kernels)
        #: the tabulated coefficients (for :meth:`add_elements`)
        self.kernels = tuple(np.ascontiguousarray(k, float) for k in kernels)
        self.spectra = tuple(self._spectrum(k) for k in kernels)
        #: number of applications (FFT pairs), for cost bookkeeping
        self.n_apply = 0

    def _spectrum(self, k):
        ny, nx = self.shape
        My, Mx = self.fft_shape
        pad = np.zeros((My, Mx))
        # offset (ky, kx) at index (ky mod My, kx mod Mx): circular placement of the linear kernel
        pad[:ny, :nx] = k[ny - 1:, nx - 1:]
        pad[:ny, Mx - nx + 1:] = k[ny - 1:, :nx - 1]
        pad[My - ny + 1:, :nx] = k[:ny - 1, nx - 1:]
        pad[My - ny + 1:, Mx - nx + 1:] = k[:ny - 1, :nx - 1]
        return sfft.fft(sfft.rfft(pad, axis=0), axis=1)

    def _fwd(self, v):
        # pruned: the columns beyond nx are zero, so transform the rows first on the nx data columns only
        My, Mx = self.fft_shape
        return sfft.fft(sfft.rfft(v, n=My, axis=0), n=Mx, axis=1)

    def _inv(self, V):
        # pruned: only the first nx columns (and ny rows) of the result are needed
        ny, nx = self.shape
        return sfft.irfft(sfft.ifft(V, axis=1)[:, :nx], n=self.fft_shape[0], axis=0)[:ny]

    def apply(self, v, k: int = 0) -> np.ndarray:
        """``K_k v`` on the grid (v: (ny, nx) tractions [Pa]) [m]."""
        self.n_apply += 1
        return self._inv(self._fwd(v) * self.spectra[k])

    def add_elements(self, u, rows, cols, values, k: int = 0) -> None:
        """``u += K_k v`` in place for the ``v`` that is ``values`` at the elements ``(rows, cols)`` and zero
        elsewhere, summed directly from the coefficients (for a few elements: ``K_k v`` by FFT costs about as
        much as 100 of them on the grids of the half-space solver)."""
        _add_elements(u, self.kernels[k], rows, cols, values)

    def apply_pair(self, vx, vy):
        """``(Kxx vx + Kxy vy, Kxy vx + Kyy vy)`` for the kernels ``(Kxx, Kxy, Kyy)`` [m]."""
        self.n_apply += 1
        Fx, Fy = self._fwd(vx), self._fwd(vy)
        Sxx, Sxy, Syy = self.spectra
        return self._inv(Fx * Sxx + Fy * Sxy), self._inv(Fx * Sxy + Fy * Syy)


@numba.njit(cache=True)
def _add_elements(u, K, rows, cols, values):  # pragma: no cover - compiled
    """``u[a, b] += values[e] K[a - rows[e] + ny - 1, b - cols[e] + nx - 1]`` for every element ``e``."""
    ny, nx = u.shape
    for e in range(rows.size):
        i, j = rows[e], cols[e]
        d = values[e]
        off = nx - 1 - j
        for a in range(ny):
            ua = u[a]
            ka = K[a - i + ny - 1][off:off + nx]
            for b in range(nx):
                ua[b] += d * ka[b]


def _key(nx, ny, dx, dy, *mat):
    # round the cell sizes to 1e-12 relative so that equal grids hit the cache
    return (int(nx), int(ny), float(f"{dx:.12e}"), float(f"{dy:.12e}")) + tuple(float(f"{m:.12e}") for m in mat)


@functools.lru_cache(maxsize=16)
def _normal_cached(key):
    nx, ny, dx, dy, E_star = key
    return InfluenceOperator([normal_coefficients(nx, ny, dx, dy, E_star)], (ny, nx))


@functools.lru_cache(maxsize=16)
def _tangential_cached(key):
    nx, ny, dx, dy, G, nu = key
    return InfluenceOperator(list(tangential_coefficients(nx, ny, dx, dy, G, nu)), (ny, nx))


def normal_operator(nx: int, ny: int, dx: float, dy: float, E_star: float) -> InfluenceOperator:
    """Cached :class:`InfluenceOperator` of the normal problem on an ``ny x nx`` grid."""
    return _normal_cached(_key(nx, ny, dx, dy, E_star))


def tangential_operator(nx: int, ny: int, dx: float, dy: float, G: float, nu: float) -> InfluenceOperator:
    """Cached :class:`InfluenceOperator` ``(Cxx, Cxy, Cyy)`` of the tangential problem."""
    return _tangential_cached(_key(nx, ny, dx, dy, G, nu))
