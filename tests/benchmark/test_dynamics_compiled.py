"""The compiled path of the dynamics against its references (issue 10).

* compiled contact path (one compiled call per evaluation, four kernels) vs the object path
  (``evaluate`` per wheel) on the same case;
* compiled integrators vs their Python references: RK4 vs ``FixedRK4``, RK45 vs scipy's RK45;
* events, divergence with partial results, progress and cooperative timeouts, kernel error
  codes, models without a kernel (plugins) and mixed cases.

The toy model (:mod:`benchmark.testing.toy`) has a kernel with the same laws as its Python
``_evaluate``, so these run without the benchmark's pipelines; the paper's models are
compared too once their kernels exist (skipped while ``kernel()`` returns None).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from benchmark.dynamics import SimulationDiverged, build_system, simulate
from benchmark.dynamics.system import BogieTrackSystem
from benchmark.testing.toy import ToyHertzContact, table_scenario, toy_kernel, toy_registry, toy_profiles
from contact_models import ModelRegistry, kernel as KL

V = 100.0 / 3.6
Q0 = (18615.0 / 4 + 1813.0 / 2) * 9.81

#: Run 1 stand-in on the transition curve: lateral dynamics, creep, flange contact
CURVE_WINDOW = {"window.s_start": 8.0, "window.s_end": 8.6, "window.lead_in": 0.0, "simulation.output_step": 2e-4}


@pytest.fixture(scope="module")
def reg():
    return toy_registry()


def _run(reg, params=None, scn=None, contact_path="auto", **ov):
    scn = scn or table_scenario("run1")
    return simulate(scn, "toy-hertz", params or {}, registry=reg, overrides=ov, contact_path=contact_path)


def _numeric(df):
    return df.select_dtypes("number").to_numpy()


# -- compiled contact path vs object path ------------------------------------------------------------
@pytest.mark.parametrize("integrator", ["fixed-rk4", "RK45"])
def test_compiled_path_equals_object_path_on_the_same_case(reg, integrator):
    """Same case, compiled (kernels + compiled integrator) vs object (evaluate + Python loop with
    FixedRK4 / scipy's RK45): every table equal to round-off. The toy kernel performs the same
    operations as its ``_evaluate`` (Numba's pow/hypot may differ from Python's by an ulp), the
    compiled RK4 those of FixedRK4 (RK45: scipy's, up to the order of its sums); the static
    equilibrium's root solve amplifies ulps to ~1e-11, hence 1e-9 relative."""
    params = {"damping": 2e4, "conicity": 0.05}
    ov = {**CURVE_WINDOW, "simulation.integrator": integrator, "simulation.fixed_step": 1e-4}
    a = _run(reg, params, contact_path="auto", **ov)
    b = _run(reg, params, contact_path="object", **ov)
    assert a.stats["path"] == "compiled" and b.stats["path"] == "object"
    assert a.stats["n_steps"] == b.stats["n_steps"] and a.stats["n_rhs_evaluations"] == b.stats["n_rhs_evaluations"]
    for ta, tb in ((a.timeseries, b.timeseries), (a.poses, b.poses), (a.states, b.states)):
        assert list(ta.columns) == list(tb.columns) and len(ta) == len(tb)
        assert ta.select_dtypes(exclude="number").equals(tb.select_dtypes(exclude="number"))
        np.testing.assert_allclose(_numeric(ta), _numeric(tb), rtol=1e-9, atol=1e-9, equal_nan=True)
    # the case is not trivial: creep, a dynamic load, lateral motion
    ts = a.timeseries
    assert ts["creep_force_y_N"].abs().max() > 1e3 and ts["normal_force_N"].max() > 1.02 * Q0


def test_python_loop_on_compiled_contact_equals_compiled_loop(reg):
    """``scipy-RK45`` (scipy's solver over the compiled equations of motion) vs the compiled RK45:
    the same method and error control, so the same steps and results to round-off."""
    ov = {**CURVE_WINDOW, "simulation.integrator": "RK45"}
    a = _run(reg, **ov)
    b = _run(reg, **{**ov, "simulation.integrator": "scipy-RK45"})
    assert b.stats["path"] == "compiled contact, Python loop"
    assert a.stats["n_steps"] == b.stats["n_steps"]
    np.testing.assert_allclose(_numeric(a.timeseries), _numeric(b.timeseries), rtol=1e-9, atol=1e-9, equal_nan=True)


def test_compiled_rk45_error_control_matches_scipy_on_a_stiff_transient(reg):
    """A rail gap (contact lost and regained: force steps of 54 kN) drives the step-size control
    through rejections. Compiled RK45 vs scipy's RK45 (object path): the same accepted steps,
    events within 1e-5 s (the issue's tolerance; here ~1e-7, the bisection's), peaks within 0.1 %."""
    scn = table_scenario("run3")
    params = {"gap_start": 0.3, "gap_end": 0.33}
    ov = {"window.s_start": 0.0, "window.s_end": 0.5, "window.lead_in": 0.0, "simulation.integrator": "RK45",
          "simulation.max_step": 1e-3}
    a = _run(reg, params, scn=scn, **ov)
    b = _run(reg, params, scn=scn, contact_path="object", **ov)
    assert a.stats["n_steps"] == b.stats["n_steps"]
    assert a.stats["n_steps"] > 2 * 0.018 / 1e-3        # the error control cut the steps at the gap, not max_step
    ea, eb = a.events, b.events
    assert len(ea) == len(eb) >= 4
    assert (ea["kind"] == eb["kind"]).all()
    np.testing.assert_allclose(ea["t_s"], eb["t_s"], atol=1e-5)
    pa = a.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    pb = b.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    np.testing.assert_allclose(pa, pb, rtol=1e-3)


# -- the paper's models, once their kernels exist ------------------------------------------------------
def _registered_kernel_model(name):
    from contact_models import default_registry

    registry = default_registry()
    if name not in registry:
        pytest.skip(f"{name} not registered")
    if not registry.get(name)().tags().kernel:
        pytest.skip(f"{name} has no compiled kernel yet")
    return registry


@pytest.mark.slow
@pytest.mark.parametrize("run, s0", [("run1", 4.0), ("run2", -3.0)])
@pytest.mark.parametrize("name", ["hertz-simple", "voco-like", "kp-fastsim", "mubodyn-like"])
def test_paper_model_compiled_path_matches_object_path(name, run, s0):
    """0.3 m of the Run 1 transition curve and of the Run 2 rails on tangent track (the static solve
    does not start inside Run 2's curve): kernels + compiled RK45 vs evaluate + scipy's RK45.
    Peak normal forces within 0.1 % (the issue's tolerance); the whole force traces within 1e-6
    relative, since the kernel equals ``evaluate`` to 1e-9 per call (conformance) and 11 ms of
    dynamics amplify that far less than 1e3."""
    from scenarios.loader import load_scenario

    registry = _registered_kernel_model(name)
    ov = {"window.s_start": s0, "window.s_end": s0 + 0.3, "window.lead_in": 0.0}
    a = simulate(load_scenario(run), name, registry=registry, overrides=ov)
    b = simulate(load_scenario(run), name, registry=registry, overrides={**ov, "simulation.integrator": "scipy-RK45"},
                 contact_path="object")
    assert a.stats["path"] == "compiled" and b.stats["path"] == "object"
    pa = a.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    pb = b.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    np.testing.assert_allclose(pa, pb, rtol=1e-3)
    fa = a.timeseries["normal_force_N"].to_numpy()
    fb = b.timeseries["normal_force_N"].to_numpy()
    np.testing.assert_allclose(fa, fb, rtol=1e-6, atol=1e-3 * Q0)


@pytest.mark.slow
@pytest.mark.parametrize("tight", [False, True], ids=["defaults", "rtol1e-6"])
@pytest.mark.parametrize("name", ["hertz-simple", "voco-like", "kp-fastsim", "mubodyn-like"])
def test_paper_model_run3_nose_impact_compiled_vs_scipy(name, tight):
    """Run 3 from 0.4 m (wing rail) to 1.2 m: the first nose impact and the loss of contact after it.
    Compiled RK45 + kernels vs scipy's RK45 + evaluate: every onset/offset of the crossing wheel within
    1e-5 s and the peak normal forces within 0.1 % (the issue's tolerances) where the integration error of
    the impact peak is below that (rtol 1e-6, atol 1e-9). The two integrators take the same steps only
    until round-off (the compiled equations of motion, BLAS in scipy's stages: it differs between CPUs)
    flips one step decision; from then on they differ by up to the integration error, which at the
    defaults (rtol 1e-5) is ~0.2 % on this impact peak (the convergence note of
    scenarios/common/simulation.yaml): that is the tolerance at the defaults (measured on an AMD EPYC:
    mubodyn-like 0.13 % at the defaults, 0.04 % at rtol 1e-6; the other models within 0.1 % at both)."""
    from scenarios.loader import load_scenario

    registry = _registered_kernel_model(name)
    ov = {"window.s_start": 0.4, "window.s_end": 1.2, "window.lead_in": 0.0}
    if tight:
        ov.update({"simulation.rtol": 1e-6, "simulation.atol": 1e-9})
    a = simulate(load_scenario("run3"), name, registry=registry, overrides=ov)
    b = simulate(load_scenario("run3"), name, registry=registry, overrides={**ov, "simulation.integrator": "scipy-RK45"},
                 contact_path="object")
    for r in (a, b):
        w = r.timeseries[(r.timeseries["wheelset"] == "trailing") & (r.timeseries["side"] == "right")]
        assert w["normal_force_N"].max() > 1.5 * Q0
    pa = a.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    pb = b.timeseries.groupby(["wheelset", "side"])["normal_force_N"].max()
    np.testing.assert_allclose(pa, pb, rtol=1e-3 if tight else 2e-3)
    ea = a.events[(a.events["wheelset"] == "trailing") & (a.events["side"] == "right")]
    eb = b.events[(b.events["wheelset"] == "trailing") & (b.events["side"] == "right")]
    assert list(ea["kind"]) == list(eb["kind"]) and (ea["kind"] == "offset").any()
    np.testing.assert_allclose(ea["t_s"].to_numpy(), eb["t_s"].to_numpy(), atol=1e-5)


# -- progress, timeout, divergence ---------------------------------------------------------------------
def test_progress_is_called_between_chunks_and_can_stop_the_run(reg):
    """The compiled loop returns to Python between chunks: progress sees increasing distances up to
    the whole window, and an exception raised there (the harness's --case-timeout) stops the run."""
    seen = []
    ov = {"window.s_start": 0.0, "window.s_end": 3.0, "window.lead_in": 0.0, "simulation.integrator": "RK45"}
    res = simulate(table_scenario("run3"), "toy-hertz", registry=reg, overrides=ov,
                   progress=lambda done, total: seen.append((done, total)))
    assert res.stats["path"] == "compiled"
    done = [d for d, _ in seen]
    assert len(seen) >= 3 and done == sorted(done)
    assert done[-1] == pytest.approx(3.0) and all(t == pytest.approx(3.0) for _, t in seen)

    class Stop(Exception):
        pass

    def stop_after_first(done, total):
        if done > 0:
            raise Stop(f"stopped at {done:.3f} m")

    with pytest.raises(Stop):
        simulate(table_scenario("run3"), "toy-hertz", registry=reg, overrides=ov, progress=stop_after_first)


@njit(cache=True)
def _table_kernel(pose, data, out):
    """The toy kernel with a "table" ending at data[1][0] [m]: beyond it, error code -2."""
    if pose[KL.S] > data[1][0]:
        return -2
    return toy_kernel(pose, (data[0],), out)


class _TableToy(ToyHertzContact):
    name = "toy-table"

    def kernel(self):
        base = super().kernel()
        return KL.CompiledKernel(fn=_table_kernel, data=(base.data[0], np.array([2.0])), max_patches=2,
                                 errors={-2: "s beyond the end of the contact table"})


def test_kernel_error_code_is_a_divergence_with_its_message_and_partial_result():
    """The table ends at s = 2 m: the leading wheels (2.56 m ahead of the trailing ones, which start
    at -1 m) reach it after 0.44 m; the kernel's error code becomes a divergence naming the wheel
    and the kernel's message, with the tables up to then."""
    reg = ModelRegistry()
    reg.add(_TableToy, origin="test")
    with pytest.raises(SimulationDiverged) as exc:
        simulate(table_scenario("run3"), "toy-table", registry=reg, overrides={
            "window.s_start": -1.0, "window.s_end": 0.0, "window.lead_in": 0.0,
            "simulation.integrator": "fixed-rk4", "simulation.fixed_step": 1e-4})
    e = exc.value
    assert "contact model rejected the pose: leading left wheel: s beyond the end of the contact table" in str(e)
    assert e.s_m == pytest.approx(-1.0 + 1.28 + 0.44, abs=0.01)
    assert e.result is not None and e.result.stats["status"] == "diverged"
    assert e.result.states["t_s"].max() == pytest.approx(e.t_s, abs=2e-4)
    # a pose the table rejects already at the start: the static equilibrium says so
    with pytest.raises(SimulationDiverged, match="static equilibrium not found.*end of the contact table"):
        simulate(table_scenario("run3"), "toy-table", registry=reg, overrides={
            "window.s_start": 0.0, "window.s_end": 1.0, "window.lead_in": 0.0})


class _GrowingTableToy(ToyHertzContact):
    """The table-limited toy whose table grows by 0.5 m whenever a pose lies beyond it (as voco-like
    extends its lateral range on the host): same laws, so the same results as an unlimited table."""

    name = "toy-growing-table"

    def __init__(self, table_end: float = 2.0):
        super().__init__()
        self.table_end = table_end

    def _prepare(self):
        super()._prepare()
        self._end = float(self.table_end)
        self.extensions = []

    def kernel(self):
        base = super().kernel()
        return KL.CompiledKernel(fn=_table_kernel, data=(base.data[0], np.array([self._end])), max_patches=2,
                                  errors={-2: "s beyond the end of the contact table"}, recover=self._recover)

    def _recover(self, code, pose):
        if code != -2:
            return None
        self._end = float(pose[KL.S]) + 0.5
        self.extensions.append(self._end)
        return self.kernel()


@pytest.mark.parametrize("integrator", ["RK45", "fixed-rk4"])
def test_kernel_repaired_by_the_model_gives_the_results_of_a_complete_one(integrator):
    """A kernel error the model repairs (``CompiledKernel.recover``: a new kernel) redoes the failed
    step from its start with the new kernel: the run equals one whose table covered everything
    (bit for bit: the table does not change the laws), in the static equilibrium too."""
    reg = ModelRegistry()
    reg.add(_GrowingTableToy, origin="test")
    ov = {"window.s_start": -1.0, "window.s_end": 1.0, "window.lead_in": 0.0, "simulation.integrator": integrator,
          "simulation.fixed_step": 1e-4}
    grown = simulate(table_scenario("run3"), "toy-growing-table", {"table_end": 1.6}, registry=reg, overrides=ov)
    whole = simulate(table_scenario("run3"), "toy-growing-table", {"table_end": 10.0}, registry=reg, overrides=ov)
    assert grown.stats["path"] == "compiled"
    for a, b in ((grown.timeseries, whole.timeseries), (grown.states, whole.states), (grown.events, whole.events)):
        assert a.equals(b)
    assert grown.stats["n_steps"] == whole.stats["n_steps"]


# -- models without a kernel -----------------------------------------------------------------------------
def test_model_without_kernel_runs_the_object_path_with_the_same_results(reg):
    ov = {**CURVE_WINDOW, "simulation.integrator": "fixed-rk4", "simulation.fixed_step": 1e-4}
    a = _run(reg, {"compiled": False}, **ov)
    b = _run(reg, **ov)
    assert a.stats["path"] == "object" and b.stats["path"] == "compiled"
    np.testing.assert_allclose(_numeric(a.timeseries), _numeric(b.timeseries), rtol=1e-9, atol=1e-9,
                               equal_nan=True)


def test_mixed_case_runs_the_object_path_and_compiled_names_the_missing_kernel():
    scn = table_scenario("run3")
    wheel, rail = toy_profiles()
    models = {"left": ToyHertzContact().prepare(wheel, rail), "right": ToyHertzContact(compiled=False).prepare(wheel, rail)}
    sysm = BogieTrackSystem(scn, models, 1.28)
    assert not sysm.compiled
    y = sysm.nominal_state()
    assert np.isfinite(sysm.rhs(0.0, y)).all()
    with pytest.raises(ValueError, match="toy-hertz has no compiled kernel"):
        BogieTrackSystem(scn, models, 1.28, contact_path="compiled")


def test_plugin_without_kernel_runs_through_simulate(monkeypatch):
    """The example plugin (hertz-she, no kernel) on the Run 1 profiles: object path, static load."""
    from scenarios.loader import load_scenario

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[2] / "examples" / "plugin_model" / "src"))
    try:
        from wrbench_hertz_she import HertzSHE
    finally:
        for name in [m for m in sys.modules if m.startswith("wrbench_hertz_she")]:
            monkeypatch.delitem(sys.modules, name)
    reg = ModelRegistry()
    reg.add(HertzSHE, origin="test")
    res = simulate(load_scenario("run1"), "hertz-she", registry=reg, overrides={
        "window.s_start": -2.0, "window.s_end": -1.8, "window.lead_in": 0.0})
    assert res.stats["path"] == "object" and res.stats["status"] == "ok"
    q = res.timeseries.groupby(["t_s", "wheelset", "side"])["Q_N"].first()
    np.testing.assert_allclose(q, Q0, rtol=0.01)         # tangent track from rest: the static wheel load


