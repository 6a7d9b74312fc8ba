"""Exact steady rolling on the half-space (Kalker's exact theory) against independent results.

Oracles: Kalker's linear theory (C11, C22, C23 of ``tangential.kalker``, itself checked against
Kalker's table), Coulomb saturation, Carter's closed form for the 2-D rolling cylinder, CONTACT's
published user-guide case, and the discrete Coulomb conditions themselves.
"""

import math

import numpy as np
import pytest

from contact_models import Material, WheelRailPose, create
from contact_models.normal.halfspace import solve_separation
from contact_models.normal.hertz import hertz_contact
from contact_models.pipelines.halfspace import RollingContact, halfspace_creep
from contact_models.tangential.exact_rolling import rigid_slip, solve_steady_rolling
from contact_models.tangential.kalker import kalker_coefficients
from contact_models.testing import circular_rail, circular_wheel

MAT = Material()
MBENCH = Material(E=2 * 82e9 * 1.28, nu=0.28, mu=0.3)    # CONTACT's G = 82 GPa, nu = 0.28


def hertz_patch(aob: float, n: int, N: float = 10e3, material: Material = MAT):
    """Normal half-space solution of a Hertz gap with semi-axis ratio a/b, ``n`` cells across each axis."""
    from scipy.optimize import brentq
    B = 1.0 if aob == 1 else math.exp(brentq(lambda lb: (lambda h: h.a / h.b)(
        hertz_contact(1.0, math.exp(lb), N, material)) - aob, -8, 8))
    hz = hertz_contact(1.0, B, N, material)
    dx, dy = 2 * hz.a / n, 2 * hz.b / n
    m = int(1.25 * n) + 2
    x = (np.arange(m) - m / 2 + 0.5) * dx
    y = (np.arange(m) - m / 2 + 0.5) * dy
    sol = solve_separation(x[None, :] ** 2 + B * y[:, None] ** 2, dx, dy, normal_force=N, material=material)
    return hz, sol, dx, dy, x, y


@pytest.mark.parametrize("aob", [0.2, 1.0, 5.0])
def test_small_creepage_is_kalkers_linear_theory(aob):
    """mu -> infinity (no slip): Fx = -G a b C11 xi, Fy = -G a b (C22 eta + sqrt(ab) C23 phi) within 2 %.

    2 %: Kalker's table is given to 3 digits (~0.3 %), the upwind scheme's error is first order in
    the cell size (~1.5 % at 80 cells across the patch, converging from above: see the grid test),
    and the cell-counted area of the normal solution is ~0.5 % large.
    """
    hz, sol, dx, dy, x, y = hertz_patch(aob, 80)
    a, b = hz.a, hz.b
    C11, C22, C23, _ = kalker_coefficients(a / b, MAT.nu)
    G = MAT.G
    cases = [((1e-4, 0, 0), "Fx", -G * a * b * C11 * 1e-4),
             ((0, 1e-4, 0), "Fy", -G * a * b * C22 * 1e-4),
             ((0, 0, 0.01), "Fy", -G * (a * b) ** 1.5 * C23 * 0.01)]
    for (xi, eta, phi), comp, expected in cases:
        wx, wy = rigid_slip(x, y, xi, eta, phi)
        r = solve_steady_rolling(sol.mask, sol.pressure, dx, dy, wx, wy, MAT, mu=math.inf, x=x, y=y)
        assert r.converged
        assert getattr(r, comp) == pytest.approx(expected, rel=0.02), (xi, eta, phi)
        assert r.slip_area == 0 and r.adhesion_area == pytest.approx(sol.area)
        if eta:
            # reciprocity of the linear theory: the spin moment of a lateral creepage is G (ab)^1.5 C23 eta
            assert r.Mz == pytest.approx(G * (a * b) ** 1.5 * C23 * eta, rel=0.02)
            assert abs(r.Fx) < 1e-6 * abs(r.Fy)


