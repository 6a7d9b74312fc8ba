"""``wrbench run`` end to end through the command line (stand-in simulate, short window)."""

import json

import pandas as pd
import pytest

from benchmark.testing.plugins import FakeEntryPoint, exploding_model_class, patch_entry_points
from wrbench.cli import main

SHORT = ["--set", "window.s_start=-1", "--set", "window.s_end=1", "--set", "simulation.output_step=2e-3"]


@pytest.fixture(autouse=True)
def _fake(fake_simulation):
    return fake_simulation


def test_run_exit_code_counts_failed_cases(tmp_path, monkeypatch, capsys):
    patch_entry_points(monkeypatch, [FakeEntryPoint(exploding_model_class("exploding"))])
    rc = main(["run", "--models", "exploding,hertz-simple", "--runs", "run1,run3", "--out", str(tmp_path),
               "--jobs", "2", "--no-sweeps", *SHORT])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.count("FAILED  exploding/") == 2 and err.count("ok      hertz-simple/") == 2
    assert "s per simulated s" in err
    m = json.loads((tmp_path / "exploding" / "run3" / "manifest.json").read_text())
    assert m["status"] == "failed" and "boom" in m["error"]


def test_run_ok_returns_zero_and_writes_the_static_sweeps_once(tmp_path, monkeypatch, capsys):
    import benchmark.sweeps
    monkeypatch.setattr(benchmark.sweeps, "REFERENCE_SWEEP_SHIFTS", ())   # the half-space sweep costs minutes
    rc = main(["run", "--models", "hertz-simple", "--runs", "run3", "--out", str(tmp_path), "--executor", "serial",
               *SHORT])
    assert rc == 0
    sweeps = json.loads((tmp_path / "sweeps" / "manifest.json").read_text())
    assert sweeps["status"] == "ok" and sweeps["error"] is None and sweeps["models"] == ["hertz-simple"]
    assert not list((tmp_path / "sweeps").glob("*.png"))   # the report draws the sweeps from sweep.parquet
    df = pd.read_parquet(tmp_path / "sweeps" / "sweep.parquet")
    assert set(df["run"]) == {"run1", "run2"} and set(df["model"]) == {"hertz-simple"}
    # a second run with the same inputs keeps them (like finished cases); --force recomputes
    before = (tmp_path / "sweeps" / "manifest.json").stat().st_mtime_ns
    assert main(["run", "--models", "hertz-simple", "--runs", "run3", "--out", str(tmp_path), "--executor", "serial",
                 *SHORT]) == 0
    assert (tmp_path / "sweeps" / "manifest.json").stat().st_mtime_ns == before
    assert "skip    static contact sweeps" in capsys.readouterr().err
    assert main(["run", "--models", "hertz-simple", "--runs", "run3", "--out", str(tmp_path), "--executor", "serial",
                 "--force", *SHORT]) == 0
    assert (tmp_path / "sweeps" / "manifest.json").stat().st_mtime_ns != before


def test_a_failing_sweep_is_recorded_and_the_run_goes_on(tmp_path, monkeypatch, capsys):
    import contact_models.sweep

    def broken(**kw):
        raise RuntimeError("sweep exploded")
    monkeypatch.setattr(contact_models.sweep, "compare_models", broken)
    rc = main(["run", "--models", "hertz-simple", "--runs", "run3", "--out", str(tmp_path), "--executor", "serial",
               *SHORT])
    assert rc == 0
    sweeps = json.loads((tmp_path / "sweeps" / "manifest.json").read_text())
    assert sweeps["status"] == "failed" and sweeps["error"] == "RuntimeError: sweep exploded"
    assert json.loads((tmp_path / "hertz-simple" / "run3" / "manifest.json").read_text())["status"] == "ok"


@pytest.mark.parametrize("args, expected", [
    (["--models", "nope"], "wrbench run: --models: unknown contact model 'nope'; known models: .*hertz-simple"),
    (["--models", "hertz-simple", "--runs", "run7"], "wrbench run: --runs: unknown run 'run7'; known runs: run1, "
                                                      "run2, run3"),
    (["--models", "hertz-simple", "--set", "oops"], "wrbench run: --set: expected KEY=VALUE"),
    (["--models", "hertz-simple", "--set", "window.s_edn=3"], "wrbench run: --set: window.s_edn: unknown scenario key"),
])
def test_bad_arguments_give_errors_listing_the_choices(tmp_path, capsys, args, expected):
    rc = main(["run", "--out", str(tmp_path / "res"), *args])
    assert rc == 64
    import re
    err = capsys.readouterr().err
    assert re.search(expected, err) and len(err.splitlines()) == 1, err
    assert not (tmp_path / "res").exists()                     # a configuration error runs and writes nothing


def test_unwritable_output_folder_is_a_clear_error(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    rc = main(["run", "--models", "hertz-simple", "--out", str(f / "out")])
    assert rc == 64
    assert f"wrbench run: results folder {f / 'out'} is not writable" in capsys.readouterr().err


def test_ctrl_c_stops_cleanly_and_keeps_finished_cases(tmp_path, fake_wrbench):
    import os
    import signal
    import subprocess
    import time
    out = tmp_path / "res"
    cmd = fake_wrbench("run", "--models", "hertz-simple", "--runs", "run1,run3", "--jobs", "1",
                       "--out", out, "--no-sweeps", "--no-progress", "--set", "window.s_start=-5",
                       "--set", "window.s_end=5", "--set", "simulation.output_step=5e-3", seconds_per_m=0.25)
    # Ctrl-C's default action, as a terminal's foreground job has it: a job started in the background by a
    # non-interactive shell (``make test &``, ``nohup``) inherits SIGINT ignored, and Python then never raises
    # KeyboardInterrupt (POSIX; the run rightly goes on there)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = out / "hertz-simple" / "run1" / "manifest.json"
    t0 = time.monotonic()
    while not first.exists() and time.monotonic() - t0 < 60 and proc.poll() is None:
        time.sleep(0.05)
    assert first.exists()
    time.sleep(0.5)                                    # the second case is simulating now
    os.killpg(proc.pid, signal.SIGINT)                 # what Ctrl-C in a terminal sends
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert "interrupted: 1 finished case(s) kept" in err
    assert json.loads(first.read_text())["status"] == "ok"
    assert not (out / "hertz-simple" / "run3" / "manifest.json").exists()
    assert not list(out.rglob("*.tmp"))
