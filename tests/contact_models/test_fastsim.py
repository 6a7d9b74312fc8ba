"""FASTSIM against Kalker's linear theory, Coulomb saturation, symmetry, the NumPy reference
of the same algorithm, its strip closed form, and CONTACT's published comparison case
(User guide section "The use of the FASTSIM algorithm", examples/fastsim.inp)."""

import math

import numpy as np
import pytest

from contact_models.tangential.fastsim import (
    ellipse_strips,
    fastsim_ellipse,
    fastsim_strips,
    fastsim_strips_numpy,
    kalker_flexibilities,
)
from contact_models.tangential.kalker import kalker_coefficients
from contact_models.tangential.strip_closed_form import fastsim_strip_closed_form
from contact_models.types import Material

STEEL = Material(E=210e9, nu=0.3, mu=0.3)
MBENCH = Material(E=2 * 82e9 * 1.28, nu=0.28, mu=0.3)  # CONTACT's G = 82 GPa, nu = 0.28
A, B, N = 6e-3, 4e-3, 60e3


@pytest.mark.parametrize("ny", [10, 40])
@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_linear_limit_longitudinal_and_lateral(ny, bound):
    """Vanishing creepage: Fx = -G a b C11 xi, Fy = -G a b C22 eta. Along x the element-centre sum
    is exact for the linear traction; across y the strip midpoint rule adds exactly 1/(2 ny^2)."""
    c11, c22, _, _ = kalker_coefficients(A / B, STEEL.nu)
    xi, eta = 1e-8, -2e-8
    r = fastsim_ellipse(A, B, N, xi, eta, 0.0, STEEL, nx=17, ny=ny, bound=bound)
    assert r.adhesion_fraction == 1.0 and not r.slip.any()
    q = 1 + 1 / (2 * ny**2)
    assert r.Fx == pytest.approx(-STEEL.G * A * B * c11 * xi * q, rel=1e-10)
    assert r.Fy == pytest.approx(-STEEL.G * A * B * c22 * eta * q, rel=1e-10)


def test_linear_limit_spin():
    """Spin-induced lateral force -> -G (ab)^1.5 C23 phi; the spin moment of the simplified theory
    (eta alone) is Mz = (eta/L2) int x^2 dA = (3 pi/32) C22 G a^2 b eta."""
    _, c22, c23, _ = kalker_coefficients(A / B, STEEL.nu)
    phi = 1e-6
    r = fastsim_ellipse(A, B, N, 0.0, 0.0, phi, STEEL, nx=200, ny=200)
    assert r.adhesion_fraction == 1.0
    assert r.Fy == pytest.approx(-STEEL.G * (A * B) ** 1.5 * c23 * phi, rel=1e-3)
    eta = 1e-8
    r = fastsim_ellipse(A, B, N, 0.0, eta, 0.0, STEEL, nx=200, ny=200)
    assert r.Mz == pytest.approx(3 * math.pi / 32 * c22 * STEEL.G * A**2 * B * eta, rel=1e-3)


@pytest.mark.parametrize("bound, tol", [("parabolic", 1e-3), ("elliptic", 3e-3)])
def test_saturation_at_mu_N(bound, tol):
    """Very large creepage: every element slips on the bound, |F| = mu N. FASTSIM's slip direction
    is that of (xi/L1, eta/L2), not of the creepage itself, when L1 != L2."""
    xi, eta = 0.3, 0.4
    r = fastsim_ellipse(A, B, N, xi, eta, 0.0, STEEL, nx=200, ny=200, bound=bound)
    assert r.adhesion_fraction < 0.01
    F = math.hypot(r.Fx, r.Fy)
    assert F / (STEEL.mu * N) == pytest.approx(1.0, abs=tol)
    L1, L2, _ = r.flexibility
    w = np.array([xi / L1[0], eta / L2[0]])
    assert (r.Fx / F, r.Fy / F) == pytest.approx(tuple(-w / np.linalg.norm(w)), abs=1e-9)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
