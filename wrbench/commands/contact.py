"""``wrbench contact sweep``, ``creep`` and ``compare``: static contact studies over lateral shift, creep curves.

The command layer checks what only it knows before anything is computed: the shift range
and its number of points (at most :data:`MAX_SWEEP_POINTS`), finite and plausible loads and
geometry, the profile files (each a SIMPACK file of the kind its option asks for), the model
and its ``--set`` parameters (by the model's declarations), and the output path.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

from contact_models import Param
from contact_models.errors import ConfigError, DataError, WrbenchError

from .options import check_input_file, check_output_dir, check_output_file, csv_list, number

__all__ = ["register", "parse_range", "range_points", "value_or_range", "MAX_SWEEP_POINTS", "cmd_sweep", "cmd_creep",
           "cmd_compare", "model_params", "models_params"]

#: the most lateral shifts one sweep evaluates (memory and time grow with it; 0.01 mm steps over +-50 mm)
MAX_SWEEP_POINTS = 10_001

_LOAD = Param.number("N", gt=0, le=1e7, doc="vertical wheel load")
_YAW = Param.number("rad", ge=-0.1, le=0.1, doc="wheelset yaw")
_YAW_PER_SHIFT = Param.number("rad/m", ge=-100, le=100, doc="yaw per metre of shift")
_LENGTH = Param.number("m", gt=0.5, le=2.5, doc="track gauge, flange-back or rail distance")
_INCLINATION = Param.number("rad", ge=-0.2, le=0.2, doc="rail inclination")
_RADIUS = Param.number("m", gt=0.1, le=1.5, doc="nominal wheel radius")
_S = Param.number("m", ge=-1e4, le=1e4, doc="track coordinate")
_SHIFT = Param.number("m", ge=-0.1, le=0.1, doc="wheelset lateral shift")
_CREEPAGE = Param.number("-", ge=-1, le=1, doc="creepage")
_SPIN = Param.number("1/m", ge=-100, le=100, doc="spin creepage")


def range_points(start: float, stop: float, step: float) -> int:
    """How many shifts ``START:STOP:STEP`` gives (STOP included, as :func:`contact_models.sweep.shift_values`)."""
    return int(math.floor((stop - start) / step + 1e-9)) + 1


def parse_range(text: str) -> tuple[float, float, float]:
    """``START:STOP:STEP`` [m] -> (start, stop, step): finite, STEP towards STOP, at most MAX_SWEEP_POINTS points."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP (three numbers in m), got {text!r}") from None
    if not all(math.isfinite(x) for x in (start, stop, step)):
        raise argparse.ArgumentTypeError(f"expected three finite numbers START:STOP:STEP in m, got {text!r}")
    if step == 0 or (stop - start) * step < 0:
        raise argparse.ArgumentTypeError(f"expected a non-zero STEP going from START towards STOP, got {text!r}")
    n = range_points(start, stop, step)
    if n > MAX_SWEEP_POINTS:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_SWEEP_POINTS} points (the sweep limit), got {text!r} "
                                         f"= {n} points; use a larger STEP")
    return start, stop, step


def value_or_range(param: Param, what: str):
    """An argparse type: one value or ``START:STOP:STEP`` (STOP included), each checked by ``param``'s range.

    Returns a list of floats (at most :data:`MAX_SWEEP_POINTS`).
    """
    unit = f" in {param.unit}" if param.unit not in ("-", "") else ""

    def parse(text: str):
        parts = text.split(":")
        if len(parts) == 1:
            return [number(param)(text)]
        try:
            if len(parts) != 3:
                raise ValueError
            start, stop, step = (float(p) for p in parts)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected one {what} or START:STOP:STEP (three numbers{unit}), "
                                             f"got {text!r}") from None
        if not all(math.isfinite(x) for x in (start, stop, step)):
            raise argparse.ArgumentTypeError(f"expected finite numbers START:STOP:STEP{unit}, got {text!r}")
        if step == 0 or (stop - start) * step < 0:
            raise argparse.ArgumentTypeError(f"expected a non-zero STEP going from START towards STOP, got {text!r}")
        n = range_points(start, stop, step)
        if n > MAX_SWEEP_POINTS:
            raise argparse.ArgumentTypeError(f"expected at most {MAX_SWEEP_POINTS} points, got {text!r} = {n} points; "
                                             "use a larger STEP")
        for x in (start, stop):
            if not param._in_range(x):  # noqa: SLF001 - the declaration's own range test
                raise argparse.ArgumentTypeError(f"expected {param.describe()}, got {text!r}")
        from contact_models.sweep import shift_values
        return [float(v) for v in shift_values(start, stop, step)]
    parse.__name__ = what
    return parse


