"""Half-space reference (own FFT BEM + Polonsky-Keer CG) against Hertz, ContactMechanics and the sharp edge."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from contact_models import Material, Profile, WheelProfile, WheelRailPose, create
from contact_models.normal.halfspace import (halfspace_snapshot, solve_pose, solve_separation,
                                             wheel_rail_separation)
from contact_models.normal.halfspace.influence import (normal_coefficients, normal_operator, rectangle_integrals,
                                                       tangential_coefficients, tangential_operator)
from contact_models.normal.halfspace.solver import Block, solve_normal
from contact_models.normal.hertz import hertz_contact

MAT = Material()
# facts §1 worked example: R_w = 0.46 m, flat wheel profile, rail crown 0.30 m, N = 10 kN
A, B = 1 / (2 * 0.46), 1 / (2 * 0.30)
HZ = hertz_contact(A, B, 10e3, MAT)   # exact (elliptic integrals): a 3.324 mm, b 2.501 mm, delta 22.43 um


def hertz_grid(n, Lx=0.010, Ly=0.008):
    nx = ny = n
    dx, dy = Lx / nx, Ly / ny
    x = (np.arange(nx) - nx / 2 + 0.5) * dx
    y = (np.arange(ny) - ny / 2 + 0.5) * dy
    return A * x[None, :] ** 2 + B * y[:, None] ** 2, dx, dy


def circ_rail(R=0.3, half=0.03, n=241):
    u = np.linspace(-half, half, n)
    return Profile(u=u, z=-(R - np.sqrt(R**2 - u**2)), name=f"circle R={R}")


def flat_wheel(half=0.05, n=201, R0=0.46):
    return WheelProfile(u=np.linspace(-half, half, n), z=np.zeros(n), nominal_radius=R0, name="cylinder")


# -- influence coefficients ------------------------------------------------------------------------
def test_rectangle_integrals_closed_forms():
    # 1/r over a square of side h about its centre: 4 h ln(1 + sqrt 2) (exact)
    I1, Ixx, Iyy, Ixy = rectangle_integrals(0.0, 0.0, 1.0, 1.0)
    assert float(I1) == pytest.approx(4 * math.log(1 + math.sqrt(2)), rel=1e-13)
    assert float(Ixx) == pytest.approx(float(I1) / 2, rel=1e-13) and float(Ixy) == 0.0
    # far field: the element acts as a point load of its area (relative error O((h/r)^2))
    X, Y = 10.0, 3.0
    r = math.hypot(X, Y)
    I1, Ixx, Iyy, Ixy = rectangle_integrals(X, Y, 1.0, 1.0)
    assert float(I1) == pytest.approx(1 / r, rel=2e-3)
    assert float(Ixx) == pytest.approx(X**2 / r**3, rel=2e-3)
    assert float(Iyy) == pytest.approx(Y**2 / r**3, rel=1e-2)
    assert float(Ixy) == pytest.approx(X * Y / r**3, rel=2e-3)


def test_tangential_coefficients_are_cerruti():
    # Cerruti (Johnson eq. 2.19), two identical bodies: u_x = (1/(pi G)) ((1-nu)/r + nu x^2/r^3) Q_x at a distance
    G, nu, h = MAT.G, MAT.nu, 1e-4
    Cxx, Cxy, Cyy = tangential_coefficients(20, 20, h, h, G, nu)
    k = (19 + 3, 19 + 15)          # offset (ky, kx) = (3, 15) cells
    x, y = 15 * h, 3 * h
    r = math.hypot(x, y)
    f = h * h / (math.pi * G)
    assert Cxx[k] == pytest.approx(f * ((1 - nu) / r + nu * x**2 / r**3), rel=3e-3)
    assert Cyy[k] == pytest.approx(f * ((1 - nu) / r + nu * y**2 / r**3), rel=3e-3)
    assert Cxy[k] == pytest.approx(f * nu * x * y / r**3, rel=3e-3)
    # the normal coefficient is the same 1/r integral with 1/(pi E*), E* = G/(1 - nu)
    Czz = normal_coefficients(20, 20, h, h, MAT.E_star)
    assert Czz[19, 19] == pytest.approx((1 - nu) / (math.pi * G) * 4 * h * math.log(1 + math.sqrt(2)), rel=1e-12)
    np.testing.assert_allclose(Cxy, -Cxy[::-1, :], atol=1e-30)     # odd in y (and in x)


def test_fft_convolution_is_the_linear_sum():
    # zero-padded FFT = direct summation over all element pairs (no periodic images), non-square grid
    rng = np.random.RandomState(1)
    ny, nx, dx, dy = 7, 11, 1e-4, 2.5e-4
    p = rng.rand(ny, nx)
    K = normal_coefficients(nx, ny, dx, dy, MAT.E_star)
    direct = np.zeros((ny, nx))
    for i in range(ny):
        for j in range(nx):
            direct[i, j] = sum(K[i - k + ny - 1, j - m + nx - 1] * p[k, m] for k in range(ny) for m in range(nx))
    np.testing.assert_allclose(normal_operator(nx, ny, dx, dy, MAT.E_star).apply(p), direct, rtol=1e-12)
    qx, qy = rng.rand(ny, nx), rng.rand(ny, nx)
    Cxx, Cxy, Cyy = tangential_coefficients(nx, ny, dx, dy, MAT.G, MAT.nu)
    ux, uy = tangential_operator(nx, ny, dx, dy, MAT.G, MAT.nu).apply_pair(qx, qy)
    conv = lambda C, q: np.array([[sum(C[i - k + ny - 1, j - m + nx - 1] * q[k, m] for k in range(ny)  # noqa: E731
                                       for m in range(nx)) for j in range(nx)] for i in range(ny)])
    np.testing.assert_allclose(ux, conv(Cxx, qx) + conv(Cxy, qy), rtol=1e-11)
    np.testing.assert_allclose(uy, conv(Cxy, qx) + conv(Cyy, qy), rtol=1e-11)


def test_sparse_update_is_the_operator_on_few_elements():
    # the CG's direct update of the displacements of the elements cut to zero or reactivated = K v by FFT
    rng = np.random.RandomState(2)
    ny, nx = 23, 9
    op = normal_operator(nx, ny, 1e-4, 2.5e-5, MAT.E_star)
    v = np.zeros((ny, nx))
    v[0, 0], v[ny - 1, nx - 1], v[5, 7], v[17, 2] = rng.randn(4)
    u0 = op.apply(rng.rand(ny, nx))
    u = u0.copy()
    rows, cols = np.nonzero(v)
    op.add_elements(u, rows, cols, v[rows, cols])
    np.testing.assert_allclose(u - u0, op.apply(v), rtol=0, atol=1e-12 * np.abs(op.apply(v)).max())


# -- grid solver -----------------------------------------------------------------------------------
def test_solve_separation_hertz_force_controlled():
    # the accuracy target of the reference: approach and p0 within 0.2 % of Hertz, area within 1.5 %
    h, dx, dy = hertz_grid(64)
    sol = solve_separation(h, dx, dy, normal_force=10e3, material=MAT)
    assert sol.converged
    assert sol.normal_force == pytest.approx(10e3, rel=1e-9)
    assert sol.approach == pytest.approx(HZ.delta, rel=2e-3)
    assert sol.max_pressure == pytest.approx(HZ.p0, rel=2e-3)
    assert sol.area == pytest.approx(math.pi * HZ.a * HZ.b, rel=1.5e-2)
    assert sol.pressure.shape == h.shape and np.all(sol.pressure >= 0)


def test_solve_separation_approach_controlled_inverts_force_control():
    h, dx, dy = hertz_grid(48)
    f = solve_separation(h, dx, dy, normal_force=10e3, material=MAT)
    sol = solve_separation(h, dx, dy, approach=f.approach, material=MAT)
    assert sol.normal_force == pytest.approx(10e3, rel=1e-4)    # the same discrete problem, solved the other way
    np.testing.assert_array_equal(sol.mask, f.mask)
    none = solve_separation(h + 1e-6, dx, dy, material=MAT)   # open gap, no approach: no contact
    assert none.normal_force == 0 and none.area == 0
    with pytest.raises(ValueError, match="not both"):
        solve_separation(h, dx, dy, normal_force=1.0, approach=1e-6)


@pytest.mark.parametrize("bumps", [1, 2])
def test_solution_meets_the_contact_conditions_by_direct_summation(bumps):
    """The CG's displacements are updated without a fresh FFT while the contact set holds (K (p - tau t) =
    K p - tau K t). Checked against the Boussinesq sum done directly (convolve2d of the influence coefficients, no
    FFT, no update): the gap closes on the contact cells and nowhere penetrates, to 1e-8 of the approach (the
    stopping tolerance 1e-9 on the pressure change, times the operator's condition on this grid, ~10). Two bumps:
    two patches whose edges move while the contact set is found (cut and reactivated elements)."""
    from scipy.signal import convolve2d
    n = 40
    h, dx, dy = hertz_grid(n)
    if bumps == 2:                     # two bumps 5 mm apart, one 2 um higher: two patches (5.7 and 4.3 kN)
        x, y = (np.arange(n) - n / 2 + 0.5) * dx, (np.arange(n) - n / 2 + 0.5) * dy
        h = np.minimum(A * (x[None, :] + 0.0025) ** 2 + B * y[:, None] ** 2,
                       A * (x[None, :] - 0.0025) ** 2 + B * y[:, None] ** 2 + 2e-6)
    sol = solve_normal([Block(h, dx, dy)], MAT.E_star, load=10e3, tol=1e-9)
    assert sol.converged
    p = sol.pressures[0]
    K = normal_coefficients(n, n, dx, dy, MAT.E_star)
    g = h + convolve2d(p, K)[n - 1:2 * n - 1, n - 1:2 * n - 1] - sol.approach
    m = p > 0
    assert np.abs(g[m]).max() < 1e-8 * sol.approach
    assert g[~m].min() > -1e-8 * sol.approach
    assert p.sum() * dx * dy == pytest.approx(10e3, rel=1e-12)
    from scipy import ndimage
    assert ndimage.label(m)[1] == bumps


@pytest.mark.parametrize("prescribed", ["load", "approach"])
def test_compiled_cg_passes_equal_their_python_oracle(monkeypatch, prescribed):
    # two blocks (a vertical load split over a tilted one), then the same solve with the passes uncompiled
    import contact_models.normal.halfspace.cg_passes as cg
    h, dx, dy = hertz_grid(24)
    c = math.cos(0.6)
    kw = dict(load=15e3) if prescribed == "load" else dict(approach=22e-6)

    def solve():
        return solve_normal([Block(h, dx, dy), Block(h + 2e-6, dx, dy, weight=c, load_weight=c)], MAT.E_star, **kw)

    compiled = solve()
    for name in cg.__all__:
        monkeypatch.setattr(cg, name, getattr(cg, name).py_func)
    oracle = solve()
    assert compiled.n_iterations == oracle.n_iterations and compiled.converged
    for a, b in zip(compiled.pressures, oracle.pressures):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * float(b.max()))


def test_area_converges_with_grid_refinement():
    exact = math.pi * HZ.a * HZ.b
    errs = []
    for n in (24, 48, 96):
        h, dx, dy = hertz_grid(n)
        errs.append(abs(solve_separation(h, dx, dy, normal_force=10e3, material=MAT).area - exact) / exact)
    assert errs[2] < errs[0]
    assert errs[2] < 0.01


def test_two_blocks_share_the_approach_and_the_vertical_load():
    # the same Hertz gap on two grids, one tilted by gamma (weight cos gamma): a vertical load splits so that
    # each block sees the normal approach alpha cos(gamma) of one common vertical approach alpha
    h, dx, dy = hertz_grid(40)
    c = math.cos(0.6)
    W = 15e3
    sol = solve_normal([Block(h, dx, dy, weight=1.0, load_weight=1.0), Block(h, dx, dy, weight=c, load_weight=c)],
                       MAT.E_star, load=W)
    N0, N1 = sol.forces
    assert N0 + c * N1 == pytest.approx(W, rel=1e-9)
    # each block alone at its own normal approach carries the same force (the blocks do not interact)
    for Nk, ck in ((N0, 1.0), (N1, c)):
        alone = solve_separation(h, dx, dy, approach=sol.approach * ck, material=MAT)
        assert alone.normal_force == pytest.approx(Nk, rel=1e-4)
    # a total normal force instead (load weights 1, rigid-mode weights cos gamma: the report's snapshots)
    tot = solve_normal([Block(h, dx, dy, weight=1.0), Block(h, dx, dy, weight=c)], MAT.E_star, load=W)
    assert sum(tot.forces) == pytest.approx(W, rel=1e-9)
    for Nk, ck in zip(tot.forces, (1.0, c)):
        alone = solve_separation(h, dx, dy, approach=tot.approach * ck, material=MAT)
        assert alone.normal_force == pytest.approx(Nk, rel=1e-4)


def test_agrees_with_contactmechanics_on_a_conformal_patch():
    """Independent oracle: ContactMechanics (FreeFFTElasticHalfSpace + its Polonsky-Keer CG) on the same grid."""
    cm = pytest.importorskip("ContactMechanics")
    from ContactMechanics.Optimization import constrained_conjugate_gradients
    st = _run1()
    sol = solve_pose(st.wheel, st.rail_left.section(0.0), _run1_pose(st, 0.006), st.material, vertical_load=54.5e3)
    g, N = sol.grids[0], sol.patches[0].normal_force
    mine = solve_separation(g.h, g.dx, g.ds, normal_force=N, material=st.material)
    ny, nx = g.h.shape
    sub = cm.FreeFFTElasticHalfSpace((ny, nx), st.material.E_star, (ny * g.ds, nx * g.dx))
    ref = constrained_conjugate_gradients(sub, -g.h, external_force=N, pentol=1e-10, maxiter=20000)
    p_ref = np.asarray(ref.jac)[:ny, :nx] / (g.dx * g.ds)
    assert np.count_nonzero((p_ref > 0) != mine.mask) <= 2                # the same contact area (to a cell or two)
    assert np.max(np.abs(p_ref - mine.pressure)) < 1e-3 * p_ref.max()
    assert mine.approach == pytest.approx(float(ref.offset), abs=1e-3 * (mine.approach - g.h.min()))


@pytest.mark.parametrize("R_rail", [0.46, 0.3, 0.08, 3.0])
def test_discretisation_error_within_the_conformance_margins(R_rail):
    """The bounds HalfspaceModel.hertz_limit gives the conformance suite, on Hertz cases a/b = 0.3-3.2 at the
    prescribed approach (how the model evaluates a pose), for 16, 32 and the default 64 cells across the patch:
    the area of the loaded cells within half a cell of the edge (2/n, x 1.1 for the grid sizing), the force
    within the second-order bound 0.25 (2/n)^2 + 1e-4 of the cell-centred midpoint rule. The error is O(h):
    at 128 cells the area is within half the 64-cell bound."""
    A_, B_ = 1 / 0.92, 0.5 / R_rail
    from contact_models.normal.hertz import hertz_from_approach
    from contact_models.testing import circular_rail, circular_wheel

    wheel, rail = circular_wheel(half_width=0.09), circular_rail(R=R_rail, half_width=min(0.035, 0.9 * R_rail), n=2001)
    d = 22.4e-6
    H = hertz_from_approach(A_, B_, d, MAT)
    errs = {}
    for n in (16, 32, 64, 128):
        m = create("halfspace", cells=n, creep=False).prepare(wheel, rail, MAT)
        lim = m.hertz_limit(A_, B_, d, MAT)
        (p,) = m.evaluate(WheelRailPose(vertical=-d)).patches
        errs[n] = p.area / H.area - 1
        assert abs(errs[n]) <= lim.area_rtol
        assert p.normal_force / H.N == pytest.approx(1.0, rel=lim.force_rtol)
    assert abs(errs[128]) <= 0.5 * create("halfspace").hertz_limit(A_, B_, d, MAT).area_rtol


# -- wheel-rail snapshots ----------------------------------------------------------------------------
def test_snapshot_hertz_semi_axes_and_p0():
    refs = halfspace_snapshot(flat_wheel(), circ_rail(), WheelRailPose(vertical=-10e-6), normal_force=10e3,
                              material=MAT)
    assert len(refs) == 1
    p = refs[0]
    assert p.normal_force == pytest.approx(10e3, rel=1e-9)
    # half extents are cell-counted: within one cell of Hertz (64 cells across the patch: 1.6 %)
    assert p.a == pytest.approx(HZ.a, rel=0.02)
    assert p.b == pytest.approx(HZ.b, rel=0.02)
    assert p.max_pressure == pytest.approx(HZ.p0, rel=2e-3)
    assert p.approach == pytest.approx(HZ.delta, rel=2e-3)
    assert p.area == pytest.approx(math.pi * HZ.a * HZ.b, rel=1.5e-2)
    assert p.y_rail == pytest.approx(0.0, abs=1e-5)
    # patch away from the grid edge, outline closed around it; the grid is sized once (no doubling)
    assert not (p.mask[0].any() or p.mask[-1].any() or p.mask[:, 0].any() or p.mask[:, -1].any())
    assert p.outline.shape[1] == 2
    assert np.max(np.abs(p.outline[:, 0])) == pytest.approx(HZ.a, rel=0.05)
    assert p.pressure.shape == (p.u_r.size, p.x.size)
    assert math.isnan(p.area_change)


def test_snapshot_refinement_option_reports_the_area_change():
    refs = halfspace_snapshot(flat_wheel(), circ_rail(), WheelRailPose(vertical=-10e-6), normal_force=10e3,
                              material=MAT, cells=24, max_refinements=2)
    assert refs[0].area_change < 0.02          # the last doubling changed the area by < 2 %
    assert refs[0].area == pytest.approx(math.pi * HZ.a * HZ.b, rel=2e-2)


def test_snapshot_from_the_pose_interference():
    # no force given: the geometric approach of the pose is used as is (Hertz: delta -> 10 kN)
    refs = halfspace_snapshot(flat_wheel(), circ_rail(), WheelRailPose(vertical=-HZ.delta), material=MAT, cells=32)
    assert len(refs) == 1
    assert refs[0].normal_force == pytest.approx(10e3, rel=3e-3)
    assert refs[0].approach == pytest.approx(HZ.delta, rel=1e-9)
    assert halfspace_snapshot(flat_wheel(), circ_rail(), WheelRailPose(vertical=1e-5), material=MAT) == []


def test_two_separate_interference_regions_give_two_patches():
    u = np.linspace(-0.03, 0.03, 601)
    z = np.maximum(-(0.3 - np.sqrt(0.3**2 - (u - 0.015) ** 2)), -(0.3 - np.sqrt(0.3**2 - (u + 0.015) ** 2)))
    rail = Profile(u=u, z=z, name="two crowns")
    refs = halfspace_snapshot(flat_wheel(), rail, WheelRailPose(vertical=-5e-6), normal_force=20e3, material=MAT,
                              cells=32)
    assert len(refs) == 2
    assert [round(p.y_rail, 3) for p in refs] == [-0.015, 0.015]
    assert sum(p.normal_force for p in refs) == pytest.approx(20e3, rel=1e-9)
    assert refs[0].normal_force == pytest.approx(refs[1].normal_force, rel=0.01)   # symmetric split
    # each is the Hertz patch of its crown at 10 kN
    assert refs[0].max_pressure == pytest.approx(HZ.p0, rel=0.01)


def sharp_edge_rail(R=0.3, b_edge=1e-3, a_edge=0.021, slope=30.0, u_max=0.03):
    """Crown of radius R on the field side (u >= 0); gauge corner: a thin ellipse (radius b^2/a = 0.05 mm)."""
    t_end = math.atan(slope * b_edge / a_edge)  # parametric angle where |dz/du| = slope
    t = np.linspace(0, t_end, 200)[1:]
    ue, ze = -b_edge * np.sin(t), -a_edge * (1 - np.cos(t))
    u_end, z_end = ue[-1], ze[-1]
    ul = u_end - np.linspace(0, 1e-3, 21)[1:]
    zl = z_end - slope * (u_end - ul)
    uf = np.linspace(0, u_max, 301)
    zf = -(R - np.sqrt(R**2 - uf**2))
    u = np.concatenate([ul[::-1], ue[::-1], uf])
    z = np.concatenate([zl[::-1], ze[::-1], zf])
    return Profile(u=u, z=z, name="sharp edge")


def test_sharp_edge_patch_is_cut_at_the_edge():
    rail = sharp_edge_rail()
    refs = halfspace_snapshot(flat_wheel(), rail, WheelRailPose(vertical=-10e-6), normal_force=10e3, material=MAT)
    assert len(refs) == 1
    p = refs[0]
    rows = np.flatnonzero(p.mask.any(axis=1))
    u_lo, u_hi = p.u_r[rows[0]], p.u_r[rows[-1]]
    # gauge side: the contact ends at the corner (the edge ellipse is 1 mm wide, radius 0.05 mm)
    assert u_lo > -0.4e-3
    # field side: it extends further than the full Hertz half-width (the load is carried by half an ellipse)
    assert u_hi > HZ.b
    # the pressure peaks at the edge, far above the Hertz p0 of the uncut crown
    i_max = np.unravel_index(np.argmax(p.pressure), p.pressure.shape)[0]
    assert p.u_r[i_max] < 0.3e-3
    assert p.max_pressure > 2 * HZ.p0


def test_separation_function_is_the_yawed_wheel():
    wheel, rail = flat_wheel(), circ_rail()
    pose = WheelRailPose(vertical=-1e-5)
    x = np.array([0.0, 0.01, 0.02])
    h = wheel_rail_separation(wheel, rail, pose, x, 0.0)
    R = 0.46
    np.testing.assert_allclose(h, -1e-5 + R - np.sqrt(R**2 - x**2), rtol=1e-9, atol=1e-12)
    # yaw: a cylinder is invariant to yaw along its own axis, the section x = 0 shifts: h(x, u) for a yawed
    # cylinder over a flat line u = const depends on xi = x cos(psi) + u sin(psi)
    psi = 0.01
    h2 = wheel_rail_separation(wheel, rail, WheelRailPose(vertical=-1e-5, yaw=psi), 0.02, 0.0)
    xi = 0.02 * math.cos(psi)
    assert float(h2) == pytest.approx(-1e-5 + R - math.sqrt(R**2 - xi**2), rel=1e-9)


def test_snapshot_lowers_a_lifted_wheel_to_carry_the_force():
    refs = halfspace_snapshot(flat_wheel(), circ_rail(), WheelRailPose(vertical=1e-4), normal_force=10e3,
                              material=MAT, cells=32)
    assert len(refs) == 1 and refs[0].normal_force == pytest.approx(10e3, rel=1e-9)
    assert refs[0].approach == pytest.approx(HZ.delta, rel=2e-3)


# -- the model and the vertical balance --------------------------------------------------------------
def test_halfspace_model_registered_and_consistent_with_snapshot():
    m = create("halfspace", cells=32, creep=False).prepare(flat_wheel(), circ_rail(), MAT)
    res = m.evaluate(WheelRailPose(vertical=-HZ.delta))
    p, = res.patches
    assert p.normal_force == pytest.approx(10e3, rel=3e-3)
    assert p.penetration == pytest.approx(HZ.delta, rel=1e-9)    # the pose's own overlap depth
    assert p.pressure[2].shape == (p.pressure[1].size, p.pressure[0].size)
    assert p.creep_force_x == 0 and p.creep_force_y == 0 and m.tags().creep_forces is False
    assert create("halfspace").tags().creep_forces is True


def _run1():
    from scenarios.sweep_setup import track_setup
    return track_setup("run1")


def _run1_pose(st, shift):
    off = 0.5 * (st.wheel_distance - st.rail_distance)
    R0 = st.wheel.nominal_radius
    return WheelRailPose(lateral=off + shift, speed=st.speed, spin=st.speed / R0, radius=R0, side="left")


@pytest.mark.parametrize("shift", [0.0, 0.006, 0.0065])
def test_vertical_load_solve_is_the_pose_that_carries_it(shift):
    """solve_vertical_load: sum N cos(gamma) = load, and the pose it returns carries it when evaluated as it stands."""
    st = _run1()
    m = create("halfspace", creep=False).prepare(st.wheel, st.rail_left, st.material)
    pose, res = m.solve_vertical_load(_run1_pose(st, shift), 54.5e3)
    assert sum(p.normal_force * math.cos(p.contact_angle) for p in res.patches) == pytest.approx(54.5e3, rel=1e-9)
    again = m.evaluate(pose)
    # approach-controlled on a grid sized anew: the force within the solver tolerance, area within grid noise
    assert sum(p.normal_force for p in again.patches) == pytest.approx(sum(p.normal_force for p in res.patches),
                                                                      rel=2e-3)
    assert sum(p.area for p in again.patches) == pytest.approx(sum(p.area for p in res.patches), rel=0.03)


def test_reference_resolution_is_grid_converged_on_run1_patches():
    """The default resolution (64 cells across the patch) against 2.5 x finer: areas within 1 %, p_max within 2 %."""
    st = _run1()
    for shift in (0.006, 0.008):            # conformal tread patch; flange patch (a/b ~ 20)
        pose = _run1_pose(st, shift)
        coarse = solve_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3)
        fine = solve_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3, cells=160)
        a0, a1 = sum(p.area for p in coarse.patches), sum(p.area for p in fine.patches)
        assert a0 == pytest.approx(a1, rel=0.01)
        assert max(p.max_pressure for p in coarse.patches) == pytest.approx(
            max(p.max_pressure for p in fine.patches), rel=0.02)
        assert coarse.pose.vertical == pytest.approx(fine.pose.vertical, abs=2e-8)


def test_vertical_load_does_not_depend_on_the_starting_height():
    """The tangent planes are those of the loaded pose: starting 1 mm too deep gives the same patch as starting
    at the answer (the coarse solve repositions the wheel and locates again)."""
    st = _run1()
    m = create("halfspace", creep=False).prepare(st.wheel, st.rail_left, st.material)
    pose = _run1_pose(st, 0.0065)                # flange contact, gamma ~ 1.2 rad
    final, res = m.solve_vertical_load(pose, 54.5e3)
    for start in (final.vertical - 1e-3, final.vertical + 1e-5):
        m2 = create("halfspace", creep=False).prepare(st.wheel, st.rail_left, st.material)
        again, res2 = m2.solve_vertical_load(dataclasses.replace(pose, vertical=start), 54.5e3)
        assert again.vertical == pytest.approx(final.vertical, abs=1e-7)
        p, q = res.patches[0], res2.patches[0]
        assert q.contact_angle == pytest.approx(p.contact_angle, abs=0.01)
        assert q.normal_force == pytest.approx(p.normal_force, rel=0.01)
        assert q.area == pytest.approx(p.area, rel=0.03)


MB = Path(__file__).resolve().parents[2] / ".." / "shared" / "mbench"


@pytest.mark.skipif(not (MB / "MBench_S1002_v3.prw").exists(), reason=f"Manchester benchmark profiles not in {MB}")
def test_yawed_flange_patch_lies_in_the_plane_at_its_centre():
    """S1002 on UIC60 at 6.5 mm and 15.6 mrad (case A-2.2 no. 14): the flange patch runs ahead and down the flange
    from the interference's deepest point; its tangent plane is the rail's at the patch centre (within 0.02 rad)."""
    from contact_models.sweep import MBENCH, setup_from_files
    st = setup_from_files(MB / "MBench_S1002_v3.prw", MB / "MBench_UIC60_v3.prr", preset="mbench")
    off = 0.5 * (st.wheel_distance - st.rail_distance)
    R0 = st.wheel.nominal_radius
    pose = WheelRailPose(lateral=off + 0.0065, yaw=0.0065 * MBENCH.yaw_per_shift, speed=st.speed, spin=st.speed / R0,
                         radius=R0, side="left")
    rail = st.rail_left.section(0.0)
    sol = solve_pose(st.wheel, rail, pose, st.material, vertical_load=MBENCH.load)
    p = max(sol.patches, key=lambda q: q.normal_force)
    assert p.contact_angle == pytest.approx(math.atan(float(rail.slope_at(p.y_rail))), abs=0.02)
    assert p.x_centre > 0.015                                   # leads the wheel centre (yaw towards the flange)
    assert sol.vertical_force == pytest.approx(MBENCH.load, rel=1e-9)


@pytest.mark.skipif(not (MB / "MBench_S1002_v3.prw").exists(), reason=f"Manchester benchmark profiles not in {MB}")
def test_a_wheel_started_millimetres_deep_finds_its_flange_window():
    """S1002 on UIC60 at 8.5 mm and 20.4 mrad, started at vertical 0 (4.3 mm of interference): within the search
    range of the flange's window the tread lies deeper than the flange, so the window is measured from the flange
    valley's own bottom (it collapsed to one sample and the coarse grid could never contain the patch). The solve
    gives the patch of a start near the answer (the sweep's, warm-started from the neighbouring shift)."""
    from contact_models.sweep import MBENCH, setup_from_files
    st = setup_from_files(MB / "MBench_S1002_v3.prw", MB / "MBench_UIC60_v3.prr", preset="mbench")
    off = 0.5 * (st.wheel_distance - st.rail_distance)
    R0 = st.wheel.nominal_radius
    pose = WheelRailPose(lateral=off + 0.0085, yaw=0.0085 * MBENCH.yaw_per_shift, speed=st.speed,
                         spin=st.speed / R0, radius=R0, side="left")
    rail = st.rail_left.section(0.0)
    deep = solve_pose(st.wheel, rail, pose, st.material, vertical_load=MBENCH.load)
    near = solve_pose(st.wheel, rail, dataclasses.replace(pose, vertical=deep.pose.vertical + 1e-5), st.material,
                      vertical_load=MBENCH.load)
    assert deep.pose.vertical == pytest.approx(near.pose.vertical, abs=1e-7)
    (p,), (q,) = deep.patches, near.patches
    assert p.contact_angle == pytest.approx(q.contact_angle, abs=0.01)
    assert p.normal_force == pytest.approx(q.normal_force, rel=0.01)
    assert p.area == pytest.approx(q.area, rel=0.03)          # a cell of 64 across, each way


# -- Run 2: the sharp gauge corner ---------------------------------------------------------------------
def _run2_right():
    scn_loader = pytest.importorskip("scenarios.loader")
    from scenarios.geometry import rail_surface, wheel_profile
    scn = scn_loader.load_scenario("run2")
    return wheel_profile(scn), rail_surface(scn, "right")


def test_run2_flange_on_the_gauge_corner_is_a_local_hertz_contact():
    """Run 2, outer trailing wheel at s_r = 25 m (mubodyn-like's stored pose and normal force, the report's Fig. 19):
    the flange bears on the gauge corner, which the rail turns through ~1 rad within the patch (vertex radius 0.048 mm;
    0.083 mm on the profile as sampled). The window of its tangent plane used to stop where the rail was inclined
    0.35 rad against it, inside the patch ("contact still reaches the coarse grid's edge after enlarging it").

    The patch is a Hertz contact of the corner (a/b ~ 150): against Hertz with the curvatures at its pressure centre,
    the peak within 11 % (across the patch core, p > 0.87 p_max, the corner's curvature is 7,700-12,100 1/m, and a
    narrow contact's peak goes as kappa^(1/2), 2-D Hertz: +-11 % over that range), the length within 5 % (a cell of
    64 across, 1.6 %, and the same curvature range entering as kappa^(1/6)); the width at least Hertz's, since on
    the field side the patch runs onto the nearly flat rail top."""
    from contact_models.normal.halfspace.geometry import PoseGeometry
    wheel, rail = _run2_right()
    section = rail.section(25.0)
    pose = WheelRailPose(s=25.0, lateral=0.032156, vertical=0.0052257, roll=0.0032660, yaw=-0.0044417,
                         speed=27.87, spin=59.99, radius=0.46, side="right")
    N = 75.904e3
    sol = solve_pose(wheel, section, pose, MAT, normal_force=N)
    (p,) = sol.patches
    assert p.normal_force == pytest.approx(N, rel=1e-9)
    rows = p.mask.any(axis=1)
    assert -0.1e-3 < p.u_r[rows].min() and p.u_r[rows].max() < 0.1e-3     # on the corner (rail slope 0-2 within 0.1 mm)
    r = sol.grids[0].group["deep"]
    kappa = float(PoseGeometry(wheel, section, sol.pose, 2e-5).separation_curvature([p.y_rail])[0])
    H = hertz_contact(math.cos(p.contact_angle) / (2 * r.rolling_radius), 0.5 * kappa, N, MAT)
    assert p.max_pressure == pytest.approx(H.p0, rel=0.11)
    assert p.a == pytest.approx(H.a, rel=0.05)
    assert p.b >= H.b
    # the plane: the wheel's tangent at the patch (the smooth body; the rail under the patch turns through more
    # than 2 MAX_TILT and its slope at the pressure centre moves by 0.1 rad with a 5 um shift of the centre)
    geom = PoseGeometry(wheel, section, sol.pose, 2e-5)
    d = (p.y_rail - sol.pose.lateral) / math.cos(sol.pose.yaw)
    wheel_slope = float(np.interp(d, geom.d, np.gradient(geom.Z, geom.d)))
    assert p.contact_angle == pytest.approx(math.atan(wheel_slope), abs=0.02)
    under = np.arctan(section.slope_at(p.u_r[rows]))
    assert np.ptp(under) > 0.7


def test_a_second_valley_beyond_a_steep_hump_stays_out_of_the_flange_window():
    """Run 1 at 6.5 mm: the flange (gamma 1.21 rad) with the tread nearly touching beyond a hump of the separation
    at u = -33 mm (rail at 0.72 rad there). Solved in the flange's plane the tread valley carries load in the coarse
    solve and the flange grid is sized from both (576 x 77 for a 64-cell patch); its window stops at the hump, so
    the fine grid is the flange patch's: the patch spans most of its rows (64 cells and the margins)."""
    st = _run1()
    sol = solve_pose(st.wheel, st.rail_left.section(0.0), _run1_pose(st, 0.0065), st.material, vertical_load=54.5e3)
    (p,) = sol.patches
    assert p.contact_angle > 1.0
    g = sol.grids[p.group]
    assert np.count_nonzero(p.mask.any(axis=1)) > 0.75 * g.shape[0]
    assert sol.vertical_force == pytest.approx(54.5e3, rel=1e-9)


def test_sharp_edge_peak_pressure_is_resolved():
    """Run 2 centred at 54.5 kN (s_r = 0 of Fig. 19): the tread patch (16 x 2.3 mm) is cut at the gauge corner and
    peaks there, on a zone ~46 um wide. The resolution rule (EDGE_CELLS across the local 2-D Hertz width
    4 p / (E* kappa)) against 12 across: the cell nearest a semi-elliptic peak lies within 1/N of its half-width,
    so each is within 1/(2 N^2) of the converged peak (1.4 % at 6, 0.35 % at 12). Without the rule the 32 cells
    across the patch (70 um) miss the zone. The local theory: the line load the corner carries (rows on the rounded
    part, curvature > 1000 1/m) as a 2-D Hertz contact of the corner's radius (0.085 mm at its sharpest loaded row,
    0.12 mm at the peak's) has a peak between the Hertz peaks of those two radii and a width between their widths
    (8 % margin each way: the half cell of the counted width and the corner not being one circle)."""
    from contact_models.normal.halfspace.resolution import EDGE_CELLS
    wheel, rail = _run2_right()
    section = rail.section(0.0)
    kw = dict(normal_force=54.5e3, cells=32)
    rule = solve_pose(wheel, section, WheelRailPose(vertical=-50e-6), MAT, **kw)
    fine = solve_pose(wheel, section, WheelRailPose(vertical=-50e-6), MAT, edge_cells=12, **kw)
    assert "edge_resolution_capped" not in fine.info
    (p,), (q,) = rule.patches, fine.patches
    bound = 1 / (2 * EDGE_CELLS**2) + 1 / (2 * 12**2)
    assert p.max_pressure == pytest.approx(q.max_pressure, rel=bound)
    assert p.area == pytest.approx(q.area, rel=0.01)
    # the local 2-D Hertz contact of the corner, on the finer solution
    j = int(np.unravel_index(np.argmax(q.pressure), q.pressure.shape)[1])
    col = q.pressure[:, j]
    kappa = -np.asarray(section.curvature_at(q.u_r))
    corner = (col > 0) & (kappa > 1000)
    ds = q.ds * math.cos(q.contact_angle)
    line_load = float(col[corner].sum()) * q.ds
    width = np.count_nonzero(corner) * ds
    r_lo, r_hi = 1 / kappa[corner].max(), 1 / kappa[np.argmax(col)]      # sharpest loaded row; the peak's row
    assert 0.08e-3 < r_lo < r_hi < 0.13e-3
    hz = [(math.sqrt(4 * line_load * r / (math.pi * MAT.E_star)), r) for r in (r_lo, r_hi)]
    p0 = [2 * line_load / (math.pi * b) for b, _ in hz]
    assert min(p0) / 1.08 < q.max_pressure < max(p0) * 1.08
    assert 2 * min(b for b, _ in hz) / 1.08 < width < 2 * max(b for b, _ in hz) * 1.08


def test_warm_started_sweep_equals_cold_solves_on_the_gauge_corner():
    """Run 2's tread patch cut at the gauge corner (s_r = 0), shifts 0, 0.5 and 1 mm in sequence: each shift's lateral
    refinement sized from, and started from, the previous shift's solution (``warm``) against each shift solved on
    its own. Up to the ``cells`` rule the two are the same solve (``base`` identical, so are the creep forces solved
    on it). The refined grids differ (the warm one sized at once, the cold one through halvings of the cell), each
    meeting the resolution rule: the peaks within 1/(2 N^2) of the converged one each (:mod:`.resolution`, the
    sum of the two bounds between them); areas within 1 % (the count of loaded cells: the longitudinal cells,
    1/64 of the patch, are the same; the lateral ones below 1/300 of it); the load exact; the wheel height within
    0.2 % of the approach (a force error 0.25 (2/n)^2 of the midpoint rule, n = 64, on the approach of a contact
    whose force grows with its 3/2 power)."""
    from contact_models.normal.halfspace.resolution import EDGE_CELLS
    pytest.importorskip("scenarios.loader")
    from scenarios.sweep_setup import track_setup
    st = track_setup("run2")
    section = st.rail_left.section(st.s)
    prev = None
    for shift in (0.0, 0.0005, 0.001):
        pose = _run1_pose(st, shift)
        cold = solve_pose(st.wheel, section, pose, st.material, vertical_load=54.5e3)
        warm = solve_pose(st.wheel, section, pose, st.material, vertical_load=54.5e3, warm=prev)
        assert cold.base is not None and warm.base is not None          # the corner is refined in both
        for a, b in zip(cold.base.pressures, warm.base.pressures):
            assert np.array_equal(a, b)
        assert warm.vertical_force == pytest.approx(54.5e3, rel=1e-9)
        assert warm.info["converged"]
        (p,), (q,) = cold.patches, warm.patches
        assert q.max_pressure == pytest.approx(p.max_pressure, rel=2 / (2 * EDGE_CELLS**2))
        assert 13.2e9 < q.max_pressure < 13.8e9       # 13.51 GPa converged at shift 0 (module resolution), +-1.4 %
        assert q.area == pytest.approx(p.area, rel=0.01)
        assert warm.pose.vertical == pytest.approx(cold.pose.vertical, abs=2e-3 * q.approach)
        prev = warm


def test_refined_and_unrefined_agree_where_no_corner_is_in_the_patch():
    """Run 1 (smooth profiles): the sharp-curvature rule asks for nothing, so the solve with it is the solve without
    it (``edge_cells=0``), bit for bit, on the tread and on the flange; a warm start changes nothing there."""
    st = _run1()
    for shift in (0.0, 0.0065):
        pose = _run1_pose(st, shift)
        a = solve_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3)
        b = solve_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3, edge_cells=0)
        c = solve_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3, warm=a)
        assert a.base is None
        for x in (b, c):
            assert x.pose.vertical == a.pose.vertical
            assert all(np.array_equal(p, q) for p, q in zip(a.pressures, x.pressures))
