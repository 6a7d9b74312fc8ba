"""Kik-Piotrowski patches: geometry closed forms, Hertz limit, multiple patches, split/merge continuity."""

import math

import numpy as np
import pytest

from contact_models.geometry.interference import InterferenceGeometry
from contact_models.geometry.profiles import Profile, WheelProfile
from contact_models.normal.hertz import hertz_from_approach
from contact_models.normal.kik_piotrowski import (kik_piotrowski, line_kernel, strip_influence,
                                                  strip_influence_fast)
from contact_models.normal.kp_closed_form import (STRIP_AREA_ERROR, STRIP_FORCE_ERROR, hertz_eps, kp_vs_hertz,
                                                  strip_area_error, strip_force_error)
from contact_models.types import Material

R0 = 0.46
MAT = Material()


def crown(R, half=0.03, n=1201, centre=0.0):
    u = np.linspace(-half, half, n)
    return Profile(u=u, z=np.sqrt(R**2 - (u - centre) ** 2) - R, name=f"crown {R}")


def wheel(R_lat=np.inf, half=0.04, n=801):
    u = np.linspace(-half, half, n)
    z = np.zeros_like(u) if not np.isfinite(R_lat) else R_lat - np.sqrt(R_lat**2 - u**2)
    return WheelProfile(u=u, z=z, nominal_radius=R0, name="wheel")


def solve(geo, lateral=0.0, vertical=0.0, roll=0.0, **kw):
    sep, regs = geo.interference(lateral, vertical, roll)
    return [kik_piotrowski(sep, r, MAT, **kw) for r in regs]


def test_line_kernel_matches_quadrature():
    from scipy.integrate import quad
    for L, d in [(1e-3, 1e-4), (1e-3, 1e-2), (2e-3, 3e-3), (1e-3, 1e-6)]:
        ex = quad(lambda x: math.sqrt(L * L - x * x) / math.sqrt(x * x + d * d), -L, L, points=[0], limit=200)[0]
        assert float(line_kernel(L, d)) == pytest.approx(ex, rel=1e-7)


def test_numba_influence_matches_numpy_version():
    y = np.arange(-40, 41) * 1e-4
    L = np.sqrt(np.maximum(4e-6 * (1 - (y / 4e-3) ** 2), 0.0))
    tgt = np.array([0, 10, 40, 41, 70])
    np.testing.assert_allclose(strip_influence_fast(y, L, 1e-4, tgt), strip_influence(y, L, 1e-4, tgt), rtol=1e-9)


@pytest.mark.parametrize("R_lat, R_rail", [(np.inf, 0.3), (0.5, 0.3), (np.inf, 0.08)])
def test_patch_is_the_eps_section_of_the_hertz_gap(R_lat, R_rail):
    """On a quadratic gap A x^2 + B y^2 the KP patch is the ellipse of semi-axes sqrt(eps delta/A), sqrt(eps delta/B)."""
    geo = InterferenceGeometry(wheel(R_lat), crown(R_rail), du=5e-5)
    delta = 60e-6
    (sol,) = solve(geo, vertical=-delta)
    (p,) = sol.patches
    A = 1 / (2 * R0)
    B = 0.5 * (1 / R_rail + (1 / R_lat if np.isfinite(R_lat) else 0.0))
    assert p.length / 2 == pytest.approx(math.sqrt(0.55 * delta / A), rel=2e-3)
    assert p.width / 2 == pytest.approx(math.sqrt(0.55 * delta / B), rel=3e-3)
    assert p.area == pytest.approx(math.pi * 0.55 * delta / math.sqrt(A * B), rel=1e-2)


