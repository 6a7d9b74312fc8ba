"""Bad command lines: each is refused before anything runs, with one line naming the option, key or value.

Generated from the shipped good command lines (the README's) by breaking one thing at a time.
"""

from __future__ import annotations

import pytest
from robustness_helpers import assert_refused

from contact_models.geometry.simpack import mbench_profiles

RUN = ["run", "--models", "hertz-simple", "--runs", "run1", "--no-sweeps", "--no-progress"]

#: (label, extra arguments of `wrbench run`, what the message must name)
RUN_CASES = [
    ("jobs-0", ["--jobs", "0"], ["--jobs", "'0'", "positive integer"]),
    ("jobs-negative", ["--jobs", "-1"], ["--jobs", "'-1'"]),
    ("jobs-text", ["--jobs", "two"], ["--jobs", "'two'"]),
    ("jobs-fraction", ["--jobs", "1.5"], ["--jobs", "'1.5'"]),
    ("case-timeout-0", ["--case-timeout", "0"], ["--case-timeout", "'0'", "positive number of seconds"]),
    ("case-timeout-negative", ["--case-timeout", "-1"], ["--case-timeout", "'-1'"]),
    ("case-timeout-nan", ["--case-timeout", "nan"], ["--case-timeout", "'nan'"]),
    ("case-timeout-inf", ["--case-timeout", "inf"], ["--case-timeout", "'inf'"]),
    ("case-timeout-text", ["--case-timeout", "soon"], ["--case-timeout", "'soon'"]),
    ("executor-unknown", ["--executor", "threads"], ["--executor", "'threads'"]),
    ("scheduler-without-dask", ["--scheduler", "tcp://127.0.0.1:8786"], ["--scheduler", "--executor dask"]),
    ("models-unknown", ["--models", "hertz-simpel"], ["--models", "'hertz-simpel'", "known models"]),
    ("models-empty", ["--models", ","], ["--models", "','"]),
    ("runs-unknown", ["--runs", "run9"], ["--runs", "'run9'", "known runs: run1, run2, run3"]),
    ("option-unknown", ["--jbos", "2"], ["--jbos"]),
    ("option-missing-value", ["--jobs"], ["--jobs", "expected one argument"]),
    ("set-no-equals", ["--set", "window.s_end"], ["--set", "KEY=VALUE", "'window.s_end'"]),
    ("set-empty-value", ["--set", "window.s_end="], ["--set", "window.s_end", "expected a value"]),
    ("set-empty-key", ["--set", "=3"], ["--set", "'=3'"]),
    ("set-twice", ["--set", "window.s_end=1", "--set", "window.s_end=2"], ["window.s_end", "given twice"]),
    ("set-unknown-section", ["--set", "windw.s_end=1"], ["--set", "windw.s_end", "unknown scenario key"]),
    ("set-unknown-field", ["--set", "window.s_edn=1"], ["--set", "window.s_edn", "unknown scenario key"]),
    ("set-too-deep", ["--set", "window.s_end.x=1"], ["--set", "window.s_end.x"]),
    ("set-number-text", ["--set", "window.s_end=abc"], ["--set", "window.s_end", "'abc'"]),
    ("set-number-nan", ["--set", "window.s_end=nan"], ["--set", "window.s_end", "nan"]),
    ("set-number-inf", ["--set", "window.s_end=inf"], ["--set", "window.s_end", "inf"]),
    ("set-window-order", ["--set", "window.s_end=-6"], ["--set", "s_end", "s_start"]),
    ("set-window-start-after-end", ["--set", "window.s_start=40"], ["--set", "s_end", "s_start"]),
    ("set-lead-in-negative", ["--set", "window.lead_in=-1"], ["--set", "window.lead_in", "[0, 1000]", "'-1'"]),
    ("set-stiffness-negative", ["--set", "bogie.k_z=-1.22e6"], ["--set", "bogie.k_z", "(0, 1e+10]", "'-1.22e6'"]),
    ("set-stiffness-zero", ["--set", "bogie.k_z=0"], ["--set", "bogie.k_z", "(0, 1e+10]", "'0'"]),
    ("set-mass-text", ["--set", "bogie.m_w=heavy"], ["--set", "bogie.m_w", "'heavy'"]),
    ("set-speed-negative", ["--set", "bogie.speed=-27"], ["--set", "bogie.speed", "(0, 150]"]),
    ("set-poisson-ratio", ["--set", "material.nu=0.7"], ["--set", "material.nu", "0.7"]),
    ("set-max-step-zero", ["--set", "simulation.max_step=0"], ["--set", "simulation.max_step", "(0, 1]"]),
    ("set-output-step-negative", ["--set", "simulation.output_step=-1e-4"], ["--set", "simulation.output_step"]),
    ("set-layout-kind", ["--set", "layout.kind=spiral"], ["--set", "layout.kind", "'spiral'"]),
    ("set-crossing-on-run1", ["--set", "crossing.alpha=0.1"], ["--set", "crossing.alpha"]),
    ("set-model-section", ["--set", "model_params.x=1"], ["--set", "model_params.x"]),
    ("set-model-param-unknown", ["--set", "model.b_flor=0.1"], ["--set", "model.b_flor", "b_floor"]),
    ("set-model-param-bare-unknown", ["--set", "cels=48"], ["--set", "model.cels"]),
    ("set-model-flag-maybe", ["--set", "model.creep=maybe"], ["--set", "model.creep", "true or false", "'maybe'"]),
    ("set-model-flag-yes", ["--set", "model.creep=yes"], ["--set", "model.creep", "'yes'"]),
    ("set-model-number-text", ["--set", "model.b_floor=wide"], ["--set", "model.b_floor", "'wide'"]),
    ("set-model-number-nan", ["--set", "model.b_floor=nan"], ["--set", "model.b_floor", "'nan'"]),
    ("set-model-number-negative", ["--set", "model.b_floor=-0.05"], ["--set", "model.b_floor", "-0.05"]),
    ("set-model-damping-negative", ["--set", "model.damping=-1"], ["--set", "model.damping"]),
    ("set-model-empty-name", ["--set", "model.=1"], ["--set", "model."]),
    # --convergence plans each case's refined twin: the same checks, before any case (twin included) starts
    ("convergence-with-value", ["--convergence=yes"], ["--convergence", "'yes'"]),
    ("convergence-max-step-zero", ["--convergence", "--set", "simulation.max_step=0"],
     ["--set", "simulation.max_step", "(0, 1]"]),
    ("convergence-rtol-text", ["--convergence", "--set", "simulation.rtol=tight"], ["--set", "simulation.rtol",
                                                                                     "'tight'"]),
    ("convergence-timeout-0", ["--convergence", "--case-timeout", "0"], ["--case-timeout", "'0'"]),
]