def _geometry_options(s) -> None:
    """Where the wheelset runs: a scenario's profiles or two profile files, and the track's geometry."""
    src = s.add_mutually_exclusive_group()
    src.add_argument("--run", help="take wheel and rail profiles from a scenario (run1, run2, run3 or a YAML path)")
    src.add_argument("--wheel", help="wheel profile file (SIMPACK .prw, type = 1); needs --rail (default with "
                     "--preset mbench: the shipped S1002 and UIC60 files)")
    s.add_argument("--rail", help="rail profile file (SIMPACK .prr, type = 0); with --wheel")
    s.add_argument("--yaw", type=number(_YAW), default=0.0, help="wheelset yaw [rad] (default 0)")
    s.add_argument("--yaw-per-shift", type=number(_YAW_PER_SHIFT), default=0.0,
                   help="extra yaw per metre of shift [rad/m] (Manchester A-2.2: 2.4 rad/m)")
    s.add_argument("--load", required=True, type=number(_LOAD), help="vertical wheel load [N], in (0, 1e7]")
    s.add_argument("--preset", choices=("mbench",), help="track/wheelset/material values of the Manchester "
                   "contact benchmark case A-2.2 (without --run/--wheel: on its shipped S1002 and UIC60 profiles)")
    s.add_argument("--gauge", type=number(_LENGTH), help="track gauge [m] (with --wheel/--rail)")
    s.add_argument("--flange-back", type=number(_LENGTH), help="flange-back distance [m] (with --wheel/--rail)")
    s.add_argument("--rail-distance", type=number(_LENGTH),
                   help="distance between rail (and wheel) profile origins [m]")
    s.add_argument("--inclination", type=number(_INCLINATION), default=None,
                   help="rail inclination [rad] to apply to the rail profile (default 0: already in it)")
    s.add_argument("--radius", type=number(_RADIUS), help="nominal wheel radius [m]")
    s.add_argument("--s", type=number(_S), default=0.0, help="track coordinate of the rail sections [m] "
                   "(e.g. inside the Run 3 crossing; default 0)")
    s.add_argument("--set", dest="set_items", action="append", default=[], metavar="KEY=VALUE",
                   help="model parameter (repeatable), checked by the model's declaration (see `wrbench models list`)")


