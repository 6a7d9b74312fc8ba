"""Hertz point contact against closed forms and published tables.

References: /work/shared/refs/contact_theory_facts.md section 1 ([C] tables computed
from the exact elliptic-integral formulas; worked examples) and the printed Hertz
table of the Timoshenko & Goodier lineage for theta >= 30 deg ([R], agrees to ~0.1 %).
"""

import math

import numpy as np
import pytest

from contact_models.normal.hertz import (
    curvature_sums,
    hertz_angle,
    hertz_coefficients,
    hertz_coefficients_fast,
    hertz_contact,
    hertz_from_approach,
    hertz_shape_ratio,
    hertz_stiffness,
    wheel_rail_curvatures,
)
from contact_models.types import Material, PoseError

STEEL = Material(E=210e9, nu=0.3)
# CONTACT Manchester benchmark material: G = 82 GPa, nu = 0.28
MBENCH = Material(E=2 * 82e9 * 1.28, nu=0.28)


def _ratio(theta_deg):
    """min(A,B)/max(A,B) for the Hertz angle theta: cos(theta) = (B-A)/(A+B)."""
    c = math.cos(math.radians(theta_deg))
    return (1 - c) / (1 + c)


# refs section 1, "Hertz coefficients vs theta" [C, exact]: theta, m, n, r
EXACT_TABLE = [
    (2, 22.243, 0.1692, 0.1793), (4, 13.293, 0.2189, 0.2631), (6, 9.788, 0.2552, 0.3274),
    (8, 7.856, 0.2851, 0.3812), (10, 6.612, 0.3110, 0.4280), (15, 4.808, 0.3657, 0.5253),
    (20, 3.816, 0.4121, 0.6038), (25, 3.179, 0.4540, 0.6698), (30, 2.731, 0.4931, 0.7263),
    (35, 2.396, 0.5306, 0.7752), (40, 2.136, 0.5673, 0.8177), (45, 1.927, 0.6038, 0.8547),
    (50, 1.754, 0.6407, 0.8867), (55, 1.609, 0.6783, 0.9143), (60, 1.486, 0.7171, 0.9376),
    (65, 1.379, 0.7575, 0.9570), (70, 1.285, 0.7999, 0.9726), (75, 1.202, 0.8448, 0.9847),
    (80, 1.128, 0.8927, 0.9932), (85, 1.061, 0.9442, 0.9983), (90, 1.0, 1.0, 1.0),
]

# Printed table (Timoshenko & Goodier lineage) for theta >= 30 deg [R]: theta, m, n
OLD_TABLE = [
    (30, 2.731, 0.493), (35, 2.397, 0.530), (40, 2.136, 0.567), (45, 1.926, 0.604),
    (50, 1.754, 0.641), (55, 1.611, 0.678), (60, 1.486, 0.717), (65, 1.378, 0.759),
    (70, 1.284, 0.802), (75, 1.202, 0.846), (80, 1.128, 0.893), (85, 1.061, 0.944),
    (90, 1.000, 1.000),
]


@pytest.mark.parametrize("theta, m_ref, n_ref, r_ref", EXACT_TABLE)
def test_coefficients_match_exact_table(theta, m_ref, n_ref, r_ref):
    m, n, r = hertz_coefficients(_ratio(theta), 1.0)
    # table printed to 4 significant digits
    assert m == pytest.approx(m_ref, rel=3e-4)
    assert n == pytest.approx(n_ref, rel=3e-4)
    assert r == pytest.approx(r_ref, rel=3e-4)
    assert math.degrees(hertz_angle(_ratio(theta), 1.0)) == pytest.approx(theta, abs=1e-9)


@pytest.mark.parametrize("theta, m_ref, n_ref", OLD_TABLE)
def test_coefficients_match_printed_table_theta_ge_30(theta, m_ref, n_ref):
    m, n, _ = hertz_coefficients(1.0, _ratio(theta))  # symmetric in A, B
    # printed to 3 decimals, with rounding slips up to ~0.3 % (n at 70 deg: 0.802 vs 0.7999)
    assert m == pytest.approx(m_ref, rel=5e-3)
    assert n == pytest.approx(n_ref, rel=5e-3)


