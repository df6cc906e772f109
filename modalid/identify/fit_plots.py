"""The pages of ``modalid fit --plots DIR``: which figures, how they are drawn fast, and written.

PNG: ``stabilization.png``, ``frf_fit.png`` (:mod:`modalid.identify.plots_frf`: every FRF on one page),
``auto_mac.png``, ``mode_shapes.png``; the interactive pages ``stabilisation.html`` and ``frf_fit.html``
are :mod:`modalid.identify.plots_html`'s.  ``modalid fit`` draws the PNG figures in a helper process
prepared while the fit runs (:func:`prepare`, :class:`modalid.workers.Prepared`): docs/identification_plots.rst.
"""
from __future__ import annotations

from pathlib import Path

from modalid.identify.plots import (mode_grid, plot_auto_mac, plot_mode_shape, plot_stabilization,
                                    _plain_log_axis)
from modalid.identify.plots_frf import frf_fit_figure
from modalid.outputs import FAST_PNG

#: matplotlib settings of the fit's figures: titles at a fixed height above the axes (matplotlib otherwise
#: measures every axes' tick labels to place its title); glyphs drawn from their outlines without FreeType's
#: hinting (12 % of the drawing time of the four figures, the text alike to the eye at 110 dpi)
FAST_RC = {"axes.titley": 1.0, "axes.titlepad": 4.0, "text.hinting": "no_hinting"}
#: resolution of the PNG figures [dots per inch]
DPI = 110


def _figure(figsize):
    """A figure outside pyplot (no window, no figure manager: drawn to PNG only, whatever the backend)."""
    from matplotlib.figure import Figure
    return Figure(figsize=figsize)


def _one_axes_figure(draw, ident, figsize, margins):
    """A page of one axes, fixed margins (left, right, bottom, top), drawn by ``draw(ident, ax)``."""
    fig = _figure(figsize)
    ax = fig.add_subplot()
    fig.subplots_adjust(**dict(zip(("left", "right", "bottom", "top"), margins)))
    draw(ident, ax)
    return fig


def stabilization_figure(ident):
    """The page ``stabilization.png``."""
    return _one_axes_figure(plot_stabilization, ident, (10, 6), (0.08, 0.9, 0.09, 0.86))


def auto_mac_figure(ident):
    """The page ``auto_mac.png``."""
    return _one_axes_figure(plot_auto_mac, ident, (6, 5), (0.17, 0.95, 0.14, 0.92))


def mode_shapes_figure(ident):
    """The page ``mode_shapes.png``: every mode a small multiple (:mod:`modalid.identify.plots_shapes`)."""
    from modalid.identify.plots_shapes import mode_shapes_figure as page
    return page(ident, _figure)


def _frf_fit_figure(ident):
    return frf_fit_figure(ident, figure=_figure)


#: the PNG files of ``modalid fit --plots DIR`` and the function drawing each (ident -> Figure)
FIT_FIGURES = {"stabilization.png": stabilization_figure, "frf_fit.png": _frf_fit_figure,
               "auto_mac.png": auto_mac_figure, "mode_shapes.png": mode_shapes_figure}