def register(subparsers) -> None:
    p = subparsers.add_parser("contact", help="static contact studies (sweeps over lateral shift, creep curves)")
    sub = p.add_subparsers(dest="contact_command", metavar="ACTION")
    p.set_defaults(func=lambda args: (p.print_help(sys.stderr), 64)[1])

    s = sub.add_parser(
        "sweep", help="static lateral-shift sweep of a wheelset on a track, one CSV row per wheel and patch",
        description="Places a wheelset on a track and, for each lateral shift (track frame, y to the left), solves "
                    "each wheel's vertical position for the given wheel load.")
    s.add_argument("--model", required=True, help="registered contact model name (see `wrbench models list`)")
    s.add_argument("--shift", required=True, type=parse_range, metavar="START:STOP:STEP",
                   help=f"wheelset lateral shifts [m], STOP included, at most {MAX_SWEEP_POINTS} points "
                        "(e.g. --shift -0.01:0.01:0.001)")
    s.add_argument("--out", required=True, help="output CSV file")
    _geometry_options(s)
    s.set_defaults(func=cmd_sweep)

    k = sub.add_parser(
        "creep", help="creep forces at creepages prescribed at the contact point (creep curves), one CSV row per "
                      "wheel, patch and creepage triple",
        description="Places a wheelset on a track at one lateral shift, solves each wheel's vertical position for "
                    "the load (as `contact sweep`), then for every patch and every combination of the given "
                    "creepages sets the wheel's spin, tangential velocity and yaw rate so that the creepages at that "
                    "patch's contact point are the given ones (CONTACT's way of prescribing them), and evaluates the "
                    "model. Forces act on the wheel; creep_force_y_N is along the patch's tangent.")
    k.add_argument("--model", required=True, type=csv_list, metavar="M[,M...]",
                   help="registered contact model name(s), comma-separated (see `wrbench models list`)")
    k.add_argument("--shift", required=True, type=number(_SHIFT), help="wheelset lateral shift [m]")
    k.add_argument("--creepage-x", type=value_or_range(_CREEPAGE, "creepage"), default=[0.0], metavar="X",
                   help="longitudinal creepage [-]: one value or START:STOP:STEP (default 0)")
    k.add_argument("--creepage-y", type=value_or_range(_CREEPAGE, "creepage"), default=[0.0], metavar="Y",
                   help="lateral creepage [-]: one value or START:STOP:STEP (default 0)")
    k.add_argument("--spin", type=value_or_range(_SPIN, "spin creepage"), default=None, metavar="PHI",
                   help="spin creepage [1/m]: one value or START:STOP:STEP (default: the geometric spin of the "
                        "rolling wheelset at each patch)")
    k.add_argument("--side", choices=("left", "right"), default=None, help="one wheel only (default both)")
    k.add_argument("--out", required=True, help="output CSV file")
    k.add_argument("--plot", help="folder for the figures (Fx/(mu N) vs creepage_x, Fy/(mu N) vs creepage_y and "
                   "vs spin; Kalker's linear theory dashed)")
    _geometry_options(k)
    k.set_defaults(func=cmd_creep)

    c = sub.add_parser("compare", help="static sweeps of several models on Runs 1-2 (or the Manchester benchmark), "
                                       "creep curves on Run 1: CSV + figures")
    c.add_argument("--models", nargs="+", default=None, help="model names (default: every registered model "
                   "except the slow half-space reference, which is added as the reference)")
    c.add_argument("--runs", nargs="+", default=None, help="scenarios (default run1 run2)")
    c.add_argument("--preset", choices=("mbench",), help="the Manchester contact benchmark case A-2.2 instead of the "
                   "runs: S1002 on UIC60 1:40, shifts 0-10 mm with yaw 2.4 mrad per mm, 10 kN, every model and the "
                   "half-space reference at every shift")
    c.add_argument("--shift", type=parse_range, default=None, metavar="START:STOP:STEP",
                   help=f"wheelset lateral shifts [m] (default -0.01:0.01:0.001, with --preset mbench 0:0.01:0.0005; "
                        f"at most {MAX_SWEEP_POINTS} points)")
    c.add_argument("--load", type=number(_LOAD), default=None, help="wheel load [N] (default 54.5 kN, with --preset "
                   "mbench 10 kN)")
    c.add_argument("--no-creep", action="store_true", help="leave out the creep curves")
    c.add_argument("--out", required=True, help="output folder (compare.csv, creep.csv and PNG figures)")
    c.set_defaults(func=cmd_compare)


def model_params(model_cls, items) -> dict:
    """``--set KEY=VALUE`` items parsed and checked by the model's parameter declarations."""
    return models_params([model_cls], items)[model_cls.name]


def models_params(classes, items) -> dict:
    """``{model: {param: value}}``: each ``--set KEY=VALUE`` goes to every given model that declares the key.

    A key that none of them declares is an error listing what each accepts; the value is parsed and checked
    with each model's own declaration.
    """
    out: dict = {c.name: {} for c in classes}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        name = key[len("model."):] if key.startswith("model.") else key
        owners = " or ".join(repr(c.name) for c in classes)
        if not sep or not name or not value.strip():
            raise ConfigError(f"--set: expected KEY=VALUE (a parameter of {owners}), got {item!r}")
        takers = [c for c in classes if name in c.param_specs()]
        if not takers:
            accepted = "; ".join(", ".join(f"{n}={d!r}" for n, d in c.param_defaults().items()) or "(none)"
                                 for c in classes)
            raise ConfigError(f"--set: {name}: expected a parameter of {owners} ({accepted}), got {name!r}")
        for c in takers:
            if name in out[c.name]:
                raise ConfigError(f"--set: {name}: given twice")
            try:
                out[c.name][name] = c.param_specs()[name].parse(value, name)
            except WrbenchError as exc:
                raise ConfigError(f"--set: {exc}") from None
    return out


def _profile(option: str, path, *, wheel: bool, radius: float | None):
    """One SIMPACK profile file of the kind ``option`` asks for (errors name the option and the file)."""
    from contact_models import WheelProfile
    from contact_models.geometry.simpack import read_simpack_profile
    from contact_models.sweep import MBENCH
    p = check_input_file(option, path)
    try:
        prof = read_simpack_profile(p, nominal_radius=radius or MBENCH.radius)   # (a rail file ignores it)
    except WrbenchError as exc:       # the reader's errors name the file (and line); add the option
        raise (DataError if isinstance(exc, DataError) else ConfigError)(f"{option}: {exc}") from None
    if wheel and not isinstance(prof, WheelProfile):
        raise DataError(f"{option}: {p}: expected a wheel profile (SIMPACK type = 1), got a rail profile (type = 0)")
    if not wheel and isinstance(prof, WheelProfile):
        raise DataError(f"{option}: {p}: expected a rail profile (SIMPACK type = 0), got a wheel profile (type = 1)")
    return prof


