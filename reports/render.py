"""Assemble the report from a results folder and write it as one self-contained HTML file and a PDF.

:func:`build_report` reads the store (never simulates), makes every figure and table and
returns a :class:`Report`; :func:`write_html` and :func:`reports.pdf.write_pdf` render the same content.
Figures are embedded in the HTML as base64 PNG (no external requests); the PDF has one
page per figure and the tables as text pages (TrueType fonts, so the text extracts).
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import sys
import traceback
from pathlib import Path
from dataclasses import dataclass
from typing import Callable

import pandas as pd
from matplotlib.figure import Figure

from benchmark.store import atomic_write_bytes

from . import claims as C
from . import convergence as CV
from . import creep_figures as CF
from . import figures as F
from . import tables as T
from .blocks import FigureBlock, Report, Section, TableBlock, TextBlock
from .claims_paper import paper_claims
from .data import RUN_TITLES, ReportData
from .pdf import _pdf_child, write_pdf
from .snapshots import SnapshotCache
from .style import PAPER_NAMES, color_map, missing_figure

__all__ = ["Report", "Section", "FigureBlock", "TableBlock", "TextBlock", "build_report", "write_html", "write_pdf",
           "write_both", "render_report"]


def _safe_fig(fig_id: str, title: str, fn: Callable[[], Figure], caption: str = "") -> FigureBlock:
    """A figure, or a 'not available' figure naming the error (the report never crashes on one figure)."""
    try:
        fig = fn()
        missing = None
        if fig.axes and not any(ax.has_data() for ax in fig.axes):
            missing = fig.axes[0].texts[0].get_text() if fig.axes[0].texts else "no data"
    except Exception as exc:  # noqa: BLE001
        fig = missing_figure(title, f"{type(exc).__name__}: {exc}")
        missing = f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=4)}"
    return FigureBlock(fig_id, title, fig, caption, missing)


def _sweep_figures(data: ReportData) -> list:
    sw = data.sweeps()
    blocks: list = []
    if not sw:
        blocks.append(TextBlock(["The static contact-sweep comparison was not computed for this results folder "
                                 "(`wrbench run --no-sweeps`, or a folder from an older run)."]))
        return blocks
    if sw.get("status") != "ok":
        blocks.append(TextBlock([f"The static contact-sweep comparison failed: {sw.get('error')}"]))
    for t in sw.get("tables") or []:
        if t.get("kind", "sweep") != "sweep":
            continue
        p = data.store.sweeps_dir / t["file"]
        try:
            df = pd.read_parquet(p)
        except Exception as exc:  # noqa: BLE001
            blocks.append(TextBlock([f"sweep table {p} unreadable: {exc}"]))
            continue
        for i, run in enumerate(sorted(set(df["run"])) if "run" in df else []):
            blocks.append(_safe_fig(f"sweep-{i + 1}", f"Static contact sweep, {run}",
                                    lambda run=run: F.fig_sweep(df, run, data.models),
                                    "compare_models (contact_models.sweep): each wheel in vertical equilibrium "
                                    "under the static load at each wheelset lateral shift, computed once per "
                                    "`wrbench run`; squares: half-space reference (coarser shift grid)."))
        blocks.append(TableBlock("sweep-table", "Static contact sweep at the reference's shifts (per wheel: total "
                                 "area and normal force, largest max pressure, position of the main patch)",
                                 _sweep_summary(df, sw.get("reference_shifts_m") or []),
                                 f"Full table ({len(df)} rows): {p.parent / 'sweep.csv'}."))
    if sw.get("reference_error"):
        blocks.append(TextBlock([f"The half-space reference sweep failed: {sw['reference_error']}"]))
    return blocks


def _creep_section(data: ReportData) -> Section:
    """Creep curves of every model and of the exact reference (from ``sweeps/creep.parquet``), and the
    reference's tractions and adhesion areas at the Fig. 16/19 poses (recomputed from the stored poses)."""
    sec = Section("creep", "Creep characterisation")
    sw = data.sweeps() or {}
    tables = [t for t in sw.get("tables") or [] if t.get("kind") == "creep"]
    poses = sw.get("creep_poses_m") or {}
    sec.blocks.append(TextBlock([
        "Creep curves on the Run 1 profiles, left wheel, at the static load, computed once per `wrbench run` "
        "(contact_models.creep_curves): the wheel's height solved for the load as in the sweep, then the "
        "creepages prescribed at each patch's contact point (as CONTACT takes them: the wheel's spin, tangential "
        "velocity and yaw rate set so that the model's own contact-point kinematics give them). Curves: "
        "longitudinal creepage with eta = 0 and the geometric spin of the rolling wheelset, lateral creepage "
        "with xi = 0 and the geometric spin, spin with xi = eta = 0. Black: the half-space reference (Kalker's "
        "exact steady rolling on the normal solution's grid); dashed: each model's Kalker linear theory on its "
        "patch's equivalent ellipse. Poses: " + (", ".join(f"{k} (shift {v * 1e3:g} mm)" for k, v in poses.items())
                                                   or "none") + "; the flange pose is the first shift of the "
        "models' sweep at which every model's main patch is on the flange (contact angle > 0.5 rad)."]))
    if not tables:
        why = sw.get("creep_error") or ("the folder's sweeps have no creep curves (an older run, or "
                                        "`wrbench run --no-sweeps`)")
        sec.blocks.append(TextBlock([f"The creep curves are not available: {why}"]))
    for t in tables:
        p = data.store.sweeps_dir / t["file"]
        try:
            df = pd.read_parquet(p)
        except Exception as exc:  # noqa: BLE001
            sec.blocks.append(TextBlock([f"creep table {p} unreadable: {exc}"]))
            continue
        for i, label in enumerate(dict.fromkeys(df["pose"])):
            d = df[df["pose"] == label]
            shift = float(d["shift_m"].iloc[0])
            sec.blocks.append(_safe_fig(
                f"creep-{i + 1}", f"Creep curves, {t['run']} {label} (shift {shift * 1e3:g} mm)",
                lambda d=d, label=label, shift=shift: CF.fig_creep_curves(
                    d, data.models + ["halfspace"], f"{t['run']}, left wheel, {label} (shift {shift * 1e3:g} mm)"),
                f"Full table: {p.parent / 'creep.csv'}."))
        sec.blocks.append(TableBlock("creep-table", "Creep forces at a few creepages (main patch), and the "
                                     "difference from the half-space reference in per cent of mu N",
                                     CF.creep_summary(df), "F/muN: force over the Coulomb bound of the patch."))
    if sw.get("creep_error") and tables:
        sec.blocks.append(TextBlock([f"Part of the creep curves failed: {sw['creep_error']}"]))
    sec.blocks += [_Pending("run1-traction"), _Pending("run2-traction")]
    return sec


