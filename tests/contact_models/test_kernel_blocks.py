"""The compiled building blocks the kernels compose, each against its NumPy/scipy statement: the rail along s
(rail_track), detection and the normal overlap (geometry.detection, geometry.normal_overlap vs
InterferenceGeometry), the KP patches
per maximum (normal.kp_per_maximum: compiled vs kp_patches_per_maximum) and the row layout contract."""

import dataclasses
import math

import numpy as np
import pytest

from contact_models.geometry.detection import (C_U, CURVE_ROWS, N_REGION, R_ANGLE, R_PEN, R_START, R_STOP, R_U,
                                               R_UW, intervals, separation, separation_window, wheel_arrays,
                                               wheel_chunks)
from contact_models.geometry.normal_overlap import normal_overlap
from contact_models.geometry.interference import InterferenceGeometry
from contact_models.geometry.profiles import ConstantRail, RailSurface
from contact_models.geometry.rail_track import (BLK, _section_at, block_max, pack_rail, rail_height_at,
                                                rail_section, spline_point)
from contact_models.kernel import PATCH_COLUMNS
from contact_models.testing import circular_rail
from contact_models.types import ContactPatch


@pytest.fixture(scope="module")
def run1():
    from scenarios.geometry import rail_surface, wheel_profile
    from scenarios.loader import load_scenario

    scn = load_scenario("run1")
    return wheel_profile(scn), rail_surface(scn, "right")


def test_patch_columns_are_contact_patch_fields_in_order():
    """patches_from_rows builds ContactPatch positionally from a row: the layout must stay the dataclass's."""
    names = tuple(f.name for f in dataclasses.fields(ContactPatch))
    assert names[:len(PATCH_COLUMNS)] == PATCH_COLUMNS


@pytest.mark.parametrize("interp", ["spline", "linear"])
def test_rail_track_is_the_crossing_surface_section_by_section(interp):
    """Points representation of the Run 3 crossing: at any s (before, inside and after the crossing,
    between and at sampled sections) the packed rail gives Profile.z_at/slope_at of rail.section(s) on
    the same grid (1e-12 m, 1e-9 slope: the kernel's natural spline vs scipy's), its curvature and
    the heights of another section (the rise) to the same round-off."""
    from scenarios.geometry import rail_surface
    from scenarios.loader import load_scenario

    rail = rail_surface(load_scenario("run3"), "right", interpolation=interp)
    du = 2e-4
    tr = pack_rail(rail, du)
    for s in (-1.0, 0.0, 0.3, 0.6195, 0.62, 0.9, 0.95123, 1.6, 2.0):
        sec = rail.section(s)
        n = max(int(math.ceil((sec.u_max - sec.u_min) / du)) + 1, 4)
        u = np.linspace(sec.u_min, sec.u_max, n)
        got = rail_section(tr, s)
        np.testing.assert_allclose(got[0], u, rtol=0, atol=1e-15)
        np.testing.assert_allclose(got[1], sec.z_at(u), rtol=0, atol=1e-12)
        np.testing.assert_allclose(got[2], sec.slope_at(u), rtol=0, atol=1e-9)
        t = 0.5 * (sec.u_min + sec.u_max)
        assert spline_point(got, t)[2] == pytest.approx(float(sec.curvature_at(t)), rel=1e-6, abs=1e-9)
        nxt = rail.section(s + 1e-3)
        t = 0.5 * (nxt.u_min + nxt.u_max)
        assert rail_height_at(tr, s + 1e-3, t, False) == pytest.approx(float(nxt.z_linear(t)), abs=1e-12)
        assert rail_height_at(tr, s + 1e-3, t, True) == pytest.approx(float(nxt.z_at(t)), abs=1e-12)
        assert math.isnan(rail_height_at(tr, s + 1e-3, nxt.u_max + 1e-3, True))   # outside the section


def test_rail_track_grid_representation_of_any_variable_rail():
    """A variable rail without point segments: its sampled sections on their common grid, linear in s
    (exact for a rail rising linearly between its samples), held at the ends."""
    class Rising(RailSurface):
        def section(self, s):
            return circular_rail(dz=1e-4 * min(max(s, 0.0), 1.0))

        @property
        def s_range(self):
            return (0.0, 1.0)

        @property
        def sampled_s(self):
            return np.linspace(0.0, 1.0, 3)

    rail = Rising()
    tr = pack_rail(rail, 1e-4)
    for s in (-0.5, 0.0, 0.37, 0.5, 1.0, 2.0):
        u, z, sl, *_ = rail_section(tr, s)
        sec = rail.section(s)
        np.testing.assert_allclose(z, sec.z_at(u), rtol=0, atol=1e-12)
        np.testing.assert_allclose(sl, sec.slope_at(u), rtol=0, atol=1e-9)
        fast = rail_section(tr, s)   # the inlined entry is the compiled section on a variable rail too
        assert all(np.array_equal(a, b) for a, b in zip(fast, _section_at(tr, s)))
    const = pack_rail(ConstantRail(profile=circular_rail()), 1e-4)
    assert rail_section(const, 5.0)[0] is rail_section(const, -3.0)[0]   # one section, no work per call
    fast = rail_section(const, 5.0)   # the packed section itself
    assert fast[0] is const[2][0] and all(np.array_equal(a, b) for a, b in zip(fast, const[2]))