def _model_classes(reg, names) -> list:
    from contact_models import UnknownModelError
    out = []
    for n in names:
        try:
            cls = reg.get(n)
        except UnknownModelError as exc:
            raise ConfigError(f"--model: {exc}") from None
        if cls not in out:
            out.append(cls)
    return out


def _setup(args):
    """The TrackSetup the geometry options describe (:func:`_geometry_options`)."""
    from contact_models import sweep
    if args.run:
        if args.rail:
            raise ConfigError("--rail: goes with --wheel, not with --run")
        from scenarios.sweep_setup import track_setup
        setup = track_setup(args.run)
    elif not args.wheel:
        if args.preset != "mbench":
            raise ConfigError("--run/--wheel: expected one of them (a scenario, or --wheel and --rail profile files; "
                              "--preset mbench alone takes the shipped Manchester benchmark profiles), got neither")
        if args.rail:
            raise ConfigError("--rail: goes with --wheel")
        from contact_models.geometry.simpack import mbench_profiles
        setup = sweep.setup_from_files(*mbench_profiles(), preset="mbench", radius=args.radius)
    else:
        if not args.rail:
            raise ConfigError("--wheel: needs --rail (the rail profile file)")
        _profile("--wheel", args.wheel, wheel=True, radius=args.radius)
        _profile("--rail", args.rail, wheel=False, radius=args.radius)
        setup = sweep.setup_from_files(args.wheel, args.rail, preset=args.preset, radius=args.radius)
    setup = setup.with_options(gauge=args.gauge, flange_back=args.flange_back, rail_distance=args.rail_distance,
                               inclination=args.inclination, radius=args.radius)
    if args.preset == "mbench" and args.run:
        setup = setup.with_options(material=sweep.MBENCH.material)
    if args.s:
        setup = dataclasses.replace(setup, s=args.s)
    return setup


def _write_csv(df, out) -> None:
    try:
        df.to_csv(out, index=False)
    except OSError as exc:
        raise ConfigError(f"--out: {out}: cannot write ({exc.strerror or exc})") from None


def cmd_sweep(args) -> int:
    from contact_models import PoseError, default_registry
    from contact_models import sweep

    reg = default_registry()
    cls = _model_classes(reg, [args.model])[0]
    params = model_params(cls, args.set_items)
    out = check_output_file("--out", args.out)
    setup = _setup(args)
    model = reg.create(args.model, **params)
    shifts = sweep.shift_values(*args.shift)
    yaws = [args.yaw + args.yaw_per_shift * s for s in shifts]
    try:
        df = sweep.static_sweep(model, setup, shifts, load=args.load, yaw=yaws)
    except PoseError as exc:
        raise ConfigError(f"--shift: {exc}") from None
    _write_csv(df, out)
    print(f"wrote {len(df)} rows to {out}")
    return 0