def _render_png(sections) -> None:
    """The PNG of every figure of ``sections`` built in this process that has none yet."""
    for sec in sections:
        for b in sec.blocks:
            if isinstance(b, FigureBlock):
                b.png()


@dataclass
class _Pending:
    """The place of a figure :func:`_snapshot_figures` builds (in a forked child, meanwhile)."""

    fig_id: str


def _snapshot_figures(data: ReportData, reference_options: dict | None) -> tuple[dict, dict]:
    """The figures that re-evaluate the stored poses (the models' patches, the half-space reference and its
    tractions: most of the report's computing) by figure id, and the snapshots they computed
    (:meth:`SnapshotCache.snapshots`, which the findings reuse)."""
    snaps = SnapshotCache(reference_options)
    blocks = {}
    for run, fig_patch in (("run1", "16"), ("run2", "19")):
        blocks[f"{run}-patches"] = _safe_fig(
            f"{run}-patches", f"{run}: contact patches (Fig. {fig_patch})",
            lambda run=run: F.fig_patch_shapes(data, run, snaps),
            "Patches at s_r = 0 and 25 m re-evaluated at the stored pose, overlaid with the half-space reference "
            "computed from the same pose and stored normal force.")
    blocks["run2-smoothing"] = _safe_fig("run2-smoothing", "run2: voco-like B-curvature smoothing (Fig. 20)",
                                         lambda: F.fig_voco_smoothing(data, snaps))
    blocks["run2-pressure"] = _safe_fig("run2-pressure", "run2: sharp-edge pressure (Fig. 21)",
                                        lambda: F.fig_sharp_edge_pressure(data, snaps))
    for run, fig in (("run1", "16"), ("run2", "19")):
        blocks[f"{run}-traction"] = _safe_fig(
            f"{run}-traction", f"{run}: reference tractions and adhesion areas (Fig. {fig} poses)",
            lambda run=run, fig=fig: _traction_figure(data, snaps, run, fig),
            "Half-space reference at each model's stored pose and normal force (the patches "
            f"of Fig. {fig}), exact steady rolling at the creepages of that pose's "
            "kinematics: |p_t| and the adhesion area (outlined in blue; the rest of the patch slips).")
    return blocks, snaps.snapshots()