def test_detection_equals_interference_geometry(run1):
    """separation + intervals (compiled) give InterferenceGeometry's separation and regions on random
    Run 1 poses with roll and yaw (g to 1e-12 m, region points to 1e-9)."""
    wheel, rail = run1
    geo = InterferenceGeometry(wheel, rail.section(0.0), du=1e-4)
    w = wheel_arrays(geo)
    n = geo.u.size
    g = np.zeros(n)
    curve = np.zeros((CURVE_ROWS, w[0].size))
    regs = np.zeros((8, N_REGION))
    rng = np.random.default_rng(3)
    for _ in range(30):
        lat, vert = rng.uniform(-0.008, 0.0075), rng.uniform(-1e-4, 3e-5)
        roll, yaw = rng.uniform(-5e-3, 5e-3), rng.uniform(-5e-3, 5e-3)
        sep = geo.separation(lat, vert, roll, yaw)
        lo, hi, m = separation(w, lat, vert, roll, yaw, geo.u, geo.z_rail, geo.slope_rail, g, curve)
        assert (lo, hi) == (sep.lo, sep.hi)
        np.testing.assert_allclose(g[lo:hi], sep.g[lo:hi], rtol=0, atol=1e-12)
        ref = geo.regions(sep)
        nr = intervals(g, lo, hi, geo.u, geo.z_rail, geo.slope_rail, curve, m, yaw, regs)
        assert nr == len(ref)
        for r, q in zip(regs[:nr], ref):
            assert (int(r[R_START]), int(r[R_STOP])) == (q.start, q.stop)
            assert r[R_U] == pytest.approx(q.u_rail, abs=1e-12) and r[R_PEN] == pytest.approx(q.penetration, abs=1e-12)
            assert r[R_ANGLE] == pytest.approx(q.contact_angle, abs=1e-9)
            assert r[R_UW] == pytest.approx(q.u_wheel, abs=1e-9)
        if ref:
            a, b = max(ref[0].start - 2, sep.lo), min(ref[-1].stop + 2, sep.hi)
            d0, uh0, F0 = geo.normal_overlap(sep, a, b)
            d, uh, F, W, dW = (np.zeros(n) for _ in range(5))
            normal_overlap(g, geo.z_rail, geo.slope_rail, geo.u, lo, hi, a, b, d, uh, F, W, dW)
            np.testing.assert_allclose(d[:b - a], d0, rtol=0, atol=1e-12)
            np.testing.assert_allclose(F[:b - a], F0, rtol=0, atol=1e-8)
    assert curve[C_U, 0] != 0.0


def _bounds(z, slope):
    """The block (BLK points) maxima of z and |slope| that separation_window reads."""
    n = z.size
    nb = (n + BLK - 1) // BLK
    zb, sb = np.zeros(nb), np.zeros(nb)
    block_max(z, slope, n, zb, sb)
    return zb, sb


def _poses(rng, k):
    """Random wheel poses over the whole contact range: lateral +-10 mm, from 60 um clear to 0.3 mm deep,
    every fourth with a large roll (up to the 1:20 cant) and yaw (curving), every seventh without roll or yaw;
    then as many far beyond the physical range (roll up to 1 rad, yaw 0.1 rad, lateral +-20 mm), where the
    flange overhangs the tread and the curve folds over the contact (the folding guard's start is tested)."""
    for i in range(k):
        big = i % 4 == 0
        roll = rng.uniform(-0.05, 0.05) if big else rng.uniform(-4e-3, 4e-3)
        yaw = rng.uniform(-0.02, 0.02) if big else rng.uniform(-4e-3, 4e-3)
        if i % 7 == 0:
            roll, yaw = 0.0, 0.0
        yield rng.uniform(-0.010, 0.010), rng.uniform(-3e-4, 6e-5), roll, yaw
    for i in range(k):
        yield rng.uniform(-0.02, 0.02), rng.uniform(-5e-4, 6e-5), rng.uniform(-1.0, 1.0), rng.uniform(-0.1, 0.1)