@pytest.mark.parametrize("label, extra, names", RUN_CASES, ids=[c[0] for c in RUN_CASES])
def test_run_refuses_bad_options_before_any_case(cli, fake_simulation, tmp_path, label, extra, names):
    out = tmp_path / "res"
    rc, _, err = cli(*RUN, "--out", out, *extra)
    assert_refused(rc, err, 64, *names)
    assert err.startswith("wrbench run: ")
    assert not out.exists()                     # nothing ran, nothing was written


def test_run_refuses_a_results_folder_under_a_file(cli, fake_simulation, tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    rc, _, err = cli(*RUN, "--out", f / "res")
    assert_refused(rc, err, 64, f / "res", "not writable")


@pytest.mark.parametrize("address, words", [("nonsense", "does not parse"), ("http://x:1", "does not parse"),
                                            ("", "expected a scheduler address")])
def test_a_malformed_scheduler_address_is_a_configuration_error(cli, fake_simulation, tmp_path, address, words):
    rc, _, err = cli(*RUN, "--out", tmp_path / "res", "--executor", "dask", "--scheduler", address)
    assert_refused(rc, err, 64, "--scheduler", words, repr(address) if not address else address)


def test_an_unreachable_scheduler_is_a_configuration_error(cli, fake_simulation, tmp_path):
    """Not a traceback after 30 s read as "1 failed case": refused, naming the address, within the timeout."""
    rc, _, err = cli(*RUN, "--out", tmp_path / "res", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9")
    assert_refused(rc, err, 64, "--scheduler", "tcp://127.0.0.1:9", "no answer within 5 s")
    assert not (tmp_path / "res" / "hertz-simple").exists()


# -- contact sweep / compare ----------------------------------------------------------------------------
WHEEL, RAIL = mbench_profiles()   # the shipped Manchester S1002 wheel and UIC60 rail

SWEEP = ["contact", "sweep", "--model", "hertz-simple", "--run", "run1", "--load", "54500"]

#: (label, replaced/added arguments of `wrbench contact sweep`, what the message must name)
SWEEP_CASES = [
    ("shift-nan", ["--shift", "nan:0.01:0.001"], ["--shift", "nan:0.01:0.001", "finite"]),
    ("shift-inf", ["--shift", "0:inf:0.001"], ["--shift", "0:inf:0.001"]),
    ("shift-step-zero", ["--shift", "0:0.01:0"], ["--shift", "STEP"]),
    ("shift-step-backwards", ["--shift", "0.01:0:0.001"], ["--shift", "STEP"]),
    ("shift-two-numbers", ["--shift", "0:0.01"], ["--shift", "START:STOP:STEP"]),
    ("shift-text", ["--shift", "a:b:c"], ["--shift", "'a:b:c'"]),
    ("shift-point-limit", ["--shift=0:1:1e-9"], ["--shift", "at most 10001 points", "= 1000000000 points"]),
    ("shift-point-limit-negative", ["--shift", "-1:1:1e-6"], ["--shift", "at most 10001 points"]),
    ("load-negative", ["--shift", "0:0:1", "--load", "-54500"], ["--load", "'-54500'"]),
    ("load-zero", ["--shift", "0:0:1", "--load", "0"], ["--load", "'0'"]),
    ("load-nan", ["--shift", "0:0:1", "--load", "nan"], ["--load", "'nan'"]),
    ("load-text", ["--shift", "0:0:1", "--load", "heavy"], ["--load", "'heavy'"]),
    ("load-implausible", ["--shift", "0:0:1", "--load", "1e9"], ["--load", "1e+07"]),
    ("yaw-too-large", ["--shift", "0:0:1", "--yaw", "1"], ["--yaw", "'1'"]),
    ("radius-zero", ["--shift", "0:0:1", "--radius", "0"], ["--radius", "'0'"]),
    ("gauge-negative", ["--shift", "0:0:1", "--gauge", "-1.435"], ["--gauge", "'-1.435'"]),
    ("s-nan", ["--shift", "0:0:1", "--s", "nan"], ["--s", "'nan'"]),
    ("preset-unknown", ["--shift", "0:0:1", "--preset", "uic"], ["--preset", "'uic'"]),
    ("model-unknown", ["--shift", "0:0:1", "--model", "hertz"], ["--model", "'hertz'", "known models"]),
    ("set-unknown-param", ["--shift", "0:0:1", "--set", "dampng=1"], ["--set", "dampng", "damping=0.0"]),
    ("set-bad-value", ["--shift", "0:0:1", "--set", "damping=abc"], ["--set", "damping", "'abc'"]),
    ("set-bad-flag", ["--shift", "0:0:1", "--set", "creep=maybe"], ["--set", "creep", "'maybe'"]),
    ("set-no-equals", ["--shift", "0:0:1", "--set", "damping"], ["--set", "'damping'"]),
    ("run-unknown", ["--shift", "0:0:1", "--run", "run9"], ["run9"]),
    ("rail-with-run", ["--shift", "0:0:1", "--rail", "x.prr"], ["--rail", "--run"]),
]


@pytest.mark.parametrize("label, extra, names", SWEEP_CASES, ids=[c[0] for c in SWEEP_CASES])
def test_contact_sweep_refuses_bad_options(cli, tmp_path, label, extra, names):
    args = list(SWEEP)
    if "--model" in extra:   # replace the good value
        i = args.index("--model")
        del args[i:i + 2]
    if "--run" in extra:
        i = args.index("--run")
        del args[i:i + 2]
    if "--load" in extra:
        i = args.index("--load")
        del args[i:i + 2]
    out = tmp_path / "s.csv"
    rc, _, err = cli(*args, "--out", out, *extra)
    assert_refused(rc, err, 64, *names)
    assert err.startswith("wrbench contact sweep: ")
    assert not out.exists()


def test_contact_sweep_refuses_an_output_that_is_a_folder_or_in_a_missing_folder(cli, tmp_path):
    rc, _, err = cli(*SWEEP, "--shift", "0:0:1", "--out", tmp_path)
    assert_refused(rc, err, 64, "--out", tmp_path, "existing folder")
    rc, _, err = cli(*SWEEP, "--shift", "0:0:1", "--out", tmp_path / "nowhere" / "s.csv")
    assert_refused(rc, err, 64, "--out", tmp_path / "nowhere")


def _garbage(tmp_path, kind):
    p = tmp_path / f"bad.{kind}"
    if kind == "binary":
        p.write_bytes(bytes(range(256)) * 4)
    elif kind == "empty":
        p.write_bytes(b"")
    else:  # a text file that is no profile
        p.write_text("y z\n1 2\n3 4\n")
    return p


@pytest.mark.parametrize("kind", ["binary", "empty", "text"])
@pytest.mark.parametrize("option", ["--wheel", "--rail"])
def test_contact_sweep_refuses_unreadable_profile_files_as_bad_data(cli, tmp_path, kind, option):
    bad = _garbage(tmp_path, kind)
    files = {"--wheel": WHEEL, "--rail": RAIL, option: bad}
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", files["--wheel"], "--rail", files["--rail"], "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 65, option, bad)


@pytest.mark.parametrize("option", ["--wheel", "--rail"])
def test_contact_sweep_refuses_a_missing_profile_file(cli, tmp_path, option):
    files = {"--wheel": tmp_path / "w.prw", "--rail": tmp_path / "r.prr"}
    if option == "--rail":
        files["--wheel"] = WHEEL
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", files["--wheel"], "--rail", files["--rail"], "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 64, option, files[option], "no such file")