def _traction_figure(data: ReportData, snaps, run: str, fig_no: str) -> Figure:
    cases = [c for c in data.ok_cases(run) if c.model != "halfspace"]
    rows = [(c.model, [snaps.reference_creep(c, "trailing", c.outer_side, s) for s in F.PATCH_S]) for c in cases]
    return CF.fig_reference_traction(rows, f"{run}: half-space reference, tangential traction of the outer "
                                     f"trailing wheel at the poses of Fig. {fig_no}",
                                     [f"s_r = {s:g} m" for s in F.PATCH_S])


def _sweep_summary(df: pd.DataFrame, shifts) -> pd.DataFrame:
    import numpy as np
    need = {"model", "run", "shift_m", "side", "area_m2", "normal_force_N"}
    if not need <= set(df.columns):
        return df.head(40)
    if shifts:
        df = df[np.isclose(df["shift_m"].to_numpy(float)[:, None], np.asarray(shifts, float)[None, :],
                           atol=1e-7).any(axis=1)]
    rows = []
    for (run, model, shift, side), g in df.groupby(["run", "model", "shift_m", "side"], sort=True):
        main = g.sort_values("normal_force_N", ascending=False).iloc[0]
        rows.append({"run": run, "shift [mm]": round(float(shift) * 1e3, 2), "side": side, "model": model,
                     "patches": int((g["normal_force_N"] > 0).sum()),
                     "area [mm^2]": round(float(g["area_m2"].sum()) * 1e6, 2),
                     "normal force [kN]": round(float(g["normal_force_N"].sum()) / 1e3, 2),
                     "max pressure [GPa]": round(float(g["max_pressure_Pa"].max()) / 1e9, 3)
                     if "max_pressure_Pa" in g else None,
                     "u_r main [mm]": round(float(main.get("y_rail_m", float("nan"))) * 1e3, 2)})
    return pd.DataFrame(rows).sort_values(["run", "side", "shift [mm]", "model"], kind="stable")


