"""The report renders from the store alone: HTML (self-contained, every figure, Table 1) and PDF (pages, text)."""

import base64
import html.parser
import os
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmark.runner import run_matrix
from benchmark.testing.fakesim import FakeSimulator
from benchmark.testing.plugins import FakeEntryPoint, exploding_model_class, patch_entry_points

ROOT = Path(__file__).resolve().parents[2]
PLUGIN_SRC = ROOT / "examples" / "plugin_model" / "src"
FAST_REF = {"cells": 24, "max_refinements": 0}
#: a short output step keeps the stand-in data small; the windows stay the scenarios' own (-5..30 m, crossing)
SETS = ["simulation.output_step=2e-3"]
FIGURE_IDS = ["run1-area", "run1-position", "run1-forces", "run1-patches", "run2-area", "run2-position", "run2-forces",
              "run2-patches", "run2-smoothing", "run2-pressure", "run3-leading", "run3-trailing"]


def _plugin_eps():
    sys.path.insert(0, str(PLUGIN_SRC))
    from wrbench_hertz_she import HertzSHE
    return [FakeEntryPoint(HertzSHE), FakeEntryPoint(exploding_model_class("exploding"))]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A store with hertz-simple and the plugin on Runs 1-3 (stand-in simulate) and a failing model on Run 1."""
    out = tmp_path_factory.mktemp("results")
    with pytest.MonkeyPatch.context() as mp:
        patch_entry_points(mp, _plugin_eps())
        run_matrix(out, models=["hertz-simple", "hertz-she"], runs=["run1", "run2", "run3"], set_items=SETS, jobs=2,
                   simulator=FakeSimulator(), progress=False, reference_shifts=(), log=lambda m: None)
        run_matrix(out, models=["exploding"], runs=["run1"], set_items=SETS, executor="serial",
                   simulator=FakeSimulator(), progress=False, sweeps=False, log=lambda m: None)
        from reports.render import build_report, write_html, write_pdf
        report = build_report(out, reference_options=FAST_REF)
        write_html(report, out / "report.html")
        write_pdf(report, out / "report.pdf")
        yield out, report


class _Checker(html.parser.HTMLParser):
    VOID = {"meta", "img", "br", "hr", "link", "input", "col", "area", "base", "source", "wbr"}

    def __init__(self):
        super().__init__()
        self.stack, self.errors, self.imgs, self.ids, self.urls = [], [], [], set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for k in ("src", "href"):
            if k in a and not a[k].startswith(("data:", "#")):
                self.urls.append(a[k])
        if tag == "img":
            self.imgs.append(a.get("src", ""))
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"unbalanced </{tag}> (open: {self.stack[-3:]})")
        else:
            self.stack.pop()


def test_html_is_self_contained_and_embeds_every_figure(results):
    out, report = results
    text = (out / "report.html").read_text(encoding="utf-8")
    chk = _Checker()
    chk.feed(text)
    chk.close()
    assert not chk.errors and not chk.stack
    assert chk.urls == []                                   # no external requests
    assert len(chk.imgs) == len(report.figures) >= len(FIGURE_IDS)
    for src in chk.imgs:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    for fid in FIGURE_IDS + ["sweep-1", "sweep-2"]:
        assert f"fig-{fid}" in chk.ids, fid
    assert "tab-sweep-table" in chk.ids
    # Table 1 with this run's values beside the paper's
    assert "tab-table1" in chk.ids and "tab-table1-paper" in chk.ids
    t1 = text[text.index('id="tab-table1"'):text.index('id="tab-table1-paper"')]
    for s in ("hertz-simple", "hertz-she", "s per simulated s", "tabulation [s]"):
        assert s in t1
    assert "11 s/s" in text and "~0.7 h/s" in text and "~33 s/s" in text
    # agreement, failed case, readings, versions
    assert "tab-agreement" in chk.ids and "NRMS" in text
    assert "FloatingPointError: boom" in text
    assert "tab-readings" in chk.ids and "Reading" in text
    assert "numpy" in text[text.index('id="tab-versions"'):]


def test_pdf_has_the_figure_and_table_pages_and_text(results):
    pypdf = pytest.importorskip("pypdf")
    out, report = results
    reader = pypdf.PdfReader(str(out / "report.pdf"))
    pages = [p.extract_text() or "" for p in reader.pages]
    assert len(pages) >= len(report.figures) + len(report.tables)
    full = "\n".join(pages)
    for s in ("Fig. 14", "Fig. 15", "Fig. 16", "Fig. 17", "Fig. 18", "Fig. 19", "Fig. 20", "Fig. 21", "Fig. 22",
              "Fig. 23", "Table 1", "hertz-she", "FloatingPointError: boom", "11 s/s", "NRMS"):
        assert s in full, s
    # one page per figure, in order: each figure's suptitle is found on its own page
    fig_pages = [i for i, t in enumerate(pages) if "contact area of the outer wheels (Fig. 14)" in t]
    assert len(fig_pages) == 2                              # Runs 1 and 2


def test_every_model_has_one_colour_across_figures(results):
    _, report = results
    seen = {}
    for blk in report.figures:
        for ax in blk.figure.axes:
            for line in ax.get_lines():
                lab = line.get_label().split(" (")[0]          # sweep legends say "model (side)"
                if lab in ("hertz-simple", "hertz-she"):
                    seen.setdefault(lab, set()).add(line.get_color())
    assert set(seen) == {"hertz-simple", "hertz-she"}
    assert all(len(c) == 1 for c in seen.values()) and seen["hertz-simple"] != seen["hertz-she"]


def test_figures_have_labelled_axes_with_units(results):
    _, report = results
    for blk in report.figures:
        if blk.fig_id not in FIGURE_IDS or blk.missing:
            continue
        for ax in blk.figure.axes:
            if ax.has_data() and ax.get_label() != "<colorbar>":
                xlabels = [a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax)]  # stacked: bottom only
                assert any(re.search(r"\[.+\]", x) for x in xlabels), (blk.fig_id, ax.get_title())
                assert re.search(r"\[.+\]", ax.get_ylabel()), (blk.fig_id, ax.get_title())


def test_patch_figures_overlay_the_halfspace_reference(results):
    _, report = results
    fig = {b.fig_id: b for b in report.figures}["run1-patches"].figure
    labels = [ln.get_label() for ax in fig.axes for ln in ax.get_lines()]
    assert labels.count("halfspace reference") == 4         # 2 models x s_r = 0, 25 m
    assert labels.count("hertz-she") == 2


def test_agreement_and_table1_values(results):
    out, report = results
    from reports.tables import nrms
    tables = {t.table_id: t.frame for t in report.tables}
    ag = tables["agreement"]
    pair = ag[(ag["run"] == "run1") & (ag["quantity"] == "normal force")]
    assert len(pair) == 1 and 0 <= pair["NRMS"].iloc[0] < 1.5
    x = np.sin(np.linspace(0, 6, 100))
    assert nrms(x, x) == 0 and nrms(x, -x) == pytest.approx(2.0)
    t1 = tables["table1"]
    row = t1[(t1["model"] == "exploding") & (t1["run"] == "run1")].iloc[0]
    assert row["status"] == "failed" and row["s per simulated s"] == "-"
    assert set(t1[t1["status"] == "ok"]["run"]) == {"run1", "run2", "run3"}


def test_crossing_marks_find_the_first_nose_contact(results):
    out, _ = results
    from reports.data import ReportData
    from reports.figures import crossing_marks
    case = ReportData(out).case("hertz-simple", "run3")
    mk = crossing_marks(case, "leading")
    from benchmark.testing.fakesim import model_factor
    s_nose = 0.92 * (2 - model_factor("hertz-simple")) ** 0.2   # where the stand-in puts the nose contact
    assert mk["first_nose_s"] == pytest.approx(s_nose, abs=0.06)


def test_missing_runs_and_unreadable_data_are_shown_not_raised(results, tmp_path):
    import shutil
    out, _ = results
    part = tmp_path / "partial"
    shutil.copytree(out / "hertz-simple" / "run3", part / "hertz-simple" / "run3")
    shutil.copytree(out / "hertz-she" / "run3", part / "hertz-she" / "run3")
    ts = part / "hertz-she" / "run3" / "timeseries.parquet"
    ts.write_bytes(ts.read_bytes()[:200])                    # truncated
    old = part / "old-model" / "run1" / "manifest.json"
    old.parent.mkdir(parents=True)
    old.write_text('{"format_version": 0, "status": "ok"}')
    from reports.render import render_report
    rep = render_report(part, part / "r.html", None, reference_options=FAST_REF)
    text = (part / "r.html").read_text()
    assert f"{old}: results format version 0" in text          # named in the failures table, not a crash
    missing = {b.fig_id for b in rep.figures if b.missing}
    assert {"run1-area", "run2-patches", "run2-smoothing"} <= missing
    assert "run3-leading" not in missing
    assert "run1 was not run" in text and "not available" in text
    # the truncated file is found by the store's verification: the case is shown as damaged, the file named
    assert "hertz-she: damaged" in "".join(t.get_text() for b in rep.figures if b.fig_id == "run3-leading"
                                           for ax in b.figure.axes for t in ax.texts)
    assert f"damaged: {ts}: 200 bytes, the manifest recorded" in text
    assert any(n.startswith(f"hertz-she/run3 is damaged: {ts}") for n in rep.notices)


def _damage(path, how):
    import pandas as pd
    if how == "truncated":
        path.write_bytes(path.read_bytes()[:500])
    elif how == "emptied":
        path.write_bytes(b"")
    elif how == "deleted":
        path.unlink()
    else:
        df = pd.read_parquet(path)
        if how == "dropped-column":
            df = df.drop(columns=["normal_force_N", "s_m"])
        else:
            df.loc[df.index[3], "normal_force_N"] = float("nan")
        df.to_parquet(path, index=False)


@pytest.mark.parametrize("format_version", [2, 1])
@pytest.mark.parametrize("how", ["truncated", "emptied", "deleted", "dropped-column", "nan"])
def test_a_damaged_case_is_shown_as_damaged_naming_the_file_and_the_rest_renders(results, tmp_path, how,
                                                                                  format_version):
    """Format 2 cases are verified by size and sha256; format 1 cases (no checksums) by their structure."""
    import json
    import shutil

    from reports.render import build_report
    out, _ = results
    part = tmp_path / "store"
    for m in ("hertz-simple", "hertz-she"):
        shutil.copytree(out / m / "run3", part / m / "run3")
    if format_version == 1:   # as an older wrbench wrote it: a list of file names, no sizes or hashes
        for m in ("hertz-simple", "hertz-she"):
            mp = part / m / "run3" / "manifest.json"
            man = json.loads(mp.read_text())
            mp.write_text(json.dumps({**man, "format_version": 1, "files": [k for k in man["files"] if "/" not in k]}))
    ts = part / "hertz-she" / "run3" / "timeseries.parquet"
    _damage(ts, how)
    rep = build_report(part, reference_options=FAST_REF)
    figs = {b.fig_id: b for b in rep.figures}
    assert not figs["run3-leading"].missing                  # hertz-simple's figure is drawn
    assert "hertz-she: damaged" in "".join(t.get_text() for ax in figs["run3-leading"].figure.axes for t in ax.texts)
    notes = [n for n in rep.notices if n.startswith("hertz-she/run3 is damaged")]
    assert len(notes) == 1 and str(ts) in notes[0], rep.notices
    failed = {t.table_id: t.frame for t in rep.tables}["failed"]
    row = failed[failed["model"] == "hertz-she"].iloc[0]
    assert row["error type"] == "StoreDamage" and str(ts) in row["error"]
    assert not any(n.startswith("hertz-simple/run3") for n in rep.notices)


def test_results_made_with_other_package_versions_than_the_lock_file_are_flagged(results, tmp_path, monkeypatch):
    import json
    import shutil

    import benchmark.manifest
    from reports.render import build_report
    out, _ = results
    part = tmp_path / "store"
    shutil.copytree(out / "hertz-simple" / "run3", part / "hertz-simple" / "run3")
    versions = json.loads((part / "hertz-simple" / "run3" / "manifest.json").read_text())["versions"]
    lock = tmp_path / "constraints.txt"
    lock.write_text(f"numpy=={versions['numpy']}\nscipy==0.1.0\n")
    monkeypatch.setattr(benchmark.manifest, "LOCK_FILE", lock)
    rep = build_report(part, reference_options=FAST_REF)
    assert rep.notices == [f"made with scipy {versions['scipy']}, but constraints.txt pins 0.1.0 (1 case(s): "
                           f"hertz-simple/run3); its numbers may differ from a run with the pinned versions"]
    lock.write_text(f"numpy=={versions['numpy']}\nscipy=={versions['scipy']}\n")
    assert build_report(part, reference_options=FAST_REF).notices == []


def test_report_cli_errors_and_defaults(results, tmp_path, capsys):
    from wrbench.cli import main
    assert main(["report", str(tmp_path / "nowhere")]) == 64
    assert "does not exist" in capsys.readouterr().err


def test_findings_section_near_the_top_with_verdicts_linked_to_figures(results):
    out, report = results
    assert [s.sec_id for s in report.sections][:2] == ["overview", "findings"]
    assert len(report.claims) == 16
    verdicts = {r.claim.number: r.verdict for r in report.claims}
    # no paper model in this folder: the claims naming them are not computable, the others are computed
    assert verdicts[1] == verdicts[12] == verdicts[16] == "not computable"
    assert verdicts[11] in ("holds", "differs") and verdicts[13] in ("holds", "differs")
    text = (out / "report.html").read_text(encoding="utf-8")
    sec = text[text.index('id="findings"'):text.index('id="run1"')]
    from reports.claims import tally
    assert tally(report.claims) in sec and "of 16 findings hold" in sec
    assert sec.count('<td class="nc">not computable</td>') == sum(v == "not computable" for v in verdicts.values())
    chk = _Checker()
    chk.feed(text)
    for r in report.claims:                                 # every row links to an anchor of the report
        assert f'href="#{r.claim.figure}"' in sec
        assert r.claim.figure in chk.ids, r.claim.figure
    assert "The first contact with the crossing nose occurs at around" in sec   # the paper's sentence
    # agreement at a glance: a heat map per run before the full table
    for run in ("run1", "run2", "run3"):
        assert f"fig-agreement-{run}" in chk.ids
    assert text.index('id="fig-agreement-run1"') < text.index('id="tab-agreement"')


def test_pdf_has_the_findings_and_the_tally(results):
    pypdf = pytest.importorskip("pypdf")
    out, report = results
    full = "\n".join(p.extract_text() or "" for p in pypdf.PdfReader(str(out / "report.pdf")).pages)
    from reports.claims import tally
    assert "The paper's findings, checked" in full and tally(report.claims) in " ".join(full.split())


def test_damage_section_with_indices_and_the_shakedown_map(results):
    out, report = results
    text = (out / "report.html").read_text(encoding="utf-8")
    chk = _Checker()
    chk.feed(text)
    assert "damage" in [s.sec_id for s in report.sections]
    for fid in ("damage-run1", "damage-run3", "shakedown-run1", "shakedown-run3"):
        assert f"fig-{fid}" in chk.ids, fid
    for tid in ("damage-accumulated", "damage-spread", "damage-parameters"):
        assert f"tab-{tid}" in chk.ids, tid
    assert "Burstow" in text and "Ekberg" in text and "USFD" in text


def test_creep_characterisation_section_with_the_curves_and_the_reference_tractions(results):
    """The matrix's static comparison stored the creep curves (sweeps/creep.parquet); the report draws them in
    the models' colours with Kalker's linear theory dashed, a summary table, and the reference's tractions at
    the Fig. 16/19 poses (recomputed from the stored poses)."""
    import pandas as pd
    out, report = results
    assert "creep" in [s.sec_id for s in report.sections]
    df = pd.read_parquet(out / "sweeps" / "creep.parquet")
    assert set(df["model"]) == {"hertz-simple", "hertz-she"} and set(df["pose"]) == {"centred", "flange"}
    figs = {b.fig_id: b for b in report.figures}
    for fid in ("creep-1", "creep-2", "run1-traction", "run2-traction"):
        assert fid in figs and not figs[fid].missing, (fid, figs.get(fid) and figs[fid].missing)
    fig = figs["creep-1"].figure
    assert [ax.get_xlabel() for ax in fig.axes] == ["longitudinal creepage $\\xi$ [10$^{-3}$]",
                                                     "lateral creepage $\\eta$ [10$^{-3}$]",
                                                     "spin creepage $\\varphi$ [1/m]"]
    from reports.data import ReportData
    from reports.style import color_map
    colours = color_map(ReportData(out).models + ["halfspace"])     # the colours of every other figure
    lines = fig.axes[0].get_lines()
    solid = {ln.get_label(): ln.get_color() for ln in lines if ln.get_linestyle() == "-" and ln.get_label()[0] != "_"}
    assert solid == {"hertz-simple": colours["hertz-simple"], "hertz-she": colours["hertz-she"]}
    dashed = [ln for ln in lines if ln.get_linestyle() == "--"]
    assert len(dashed) == 2                                       # one Kalker line per model
    # the curve itself: Fx/(mu N) from 0 towards -1 as xi grows (forces oppose the creepage, Coulomb bound)
    y = [ln for ln in lines if ln.get_label() == "hertz-simple"][0].get_ydata()
    assert y[0] == pytest.approx(0.0, abs=1e-6) and np.all(np.diff(y) < 0) and -1.0 <= y[-1] < -0.9
    table = {t.table_id: t.frame for t in report.tables}["creep-table"]
    assert set(table["model"]) == {"hertz-simple", "hertz-she"} and len(table) == 4
    text = (out / "report.html").read_text(encoding="utf-8")
    assert 'id="fig-creep-1"' in text and "Creep characterisation" in text and "flange (shift 7 mm)" in text
    tr = figs["run1-traction"].figure
    assert any("|p_t| [MPa]" == ax.get_ylabel() for ax in tr.axes)   # the colour bars of the traction maps
    titles = [ax.get_title() for ax in tr.axes if ax.get_title()]
    assert len(titles) == 4 and all("Fx/muN" in t and "adhesion" in t for t in titles)   # the reference's forces


@pytest.mark.parametrize("png", [False, True])
def test_html_and_pdf_written_at_once_equal_the_serial_ones(results, tmp_path, png):
    """render_report writes the PDF in a forked child while it writes the HTML (write_both); the files equal
    those of write_html then write_pdf in one process (the fixture's, from another build of the same store):
    the HTML byte for byte and every PDF page's content stream and images, the generation time masked. (Every
    figure is laid out once, at the PNG's resolution, and the PDF keeps that layout: the child draws the figures
    it has not inherited drawn (FigureBlock.settle) as the HTML's PNGs did in one process; a figure's first draw
    settles e.g. the limits of equal-aspect axes and its constrained layout. With ``png`` the figures built in the
    parent are drawn there during the build, before the child is forked, and the child does not draw them again.)"""
    pypdf = pytest.importorskip("pypdf")
    from reports.render import build_report, write_both
    out, _ = results
    report = build_report(out, reference_options=FAST_REF, png=png)
    if png:     # the figures built in this process drawn as PNGs during the build (the child skips their first draw)
        drawn = [f.fig_id for f in report.figures if f.drawn_in == os.getpid()]
        assert "run1-area" in drawn and "run3-leading" in drawn and "run1-patches" not in drawn
    write_both(report, tmp_path / "r.html", tmp_path / "r.pdf")
    stamp = re.compile(rb"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00")

    def pages(path):
        reader = pypdf.PdfReader(str(path))
        got = []
        for p in reader.pages:
            xo = p["/Resources"].get("/XObject", {})
            xo = xo.get_object() if hasattr(xo, "get_object") else xo
            text = (p.extract_text() or "").encode()
            # the title page's generation time: compared as text (the content stream holds glyph ids)
            body = stamp.sub(b"T", text) if stamp.search(text) else p.get_contents().get_data()
            got.append((body, [xo[k].get_object().get_data() for k in sorted(xo)]))
        return got

    def masked(path):
        return stamp.sub(b"T", path.read_bytes())
    assert masked(tmp_path / "r.html") == masked(out / "report.html")
    a, b = pages(tmp_path / "r.pdf"), pages(out / "report.pdf")
    assert len(a) == len(b) > len(report.figures)
    assert [i for i, (x, y) in enumerate(zip(a, b)) if x != y] == []


def test_a_section_built_in_a_forked_child_equals_the_one_built_here(results):
    """build_report builds the damage section in a forked child (reports.render._Forked) and gets it back pickled:
    the same blocks as built in this process, tables equal and figures drawing the same PNG bytes; a child that
    fails leaves the work to this process, whose error is then raised here."""
    from reports.blocks import FigureBlock, TableBlock
    from reports.data import ReportData
    from reports.render import _damage_section, _Forked
    out, _ = results
    data = ReportData(out)
    here, there = _damage_section(data), _Forked(_damage_section, data).result()
    assert [type(b) for b in there.blocks] == [type(b) for b in here.blocks] and len(here.blocks) > 5
    for a, b in zip(here.blocks, there.blocks):
        if isinstance(a, TableBlock):
            assert a.frame.equals(b.frame) and a.title == b.title
        elif isinstance(a, FigureBlock):
            assert (a.fig_id, a.missing) == (b.fig_id, b.missing) and a.png() == b.png()

    def boom():
        raise ValueError("no damage today")
    with pytest.raises(ValueError, match="no damage today"):
        _Forked(boom).result()


def test_snapshot_figures_built_in_a_forked_child_equal_the_ones_built_here(results):
    """build_report builds the figures that solve the half-space reference at stored poses (patches, smoothing,
    sharp-edge pressure, reference tractions) in a forked child while it builds the rest: the figures equal
    those built in this process (same PNG bytes), and the snapshots the child computed, handed over with
    SnapshotCache.snapshots/add, are the ones this process computes (so the findings read the same values)."""
    from reports.data import ReportData
    from reports.render import _Forked, _snapshot_figures
    from reports.snapshots import SnapshotCache
    out, report = results
    data = ReportData(out)
    here, snaps_here = _snapshot_figures(data, FAST_REF)
    there, snaps_there = _Forked(_snapshot_figures, data, FAST_REF).result()
    assert sorted(here) == sorted(there) == sorted(["run1-patches", "run2-patches", "run2-smoothing", "run2-pressure",
                                                    "run1-traction", "run2-traction"])
    for k in here:
        assert (here[k].fig_id, here[k].title, here[k].caption, here[k].missing) == \
            (there[k].fig_id, there[k].title, there[k].caption, there[k].missing)
        assert here[k].png() == there[k].png(), k
    # the hand-over: only finished snapshots (model and reference patches, reference tractions), keyed alike
    assert snaps_here.keys() == snaps_there.keys() and {k[0] for k in snaps_here} <= {"model", "ref", "creep"}
    assert any(k[0] == "ref" for k in snaps_here)
    cache = SnapshotCache(FAST_REF)
    cache.add(snaps_there)
    key = next(k for k in snaps_there if k[0] == "ref")
    _, model, run, wheelset, side, s, label = key
    case = data.case(model, run)
    assert cache.reference_snapshot(case, wheelset, side, s, label) is snaps_there[key]   # taken, not recomputed
    # in the report, each placeholder was replaced by its figure, in the paper's order
    ids = [f.fig_id for f in report.figures]
    assert ids.index("run1-forces") < ids.index("run1-patches") < ids.index("run2-area")
    assert ids.index("run2-patches") < ids.index("run2-smoothing") < ids.index("run2-pressure") < ids.index("run3-leading")
    creep = next(sec for sec in report.sections if sec.sec_id == "creep")
    assert [getattr(b, "fig_id", None) for b in creep.blocks[-2:]] == ["run1-traction", "run2-traction"]