@pytest.mark.parametrize("c", [(2e-4, -1e-3, 0.3), (-1.5e-3, 5e-4, -0.8), (0.0, 2e-3, 1.5)])
def test_odd_symmetry_and_lateral_mirror(bound, c):
    xi, eta, phi = c
    r = fastsim_ellipse(A, B, N, xi, eta, phi, STEEL, nx=30, ny=30, bound=bound)
    m = fastsim_ellipse(A, B, N, -xi, -eta, -phi, STEEL, nx=30, ny=30, bound=bound)
    tol = dict(rel=1e-9, abs=1e-9 * STEEL.mu * N)  # rounding only (sums run in another order)
    assert (m.Fx, m.Fy, m.Mz) == pytest.approx((-r.Fx, -r.Fy, -r.Mz), **tol)
    # reflection y -> -y flips eta, phi, Fy, Mz and keeps Fx
    s = fastsim_ellipse(A, B, N, xi, -eta, -phi, STEEL, nx=30, ny=30, bound=bound)
    assert (s.Fx, s.Fy, s.Mz) == pytest.approx((r.Fx, -r.Fy, -r.Mz), **tol)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_grid_convergence(bound):
    """Errors against a 640 x 640 solution fall about linearly with the element size."""
    args = (A, B, N, 5e-4, -5e-4, 0.5, STEEL)
    ref = fastsim_ellipse(*args, nx=640, ny=640, bound=bound)
    err = {n: fastsim_ellipse(*args, nx=n, ny=n, bound=bound) for n in (40, 160)}
    for k in ("Fx", "Fy", "Mz"):
        e40, e160 = (abs(getattr(err[n], k) / getattr(ref, k) - 1) for n in (40, 160))
        assert e40 < 6e-3
        assert e160 < 0.5 * e40 or e160 < 1e-3


def _random_strips(rng, ny=23):
    y = np.sort(rng.uniform(-4e-3, 4e-3, ny))
    dy = rng.uniform(0.2e-3, 0.4e-3, ny)
    h = rng.uniform(0.0, 6e-3, ny)
    h[3] = 0.0  # an empty strip
    x_le = h + rng.uniform(-1e-3, 1e-3, ny)
    pmax = rng.uniform(2e8, 1.2e9, ny)
    xi = rng.uniform(-2e-3, 2e-3, ny)
    eta = rng.uniform(-2e-3, 2e-3, ny)
    L = tuple(rng.uniform(3e-14, 6e-14, ny) for _ in range(3))
    return y, dy, x_le, h, pmax, xi, eta, L


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_numba_kernel_matches_numpy_reference(bound):
    rng = np.random.default_rng(7)
    y, dy, x_le, h, pmax, xi, eta, L = _random_strips(rng)
    args = (y, dy, x_le, h, pmax, xi, eta, 0.7, L, rng.uniform(0.2, 0.4, y.size))
    r1 = fastsim_strips(*args, nx=25, bound=bound, return_field=True)
    r2 = fastsim_strips_numpy(*args, nx=25, bound=bound, return_field=True)
    for k in ("Fx", "Fy", "Mz", "adhesion_fraction"):
        assert getattr(r1, k) == pytest.approx(getattr(r2, k), rel=1e-12, abs=1e-12)
    np.testing.assert_array_equal(r1.slip, r2.slip)
    for k in ("px", "py", "x"):
        np.testing.assert_allclose(getattr(r1, k), getattr(r2, k), rtol=1e-12, atol=1e-6)
    assert 0 < r1.adhesion_fraction < 1  # a mixed case, not a trivial one


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_strip_closed_form_matches_discretised_fastsim(bound):
    rng = np.random.default_rng(11)
    y, dy, x_le, h, pmax, xi, eta, L = _random_strips(rng)
    mu = 0.3
    cf = fastsim_strip_closed_form(y, dy, x_le, h, pmax, xi, eta, L[0], L[1], mu, bound=bound)
    fs = fastsim_strips(y, dy, x_le, h, pmax, xi, eta, 0.0, L, mu, nx=4000, bound=bound)
    scale = mu * np.sum(pmax * h * dy)
    assert cf.Fx == pytest.approx(fs.Fx, abs=2e-3 * scale)
    assert cf.Fy == pytest.approx(fs.Fy, abs=2e-3 * scale)
    assert cf.Mz == pytest.approx(fs.Mz, abs=2e-3 * scale * 6e-3)
    # slip onset: first slipping node of each live strip
    for j in np.nonzero(h > 0)[0]:
        dxj = 2 * h[j] / 4000
        i_slip = np.argmax(fs.slip[j]) if fs.slip[j].any() else 4000
        x_first = x_le[j] - (i_slip + 1) * dxj
        assert cf.x_slip[j] == pytest.approx(x_first, abs=3 * dxj + 1e-4 * h[j])


