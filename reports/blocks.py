"""The blocks a report section is made of (figures, tables, text) and the report they make up (rendered to HTML by
:mod:`reports.render`, to PDF by :mod:`reports.pdf`)."""

from __future__ import annotations

import io
import os
from dataclasses import dataclass, field

import pandas as pd
from matplotlib.figure import Figure

__all__ = ["FigureBlock", "TableBlock", "TextBlock", "Section", "Report", "PNG_DPI"]

#: resolution of the HTML's figures; every figure is laid out once, at it (:meth:`FigureBlock.settle`)
PNG_DPI = 100


@dataclass
class FigureBlock:
    fig_id: str
    title: str
    figure: Figure
    caption: str = ""
    missing: str | None = None      # why the figure is (partly) missing

    _png: bytes | None = field(default=None, repr=False)
    #: the process whose copy of the figure has been drawn (its first draw settles e.g. the limits of equal-aspect
    #: axes, and its constrained layout, at PNG_DPI)
    drawn_in: int | None = field(default=None, repr=False)

    def png(self) -> bytes:
        if self._png is None:
            buf = io.BytesIO()
            self.figure.savefig(buf, format="png", dpi=PNG_DPI)
            self._png = buf.getvalue()
            self.drawn_in = os.getpid()
        return self._png

    def settle(self) -> None:
        """Draw the figure once in this process without rendering, as its PNG does (layout at :data:`PNG_DPI`),
        unless it has been drawn here already. The PDF then keeps that layout (:func:`reports.pdf.write_part`), so
        every figure is laid out once, the same way whichever process writes it."""
        if self.drawn_in == os.getpid():
            return
        fig = self.figure
        dpi = fig.dpi
        fig.dpi = PNG_DPI
        try:
            fig.draw_without_rendering()
        finally:
            fig.dpi = dpi
        self.drawn_in = os.getpid()


@dataclass
class TableBlock:
    table_id: str
    title: str
    frame: pd.DataFrame
    note: str = ""
    empty_text: str = "(none)"
    #: column -> one in-page anchor per row: that column's cells link to it (HTML)
    links: dict[str, list[str]] = field(default_factory=dict)
    #: column -> one CSS class per row for that column's cells (HTML), e.g. verdict colours
    cell_classes: dict[str, list[str]] = field(default_factory=dict)


@dataclass
class TextBlock:
    paragraphs: list[str]
    title: str = ""


@dataclass
class Section:
    sec_id: str
    title: str
    blocks: list = field(default_factory=list)


@dataclass
class Report:
    """A built report: its sections of blocks (what :func:`reports.render.build_report` returns and the HTML and
    PDF writers render)."""

    title: str
    root: str
    generated_utc: str
    sections: list[Section]
    #: the paper's findings, checked (:class:`reports.claims.ClaimResult` per claim)
    claims: list = field(default_factory=list)
    notices: list[str] = field(default_factory=list)   # damaged cases, versions other than the lock file's

    @property
    def figures(self) -> list[FigureBlock]:
        return [b for s in self.sections for b in s.blocks if isinstance(b, FigureBlock)]

    @property
    def tables(self) -> list[TableBlock]:
        return [b for s in self.sections for b in s.blocks if isinstance(b, TableBlock)]