def test_contact_sweep_refuses_a_wheel_given_as_rail_and_the_reverse(cli, tmp_path):
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", RAIL, "--rail", WHEEL, "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 65, "--wheel", RAIL, "expected a wheel profile")
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", WHEEL, "--rail", WHEEL, "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 65, "--rail", WHEEL, "expected a rail profile")


def test_contact_sweep_wheel_needs_rail(cli, tmp_path):
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", tmp_path / "w.prw", "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 64, "--wheel", "--rail")


COMPARE_CASES = [
    ("models-unknown", ["--models", "nope"], ["--models", "'nope'"]),
    ("runs-unknown", ["--runs", "run4"], ["--runs", "'run4'"]),
    ("shift-point-limit", ["--shift", "-0.01:0.01:1e-8"], ["--shift", "at most 10001 points"]),
    ("load-negative", ["--load", "-1"], ["--load", "'-1'"]),
]


@pytest.mark.parametrize("label, extra, names", COMPARE_CASES, ids=[c[0] for c in COMPARE_CASES])
def test_contact_compare_refuses_bad_options(cli, tmp_path, label, extra, names):
    rc, _, err = cli("contact", "compare", "--out", tmp_path / "cmp", *extra)
    assert_refused(rc, err, 64, *names)
    assert not (tmp_path / "cmp" / "compare.csv").exists()