def test_strip_closed_form_limits():
    h, dy, pmax, L1, mu = 5e-3, 1e-3, 1e9, 4e-14, 0.3
    # vanishing creepage: |f| -> 2 h^2 |w| dy; slip only in a zone kappa h at the trailing edge
    w = 1e-9 / L1
    kappa = h * w / (mu * pmax)
    cf = fastsim_strip_closed_form(0.0, dy, h, h, pmax, 1e-9, 0.0, L1, L1, mu, bound="parabolic")
    assert cf.Fx == pytest.approx(-2 * h**2 * w * dy, rel=2 * kappa)
    assert cf.x_slip[0] == pytest.approx(-h + kappa * h, rel=1e-9)
    # full slip: mu times the strip load (4/3 or pi/2 times pmax h)
    for bound, fac in (("parabolic", 4 / 3), ("elliptic", math.pi / 2)):
        cf = fastsim_strip_closed_form(0.0, dy, h, h, pmax, 0.0, -1.0, L1, L1, mu, bound=bound)
        assert cf.Fy == pytest.approx(mu * fac * pmax * h * dy, rel=1e-6)


def test_contact_user_guide_case():
    """CONTACT UG: a = 8, b = 4 mm, FN = 82 kN, eta = -0.000625, phi = 0.000625 rad/mm, mu = 0.3,
    G = 82 GPa, nu = 0.28. Published Fy/(mu FN): CONTACT (exact) -0.61, FASTSIM parabolic -0.64,
    FASTSIM elliptic -0.60. CONTACT's FASTSIM blends the flexibilities (simpflex); with that
    option on a 44 x 44 grid we reproduce both FASTSIM values to their printed 2 decimals."""
    a, b, FN = 8e-3, 4e-3, 82e3
    args = (a, b, FN, 0.0, -0.000625, 0.625, MBENCH)
    par = fastsim_ellipse(*args, nx=44, ny=44, bound="parabolic", flexibility="blended").Fy / (0.3 * FN)
    ell = fastsim_ellipse(*args, nx=44, ny=44, bound="elliptic", flexibility="blended").Fy / (0.3 * FN)
    assert par == pytest.approx(-0.64, abs=0.005)
    assert ell == pytest.approx(-0.60, abs=0.005)
    # the known bias against exact theory: parabolic bound over-, elliptic bound under-estimates
    assert par < -0.61 < ell
    # three constant flexibilities (no blending): -0.65 / -0.60
    par3 = fastsim_ellipse(*args, nx=44, ny=44, bound="parabolic").Fy / (0.3 * FN)
    ell3 = fastsim_ellipse(*args, nx=44, ny=44, bound="elliptic").Fy / (0.3 * FN)
    assert par3 == pytest.approx(-0.65, abs=0.005)
    assert ell3 == pytest.approx(-0.60, abs=0.005)


def test_flexibilities_formulae():
    c11, c22, c23, _ = kalker_coefficients(2.0, 0.28)
    L1, L2, L3 = kalker_flexibilities(8e-3, 4e-3, MBENCH)
    G = MBENCH.G
    assert (L1, L2, L3) == pytest.approx((8 * 8e-3 / (3 * c11 * G), 8 * 8e-3 / (3 * c22 * G),
                                          math.pi * 8e-3 * math.sqrt(2.0) / (4 * c23 * G)), rel=1e-12)
    # Kalker's single flexibility is a creepage-weighted mean of the three
    Ls = kalker_flexibilities(8e-3, 4e-3, MBENCH, 1e-3, 0.0, 0.0, flexibility="single")
    assert Ls == pytest.approx((L1, L1, L1), rel=1e-12)
    # blending vanishes at zero creepage
    Lb = kalker_flexibilities(8e-3, 4e-3, MBENCH, 0.0, 0.0, 0.0, N=82e3, mu=0.3, flexibility="blended")
    assert Lb == pytest.approx((L1, L2, L3), rel=1e-12)


