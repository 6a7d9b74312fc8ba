"""The report as a PDF: one page per figure (heavy data artists rasterised), the tables as text pages
(TrueType fonts, so the text extracts), written as two parts of about equal work and joined (pypdf), so that
:func:`reports.render.write_both` writes them at once; :func:`write_pdf` renders the :class:`reports.blocks.Report` that
:func:`reports.render.build_report` built."""

from __future__ import annotations

import io
import os
import sys
import textwrap
from contextlib import contextmanager
from pathlib import Path

from matplotlib.figure import Figure

from benchmark.store import atomic_write_bytes

from .blocks import FigureBlock, Report, TableBlock, TextBlock
from .style import new_figure

__all__ = ["write_pdf", "pdf_parts", "write_part", "join_parts"]


_ROWS_PER_PAGE = 62


def _table_pages(block: TableBlock) -> list[Figure]:
    """A table as monospaced text on A4-landscape pages (long cells wrap; text stays extractable)."""
    df = block.frame
    pages = []
    if df is None or df.empty:
        lines = [block.empty_text]
    else:
        cols = [str(c) for c in df.columns]
        n = len(cols)
        budget = 190                                        # characters across A4 landscape at 6.5 pt
        cells = [[" ".join(str(v).split()) if v is not None else "-" for v in row] for row in df.itertuples(index=False)]
        widths = [max([len(c)] + [len(r[i]) for r in cells[:300]]) for i, c in enumerate(cols)]
        while sum(widths) + 2 * (n - 1) > budget and max(widths) > 10:
            i = widths.index(max(widths))
            widths[i] -= 1

        def fmt(values):
            wrapped = [textwrap.wrap(v, w, break_long_words=True) or [""] for v, w in zip(values, widths)]
            return ["  ".join((wr[k] if k < len(wr) else "").ljust(w) for wr, w in zip(wrapped, widths)).rstrip()
                    for k in range(max(len(wr) for wr in wrapped))]

        head = fmt(cols)
        lines = head + ["-" * min(budget, sum(widths) + 2 * (n - 1))]
        for r in cells:
            lines += fmt(r)
    chunks = [lines[i:i + _ROWS_PER_PAGE] for i in range(0, max(len(lines), 1), _ROWS_PER_PAGE)] or [[]]
    note = textwrap.wrap(block.note, 180) if block.note else []
    for k, chunk in enumerate(chunks):
        fig = new_figure(11.69, 8.27)
        fig.set_layout_engine(None)
        suffix = f" (page {k + 1}/{len(chunks)})" if len(chunks) > 1 else ""
        fig.text(0.04, 0.96, "\n".join(textwrap.wrap(block.title + suffix, 120)), fontsize=11, weight="bold", va="top")
        fig.text(0.04, 0.89, "\n".join(chunk), family="monospace", fontsize=6.5, va="top")
        if note and k == len(chunks) - 1:
            fig.text(0.04, 0.04, "\n".join(note), fontsize=7, va="bottom", style="italic")
        pages.append(fig)
    return pages


def _text_page(title: str, paragraphs: list[str]) -> Figure:
    fig = new_figure(11.69, 8.27)
    fig.set_layout_engine(None)
    fig.text(0.04, 0.95, title, fontsize=14, weight="bold", va="top")
    body = "\n\n".join("\n".join(textwrap.wrap(p, 150)) for p in paragraphs)
    fig.text(0.04, 0.88, body, fontsize=8, va="top")
    return fig


#: Data artists with more points than this are drawn as raster images in the PDF (at :data:`_PDF_DPI`); axes,
#: labels and text stay vector. A 12,600-sample time series or a shakedown map of 10^5 patches as PDF vector
#: paths costs seconds per page to write and to display, for no detail a reader can see.
_PDF_RASTER_POINTS = 2000
_PDF_DPI = 200


def _rasterize_heavy(fig: Figure) -> None:
    """Rasterise the heavy data artists of each axes as one raster pass.

    matplotlib's mixed-mode renderer starts a figure-sized raster canvas for each run of consecutive rasterised
    artists (its allocation is most of a PDF page's cost), so the heavy artists of an axes are moved just below
    the lowest of their z-orders, keeping their own order: they then draw consecutively, in one pass, and the
    light artists of that z-order (reference lines, markers) draw over them instead of between them."""
    from matplotlib.collections import Collection, QuadMesh
    from matplotlib.lines import Line2D
    for ax in fig.axes:
        heavy = []
        for i, art in enumerate(ax.get_children()):
            if isinstance(art, QuadMesh):
                is_heavy = True
            elif isinstance(art, Line2D):
                is_heavy = len(art.get_xdata(orig=False)) > _PDF_RASTER_POINTS
            elif isinstance(art, Collection):
                is_heavy = len(art.get_offsets()) > _PDF_RASTER_POINTS or len(art.get_paths()) > _PDF_RASTER_POINTS
            else:
                is_heavy = False
            if is_heavy:
                heavy.append((art.get_zorder(), i, art))
        if not heavy:
            continue
        heavy.sort(key=lambda t: t[:2])            # the order they drew in (z-order, then insertion: stable sort)
        z0 = heavy[0][0] - _Z_BELOW
        for rank, (_, _, art) in enumerate(heavy):
            art.set_rasterized(True)
            art.set_zorder(z0 + rank * _Z_BELOW / (10 * len(heavy)))