def build_report(root, *, title: str = "wrbench report", reference_options: dict | None = None,
                 png: bool = False) -> Report:
    """Every figure and table of the report from the results folder ``root``.

    ``reference_options`` go to ``halfspace_snapshot`` (e.g. ``{"cells": 32, "max_refinements": 0}`` for a quick look).
    With ``png`` the figures built here are rendered as the HTML's PNGs while the forked children build theirs
    (:meth:`FigureBlock.png`, the figure's first draw, as :func:`write_html` would do it next).
    """
    data = ReportData(root)
    damage = _Forked(_damage_section, data)        # the damage section meanwhile in a forked child
    # and the figures that solve the half-space reference at stored poses in another one (placeholders below)
    snapshot_figures = _Forked(_snapshot_figures, data, reference_options)
    snaps = SnapshotCache(reference_options)
    models = data.models
    colors = color_map(models + ["halfspace"])
    sections: list[Section] = []

    overview = Section("overview", "Overview")
    n_ok = sum(c.ok for c in data.cases.values())
    overview.blocks.append(TextBlock([
        f"Results folder: {data.root} - {len(data.cases)} case(s), {n_ok} ok, {len(data.cases) - n_ok} failed.",
        "Models (colour used in every figure): " + ", ".join(
            f"{m} ({colors[m]}{', reproduces the methods of ' + PAPER_NAMES[m] if m in PAPER_NAMES else ''})"
            for m in models) + "; half-space reference: black, dashed.",
        "Runs 1-2 curve to the left, so the outer wheels are the right wheels; Run 3's crossing is in the right rail. "
        "s_r is each wheel's own track coordinate (0 at the transition start, or at crossing section '1').",
    ]))
    if data.notices:
        overview.blocks.append(TextBlock(["Warning: " + n for n in data.notices]))
    matrix = pd.DataFrame([{"model": m, **{r: (data.case(m, r).manifest.get("status") if data.case(m, r) else "not run")
                                           for r in data.runs}} for m in models])
    overview.blocks.append(TableBlock("matrix", "Cases in the results folder", matrix))
    sections.append(overview)

    for run, fig_pos, fig_force, fig_patch in (("run1", "15", "17", "16"), ("run2", "18", "22", "19")):
        sec = Section(run, RUN_TITLES[run])
        if run not in data.runs:
            sec.blocks.append(TextBlock([f"{run} was not run: no case in this results folder."]))
        sec.blocks.append(_safe_fig(f"{run}-area", f"{run}: contact area (Fig. 14)",
                                    lambda run=run: F.fig_contact_area(data, run),
                                    "Contact area of the patches of the outer trailing (a) and leading (b) wheels."))
        sec.blocks.append(_safe_fig(f"{run}-position", f"{run}: contact position (Fig. {fig_pos})",
                                    lambda run=run: F.fig_contact_position(data, run),
                                    "Contact position on the wheel and on the rail, outer trailing wheel, beside "
                                    "the profiles."))
        sec.blocks.append(_safe_fig(f"{run}-forces", f"{run}: contact forces (Fig. {fig_force})",
                                    lambda run=run: F.fig_forces(data, run),
                                    "Normal, longitudinal and lateral creep force, outer trailing wheel."))
        sec.blocks.append(_Pending(f"{run}-patches"))
        if run == "run2":
            sec.blocks += [_Pending("run2-smoothing"), _Pending("run2-pressure")]
        sections.append(sec)

    sec3 = Section("run3", RUN_TITLES["run3"])
    if "run3" not in data.runs:
        sec3.blocks.append(TextBlock(["run3 was not run: no case in this results folder."]))
    for ws in ("leading", "trailing"):
        sec3.blocks.append(_safe_fig(f"run3-{ws}", f"run3: crossing, {ws} wheelset (Fig. 23)",
                                     lambda ws=ws: F.fig_crossing(data, ws),
                                     "Contact position along the crossing and normal force of the right (crossing) "
                                     "wheel, whole window and intervals '1', '2', '3'; dashed: first contact on the "
                                     "nose, x: loss of contact."))
    sections.append(sec3)

    perf = Section("table1", "Table 1: computing time per simulated second")
    perf.blocks.append(TableBlock("table1", "Table 1 (this run): computing time per simulated second, tabulation "
                                  "time, and the paper's value for the code each pipeline reproduces", T.table1(data),
                                  "s per simulated s = time integration wall time / simulated time (lead-in included), as the "
                                  "simulator reports it; wall per simulated s also counts tabulation (its own "
                                  "column), the static equilibrium and setup. Tables a model extends during the "
                                  "run (voco-like, when a pose leaves the tabulated lateral range) count in the "
                                  "integration time; the scenario section lists each case's range, extensions and "
                                  "their time. The paper's "
                                  "MUBODyn values are given in h/s (x 3600 for s/s). Different machines, languages "
                                  "and models: compare orders of magnitude, not values."))
    perf.blocks.append(TableBlock("table1-paper", "Table 1 as published (paper)", T.table1_paper()))
    sections.append(perf)
    sections.append(CV.convergence_section(data))

    agree = Section("agreement", "Agreement between models")
    agreement = T.agreement(data)
    for run in data.runs:
        agree.blocks.append(_safe_fig(f"agreement-{run}", f"{run}: agreement at a glance (NRMS)",
                                      lambda run=run: F.fig_agreement_heatmap(agreement, run),
                                      "NRMS of each quantity for each pair of models; the full table follows."))
    agree.blocks.append(TableBlock("agreement", "Normalised RMS difference per quantity and pair of models",
                                   agreement,
                                   "NRMS = RMS(a - b) / sqrt((RMS(a)^2 + RMS(b)^2) / 2) over the common window, per "
                                   "wheel totals (positions: the patch with the largest normal force) of the outer "
                                   "trailing wheel (Runs 1-2) or the leading right wheel (Run 3); 0 = identical.",
                                   "(needs at least two successful models on a run)"))
    agree.blocks.append(TableBlock("peaks", "Peak values per model", T.peaks(data)))
    sections.append(agree)

    if png:
        _render_png(sections)
    sections.append(damage.result())

    sweep = Section("sweeps", "Static contact-sweep comparison")
    sweep.blocks.extend(_sweep_figures(data))
    sections.append(sweep)
    sections.append(_creep_section(data))

    scen = Section("scenario", "Scenario parameters, readings and assumptions")
    scen.blocks.append(TableBlock("readings", "Readings and assumptions (comments of the stored scenario files)",
                                  T.readings(data), empty_text="(no stored scenario files)"))
    scen.blocks.append(TableBlock("parameters", "Scenario parameters as simulated (SI units)",
                                  T.scenario_parameters(data)))
    scen.blocks.append(TableBlock("contact-run-info", "Contact models' run facts per case and rail (tabulated "
                                  "ranges and their extensions during the run)", T.contact_run_info(data),
                                  "ContactModel.run_info() of each rail's model at the end of the run, as the "
                                  "manifest records it. voco-like: lateral_range_m is the lateral range its tables "
                                  "cover (the lateral_range parameter, extended by the run when a pose left it), "
                                  "table_extensions how often the run extended it and table_extension_time_s how "
                                  "long that took (inside the integration time), cache_hit whether the first "
                                  "tables came from the on-disk cache.",
                                  "(no contact model of these cases reports run facts)"))
    sections.append(scen)

    if png:
        _render_png(sections)
    blocks, done = snapshot_figures.result()
    snaps.add(done)                                 # the findings reuse the snapshots the figures computed
    for sec in sections:
        sec.blocks = [blocks[b.fig_id] if isinstance(b, _Pending) else b for b in sec.blocks]

    fails = Section("failures", "Failed cases")
    fails.blocks.append(TableBlock("failed", "Failed cases and their errors", T.failed_cases(data),
                                   empty_text="(none: every stored case finished ok)"))
    missing = [b for s in sections for b in s.blocks if isinstance(b, FigureBlock) and b.missing]
    if missing:
        fails.blocks.append(TableBlock("missing-figures", "Figures not (fully) available",
                                       pd.DataFrame([{"figure": b.title, "reason": b.missing.splitlines()[0]}
                                                     for b in missing])))
    sections.append(fails)

    ver = Section("versions", "Package versions")
    ver.blocks.append(TableBlock("versions", "Package versions recorded in the manifests", T.versions(data)))
    sections.append(ver)

    # the findings are evaluated last (they reuse the figures' snapshots and the agreement table) but shown first
    claim_results = C.evaluate_claims(data, paper_claims(), snaps=snaps, agreement=agreement)
    sections.insert(1, _claims_section(claim_results))
    return Report(title=title, root=str(data.root), sections=sections, claims=claim_results,
                  notices=list(data.notices),
                  generated_utc=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))