def test_kp_closed_forms_against_an_independent_quadrature():
    """kp_vs_hertz's force ratio (elliptic integrals) equals the Boussinesq centre displacement of KP's pressure
    integrated numerically: int_0^rho sqrt(1 - s^2/rho^2) ds = pi rho/4, so the centre displacement of
    p0 sqrt(1 - x^2/a^2 - y^2/b^2) is p0/(4 E*) int_0^2pi rho(theta) dtheta, a 1-D quadrature; against the
    exact Hertz force. eps_x against the facts table (section 5), eps_x + eps_y = 1."""
    from scipy.integrate import quad

    delta = 1e-5
    for ab in (1.0, 0.652, 0.2, 0.01, 5.0):
        A, B = ab, 1.0
        av, bv = math.sqrt(0.55 * delta / A), math.sqrt(0.55 * delta / B)
        ring = quad(lambda t: 1.0 / math.sqrt(math.cos(t) ** 2 / av**2 + math.sin(t) ** 2 / bv**2), 0.0, 2 * math.pi,
                    limit=400, epsrel=1e-12)[0]
        p0 = delta * MAT.E_star / (ring / 4.0)
        N_kp = 2.0 / 3.0 * math.pi * av * bv * p0
        r = kp_vs_hertz(A, B, 0.55)
        assert r.force == pytest.approx(N_kp / hertz_from_approach(A, B, delta, MAT).N, rel=1e-9)
        assert r.area == pytest.approx(0.55 / math.sqrt(r.eps_x * r.eps_y), rel=1e-12)
        assert r.eps_x + r.eps_y == pytest.approx(1.0, abs=1e-9)
        assert r.area_at_force == pytest.approx(r.area * r.force ** (-2 / 3), rel=1e-12)
    for ab, ex in ((1.0, 0.500), (0.5, 0.557), (0.2, 0.626), (0.1, 0.669), (0.01, 0.768)):
        assert hertz_eps(ab, 1.0)[0] == pytest.approx(ex, abs=6e-4)
    assert kp_vs_hertz(1.0, 1.0).force == pytest.approx(math.sqrt(1.1), rel=1e-9)   # circle: sqrt(eps/0.5)


def test_strip_sum_error_bounds():
    """STRIP_AREA_ERROR / STRIP_FORCE_ERROR bound the midpoint strip sums of sqrt(1 - y^2/b^2) (area) and
    1 - y^2/b^2 (force) over every position of the patch edge between strips (grid centred at the deepest
    point, as KP's), for w/b up to 0.5; and they are not loose by more than a third (the worst case found
    is within 3/4 of each)."""
    worst_a = worst_f = 0.0
    for q in (0.02, 0.05, 0.1, 0.2, 0.35, 0.5):
        y = np.arange(-200, 201) * q
        for t in np.linspace(0.0, 1.0, 101):
            b = 1.0 + t * q
            f = np.clip(1.0 - (y / b) ** 2, 0.0, None)
            ea = abs(np.sqrt(f).sum() * q / (0.5 * math.pi * b) - 1) / q**1.5
            ef = abs(f.sum() * q / (4.0 * b / 3.0) - 1) / q**2
            assert ea <= STRIP_AREA_ERROR and ef <= STRIP_FORCE_ERROR
            worst_a, worst_f = max(worst_a, ea), max(worst_f, ef)
    assert worst_a > 0.75 * STRIP_AREA_ERROR and worst_f > 0.75 * STRIP_FORCE_ERROR


@pytest.mark.parametrize("band", [0.0, 0.05])
@pytest.mark.parametrize("R_lat, R_rail, delta", [(np.inf, 0.3, 20e-6), (np.inf, 0.3, 100e-6),
                                                  (0.5, 0.3, 50e-6), (np.inf, 0.08, 50e-6)])