def test_contact_compare_refuses_an_output_folder_that_is_a_file(cli, tmp_path):
    f = tmp_path / "cmp"
    f.write_text("")
    rc, _, err = cli("contact", "compare", "--models", "hertz-simple", "--out", f)
    assert_refused(rc, err, 64, "--out", f, "existing file")


# -- scenarios export / validate, report ----------------------------------------------------------------
def test_scenarios_export_refuses_an_existing_file_as_output(cli, tmp_path):
    f = tmp_path / "exp"
    f.write_text("keep me")
    rc, _, err = cli("scenarios", "export", "run1", "--out", f)
    assert_refused(rc, err, 64, "--out", f, "existing file")
    assert f.read_text() == "keep me"


@pytest.mark.parametrize("step", ["0", "-0.1", "nan", "abc"])
def test_scenarios_export_refuses_a_bad_track_step(cli, tmp_path, step):
    rc, _, err = cli("scenarios", "export", "run1", "--out", tmp_path / "e", "--track-step", step)
    assert_refused(rc, err, 64, "--track-step", repr(step))


@pytest.mark.parametrize("verb", ["export", "validate"])
def test_scenarios_refuse_an_unknown_run_naming_it(cli, tmp_path, verb):
    extra = ["--out", tmp_path / "e"] if verb == "export" else []
    rc, _, err = cli("scenarios", verb, "run7", *extra)
    assert_refused(rc, err, 64, "run7", "no such scenario")