class _Forked:
    """``fn(*args)`` in a forked child (its value pickled back), or here where ``fork`` is not available or the
    child fails (then an error is raised here, with its own message). Blocks of figures pickle (matplotlib
    figures do), so a section can be built beside the rest of the report."""

    def __init__(self, fn, *args):
        import multiprocessing as mp
        import os

        from benchmark.procs import stop_signals_blocked
        self.fn, self.args, self.proc, self.conn = fn, args, None, None
        if "fork" not in mp.get_all_start_methods():
            return
        ctx = mp.get_context("fork")
        self.conn, child_end = ctx.Pipe(duplex=False)
        self.proc = ctx.Process(target=_forked_main, args=(fn, args, child_end, os.getpid()),
                                name="wrbench report", daemon=True)
        with stop_signals_blocked():
            self.proc.start()
        child_end.close()

    def result(self):
        import pickle
        value = None
        if self.proc is not None:
            try:
                value = pickle.loads(self.conn.recv_bytes())
            except (EOFError, OSError, pickle.UnpicklingError):
                value = None
            finally:
                self.conn.close()
                self.proc.join(timeout=10)
                if self.proc.is_alive():
                    self.proc.terminate()
                    self.proc.join(timeout=5)
        return self.fn(*self.args) if value is None else value