def test_hertz_limit_is_the_kp_closed_form(R_lat, R_rail, delta, band):
    """KP (eps = 0.55) vs Hertz at the same approach on circular profiles (A/B = 0.17..0.65) is the method's
    closed form (kp_closed_form.kp_vs_hertz: force +3.4..+4.8 %, area +10..+14 %, length sqrt(0.55/eps_x),
    width sqrt(0.55/eps_y)). Margins: the strip sums (du = 0.05 mm, w/b_v <= 0.024: area <= 0.15 %, force
    <= 0.02 %), plus 0.5 % on the force for the top band (< 0.5 %, kik_piotrowski) and the quadrature of
    the strip influence, 0.1 % on the area for the sampled circles (quartic term < 1e-4)."""
    geo = InterferenceGeometry(wheel(R_lat), crown(R_rail), du=5e-5)
    (sol,) = solve(geo, vertical=-delta, band=band)
    (p,) = sol.patches
    A = 1 / (2 * R0)
    B = 0.5 * (1 / R_rail + (1 / R_lat if np.isfinite(R_lat) else 0.0))
    H = hertz_from_approach(A, B, delta, MAT)
    r = kp_vs_hertz(A, B, 0.55)
    b_v = math.sqrt(0.55 * delta / B)
    assert sol.normal_force / H.N == pytest.approx(r.force, rel=strip_force_error(5e-5, b_v) + 0.005)
    assert p.area / H.area == pytest.approx(r.area, rel=strip_area_error(5e-5, b_v) + 0.001)
    assert p.length / 2 / H.a == pytest.approx(r.length, rel=3e-3)
    assert p.width / 2 / H.b == pytest.approx(r.width, rel=3e-3)
    a_eq, b_eq = p.equivalent_ellipse
    assert math.pi * a_eq * b_eq == pytest.approx(p.area)
    assert b_eq == pytest.approx(p.width / 2)


def test_inclined_contact_uses_normal_curvature_cos_gamma_over_R():
    """Convex wheel on a crown, shifted so that the contact sits at ~0.35 rad: Hertz in the tangent plane."""
    Rw, Rr = 0.1, 0.1
    geo = InterferenceGeometry(wheel(Rw, half=0.06, n=1201), crown(Rr, half=0.05, n=2001), du=5e-5)
    lat, vert = 0.0, -60e-6
    # move the wheel circle centre onto the line through the crown centre at angle g
    g = 0.35
    dist = Rw + Rr - 80e-6
    cw = np.array([-dist * math.sin(g), -Rr + dist * math.cos(g)])
    lat, vert = cw[0], cw[1] - Rw
    sep = geo.separation(lat, vert)
    (r,) = geo.normal_regions(sep, split="intervals")
    assert r.contact_angle == pytest.approx(g, abs=1e-3)
    assert r.normal_penetration == pytest.approx(80e-6, rel=3e-3)
    sol = kik_piotrowski(sep, r, MAT)
    R_roll = R0 - float(geo.wheel.z_at(r.u_wheel))
    A = math.cos(g) / (2 * R_roll)
    B = 0.5 * (1 / Rw + 1 / Rr)
    # KP's closed forms at this A/B (0.10) and the region's own normal penetration: force +2.5 %, area +16.7 %.
    # Margins as on the circles above: the strip sums (w = du/cos(g), w/b_v = 0.025: force 0.02 %, area 0.15 %),
    # the top band and the influence quadrature (0.5 % on the force), the crossed circles' quartic gap terms
    # ((b_v/2R)^2 ~ 1e-4) and the tangent-plane projection of the sampled profiles (0.1 % on the area)
    d0 = r.normal_penetration
    H = hertz_from_approach(A, B, d0, MAT)
    r_kp = kp_vs_hertz(A, B)
    w, b_v = 5e-5 / math.cos(g), math.sqrt(0.55 * d0 / B)
    assert sol.normal_force / H.N == pytest.approx(r_kp.force, rel=strip_force_error(w, b_v) + 0.005)
    assert sol.patches[0].area / H.area == pytest.approx(r_kp.area, rel=strip_area_error(w, b_v) + 0.001)
    assert sol.patches[0].length / 2 == pytest.approx(math.sqrt(0.55 * 80e-6 / A), rel=5e-3)