def test_report_refuses_a_missing_or_wrong_results_folder(cli, tmp_path):
    rc, _, err = cli("report", tmp_path / "nowhere")
    assert_refused(rc, err, 64, tmp_path / "nowhere", "does not exist")
    f = tmp_path / "afile"
    f.write_text("")
    rc, _, err = cli("report", f)
    assert_refused(rc, err, 64, f, "a file")
    (tmp_path / "res").mkdir()
    rc, _, err = cli("report", tmp_path / "res", "--html", tmp_path)
    assert_refused(rc, err, 64, "--html", tmp_path, "existing folder")
    rc, _, err = cli("report", tmp_path / "res", "--pdf", tmp_path / "no" / "r.pdf")
    assert_refused(rc, err, 64, "--pdf", tmp_path / "no")


@pytest.mark.parametrize("argv, names", [
    (["runn"], ["'runn'", "invalid choice"]),
    (["contact", "swep"], ["'swep'"]),
    (["models", "show"], ["'show'"]),
])
def test_unknown_verbs_are_usage_errors(cli, argv, names):
    rc, _, err = cli(*argv)
    assert_refused(rc, err, 64, *names)


@pytest.mark.parametrize("damage, words", [
    ("no-point-end", "point.end"),
    ("nan", "nan"),
    ("shuffled", "line"),
])
def test_contact_sweep_refuses_a_damaged_shipped_profile_naming_the_option_and_file(cli, tmp_path, damage, words):
    """Generated from the shipped wheel file; the reader (scenarios side) finds the damage, the command names
    the option."""
    lines = WHEEL.read_text().splitlines()
    begin = next(i for i, ln in enumerate(lines) if "point.begin" in ln)
    end = next(i for i, ln in enumerate(lines) if "point.end" in ln)
    if damage == "no-point-end":
        lines = lines[:end]
    elif damage == "nan":
        parts = lines[begin + 5].split()
        lines[begin + 5] = f"  nan {parts[1]}"
    else:
        pts = lines[begin + 1:end]
        lines[begin + 1:end] = pts[::7] + [p for i, p in enumerate(pts) if i % 7]
    bad = tmp_path / "wheel.prw"
    bad.write_text("\n".join(lines) + "\n")
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     "--wheel", bad, "--rail", RAIL, "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 65, "--wheel", bad, words)


def test_contact_sweep_on_the_shipped_profiles_works_with_a_negative_shift_as_typed(cli, tmp_path):
    out = tmp_path / "s.csv"
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--wheel", WHEEL, "--rail", RAIL,
                     "--preset", "mbench", "--shift", "-0.002:0.002:0.002", "--load", "10000", "--out", out)
    assert rc == 0, err
    import pandas as pd
    assert sorted(pd.read_csv(out)["shift_m"].unique()) == pytest.approx([-0.002, 0.0, 0.002])


def test_contact_sweep_preset_alone_takes_the_shipped_profiles(cli, tmp_path):
    """`--preset mbench` without --run/--wheel: the same rows as with the shipped files given explicitly."""
    import pandas as pd
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    common = ("--model", "hertz-simple", "--preset", "mbench", "--shift", "-0.004:0.004:0.004", "--load", "10000")
    rc, _, err = cli("contact", "sweep", *common, "--out", a)
    assert rc == 0, err
    rc, _, err = cli("contact", "sweep", *common, "--wheel", WHEEL, "--rail", RAIL, "--out", b)
    assert rc == 0, err
    pd.testing.assert_frame_equal(pd.read_csv(a), pd.read_csv(b))


@pytest.mark.parametrize("extra, key, words", [
    ((), "--run/--wheel", ("expected one of them", "got neither")),
    (("--preset", "mbench", "--rail", str(RAIL)), "--rail", ("goes with --wheel",)),
])
def test_contact_sweep_without_profiles_is_refused(cli, tmp_path, extra, key, words):
    rc, _, err = cli("contact", "sweep", "--model", "hertz-simple", "--shift", "0:0:1", "--load", "10000",
                     *extra, "--out", tmp_path / "s.csv")
    assert_refused(rc, err, 64, key, *words)