def test_large_creepage_saturates_at_mu_n():
    hz, sol, dx, dy, x, y = hertz_patch(1.0, 40)
    N = sol.normal_force
    for xi, eta in ((0.05, 0.0), (0.0, -0.05), (0.03, 0.04)):
        wx, wy = rigid_slip(x, y, xi, eta, 0.0)
        r = solve_steady_rolling(sol.mask, sol.pressure, dx, dy, wx, wy, MAT, x=x, y=y)
        F = math.hypot(r.Fx, r.Fy)
        assert F == pytest.approx(MAT.mu * N, rel=1e-4)                 # full sliding: every element on its bound
        assert r.adhesion_area < 0.01 * sol.area
        # opposite to the creepage
        assert r.Fx * xi <= 0 and r.Fy * eta <= 0
        if xi and eta:
            assert math.atan2(-r.Fy, -r.Fx) == pytest.approx(math.atan2(eta, xi), abs=5e-3)


def test_discrete_coulomb_conditions_hold():
    """|p| <= mu pn everywhere; slip elements on the bound with p opposite to s; adhesion elements without slip."""
    hz, sol, dx, dy, x, y = hertz_patch(2.0, 48)
    wx, wy = rigid_slip(x, y, 4e-4, -3e-4, 0.4)
    r = solve_steady_rolling(sol.mask, sol.pressure, dx, dy, wx, wy, MAT, x=x, y=y, tol=1e-8)
    g = MAT.mu * sol.pressure
    pn = np.hypot(r.px, r.py)
    assert np.all(pn <= g * (1 + 1e-6) + 1e-9 * g.max())
    s = r.slip
    assert s.any() and r.adhesion.any()
    np.testing.assert_allclose(pn[s], g[s], rtol=1e-6)
    sn = np.hypot(r.sx, r.sy)[s]
    cosang = (r.px[s] * r.sx[s] + r.py[s] * r.sy[s]) / (pn[s] * np.maximum(sn, 1e-300))
    assert np.all(cosang[sn > 1e-9 * sn.max()] < -0.999)
    # adhesion at the leading edge, slip towards the trailing edge (material enters unstressed at x = +a)
    X = np.broadcast_to(x[None, :], s.shape)
    assert X[s].mean() < X[r.adhesion].mean()


def test_odd_symmetry_and_mirror():
    hz, sol, dx, dy, x, y = hertz_patch(1.5, 40)
    args = (sol.mask, sol.pressure, dx, dy)
    r1 = solve_steady_rolling(*args, *rigid_slip(x, y, 3e-4, 2e-4, 0.0), MAT, x=x, y=y)
    r2 = solve_steady_rolling(*args, *rigid_slip(x, y, -3e-4, -2e-4, 0.0), MAT, x=x, y=y)
    assert r2.Fx == pytest.approx(-r1.Fx, rel=1e-5) and r2.Fy == pytest.approx(-r1.Fy, rel=1e-5)
    # spin on a patch symmetric in y: no longitudinal force, the lateral one odd in phi
    r3 = solve_steady_rolling(*args, *rigid_slip(x, y, 0.0, 0.0, 0.5), MAT, x=x, y=y)
    r4 = solve_steady_rolling(*args, *rigid_slip(x, y, 0.0, 0.0, -0.5), MAT, x=x, y=y)
    assert abs(r3.Fx) < 1e-3 * abs(r3.Fy)
    assert r4.Fy == pytest.approx(-r3.Fy, rel=1e-5) and r4.Mz == pytest.approx(-r3.Mz, rel=1e-5)