def two_crowns(c=0.012, dz=5e-6, R=0.3, R2=None):
    R2 = R if R2 is None else R2
    u = np.linspace(-0.03, 0.03, 2401)
    z1 = np.sqrt(R**2 - (u + c) ** 2) - R
    z2 = np.sqrt(R2**2 - (u - c) ** 2) - R2 - dz
    return Profile(u=u, z=np.maximum(z1, z2), name="two crowns")


def test_two_interference_regions_give_two_independent_patches():
    geo = InterferenceGeometry(wheel(), two_crowns())
    sols = solve(geo, vertical=-40e-6)
    assert len(sols) == 2 and all(len(s.patches) == 1 for s in sols)
    # each is the single-crown solution for its own penetration
    single = InterferenceGeometry(wheel(), crown(0.3))
    for s, d in zip(sols, (40e-6, 35e-6)):
        (ref,) = solve(single, vertical=-d)
        assert s.normal_force == pytest.approx(ref.normal_force, rel=5e-3)
        assert s.patches[0].u_max == pytest.approx(-0.012 if d == 40e-6 else 0.012, abs=1e-6)


def test_no_contact_without_penetration():
    geo = InterferenceGeometry(wheel(), crown(0.3))
    assert solve(geo, vertical=1e-6) == []


def test_split_and_merge_inside_one_region_is_continuous():
    """Two crowns 6 mm apart (valley 15 um): for 15 um < delta0 < 15/0.55 um one interference, two patches."""
    geo = InterferenceGeometry(wheel(), two_crowns(c=0.003, dz=0.0), du=5e-5)
    s = 0.3 - math.sqrt(0.3**2 - 0.003**2)
    deltas = np.linspace(s * 1.1, s / 0.55 * 1.4, 121)
    N, area, npatch = [], [], []
    for d in deltas:
        (sol,) = solve(geo, vertical=-d)
        N.append(sol.normal_force)
        area.append(sol.area)
        npatch.append(len(sol.patches))
    N, area, npatch = map(np.asarray, (N, area, npatch))
    assert npatch[0] == 2 and npatch[-1] == 1  # the split happens inside the sweep
    k = int(np.argmax(npatch == 1))
    assert deltas[k] == pytest.approx(s / 0.55, rel=0.02)
    for y in (N, area):
        dy = np.abs(np.diff(y))
        # no jump: the step across the split is like its neighbours (smooth growth)
        assert dy[k - 1] < 2.0 * np.median(dy[max(k - 10, 0):k + 10])
        assert np.all(np.diff(y) > 0)


def test_lobe_swap_is_continuous_with_band_and_jumps_without():
    """Crowns of radii 0.3 and 0.15 m at the same height, one interference with two patches;
    rolling the wheel swaps the deeper lobe at roll = 0. KP's single-point condition (band = 0)
    jumps there by ~9 %; the weighted band condition shrinks with the step (continuous)."""
    geo = InterferenceGeometry(wheel(), two_crowns(c=0.003, dz=0.0, R2=0.15), du=5e-5)

    def force(roll, band):
        sols = solve(geo, vertical=-25e-6, roll=roll, band=band)
        assert len(sols) == 1 and len(sols[0].patches) == 2
        return sols[0].normal_force

    N = force(0.0, 0.05)
    for h in (1e-6, 1e-7):
        jump_kp = abs(force(h, 0.0) - force(-h, 0.0))
        jump_band = abs(force(h, 0.05) - force(-h, 0.05))
        assert jump_kp > 0.05 * N
        assert jump_band < 2e-3 * N * (h / 1e-6)  # ~ slope x 2h: vanishes with the step


# -- one patch per maximum (MUBODyn-like extended KP) ------------------------------------------
from contact_models.normal.kp_per_maximum import kp_patches_per_maximum  # noqa: E402