@pytest.mark.parametrize("run", ["run1", "run2", "run3"])
def test_windowed_separation_is_the_separation_wherever_negative(run):
    """separation_window computes only the wheel samples that can reach the rail; wherever the full
    separation is negative it must give the same g bit for bit (the window changes which samples are
    computed, not how), and so the same intervals records (exact, curve interpolation included). Checked
    against the compiled separation and the uncompiled oracles: InterferenceGeometry's NumPy separation
    (1e-12 m, as test_detection_equals_interference_geometry) and separation_window's own Python source
    (bit for bit). Both rails of Runs 1-3, on Run 3 sections before, inside and after the crossing, random
    poses with roll and yaw; the packed rail's block maxima are those of its section."""
    from scenarios.geometry import rail_surface, wheel_profile
    from scenarios.loader import load_scenario

    scn = load_scenario(run)
    wheel = wheel_profile(scn)
    rng = np.random.default_rng({"run1": 11, "run2": 12, "run3": 13}[run])
    s_values = (0.0, 0.3, 0.62, 0.95123, 1.6) if run == "run3" else (0.0,)
    regs, regs_w = np.zeros((8, N_REGION)), np.zeros((8, N_REGION))
    n_neg = 0
    for side in ("right", "left"):
        rail = rail_surface(scn, side)
        track = pack_rail(rail, 1e-4)
        for s in s_values:
            sec = rail_section(track, s)
            for got, want in zip(sec[7:9], _bounds(sec[1], sec[2])):
                np.testing.assert_array_equal(got, want)
            geo = InterferenceGeometry(wheel, rail.section(s), du=1e-4)
            w = wheel_arrays(geo)
            chunks = wheel_chunks(w)
            u, zr, sl = geo.u, geo.z_rail, geo.slope_rail
            zb, sb = _bounds(zr, sl)
            n = u.size
            g, gw = np.zeros(n), np.zeros(n)
            curve, curve_w = np.zeros((CURVE_ROWS, w[0].size)), np.zeros((CURVE_ROWS, w[0].size))
            work = np.zeros((2, chunks[1].size + 1))
            for k, (lat, vert, roll, yaw) in enumerate(_poses(rng, 60)):
                lo, hi, m = separation(w, lat, vert, roll, yaw, u, zr, sl, g, curve)
                gw[:] = np.nan   # separation_window writes g[lo:hi] only
                low, hiw, mw = separation_window(w, chunks, lat, vert, roll, yaw, u, zr, sl, zb, sb, gw,
                                                 curve_w, work)
                neg = np.flatnonzero(g < 0.0)
                n_neg += neg.size
                if neg.size:
                    assert mw > 0 and low <= neg[0] and neg[-1] < hiw
                    np.testing.assert_array_equal(gw[neg], g[neg])
                    np.testing.assert_array_equal(gw[low:hiw] < 0.0, g[low:hiw] < 0.0)
                    np.testing.assert_allclose(gw[neg], geo.separation(lat, vert, roll, yaw).g[neg], rtol=0,
                                               atol=1e-12)
                    nr = intervals(g, lo, hi, u, zr, sl, curve, m, yaw, regs)
                    assert intervals(gw, low, hiw, u, zr, sl, curve_w, mw, yaw, regs_w) == nr
                    np.testing.assert_array_equal(regs_w[:nr], regs[:nr])
                elif mw > 0:
                    assert not np.any(gw[low:hiw] < 0.0)
                if k % 5 == 0:   # the Python source of the window (its compiled helpers) gives the same
                    g2 = np.full(n, np.nan)
                    c2 = np.zeros_like(curve_w)
                    got = separation_window.py_func(w, chunks, lat, vert, roll, yaw, u, zr, sl, zb, sb, g2,
                                                    c2, np.zeros_like(work))
                    assert got == (low, hiw, mw)
                    np.testing.assert_array_equal(g2[low:hiw], gw[low:hiw])
                    np.testing.assert_array_equal(c2[:, :mw], curve_w[:, :mw])
    assert n_neg > 1000   # the poses do reach the rail


