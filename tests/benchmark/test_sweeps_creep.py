"""The creep characterisation of the matrix's static comparison (benchmark.sweeps): stored under sweeps/."""

import json

import pandas as pd
import pytest

from benchmark.store import ResultStore
from benchmark.sweeps import run_sweeps
from contact_models import default_registry
from contact_models.creep_curves import CREEP_COLUMNS


def test_the_sweeps_store_creep_curves_at_the_centred_and_the_flange_pose(tmp_path):
    store = ResultStore(tmp_path)
    assert run_sweeps(store, ["hertz-simple"], registry=default_registry(), reference_shifts=(),
                      log=lambda m: None) is None
    m = json.loads((tmp_path / "sweeps" / "manifest.json").read_text())
    assert m["status"] == "ok" and "creep_error" not in m
    # the flange pose: the first shift of the sweep (1 mm steps) with the main patch on the flange (Run 1: 7 mm)
    assert m["creep_poses_m"] == {"centred": 0.0, "flange": pytest.approx(0.007)}
    assert m["creep_models"] == ["hertz-simple"]          # no reference without the reference sweep
    assert {"file": "creep.parquet", "kind": "creep", "run": "run1", "rows": m["tables"][1]["rows"]} in m["tables"]
    cr = pd.read_parquet(tmp_path / "sweeps" / "creep.parquet")
    assert set(CREEP_COLUMNS) <= set(cr.columns) and set(cr["curve"]) == {"xi", "eta", "spin"}
    assert set(cr["side"]) == {"left"} and set(cr["run"]) == {"run1"}
    assert len(cr) == m["tables"][1]["rows"] == 2 * (13 + 13 + 13)        # 2 poses x the three 13-point curves
    assert pd.read_csv(tmp_path / "sweeps" / "creep.csv").shape == cr.shape


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_failing_creep_characterisation_is_recorded_and_the_sweep_kept(tmp_path, monkeypatch, jobs):
    import contact_models.creep_curves

    def broken(*a, **kw):
        raise RuntimeError("creep exploded")
    monkeypatch.setattr(contact_models.creep_curves, "compare_creep", broken)
    store = ResultStore(tmp_path)
    assert run_sweeps(store, ["hertz-simple"], registry=default_registry(), reference_shifts=(),
                      log=lambda m: None, jobs=jobs) is None
    m = json.loads((tmp_path / "sweeps" / "manifest.json").read_text())
    assert m["status"] == "ok" and m["creep_error"] == "RuntimeError: creep exploded"
    assert [t["file"] for t in m["tables"]] == ["sweep.parquet"] and not (tmp_path / "sweeps" / "creep.parquet").exists()


@pytest.mark.parametrize("runs, shifts, models", [(("run1", "run2"), (), ["hertz-simple", "kp-fastsim"]),
                                                    (("run2",), (0.004,), ["hertz-simple"])])
def test_the_sweeps_in_two_processes_write_the_same_tables_as_in_one(tmp_path, runs, shifts, models):
    """jobs=2 computes the pieces (sweep per run, reference per run and wheel, creep curves per model and pose)
    in forked processes: every piece prepares its own models as in one process, so the tables are equal (the
    one-process run is the oracle), rows in the same order. (The reference's creep curves cost seconds: the
    first case has the creep curves of two models, the second the reference's pieces without creep curves.)"""
    reg = default_registry()
    out = {}
    for jobs in (1, 2):
        store = ResultStore(tmp_path / f"j{jobs}")
        assert run_sweeps(store, models, registry=reg, reference_shifts=shifts, runs=runs, log=lambda m: None,
                          jobs=jobs) is None
        out[jobs] = store.sweeps_dir
    m = json.loads((out[2] / "manifest.json").read_text())
    assert m["status"] == "ok" and "reference_error" not in m and "creep_error" not in m
    names = ["sweep.parquet"] + (["creep.parquet"] if "run1" in runs else [])
    for name in names:
        a, b = pd.read_parquet(out[1] / name), pd.read_parquet(out[2] / name)
        assert len(a) and a.equals(b), name
    got = pd.read_parquet(out[2] / "sweep.parquet")
    assert list(dict.fromkeys(got["model"])) == models + (["halfspace"] if shifts else [])
    assert list(dict.fromkeys(got["run"])) == list(runs)
    if "run1" in runs:
        assert list(dict.fromkeys(pd.read_parquet(out[2] / "creep.parquet")["model"])) == models
    assert (out[1] / "sweep.csv").read_bytes() == (out[2] / "sweep.csv").read_bytes()