def prepare() -> None:
    """Import and warm up what :func:`render_fit_plots` draws with (the Agg canvas, fonts, markers, colour
    bars, triangulations: the first use of each costs 0.02-0.05 s): the helper process of ``modalid fit
    --plots`` runs it while the fit runs (:class:`modalid.workers.Prepared`)."""
    import io

    import matplotlib
    import matplotlib.tri as mtri
    import numpy as np
    from matplotlib.collections import LineCollection, PolyCollection

    import modalid.identify.runs  # noqa: F401  (the classes of the fit, to unpickle it)
    with matplotlib.rc_context(FAST_RC):
        fig = _figure((3, 2))
        ax, ax2 = fig.subplots(1, 2)
        ax.semilogy([1, 2], [1, 10], ls="--", label="a")
        _plain_log_axis(ax)
        ax.twinx().plot([1, 2], [1, 2])
        for marker in "ox+^s*":
            ax.scatter([1.5], [2], marker=marker, s=12, facecolors="none" if marker in "os^" else "k",
                       edgecolors="k" if marker in "os^" else None, label=marker)
        ax.legend(fontsize=7, ncol=4)
        ax.set_title("warm-up", fontsize=9)
        ax.vlines([1.5], 0, 1, transform=ax.get_xaxis_transform(), ls=":")
        ax.add_collection(LineCollection([[(1, 1), (2, 2)]], linestyles="--"))
        ax.add_collection(PolyCollection([[(1, 1), (2, 1), (2, 2)]], facecolors="w"))
        for size in (6, 6.5, 7, 8, 9, 10):
            ax.text(1, 1, "0.1 Hz -1e+02", fontsize=size)
        im = ax2.imshow(np.eye(2), vmin=0, vmax=1)
        fig.colorbar(im, ax=ax2, label="MAC")
        tri = mtri.Triangulation([0, 1, 0, 1], [0, 0, 1, 1])
        ax2.tripcolor(tri, [0.0, 1.0, 0.5, 0.2], shading="gouraud", cmap="RdBu_r")
        sc = ax2.scatter([0, 1], [0, 1], c=[0, 1], cmap="RdBu_r", edgecolors="k")
        ax2.set_aspect("equal")
        fig.colorbar(sc, cax=ax2.inset_axes((1.02, 0.0, 0.025, 1.0)), ticks=[0, 1], format="%.3g")
        fig.savefig(io.BytesIO(), format="png", dpi=20, pil_kwargs=FAST_PNG)


def render_fit_plots(ident, names=None, pages=()) -> list[tuple[str, bytes]]:
    """The PNG files ``names`` (default: every one of :data:`FIT_FIGURES`) as (file name, bytes), dpi 110,
    :data:`modalid.outputs.FAST_PNG`, fixed layouts (no tight_layout: it draws a figure once more to measure
    it); then the interactive ``pages`` (names of :data:`modalid.identify.plots_html.FIT_PAGES`)."""
    import io

    import matplotlib
    out = []
    with matplotlib.rc_context(FAST_RC):
        for name in FIT_FIGURES if names is None else names:
            buf = io.BytesIO()
            FIT_FIGURES[name](ident).savefig(buf, dpi=DPI, format="png", pil_kwargs=FAST_PNG)
            out.append((name, buf.getvalue()))
    if pages:
        from modalid.identify.plots_html import FIT_PAGES
        out += [(name, FIT_PAGES[name](ident)) for name in pages]
    return out


def start_pages(names, folder, outs, stack) -> dict:
    """Open the interactive pages ``names`` in ``folder`` via the OutputSet ``outs`` and write what precedes their
    figure -- the head and plotly.js, 4.6 MB a page -- now (``modalid fit`` does while its helpers draw);
    ``stack`` (an ExitStack) closes the files.  Returns {name: open file} for :func:`write_rendered`."""
    from modalid.identify.plots_html import FIT_PAGE_NAMES, page_head, plotly_js
    out = {}
    for name in names:
        fh = out[name] = stack.enter_context(open(outs.add(Path(folder) / name), "wb"))
        fh.write(page_head(*FIT_PAGE_NAMES[name]))
        fh.write(plotly_js())
    return out


def write_rendered(rendered, folder, outs, started=None) -> list[Path]:
    """Write the (file name, bytes) of :func:`render_fit_plots` into ``folder`` via the OutputSet ``outs``.

    A page comes as its two parts (:func:`modalid.identify.plots_html.page_parts`): its file gets plotly.js
    between them, or, when :func:`start_pages` began it (``started``), the second part only.
    """
    from modalid.identify.plots_html import page_bytes
    written = []
    for name, data in rendered:
        path = Path(folder) / name
        if started and name in started:
            fh = started.pop(name)
            fh.write(data[1])
            fh.close()
        else:
            with open(outs.add(path), "wb") as fh:
                fh.write(page_bytes(data) if isinstance(data, tuple) else data)
        written.append(path)
    return written


def save_fit_plots(ident, folder, outs) -> list[Path]:
    """Write stabilization.png, frf_fit.png (every FRF, :mod:`modalid.identify.plots_frf`), auto_mac.png and
    mode_shapes.png into ``folder`` via an OutputSet."""
    return write_rendered(render_fit_plots(ident), folder, outs)