#: how far below the lowest heavy z-order of an axes its heavy artists move (far below any z-order step a figure
#: uses, so no other artist falls between them)
_Z_BELOW = 1e-3


def _page_items(report: Report) -> list[tuple]:
    """The PDF's pages in order: ``("text", title, paragraphs)``, ``("figure", FigureBlock)``, ``("table",
    TableBlock)`` (one item, its pages)."""
    contents = [f"{i + 1}. {s.title}" for i, s in enumerate(report.sections)]
    items: list[tuple] = [("text", report.title, [f"Results folder: {report.root}",
                                                  f"Generated {report.generated_utc}", "Contents: " + "; ".join(contents)])]
    for s in report.sections:
        texts = [p for b in s.blocks if isinstance(b, TextBlock) for p in b.paragraphs]
        if texts:
            items.append(("text", s.title, texts))
        items += [("figure", b) if isinstance(b, FigureBlock) else ("table", b)
                  for b in s.blocks if isinstance(b, (FigureBlock, TableBlock))]
    return items


#: relative cost of writing an item's pages, for splitting the PDF in two parts of about equal work (measured on
#: the main job's report: a figure page ~0.5 s, a table page ~0.15 s, a text page ~0.05 s)
_COST = {"figure": 10.0, "table": 3.0, "text": 1.0}


def pdf_parts(report: Report) -> tuple[list, list]:
    """The PDF's pages as two parts of about equal writing cost (a function of the report only, so that the
    PDF is the same whether the parts are written one after the other or at once)."""
    items = _page_items(report)
    cost = [_COST[it[0]] for it in items]
    total, run, k = sum(cost), 0.0, 0
    while k < len(items) and run + cost[k] / 2 < total / 2:
        run += cost[k]
        k += 1
    return items[:k], items[k:]


def write_part(items: list) -> bytes:
    """The PDF of ``items`` (of :func:`pdf_parts`): one page per figure, table page and text page."""
    import matplotlib
    from matplotlib.backends.backend_pdf import PdfPages
    buf = io.BytesIO()
    with matplotlib.rc_context({"pdf.fonttype": 42}):
        with PdfPages(buf, metadata={"Creator": "wrbench"}) as pdf:
            for it in items:
                if it[0] == "text":
                    pdf.savefig(_text_page(it[1], it[2]))
                elif it[0] == "figure":
                    it[1].settle()
                    _rasterize_heavy(it[1].figure)
                    with _layout_kept(it[1].figure):
                        pdf.savefig(it[1].figure, dpi=_PDF_DPI)
                else:
                    for page in _table_pages(it[1]):
                        pdf.savefig(page)
    return buf.getvalue()


@contextmanager
def _layout_kept(fig: Figure):
    """The figure's layout engine switched off (its axes stay where its last draw put them) while the PDF page is
    written: a constrained layout costs ~0.2 s per figure, and the PNG's draw (or :meth:`FigureBlock.settle`) has
    computed it already."""
    engine = fig.get_layout_engine()
    if engine is None:          # nothing to keep (and set_layout_engine(None) would read the rcParams)
        yield
        return
    fig.set_layout_engine("none")
    try:
        yield
    finally:
        fig.set_layout_engine(engine)


def join_parts(report: Report, parts: list[bytes], path) -> Path:
    """The parts' pages in order, as one PDF at ``path`` (pypdf; the pages' content streams and images as the
    parts wrote them)."""
    from pypdf import PdfReader, PdfWriter
    writer = PdfWriter()
    for part in parts:
        writer.append(PdfReader(io.BytesIO(part)))
    writer.add_metadata({"/Title": report.title, "/Creator": "wrbench"})
    buf = io.BytesIO()
    writer.write(buf)
    path = Path(path)
    atomic_write_bytes(path, buf.getvalue())
    return path


def write_pdf(report: Report, path) -> Path:
    """The report's PDF at ``path``: its two parts (:func:`pdf_parts`) written one after the other, joined
    (:func:`reports.render.write_both` writes the same two parts at once, in two processes)."""
    return join_parts(report, [write_part(items) for items in pdf_parts(report)], path)


def _pdf_child(report: Report, items: list, path, parent_pid: int) -> None:
    """Write the PDF part ``items`` to ``path`` in a forked child (:func:`reports.render.write_both`)."""
    from benchmark.procs import die_with_parent, reset_worker_signals
    reset_worker_signals()
    die_with_parent(parent_pid)
    try:
        # the figures the parent had drawn before it forked this child are drawn here too (their state is
        # inherited); write_part settles the others (FigureBlock.settle), as it does in one process
        for it in items:
            if it[0] == "figure" and it[1].drawn_in == parent_pid:
                it[1].drawn_in = os.getpid()
        atomic_write_bytes(Path(path), write_part(items))
    except Exception:  # noqa: BLE001 - the parent writes it again and reports the error with its own message
        sys.exit(1)