def test_coefficient_identities():
    """n/m = g and m n^2 = 2E(e)/pi (refs section 1): checked through the Hertz relation
    delta = A a^2 + B b^2, which the coefficients do not use directly."""
    for ratio in np.geomspace(1e-4, 1.0, 25):
        s = hertz_contact(ratio * 2.0, 2.0, 5e4, STEEL)
        assert s.delta == pytest.approx(s.A * s.a**2 + s.B * s.b**2, rel=1e-10)


def test_sphere_on_plane_closed_form():
    R, N = 0.25, 3.0e4
    A = B = 1.0 / (2 * R)
    s = hertz_contact(A, B, N, STEEL)
    a_ref = (3 * N * R / (4 * STEEL.E_star)) ** (1 / 3)
    assert s.a == pytest.approx(a_ref, rel=1e-12)
    assert s.b == pytest.approx(a_ref, rel=1e-12)
    assert s.delta == pytest.approx(a_ref**2 / R, rel=1e-12)
    assert s.p0 == pytest.approx(3 * N / (2 * math.pi * a_ref**2), rel=1e-12)
    assert hertz_stiffness(A, B, STEEL) == pytest.approx(4 / 3 * STEEL.E_star * math.sqrt(R), rel=1e-12)


def test_crossed_cylinders_equal_radii_are_a_sphere_on_plane():
    """Two equal cylinders crossed at right angles: A = B = 1/(2R), same as sphere R on plane."""
    R, N = 0.3, 1.0e4
    A, B = curvature_sums(R, np.inf, np.inf, R)
    assert (A, B) == pytest.approx((1 / (2 * R), 1 / (2 * R)))
    s = hertz_contact(A, B, N, STEEL)
    a_ref = (3 * N * R / (4 * STEEL.E_star)) ** (1 / 3)
    assert (s.a, s.b, s.delta) == pytest.approx((a_ref, a_ref, a_ref**2 / R), rel=1e-12)


# refs section 1 worked examples [C], E = 210 GPa, nu = 0.3:
# R_w, R'_w, R_r, N, theta, a, b [mm], delta [um], p0 [MPa], K [GN/m^1.5]
WORKED = [
    (0.46, np.inf, 0.30, 10e3, 77.85, 3.324, 2.501, 22.4, 574, 94.1),
    (0.46, np.inf, 0.30, 100e3, 77.85, 7.162, 5.387, 104.1, 1238, 94.1),
    (0.46, -0.50, 0.30, 10e3, 76.13, 2.852, 3.949, 19.2, 424, 118.5),
    (0.50, np.inf, 0.30, 80e3, 75.52, 6.923, 4.927, 88.4, 1120, 96.3),
]


@pytest.mark.parametrize("Rw, Rwl, Rr, N, theta, a, b, delta, p0, K", WORKED)
def test_worked_examples(Rw, Rwl, Rr, N, theta, a, b, delta, p0, K):
    A, B = wheel_rail_curvatures(Rw, Rwl, Rr)
    s = hertz_contact(A, B, N, STEEL)
    assert math.degrees(hertz_angle(A, B)) == pytest.approx(theta, abs=0.006)
    assert s.a * 1e3 == pytest.approx(a, abs=0.0006)
    assert s.b * 1e3 == pytest.approx(b, abs=0.0006)
    assert s.delta * 1e6 == pytest.approx(delta, abs=0.06)
    assert s.p0 / 1e6 == pytest.approx(p0, abs=0.6)
    assert hertz_stiffness(A, B, STEEL) / 1e9 == pytest.approx(K, abs=0.06)


def test_worked_example_manchester_material():
    A, B = wheel_rail_curvatures(0.46, np.inf, 0.30)
    s = hertz_contact(A, B, 10e3, MBENCH)
    assert (s.a * 1e3, s.b * 1e3) == pytest.approx((3.339, 2.511), abs=0.0006)
    assert s.delta * 1e6 == pytest.approx(22.6, abs=0.06)
    assert s.p0 / 1e6 == pytest.approx(569, abs=0.6)
    assert hertz_stiffness(A, B, MBENCH) / 1e9 == pytest.approx(92.9, abs=0.06)