def _overlap(geo, vertical, lateral=0.0):
    sep = geo.separation(lateral, vertical)
    d, uh, _ = geo.normal_overlap(sep, sep.lo, sep.hi)
    R = np.interp(uh, sep.u[sep.lo:sep.hi], sep.radius[sep.lo:sep.hi])
    return sep, d, R, np.arctan(geo.slope_rail[sep.lo:sep.hi])


def test_per_maximum_patch_is_the_kp_ellipse_on_hertzian_geometry():
    geo = InterferenceGeometry(wheel(0.5), crown(0.3), du=5e-5)
    delta = 60e-6
    sep, d, R, gam = _overlap(geo, -delta)
    (p,) = kp_patches_per_maximum(d, R, gam, geo.du)
    A, B = 1 / (2 * R0), 0.5 * (1 / 0.3 + 1 / 0.5)
    assert p.separation_weight == 1.0 and p.parent is None
    assert p.delta == pytest.approx(delta, rel=1e-3)
    assert p.virtual_penetration == pytest.approx(0.55 * p.delta)
    assert p.width / 2 == pytest.approx(math.sqrt(0.55 * delta / B), rel=3e-3)
    assert p.area == pytest.approx(math.pi * 0.55 * delta / math.sqrt(A * B), rel=1e-2)
    assert p.own_area == pytest.approx(p.area) and p.own_width == pytest.approx(p.width)


def test_per_maximum_separate_lobes_are_independent_and_fusion_changes_nothing():
    """Two crowns 24 mm apart: pressing until their interference intervals fuse leaves both patches KP-exact."""
    geo = InterferenceGeometry(wheel(), two_crowns(c=0.012, dz=5e-6), du=5e-5)
    for vertical in (-40e-6, -300e-6):  # separate intervals, then one interval (the valley is ~0.24 mm deep)
        sep, d, R, gam = _overlap(geo, vertical)
        ps = kp_patches_per_maximum(d, R, gam, geo.du)
        assert len(ps) == 2 and all(p.separation_weight == 1.0 for p in ps)
        for p in ps:
            assert p.threshold == pytest.approx(0.45 * p.delta)
    assert len(geo.regions(geo.separation(0.0, -300e-6))) == 1


def bump_rail(hb, c=0.006, sig=0.8e-3):
    """Crown R = 0.3 m with a Gaussian bump of height hb [m] on its flank at u = c."""
    u = np.linspace(-0.03, 0.03, 2401)
    return Profile(u=u, z=np.sqrt(0.09 - u**2) - 0.3 + hb * np.exp(-0.5 * ((u - c) / sig) ** 2))


def test_per_maximum_sinking_maximum_fades_out_continuously():
    """Lowering the bump makes its maximum sink into the crown's. Its weight falls from 1, its patch
    shrinks to nothing, and the total area passes through the disappearance without a jump."""
    w0 = wheel()
    ws, areas, counts = [], [], []
    for hb in np.linspace(55e-6, 22e-6, 67):
        geo = InterferenceGeometry(w0, bump_rail(hb), du=5e-5)
        sep, d, R, gam = _overlap(geo, -40e-6)  # crown top at z = 0, bump top lower
        ps = kp_patches_per_maximum(d, R, gam, geo.du)
        counts.append(len(ps))
        ws.append(min(p.separation_weight for p in ps) if len(ps) == 2 else 0.0)
        areas.append(sum(p.area for p in ps))
    ws, areas, counts = map(np.asarray, (ws, areas, counts))
    assert counts[0] == 2 and counts[-1] == 1
    assert ws[0] == 1.0 and 0.0 < ws[counts == 2].min() < 0.5
    assert np.all(np.diff(ws[counts == 2]) <= 1e-12)  # monotone hand-over
    k = int(np.argmax(counts == 1))
    da = np.abs(np.diff(areas))
    assert da[k - 1] <= da[k - 6:k - 1].max()  # no jump when the second patch disappears