@pytest.mark.parametrize("run", ["run1", "run2"])
def test_the_window_trimmed_to_sub_chunks_lies_inside_the_chunks_one_and_keeps_every_interval(run):
    """separation_window trims its first and last chunk to the sub-chunks that can reach the rail: the window
    (wheel samples and grid points) lies inside the one of whole chunks (one sub-chunk per chunk), every negative
    separation is the same bit for bit and so are the intervals; on these poses it is narrower on average."""
    from scenarios.geometry import rail_surface, wheel_profile
    from scenarios.loader import load_scenario

    scn = load_scenario(run)
    rail = rail_surface(scn, "right")
    geo = InterferenceGeometry(wheel_profile(scn), rail.section(0.0), du=1e-4)
    w = wheel_arrays(geo)
    u, zr, sl = geo.u, geo.z_rail, geo.slope_rail
    zb, sb = _bounds(zr, sl)
    subs, whole = wheel_chunks(w), wheel_chunks(w, n_sub=1)
    assert subs[0] == whole[0] and subs[4] * 5 == subs[0] and whole[4] == whole[0]
    n = u.size
    rng = np.random.default_rng(21)
    widths = []
    for lat, vert, roll, yaw in _poses(rng, 60):
        out = []
        for chunks in (subs, whole):
            g, curve = np.full(n, np.nan), np.zeros((CURVE_ROWS, w[0].size))
            regs = np.zeros((8, N_REGION))
            lo, hi, m = separation_window(w, chunks, lat, vert, roll, yaw, u, zr, sl, zb, sb, g, curve,
                                          np.zeros((2, chunks[1].size + 1)))
            nr = intervals(g, lo, hi, u, zr, sl, curve, m, yaw, regs) if m > 0 else 0
            out.append((lo, hi, m, g, regs[:nr].copy()))
        (lo, hi, m, g, regs), (lo1, hi1, m1, g1, regs1) = out
        if m1 == 0:
            assert m == 0
            continue
        assert m <= m1 and (m == 0 or lo1 <= lo <= hi <= hi1)
        neg = np.flatnonzero(g1[lo1:hi1] < 0.0) + lo1
        np.testing.assert_array_equal(g[neg], g1[neg])
        np.testing.assert_array_equal(regs, regs1)
        widths.append((m, m1))
    assert len(widths) > 20 and np.mean([a for a, _ in widths]) < np.mean([b for _, b in widths])


def test_kp_per_maximum_equals_the_reference():
    """The compiled KP patches per maximum against kp_patches_per_maximum on overlaps with one, two and
    three maxima, merging and separate (thresholds, weights, areas, widths, memberships to 1e-12)."""
    from contact_models.normal.kp_per_maximum import kp_patches_per_maximum
    from contact_models.normal.kp_per_maximum import (MP_AREA, MP_OWN_AREA, MP_PARENT, MP_PEAK, MP_THRESHOLD,
                                                      MP_WEIGHT, MP_WIDTH, N_MP, kp_per_maximum)

    x = np.linspace(-0.02, 0.02, 401)
    du = x[1] - x[0]
    R, gam = np.full(x.size, 0.46), 0.2 * np.sin(30 * x)
    rng = np.random.default_rng(0)
    cases = [40e-6 - 0.2 * x**2]
    for _ in range(20):
        c = rng.uniform(-0.015, 0.015, 3)
        h = rng.uniform(5e-6, 50e-6, 3)
        cases.append(np.max([hk - 0.3 * (x - ck) ** 2 for hk, ck in zip(h, c)], axis=0))
    for d in cases:
        ref = kp_patches_per_maximum(d, R, gam, du, eps=0.55)
        n = d.size
        mp, member = np.zeros((8, N_MP)), np.zeros((8, n))
        L, cw, La2, t = (np.zeros(n) for _ in range(4))
        k = kp_per_maximum(d, R, gam, n, du, 0.55, mp, member, L, cw, La2, t)
        assert k == len(ref)
        for r, q, mem in zip(mp[:k], ref, member[:k]):
            assert int(r[MP_PEAK]) == q.i_peak and r[MP_THRESHOLD] == pytest.approx(q.threshold, abs=1e-15)
            assert r[MP_WEIGHT] == pytest.approx(q.separation_weight, abs=1e-12)
            assert int(r[MP_PARENT]) == (-1 if q.parent is None else q.parent)
            assert r[MP_AREA] == pytest.approx(q.area, rel=1e-12) and r[MP_WIDTH] == pytest.approx(q.width, rel=1e-12)
            assert r[MP_OWN_AREA] == pytest.approx(q.own_area, rel=1e-12)
            np.testing.assert_array_equal(np.flatnonzero(mem), q.index)
            np.testing.assert_allclose(mem[q.index], q.weight, rtol=1e-12)
            np.testing.assert_allclose(L[q.index], q.half_length, rtol=1e-12)


@pytest.mark.parametrize("name", ["voco-like", "kp-fastsim", "hertz-simple", "mubodyn-like"])
def test_kernels_refuse_more_patches_than_the_buffer_has_rows(name, tmp_path):
    """Two crowns give two patches: with a one-row buffer every kernel returns an error code (never writes
    past the buffer, never drops a patch silently), and the code has a message."""
    from contact_models.kernel import N_PATCH, pose_row
    from contact_models.registry import create
    from contact_models.testing import _geometries, _pose

    wheel, rail = _geometries()["two"]
    m = create(name, **({"cache_dir": str(tmp_path)} if name == "voco-like" else {})).prepare(wheel, rail)
    k = m.kernel()
    row = pose_row(_pose(vertical=-20e-6))
    assert k.fn(row, k.data, np.zeros((2, N_PATCH))) == 2
    code = k.fn(row, k.data, np.zeros((1, N_PATCH)))
    assert code < 0 and code in k.errors