def _forked_main(fn, args, conn, parent_pid: int) -> None:
    import pickle

    from benchmark.procs import die_with_parent, reset_worker_signals
    reset_worker_signals()
    die_with_parent(parent_pid)
    try:
        payload = pickle.dumps(fn(*args), protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # noqa: BLE001 - the parent computes it again and reports the error with its own message
        sys.exit(1)
    conn.send_bytes(payload)
    conn.close()


def _damage_section(data: ReportData) -> Section:
    """Wear and RCF indices per patch (T-gamma, Burstow, FI_surf, USFD wear), accumulated, and the shakedown map."""
    from . import damage as D
    from . import damage_figures as DF
    sec = Section("damage", "Damage: wear and rolling-contact-fatigue indices")
    try:
        rep = D.damage_report(data)
    except Exception as exc:  # noqa: BLE001  (the report never crashes on one section)
        sec.blocks.append(TextBlock([f"The damage indices could not be computed: {type(exc).__name__}: {exc}"]))
        return sec
    p = rep.params
    sec.blocks.append(TextBlock([
        "Post-processing of the stored patches (no re-run): T-gamma = |Fx xi| + |Fy eta| + |Mz phi| [N = J/m]; "
        "Burstow's RCF damage function (WLRM) of T-gamma without its spin term, per passage of a rail section "
        "and per revolution of the wheel; Ekberg's FI_surf = mu_eff - 2 pi a b k / (3 Fz) with pi a b the patch "
        f"area and k = {p.k_Pa / 1e6:.0f} MPa; the USFD wear function of T-gamma / A. An index needing a quantity "
        "a model does not provide is not available (table below), never estimated."]))
    for run in data.runs:
        sec.blocks.append(_safe_fig(f"damage-{run}", f"{run}: T-gamma and FI_surf vs s_r",
                                    lambda run=run: DF.fig_damage_vs_s(rep.indices, run, data.models),
                                    "Outer trailing wheel (Runs 1-2), crossing wheels (Run 3); T-gamma summed over "
                                    "patches, FI_surf of the patch with the largest value."))
    for run in data.runs:
        sec.blocks.append(_safe_fig(f"shakedown-{run}", f"{run}: shakedown map",
                                    lambda run=run: DF.fig_shakedown_map(rep.indices, run, data.models, p.k_Pa),
                                    "Johnson's shakedown map for a Hertzian line contact (limits computed from its "
                                    "elastic stress field, Tresca): each patch at (mu_eff, p0/k), p0 = 3 Fz / (2 A)."))
    sec.blocks.append(TableBlock("damage-accumulated", "Indices accumulated over the window per model, run and wheel "
                                 "(Run 3 crossing wheels also per rail part)", _round(rep.accumulated),
                                 "wear: integral of the USFD wear per metre; energy: integral of T-gamma; wheel RCF "
                                 "damage: Miner sum over the wheel's revolutions; rail RCF damage: largest damage per "
                                 "passage at one rail section."))
    sec.blocks.append(TableBlock("damage-spread", "Spread of the accumulated indices between models",
                                 _round(rep.spread), empty_text="(needs at least two successful models on a run)"))
    na = rep.availability[rep.availability["availability"] != "available"] if not rep.availability.empty \
        else rep.availability
    sec.blocks.append(TableBlock("damage-availability", "Indices not available (a quantity the model did not provide)",
                                 na, empty_text="(every index is available for every case)"))
    sec.blocks.append(TableBlock("damage-parameters", "Formulas, parameters and sources of the indices",
                                 pd.DataFrame([
                                     {"index": "RCF damage (Burstow, WLRM)", "parameters":
                                      f"0 below {p.rcf.onset:g} N, {p.rcf.peak_damage:g} at {p.rcf.peak:g} N, 0 from "
                                      f"{p.rcf.wear_only:g} N (linear between)", "source": p.rcf.source},
                                     {"index": "wear rate (USFD)", "parameters":
                                      f"{p.wear.mild_slope:g} Tg/A below {p.wear.mild_end:g} N/mm^2, "
                                      f"{p.wear.severe_rate:g} ug/(m mm^2) up to {p.wear.severe_end:g} N/mm^2, "
                                      "not available above", "source": p.wear.source},
                                     {"index": "FI_surf (Ekberg)", "parameters": f"k = {p.k_Pa / 1e6:g} MPa",
                                      "source": p.k_source},
                                     {"index": "shakedown map (Johnson)", "parameters": "line contact, Tresca, "
                                      "full-slip traction mu p", "source": "Johnson (1985) Contact Mechanics; Johnson "
                                      "(1989) Proc IMechE C 203:151-163; limits recomputed in reports.shakedown"}])))
    return sec


def _round(df: pd.DataFrame) -> pd.DataFrame:
    """Numbers to 4 significant digits for display."""
    if df is None or df.empty:
        return df
    out = df.copy()
    for c in out.columns:
        if pd.api.types.is_float_dtype(out[c]):
            out[c] = [T._f(v, 4) for v in out[c]]
    return out


_VERDICT_CLASS = {C.HOLDS: "holds", C.DIFFERS: "differs", C.NOT_COMPUTABLE: "nc"}


def _claims_section(results) -> Section:
    """'The paper's findings, checked': the tally, one row per claim linked to its figure, the criteria."""
    sec = Section("findings", "The paper's findings, checked")
    sec.blocks.append(TextBlock([
        f"{C.tally(results)}. Each claim of the paper's Section 4 is computed from this results folder "
        "(mubodyn-like stands for MUBODyn, voco-like for VOCO, kp-fastsim for VI-Rail). A claim is 'not computable' "
        "when a model it names is not in the folder or its case failed. The numeric criteria follow the table, "
        "each with its reason; they were chosen from the paper's wording and the physics, not tuned to the results."]))
    table = C.claims_table(results)
    shown = table[["#", "run", "claim", "verdict", "our numbers", "paper", "figure"]]
    sec.blocks.append(TableBlock(
        "claims", "Findings of the paper (Section 4) and their verdict on this folder", shown,
        "figure: the report figure or table the claim is about (a link in the HTML report).",
        links={"figure": [f"#{a}" for a in table["figure"]]},
        cell_classes={"verdict": [_VERDICT_CLASS[v] for v in table["verdict"]]}))
    sec.blocks.append(TableBlock("claims-criteria", "How each claim is computed", table[["#", "claim", "criterion"]]))
    sec.blocks.append(TableBlock("criteria", "The numeric criteria (defined once, reports.claims.CRITERIA)",
                                 pd.DataFrame([{"name": c.name, "value": c.value, "meaning": c.meaning,
                                                "reason": c.reason} for c in C.CRITERIA.values()])))
    return sec


# -- HTML ------------------------------------------------------------------------------------------------
def _table_html(frame: pd.DataFrame, empty_text: str, links: dict | None = None, classes: dict | None = None) -> str:
    if frame is None or frame.empty:
        return f'<p class="empty">{html.escape(empty_text)}</p>'
    if not links and not classes:
        return frame.to_html(index=False, border=0, classes="tbl", na_rep="-", escape=True)
    links, classes = links or {}, classes or {}
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in frame.columns)
    rows = []
    for i, row in enumerate(frame.itertuples(index=False)):
        cells = []
        for col, v in zip(frame.columns, row):
            text = "-" if v is None or (isinstance(v, float) and v != v) else html.escape(str(v))
            if col in links and links[col][i]:
                text = f'<a href="{html.escape(links[col][i])}">{text}</a>'
            cls = f' class="{html.escape(classes[col][i])}"' if col in classes and classes[col][i] else ""
            cells.append(f"<td{cls}>{text}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<table class="tbl"><thead><tr>{head}</tr></thead><tbody>' + "".join(rows) + "</tbody></table>")


def write_html(report: Report, path) -> Path:
    import jinja2
    env = jinja2.Environment(loader=jinja2.PackageLoader("reports", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]))
    tpl = env.get_template("report.html.j2")
    sections = []
    for s in report.sections:
        blocks = []
        for b in s.blocks:
            if isinstance(b, FigureBlock):
                blocks.append({"kind": "figure", "id": b.fig_id, "title": b.title, "caption": b.caption,
                               "missing": b.missing, "src": "data:image/png;base64," +
                               base64.b64encode(b.png()).decode("ascii")})
            elif isinstance(b, TableBlock):
                blocks.append({"kind": "table", "id": b.table_id, "title": b.title, "note": b.note,
                               "html": _table_html(b.frame, b.empty_text, b.links, b.cell_classes)})
            else:
                blocks.append({"kind": "text", "title": b.title, "paragraphs": b.paragraphs})
        sections.append({"id": s.sec_id, "title": s.title, "blocks": blocks})
    text = tpl.render(title=report.title, root=report.root, generated=report.generated_utc, sections=sections)
    path = Path(path)
    atomic_write_bytes(path, text.encode("utf-8"))
    return path