def test_ellipse_strips_carry_the_normal_force():
    for bound in ("parabolic", "elliptic"):
        y, dy, x_le, h, pmax = ellipse_strips(A, B, N, 400, bound)
        fac = 4 / 3 if bound == "parabolic" else math.pi / 2
        assert np.sum(fac * pmax * h * dy) == pytest.approx(N, rel=1e-4)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_compiled_strip_closed_form_equals_numpy_reference(bound):
    """The compiled one-strip primitive (used by voco-like) and the vectorised NumPy closed form agree to
    round-off, spin equivalents included."""
    from contact_models.tangential.strip_closed_form import fastsim_strip_closed, strip_spin_slip

    rng = np.random.default_rng(5)
    y, dy, x_le, h, pmax, xi, eta, L = _random_strips(rng)
    phi = rng.uniform(-2.0, 2.0, y.size)
    mu = 0.3
    cf = fastsim_strip_closed_form(y, dy, x_le, h, pmax, xi, eta, L[0], L[1], mu, phi=phi, L3=L[2], bound=bound)
    for j in range(y.size):
        wx = xi[j] / L[0][j] - phi[j] * y[j] / L[2][j]
        wy_f, wy_m = strip_spin_slip(eta[j] / L[1][j], phi[j] / L[2][j], x_le[j] - h[j], h[j])
        sx, sy, sxy = fastsim_strip_closed(x_le[j], h[j], mu * pmax[j], wx, wy_f, wy_m, bound == "parabolic")
        assert sx * dy[j] == pytest.approx(cf.fx[j], rel=1e-12, abs=1e-12)
        assert sy * dy[j] == pytest.approx(cf.fy[j], rel=1e-12, abs=1e-12)
        assert (sxy - y[j] * sx) * dy[j] == pytest.approx(cf.mz[j], rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_strip_closed_form_spin_equivalent_is_exact_in_full_adhesion(bound):
    """Small creepages with spin (full adhesion): the closed form's constant equivalent slips reproduce
    FASTSIM's strip integrals (nx = 2000, whose own error is O(1/nx^2) here) for Fx, Fy and Mz, so the
    linear theory's C23 coupling is kept; at saturation both give mu times the strip load."""
    rng = np.random.default_rng(3)
    y, dy, x_le, h, pmax, xi, eta, L = _random_strips(rng)
    phi = rng.uniform(-0.5, 0.5, y.size)
    s = 1e-4  # creepages 1e-4 of the random ones: far below saturation
    args = (y, dy, x_le, h, pmax, s * xi, s * eta)
    cf = fastsim_strip_closed_form(*args, L[0], L[1], 0.3, phi=s * phi, L3=L[2], bound=bound)
    fs = fastsim_strips(*args, s * phi, L, 0.3, nx=2000, bound=bound)
    assert fs.adhesion_fraction > 0.999
    for k in ("Fx", "Fy", "Mz"):
        assert getattr(cf, k) == pytest.approx(getattr(fs, k), rel=1e-4)
    # pure spin (the term the strip-centre reading lost): Fy from the h/3 lever alone
    cf = fastsim_strip_closed_form(y, dy, x_le, h, pmax, 0.0, 0.0, L[0], L[1], 0.3, phi=1e-4, L3=L[2], bound=bound)
    fs = fastsim_strips(y, dy, x_le, h, pmax, 0.0, 0.0, 1e-4, L, 0.3, nx=2000, bound=bound)
    assert cf.Fy == pytest.approx(fs.Fy, rel=1e-4) and cf.Mz == pytest.approx(fs.Mz, rel=1e-4)


def test_batched_march_is_the_strip_march_bit_for_bit():
    """fastsim_batch (the kernels' hot path: all strips element by element, the slip test a select) performs
    the floating-point operations of fastsim_strip strip by strip, so its integrals and adhesion counts are
    identical, on strips in adhesion, partial slip and full slip, with and without spin."""
    from contact_models.tangential import fastsim as fs

    rng = np.random.default_rng(7)
    nx, n = 12, 57
    shape = np.zeros(nx)
    fs.bound_shape(nx, False, shape)
    fb = np.zeros((fs.FB_ROWS, n))
    h = rng.uniform(0.5e-3, 6e-3, n)
    fb[fs.FB_XLE] = h + rng.normal(0.0, 1e-3, n)
    fb[fs.FB_H] = h
    fb[fs.FB_G0] = rng.uniform(0.2e9, 1.5e9, n)
    # slips from far below to far above the bound's scale g0/h (adhesion ... full slip), a third without spin
    scale = fb[fs.FB_G0] / h * 10.0 ** rng.uniform(-3.0, 1.5, n)
    fb[fs.FB_WX] = scale * rng.normal(size=n)
    fb[fs.FB_WY] = scale * rng.normal(size=n)
    fb[fs.FB_SP] = np.where(np.arange(n) % 3 == 0, 0.0, scale / h * rng.normal(size=n))
    fs.fastsim_batch(fb, n, nx, shape)
    none = np.zeros(0)
    adh = []
    for j in range(n):
        sx, sy, sxy, na = fs.fastsim_strip(fb[fs.FB_XLE, j], h[j], fb[fs.FB_G0, j], fb[fs.FB_WX, j], fb[fs.FB_WY, j],
                                           fb[fs.FB_SP, j], nx, False, none > 0, none, none, none, False, shape)
        assert (fb[fs.FB_SX, j], fb[fs.FB_SY, j], fb[fs.FB_SXY, j], fb[fs.FB_ADH, j]) == (sx, sy, sxy, na)
        adh.append(na)
    # the sample covers every regime: full slip, full adhesion and partial slip
    assert 0 in adh and nx in adh and any(0 < a < nx for a in adh)
