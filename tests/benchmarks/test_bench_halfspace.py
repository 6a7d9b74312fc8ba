"""Speed of the half-space reference and of hertz-simple (pytest-benchmark; disabled by default, run with
``pytest tests/benchmarks --benchmark-enable``). Nothing is asserted about time; the physics is asserted
so that a benchmark never times a wrong answer."""


import math

import numpy as np
import pytest

from contact_models import Material, WheelRailPose, create
from contact_models.normal.halfspace import halfspace_snapshot, solve_pose, solve_separation
from contact_models.pipelines.halfspace import RollingContact
from contact_models.testing import circular_rail, circular_wheel

M = Material()
A, B = 1 / (2 * 0.46), 1 / (2 * 0.30)


def _hertz_grid(nx=256, ny=128, Lx=0.02, Ly=0.012):
    dx, dy = Lx / nx, Ly / ny
    x = (np.arange(nx) - nx / 2 + 0.5) * dx
    y = (np.arange(ny) - ny / 2 + 0.5) * dy
    return A * x[None, :] ** 2 + B * y[:, None] ** 2, dx, dy


def test_bench_solve_separation_run1_centred_256x128(benchmark):
    """A Hertz case on a fixed 256 x 128 grid (the grid-level solver alone) within 1 % of Hertz."""
    h, dx, dy = _hertz_grid()
    sol = benchmark.pedantic(solve_separation, args=(h, dx, dy), kwargs=dict(normal_force=10e3, material=M),
                             rounds=3, iterations=1, warmup_rounds=1)
    assert sol.max_pressure == pytest.approx(574e6, rel=0.01)
    assert sol.approach == pytest.approx(22.4e-6, rel=0.01)


def _run1_pose(shift):
    from scenarios.sweep_setup import track_setup
    st = track_setup("run1")
    off = 0.5 * (st.wheel_distance - st.rail_distance)
    R0 = st.wheel.nominal_radius
    return st, WheelRailPose(lateral=off + shift, speed=st.speed, spin=st.speed / R0, radius=R0, side="left")


@pytest.mark.parametrize("shift", [0.006, 0.0065])
def test_bench_normal_solve_run1_at_load(benchmark, shift):
    """#10 item 6: one half-space normal solve at a prescribed (vertical) load on the Run 1 conformal patch
    (6 mm) and the flange patch (6.5 mm), reference resolution (64 cells across the patch): target <= 0.2 s."""
    pytest.importorskip("scenarios.loader")
    st, pose = _run1_pose(shift)
    rail = st.rail_left.section(0.0)
    sol = benchmark.pedantic(solve_pose, args=(st.wheel, rail, pose, st.material), kwargs=dict(vertical_load=54.5e3),
                             rounds=5, iterations=1, warmup_rounds=1)
    assert sol.vertical_force == pytest.approx(54.5e3, rel=1e-9)
    assert sol.info["converged"]


def test_bench_creep_point_run1_conformal(benchmark):
    """#11 section 2: one creep-curve point (exact steady rolling) on the Run 1 conformal patch: target a few s."""
    pytest.importorskip("scenarios.loader")
    st, pose = _run1_pose(0.006)
    rc = RollingContact.from_pose(st.wheel, st.rail_left, pose, st.material, vertical_load=54.5e3)
    res = benchmark.pedantic(rc.creep, args=(1e-3, -5e-4, 0.3), kwargs=dict(warm=False), rounds=3, iterations=1,
                             warmup_rounds=1)
    assert res.info["converged"]
    assert math.hypot(res.Fx, res.Fy) <= st.material.mu * res.normal_force * (1 + 1e-6)


@pytest.mark.parametrize("creep", [False, True])
def test_bench_static_sweeps_runs12_33_shifts(benchmark, creep):
    """#10 targets: the half-space reference over 33-shift sweeps of Runs 1 and 2, both wheels (132 solves at a
    prescribed vertical load; with the exact steady-rolling creep forces or without). Was ~5 min per run.
    A speed measurement only (``make benchmarks``): skipped in the test suite, where the warm-started sweeps
    are held equal to cold solves (tests/contact_models/test_halfspace.py, test_exact_rolling.py)."""
    if benchmark.disabled:
        pytest.skip("a speed measurement: run it with --benchmark-enable (make benchmarks)")
    pytest.importorskip("scenarios.loader")
    from contact_models.sweep import shift_values, static_sweep
    from scenarios.sweep_setup import track_setups
    setups = track_setups(["run1", "run2"])
    shifts = shift_values(-0.008, 0.008, 0.0005)
    assert len(shifts) == 33

    def sweeps():
        return [static_sweep(create("halfspace", creep=creep), st, shifts, 54.5e3) for st in setups.values()]

    dfs = benchmark.pedantic(sweeps, rounds=1, iterations=1)
    for df in dfs:
        assert len(df[df.patch >= 0]) >= 66
        assert ((df.creep_force_x_N ** 2 + df.creep_force_y_N ** 2) ** 0.5 <= 0.3 * df.normal_force_N * (1 + 1e-6)).all()


def test_bench_snapshot_hertz_refined(benchmark):
    refs = benchmark.pedantic(halfspace_snapshot, args=(circular_wheel(), circular_rail(), WheelRailPose()),
                              kwargs=dict(normal_force=10e3, material=M), rounds=3, iterations=1, warmup_rounds=1)
    assert refs[0].a == pytest.approx(3.324e-3, rel=0.02)


def test_bench_snapshot_run2_sharp_edge(benchmark):
    scn_loader = pytest.importorskip("scenarios.loader")
    from scenarios.geometry import rail_surface, wheel_profile
    scn = scn_loader.load_scenario("run2")
    wheel, rail = wheel_profile(scn), rail_surface(scn, "right").section(0.0)
    refs = benchmark.pedantic(halfspace_snapshot, args=(wheel, rail, WheelRailPose(vertical=-50e-6)),
                              kwargs=dict(normal_force=54.5e3, material=M), rounds=2, iterations=1,
                              warmup_rounds=1)
    assert max(p.max_pressure for p in refs) > 3e9   # the paper's Fig. 21: 3-12 GPa at the sharp edge


def test_bench_hertz_simple_evaluate(benchmark):
    m = create("hertz-simple").prepare(circular_wheel(), circular_rail(), M)
    pose = WheelRailPose(vertical=-22.4e-6, yaw=1e-3, lateral_rate=0.01)
    res = benchmark(m.evaluate, pose)
    assert res.normal_force == pytest.approx(10e3, rel=5e-3)


def test_bench_hertz_simple_run1_flange(benchmark):
    scn_loader = pytest.importorskip("scenarios.loader")
    from scenarios.geometry import rail_surface, wheel_profile
    scn = scn_loader.load_scenario("run1")
    m = create("hertz-simple").prepare(wheel_profile(scn), rail_surface(scn, "right"), M)
    pose = WheelRailPose(lateral=0.008, vertical=-0.3e-3, yaw=2e-3)
    res = benchmark(m.evaluate, pose)
    assert res.in_contact and max(p.contact_angle for p in res.patches) > 0.9