def render_report(root, html_path=None, pdf_path=None, title: str = "wrbench report",
                  reference_options: dict | None = None) -> Report:
    """Build the report of ``root`` and write the HTML and/or PDF (default: ROOT/report.html and ROOT/report.pdf)."""
    report = build_report(root, title=title, reference_options=reference_options, png=bool(html_path) or not pdf_path)
    if html_path is None and pdf_path is None:
        html_path, pdf_path = Path(root) / "report.html", Path(root) / "report.pdf"
    if html_path and pdf_path:
        write_both(report, html_path, pdf_path)
    elif html_path:
        write_html(report, html_path)
    elif pdf_path:
        write_pdf(report, pdf_path)
    return report


def write_both(report: Report, html_path, pdf_path) -> None:
    """The HTML and the PDF at once: a forked child writes the PDF's first part (:func:`reports.pdf.pdf_parts`;
    it inherits the built report, figures included) while this process writes the HTML and then the second
    part; the parts are joined. The files are those :func:`write_html` and :func:`write_pdf` write. Where
    ``fork`` is not available, or when the child fails, its part is written here (a failure then raises with
    its own message)."""
    import multiprocessing as mp
    import os

    from benchmark.procs import stop_signals_blocked

    from .pdf import join_parts, pdf_parts, write_part
    if "fork" not in mp.get_all_start_methods():
        write_html(report, html_path)
        write_pdf(report, pdf_path)
        return
    first, second = pdf_parts(report)
    part_path = Path(f"{pdf_path}.part1")
    proc = mp.get_context("fork").Process(target=_pdf_child, args=(report, first, part_path, os.getpid()),
                                          name="wrbench report pdf", daemon=True)
    with stop_signals_blocked():
        proc.start()
    try:
        try:
            write_html(report, html_path)
            rest = write_part(second)
            proc.join()
        finally:
            if proc.is_alive():
                proc.terminate()
                proc.join(timeout=5)
        head = part_path.read_bytes() if proc.exitcode == 0 else write_part(first)
    finally:
        part_path.unlink(missing_ok=True)
    join_parts(report, [head, rest], pdf_path)