def cmd_creep(args) -> int:
    import pandas as pd

    from contact_models import PoseError, default_registry
    from contact_models import creep_curves as cc

    reg = default_registry()
    classes = _model_classes(reg, args.model)
    params = models_params(classes, args.set_items)
    models = [reg.create(c.name, **params[c.name]) for c in classes]
    for m in models:
        if not m.tags().creep_forces:
            raise ConfigError(f"--model: {m.name}: computes no creep forces with these parameters (its tags say "
                              f"creep_forces=False); choose another model or switch its creep on with --set")
    n_spin = 1 if args.spin is None else len(args.spin)
    n = len(args.creepage_x) * len(args.creepage_y) * n_spin
    if n > MAX_SWEEP_POINTS:
        raise ConfigError(f"--creepage-x/--creepage-y/--spin: expected at most {MAX_SWEEP_POINTS} creepage points in "
                          f"their product, got {len(args.creepage_x)} x {len(args.creepage_y)} x {n_spin} = {n}; use "
                          "larger STEPs")
    out = check_output_file("--out", args.out)
    plot = check_output_dir("--plot", args.plot) if args.plot else None
    setup = _setup(args)
    sides = (args.side,) if args.side else ("left", "right")
    yaw = args.yaw + args.yaw_per_shift * args.shift
    frames = []
    for m in models:
        try:
            df = cc.creep_curve(m, setup, args.shift, args.load, xi=args.creepage_x, eta=args.creepage_y,
                                phi=args.spin, yaw=yaw, sides=sides)
        except PoseError as exc:
            raise ConfigError(f"--shift: {exc}") from None
        df.insert(0, "model", m.name)
        frames.append(df)
    df = pd.concat(frames, ignore_index=True)
    _write_csv(df, out)
    print(f"wrote {len(df)} rows to {out}")
    if plot is not None:
        from reports.creep_figures import fig_creep_curves
        for side in sides:
            d = df[df["side"] == side]
            title = (f"{setup.name or 'profiles'}: {side} wheel at shift {args.shift * 1e3:g} mm, "
                     f"load {args.load / 1e3:g} kN")
            path = plot / f"creep_{side}.png"
            fig_creep_curves(d, [m.name for m in models], title).savefig(path, dpi=110)
            print(f"wrote {path}")
    bad = cc.unrealised(df)
    if len(bad):
        worst = bad.iloc[0]
        raise DataError(f"--model: {', '.join(sorted(set(bad['model'])))}: reported creepages other than the "
                        f"prescribed ones in {len(bad)} of {len(df)} rows (e.g. creepage_x {worst['creepage_x']:.6g} "
                        f"-> {worst['realised_creepage_x']:.6g}); its creepages do not follow the pose's kinematics, "
                        f"see the realised_* columns of {out}")
    return 0


def cmd_compare(args) -> int:
    from benchmark.plan import resolve_models, resolve_runs
    from contact_models import default_registry
    from contact_models import creep_curves as cc
    from contact_models import sweep
    from contact_models.geometry.simpack import mbench_profiles
    from reports.creep_figures import fig_creep_curves
    from reports.figures import fig_sweep
    from scenarios import list_runs
    from scenarios.sweep_setup import track_setups

    reg = default_registry()
    models = resolve_models(args.models, reg) if args.models else [n for n in reg.names() if n != "halfspace"]
    if args.preset == "mbench":
        if args.runs:
            raise ConfigError("--runs: goes without --preset mbench (the preset sets the profiles)")
        setups = {"mbench": sweep.setup_from_files(*mbench_profiles(), preset="mbench")}
        shifts = sweep.shift_values(*(args.shift or (0.0, 0.010, 0.0005)))
        load = args.load or sweep.MBENCH.load
        yaw_per_shift = sweep.MBENCH.yaw_per_shift
    else:
        setups = track_setups(resolve_runs(args.runs or ["run1", "run2"], [r[0] for r in list_runs()]))
        shifts = sweep.shift_values(*(args.shift or (-0.01, 0.01, 0.001)))
        load = args.load or 54.5e3
        yaw_per_shift = 0.0
    out = check_output_dir("--out", args.out)
    ref = ["halfspace"] if "halfspace" in reg and "halfspace" not in models else []
    df = sweep.compare_models(models + ref, setups=setups, shifts=shifts, load=load, registry=reg,
                              yaw_per_shift=yaw_per_shift)
    df.to_csv(out / "compare.csv", index=False)
    names = models + ref
    for run in setups:
        fig_sweep(df, run, names).savefig(out / f"compare_{run}.png", dpi=110)
    print(f"wrote {len(df)} rows and figures to {out}")
    if args.no_creep or "run1" not in setups:
        return 0
    flange = cc.flange_shift(df[df["model"].isin(models)], side="left", run="run1")
    poses = {"centred": 0.0, **({"flange": flange} if flange is not None else {})}
    creepers = [m for m in names if reg.create(m).tags().creep_forces]
    cr = cc.compare_creep(creepers, setups["run1"], poses, load, side="left", registry=reg)
    cr.insert(0, "run", "run1")
    cr.to_csv(out / "creep.csv", index=False)
    for label, shift in poses.items():
        d = cr[cr["pose"] == label]
        fig_creep_curves(d, names, f"run1, left wheel, {label} (shift {shift * 1e3:g} mm), load {load / 1e3:g} kN"
                         ).savefig(out / f"creep_run1_{label}.png", dpi=110)
    where = f"; flange pose: shift {flange * 1e3:g} mm" if flange is not None else "; no flange pose in the sweep"
    print(f"wrote {len(cr)} creep-curve rows and figures to {out}{where}")
    return 0
