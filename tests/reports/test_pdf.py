"""The PDF writer's rasterisation of heavy data artists (reports/pdf.py): each axes' heavy artists are drawn as
one raster pass (matplotlib's mixed-mode renderer starts a figure-sized canvas for each run of consecutive
rasterised artists), in the order they drew in, and everything else stays vector."""

from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_mixed import MixedModeRenderer
from matplotlib.backends.backend_pdf import PdfPages

from reports.pdf import _PDF_RASTER_POINTS, _rasterize_heavy
from reports.style import new_figure


def _figure():
    fig = new_figure(6, 4)
    ax = fig.add_subplot()
    x = np.linspace(0.0, 1.0, _PDF_RASTER_POINTS + 1)
    light1, = ax.plot([0, 1], [0, 1], zorder=2)
    heavy_a, = ax.plot(x, x ** 2, zorder=2)
    light2, = ax.plot([0, 1], [1, 0], zorder=2)
    heavy_b, = ax.plot(x, x ** 3, zorder=2.5)
    heavy_c = ax.scatter(x, x, zorder=1)
    light3 = ax.scatter([0.5], [0.5], zorder=1)
    return fig, ax, (heavy_c, heavy_a, heavy_b), (light1, light2, light3)


def _raster_passes(fig, monkeypatch) -> int:
    n = [0]
    start = MixedModeRenderer.start_rasterizing

    def counting(self):
        n[0] += 1
        return start(self)

    monkeypatch.setattr(MixedModeRenderer, "start_rasterizing", counting)
    with PdfPages(io.BytesIO()) as pdf:
        pdf.savefig(fig, dpi=50)
    return n[0]


def test_heavy_artists_of_an_axes_draw_consecutively_in_their_order_and_light_ones_stay_vector():
    fig, ax, heavy, light = _figure()
    _rasterize_heavy(fig)
    assert all(a.get_rasterized() for a in heavy) and not any(a.get_rasterized() for a in light)
    order = sorted(ax.get_children(), key=lambda a: a.get_zorder())        # Axes.draw's (stable) order
    idx = [order.index(a) for a in heavy]
    assert idx == list(range(idx[0], idx[0] + len(heavy)))                  # consecutive, in their old order
    # below every artist they were not below before: nothing light of z-order >= 1 is drawn under them now
    assert all(a.get_zorder() < 1.0 for a in heavy) and all(a.get_zorder() > 0.99 for a in heavy)


def test_one_raster_pass_per_axes(monkeypatch):
    fig, *_ = _figure()
    assert _raster_passes(fig, monkeypatch) == 0                            # nothing rasterised by default
    fig, _, heavy, _ = _figure()
    for a in heavy:                                                         # rasterised where they are: 3 runs
        a.set_rasterized(True)
    in_place = _raster_passes(fig, monkeypatch)
    fig, *_ = _figure()
    _rasterize_heavy(fig)
    assert _raster_passes(fig, monkeypatch) * 3 == in_place


def test_a_figure_is_laid_out_once_and_its_pdf_page_keeps_the_png_layout(monkeypatch):
    """The constrained layout runs once per figure: in the PNG's draw (or FigureBlock.settle, at the PNG's
    resolution, for a figure not drawn in this process); write_part keeps it (the axes where the PNG put them) and
    gives the figure its layout engine back."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from reports.blocks import FigureBlock
    from reports.pdf import write_part
    runs = [0]
    execute = ConstrainedLayoutEngine.execute

    def counting(self, fig):
        runs[0] += 1
        return execute(self, fig)

    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", counting)
    for drawn in (True, False):
        fig = new_figure(6, 4)
        for k in range(2):
            ax = fig.add_subplot(1, 2, k + 1)
            ax.plot([0, 1], [0, 10 ** (3 * k)])
            ax.set_ylabel("a long label " * (k + 1))
        block = FigureBlock("f", "title", fig)
        runs[0] = 0
        if drawn:
            block.png()
        else:
            block.settle()
        placed = [ax.get_position().bounds for ax in fig.axes]
        assert runs[0] == 1
        assert placed != [ax.get_position(original=True).bounds for ax in new_figure(6, 4).subplots(1, 2)]
        pdf = write_part([("figure", block)])
        assert pdf.startswith(b"%PDF") and runs[0] == 1
        assert [ax.get_position().bounds for ax in fig.axes] == placed
        assert isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine)