def test_compiled_system_diagnostics_match_the_object_system(reg):
    """energy(), wheel_loads(), last_results on the compiled path are those of the object path."""
    sa, _ = build_system(table_scenario("run3"), "toy-hertz", registry=reg)
    sb, _ = build_system(table_scenario("run3"), "toy-hertz", registry=reg, contact_path="object")
    assert sa.compiled and not sb.compiled
    y, _ = sa.static_equilibrium(0.0)
    np.testing.assert_allclose(sa.wheel_loads(0.0, y), sb.wheel_loads(0.0, y), rtol=1e-12)
    ea, eb = sa.energy(0.0, y), sb.energy(0.0, y)
    assert ea["total"] == pytest.approx(eb["total"], rel=1e-12)
    pa, pb = sa.last_results[1].patches[0], sb.last_results[1].patches[0]
    assert pa.normal_force == pytest.approx(pb.normal_force, rel=1e-12) and pa.area == pytest.approx(pb.area, rel=1e-12)


def test_table1_says_which_path_ran(reg):
    """stats["path"] reaches the report's Table 1 (one column per case)."""
    from reports.tables import table1

    ov = {"window.s_start": 0.0, "window.s_end": 0.05, "window.lead_in": 0.0}
    stats = {p: simulate(table_scenario("run3"), "toy-hertz", registry=reg, overrides=ov, contact_path=p).stats
             for p in ("auto", "object")}

    class _Case:
        def __init__(self, st):
            self.manifest = {"status": "ok", "stats": st, "s_per_simulated_s": st["s_per_simulated_s"],
                             "wall_time_s": st["wall_time_s"], "simulated_time_s": st["simulated_time_s"]}
            self.ok = True

    class _Data:
        runs = ["run3"]
        models = ["compiled-toy", "object-toy"]

        def case(self, m, r):
            return _Case(stats["auto" if m == "compiled-toy" else "object"])

    t1 = table1(_Data())
    assert dict(zip(t1["model"], t1["path"])) == {"compiled-toy": "compiled", "object-toy": "object"}