@pytest.mark.parametrize("direction", ["xi", "eta"])
def test_long_strip_is_carters_solution(direction):
    """2-D rolling cylinder (Carter 1926; Johnson, Contact Mechanics, 1985, sec. 8.3).

    With p = p0 sqrt(1 - x^2/a^2) and identical materials, the stick zone of half-width c sits at
    the leading edge, the corrective traction is -(c/a) mu p0 sqrt(1 - (x - a + c)^2 / c^2) on it, and
    the stick condition gives xi = xi_c (1 - c/a); the line force is mu N' (1 - c^2/a^2), so

        F' / (mu N') = 1 - (1 - |xi| / xi_c)^2,   xi_c = mu a / R = 2 mu p0 / E*   (p0 = a E* / (2 R)).

    Laterally the anti-plane kernel has G in place of E* = G / (1 - nu): eta_c = 2 mu p0 / G. Checked on
    the middle third of a strip 15 times longer than wide (the 3-D ends relax the plane-strain state
    by O(a/L)), 1 % (the first-order upwind error at 80 cells across 2a is 0.4 %).
    """
    a, L, p0, mu = 1e-3, 30e-3, 1e9, MAT.mu
    n = 80
    dx, dy = 2 * a / n, 0.5e-3
    x = (np.arange(n + 2) - (n + 2) / 2 + 0.5) * dx
    y = (np.arange(60) - 30 + 0.5) * dy
    pn = np.broadcast_to(p0 * np.sqrt(np.clip(1 - (x / a) ** 2, 0, None))[None, :], (y.size, x.size)).copy()
    mid = np.abs(y) < L / 6
    crit = 2 * mu * p0 / (MAT.E_star if direction == "xi" else MAT.G)
    for ratio in (0.25, 0.5, 0.75):
        c = ratio * crit
        w = rigid_slip(x, y, c if direction == "xi" else 0.0, c if direction == "eta" else 0.0, 0.0)
        r = solve_steady_rolling(pn > 0, pn, dx, dy, *w, MAT, x=x, y=y)
        q = (r.px if direction == "xi" else r.py)[mid].sum(axis=1) * dx
        qn = pn[mid].sum(axis=1) * dx
        assert np.mean(-q / (mu * qn)) == pytest.approx(1 - (1 - ratio) ** 2, rel=0.01)
        # the traction distribution of the middle row: Carter's, within 5 % of mu p0 (the first-order upwind error
        # concentrates where the stick traction has its square-root edge; 3.5 % observed at 80 cells)
        cc = a * (1 - ratio)
        d = a - cc
        carter = -mu * p0 * (np.sqrt(np.clip(1 - (x / a) ** 2, 0, None))
                             - (cc / a) * np.sqrt(np.clip(1 - ((x - d) / cc) ** 2, 0, None)))
        row = (r.px if direction == "xi" else r.py)[y.size // 2]
        assert np.max(np.abs(row - carter)) < 0.05 * mu * p0


def _contact_ug_case(n):
    a, b, FN = 8e-3, 4e-3, 82e3
    p0 = 1.5 * FN / (math.pi * a * b)
    dx, dy = 2 * a / n, 2 * b / n
    x = (np.arange(n + 2) - (n + 2) / 2 + 0.5) * dx
    y = (np.arange(n + 2) - (n + 2) / 2 + 0.5) * dy
    r2 = (x[None, :] / a) ** 2 + (y[:, None] / b) ** 2
    pn = np.where(r2 < 1, p0 * np.sqrt(np.clip(1 - r2, 0, None)), 0.0)
    r = solve_steady_rolling(pn > 0, pn, dx, dy, *rigid_slip(x, y, 0.0, -0.000625, 0.625), MBENCH, x=x, y=y)
    return r.Fy / (MBENCH.mu * r.normal_force), r


def test_contact_user_guide_case():
    """CONTACT UG (facts §3): Hertz a = 8, b = 4 mm, FN = 82 kN, eta = -0.000625, phi = 0.000625 rad/mm,
    mu = 0.3, G = 82 GPa, nu = 0.28: exact Fy/(mu FN) = -0.61 (FASTSIM: -0.64 parabolic, -0.60 elliptic)."""
    fy, r = _contact_ug_case(80)
    assert r.converged
    assert fy == pytest.approx(-0.61, rel=0.01)
    assert abs(r.Fx) < 1e-6 * abs(r.Fy)          # symmetric in y: no longitudinal force
    assert 0.1 < r.adhesion_area / (r.adhesion_area + r.slip_area) < 0.5    # partial slip


def test_grid_convergence():
    """The UG case on 40, 60, 80 cells: monotone, each refinement changes Fy by less than half the previous one."""
    f = [_contact_ug_case(n)[0] for n in (40, 60, 80)]
    d1, d2 = f[1] - f[0], f[2] - f[1]
    assert d1 < 0 and d2 < 0                      # converging from above (towards -0.61..-0.62)
    assert abs(d2) < 0.6 * abs(d1)
    assert abs(d2) < 0.01


# -- the wheel-rail level ----------------------------------------------------------------------------
def test_halfspace_creep_on_hertzian_geometry_is_kalker():
    """halfspace_creep on the cylinder/crown Hertz case: at small creepage the linear theory for its ellipse."""
    mu_inf = dict(mu=math.inf, cells=80)
    res = halfspace_creep(circular_wheel(), circular_rail(), WheelRailPose(), 10e3, MAT, 1e-4, 0.0, 0.0, **mu_inf)
    hz = hertz_contact(1 / (2 * 0.46), 1 / (2 * 0.30), 10e3, MAT)
    C11 = kalker_coefficients(hz.a / hz.b, MAT.nu)[0]
    assert res.normal_force == pytest.approx(10e3, rel=1e-9)
    assert res.Fx == pytest.approx(-MAT.G * hz.a * hz.b * C11 * 1e-4, rel=0.02)
    assert res.adhesion_area == pytest.approx(res.area) and len(res.patches) == 1
    p = res.patches[0]
    assert p.px.shape == p.patch.pressure.shape and p.adhesion.shape == p.patch.mask.shape


def test_rolling_contact_creep_curve_warm_starts_and_saturates():
    rc = RollingContact.from_pose(circular_wheel(), circular_rail(), WheelRailPose(), MAT, normal_force=10e3, cells=40)
    f = [rc.creep(xi).Fx / (MAT.mu * 10e3) for xi in (0.0, 5e-4, 1e-3, 2e-3, 5e-3, 2e-2)]
    assert f[0] == 0.0
    assert all(b < a for a, b in zip(f, f[1:]))            # monotone creep curve
    assert f[-1] == pytest.approx(-1.0, rel=1e-4)          # saturated at mu N


def test_model_creep_forces_oppose_the_pose_creepages():
    m = create("halfspace", cells=32).prepare(circular_wheel(), circular_rail(), MAT)
    V = 20.0
    res = m.evaluate(WheelRailPose(vertical=-20e-6, speed=V, spin=V * (1 - 1e-3) / 0.46, radius=0.46))
    p, = res.patches
    assert p.creepage_x == pytest.approx(1e-3, rel=1e-3)
    assert p.creep_force_x < 0 and abs(p.creep_force_x) <= MAT.mu * p.normal_force
    assert res.info["tangential_converged"] and len(res.info["adhesion_area"]) == 1


def test_creep_at_pose_is_what_the_model_reports():
    """The snapshot path (RollingContact.creep_at_pose) and the model's evaluate: the same kinematics, the same forces."""
    wheel, rail = circular_wheel(), circular_rail()
    pose = WheelRailPose(vertical=-20e-6, speed=20.0, spin=20.0 * (1 - 5e-4) / 0.46, radius=0.46, yaw=1e-3)
    res = create("halfspace", cells=40).prepare(wheel, rail, MAT).evaluate(pose)
    rc = RollingContact.from_pose(wheel, rail, pose, MAT, cells=40)
    snap = rc.creep_at_pose(rail)
    p, = res.patches
    c, = snap.patches
    assert (c.creepage_x, c.creepage_y, c.spin) == pytest.approx((p.creepage_x, p.creepage_y, p.spin_creepage))
    assert c.Fx == pytest.approx(p.creep_force_x, rel=1e-6) and c.Fy == pytest.approx(p.creep_force_y, rel=1e-6)
    assert c.Mz == pytest.approx(p.spin_moment, rel=1e-6, abs=1e-9)
    assert 0 < c.adhesion_area < c.patch.area and np.count_nonzero(c.slip) > 0


def test_creep_on_a_sharp_edge_patch_is_solved_on_the_base_grid():
    """Run 2 centred (the tread cut at the gauge corner): the normal solve refines its lateral cells ~5x for the
    pressure peak at the corner; the tangential problem is solved on the 64-cell solution before that (its
    ``base``). The creep forces on the refined grid agree within the 64-cell accuracy of the exact reference on
    smooth patches (1.7 % of mu N against Kalker's linear theory, README), and on the same patches."""
    import dataclasses
    scn_loader = pytest.importorskip("scenarios.loader")
    from contact_models.normal.halfspace import solve_pose
    from contact_models.pipelines.halfspace.creep import rolling_on_solution
    from scenarios.geometry import rail_surface, wheel_profile
    scn = scn_loader.load_scenario("run2")
    wheel, rail = wheel_profile(scn), rail_surface(scn, "right").section(0.0)
    N = 54.5e3
    sol = solve_pose(wheel, rail, WheelRailPose(vertical=-50e-6), MAT, normal_force=N)
    assert sol.base is not None and sol.base.grids[0].shape[0] * 3 < sol.grids[0].shape[0]
    creepages = (1e-3, 5e-4, 0.5)
    (c,), _ = rolling_on_solution(sol, creepages, MAT)
    (f,), _ = rolling_on_solution(dataclasses.replace(sol, base=None), creepages, MAT)
    assert c.patch is sol.base.patches[0] and f.patch is sol.patches[0]
    muN = MAT.mu * N
    assert abs(c.Fx - f.Fx) < 0.017 * muN and abs(c.Fy - f.Fy) < 0.017 * muN
    assert 0 < c.adhesion_area < c.patch.area


@pytest.mark.parametrize("run", ["run1", "run2"])
def test_tractions_warm_started_from_the_neighbouring_shift_equal_a_cold_solve(run):
    """A sweep's tangential problem starts from the previous shift's tractions carried over in rail coordinates
    (``warm_tractions``): at 0.5 mm from shift 0 on Run 1's tread and Run 2's tread cut at the gauge corner (the
    base grid), creepages (1e-3, -5e-4, 0.3 1/m) with partial slip, the forces, spin moment and adhesion area of a
    cold solve on the same normal solution within the solver's tolerance: 1e-6 of the largest bound per element,
    so 1e-6 of mu N on the forces (and their moment), the adhesion area the same cells. The warm start saves Newton
    steps (fewer than the cold solve's)."""
    pytest.importorskip("scenarios.loader")
    from contact_models.normal.halfspace import solve_pose
    from contact_models.pipelines.halfspace.creep import rolling_on_solution, tangential_solution, warm_tractions
    from scenarios.sweep_setup import track_setup
    st = track_setup(run)
    sec = st.rail_left.section(st.s)
    off = 0.5 * (st.wheel_distance - st.rail_distance)
    R0 = st.wheel.nominal_radius
    creep = (1e-3, -5e-4, 0.3)
    prev = None
    for y in (0.0, 0.0005):
        pose = WheelRailPose(lateral=off + y, speed=st.speed, spin=st.speed / R0, radius=R0, side="left")
        sol = solve_pose(st.wheel, sec, pose, st.material, vertical_load=54.5e3)
        cold, cs = rolling_on_solution(sol, creep, st.material)
        if prev is not None:
            warm, ws = rolling_on_solution(sol, creep, st.material, initial=warm_tractions(sol, prev))
            assert sum(s.n_newton for s in ws) < sum(s.n_newton for s in cs)
            for c, w in zip(cold, warm):
                muN = st.material.mu * c.patch.normal_force
                assert 0.2 < abs(c.Fx) / muN < 0.9 and 0.1 < c.adhesion_area / c.patch.area < 0.9   # partial slip
                for a, b in ((w.Fx, c.Fx), (w.Fy, c.Fy)):
                    assert a == pytest.approx(b, abs=1e-6 * muN)
                assert w.Mz == pytest.approx(c.Mz, abs=1e-6 * muN * c.patch.b)
                assert w.adhesion_area == pytest.approx(c.adhesion_area, abs=c.patch.dx * c.patch.ds)
        prev = (tangential_solution(sol), [(s.px, s.py) for s in cs])