def test_swapping_curvatures_swaps_axes():
    s1 = hertz_contact(0.8, 2.5, 4e4, STEEL)
    s2 = hertz_contact(2.5, 0.8, 4e4, STEEL)
    assert s1.a > s1.b and s2.b > s2.a
    assert (s2.a, s2.b) == pytest.approx((s1.b, s1.a), rel=1e-12)
    assert (s2.delta, s2.p0) == pytest.approx((s1.delta, s1.p0), rel=1e-12)


def test_from_approach_inverts_contact():
    A, B = wheel_rail_curvatures(0.46, np.inf, 0.3)
    s = hertz_contact(A, B, 54.5e3, STEEL)
    t = hertz_from_approach(A, B, s.delta, STEEL)
    assert t.N == pytest.approx(54.5e3, rel=1e-10)
    assert (t.a, t.b, t.p0) == pytest.approx((s.a, s.b, s.p0), rel=1e-10)
    assert hertz_from_approach(A, B, -1e-6, STEEL).N == 0.0


def test_fast_path_matches_exact():
    ratios = np.geomspace(1.5e-6, 1.0, 301)
    m, n, r = hertz_coefficients(ratios, 1.0)
    mf, nf, rf = hertz_coefficients_fast(ratios, np.ones_like(ratios))
    for exact, fast in ((m, mf), (n, nf), (r, rf)):
        assert np.max(np.abs(fast / exact - 1)) < 1e-5
    s, sf = hertz_contact(1.087, 1.667, 1e4, STEEL), hertz_contact(1.087, 1.667, 1e4, STEEL, fast=True)
    assert sf.a == pytest.approx(s.a, rel=1e-5) and sf.delta == pytest.approx(s.delta, rel=1e-5)


def test_compiled_lookup_is_the_interpolation_of_each_column():
    """hertz_mnr_tabulated (the kernels' lookup: one interval for the three columns) equals interp_sorted of
    each column bit for bit (its definition), and its NumPy oracle hertz_coefficients_fast (np.interp, NumPy's
    log: equal to round-off, 1e-13 relative): ratios over the table, both ends and beyond, the table's nodes,
    A and B swapped."""
    from contact_models.normal.hertz import hertz_mnr_tabulated, hertz_table
    from contact_models.uniform_table import interp_sorted

    tab = hertz_table()
    ly = tab[0]
    rng = np.random.default_rng(3)
    ratios = np.concatenate([10.0 ** rng.uniform(-7.0, 0.0, 400), np.exp(ly[::97]), [1e-6, 1e-7, 1.0]])
    for A, B in [(r, 1.0) for r in ratios] + [(2.5, 2.5 * r) for r in ratios[::7]]:
        got = hertz_mnr_tabulated(A, B, *tab)
        x = math.log(min(A, B) / max(A, B))
        assert got == tuple(math.exp(interp_sorted(ly, col, x)) for col in tab[1:])
        np.testing.assert_allclose(got, hertz_coefficients_fast(A, B), rtol=1e-13, atol=0)


def test_vectorised_equals_scalar():
    A = np.array([0.3, 1.0, 4.0])
    B = np.array([2.0, 1.0, 0.5])
    m, n, r = hertz_coefficients(A, B)
    for i in range(3):
        assert (m[i], n[i], r[i]) == pytest.approx(hertz_coefficients(A[i], B[i]), rel=1e-14)
    assert hertz_shape_ratio(A, B)[1] == 1.0


def test_rejects_non_convex_curvature():
    A, B = wheel_rail_curvatures(0.46, -0.29, 0.30)  # conformal: B < 0
    assert B < 0
    with pytest.raises(PoseError):
        hertz_contact(A, B, 1e4, STEEL)


def test_shape_solver_round_trip_including_near_circle_and_slender():
    """g from the curvature ratio, and the ratio back from g (the defining relation
    (K - E)/(E/g^2 - K)), agree to 1e-10 from a/b ~ 1e6 to circles 1e-15 away from round."""
    from contact_models.normal.hertz import _ratio_of_g

    r = np.concatenate([np.geomspace(1e-12, 1.0, 400), 1 - np.geomspace(1e-15, 1e-2, 40)])
    g = hertz_shape_ratio(r, np.ones_like(r))
    assert np.all(np.diff(g[:400]) > 0) and np.all(g <= 1.0)
    np.testing.assert_allclose(_ratio_of_g(g), r, rtol=1e-10)