def test_refined_settings_halve_steps_and_tighten_tolerances():
    from benchmark.dynamics.integrators import refined_settings

    opt = table_scenario("run1").simulation
    r = refined_settings(opt)
    assert r == {"simulation.max_step": opt.max_step / 2, "simulation.fixed_step": opt.fixed_step / 2,
                 "simulation.rtol": opt.rtol / 10, "simulation.atol": opt.atol / 10}


def test_compile_lock_is_exclusive_across_processes():
    """Two workers compiling the same dynamics entry on a cold cache: the second waits for the first."""
    import os
    import subprocess
    import sys

    from benchmark.dynamics import _compiled as CC
    from benchmark.dynamics import _integrate as IG

    path = os.path.join(IG.advance._cache._cache_path, f"{IG.advance.py_func.__qualname__}.lock")
    probe = [sys.executable, "-c", f"import fcntl, os; fcntl.flock(os.open({path!r}, os.O_RDWR), "
                                   "fcntl.LOCK_EX | fcntl.LOCK_NB)"]
    with CC.compile_lock(IG.advance):
        held = subprocess.run(probe, capture_output=True, text=True)
    free = subprocess.run(probe, capture_output=True, text=True)
    assert held.returncode != 0 and "BlockingIOError" in held.stderr
    assert free.returncode == 0, free.stderr
