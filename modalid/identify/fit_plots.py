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
#: measures every axes' tick labels to place its title)
FAST_RC = {"axes.titley": 1.0, "axes.titlepad": 4.0}


def _figure(figsize):
    """A figure outside pyplot (no window, no figure manager: drawn to PNG only, whatever the backend)."""
    from matplotlib.figure import Figure
    return Figure(figsize=figsize)


def stabilization_figure(ident):
    """The page ``stabilization.png``."""
    fig = _figure((10, 6))
    ax = fig.add_subplot()
    fig.subplots_adjust(left=0.08, right=0.9, bottom=0.09, top=0.86)
    plot_stabilization(ident, ax)
    return fig


def auto_mac_figure(ident):
    """The page ``auto_mac.png``."""
    fig = _figure((6, 5))
    ax = fig.add_subplot()
    fig.subplots_adjust(left=0.17, right=0.95, bottom=0.14, top=0.92)
    plot_auto_mac(ident, ax)
    return fig


def mode_shapes_figure(ident):
    """The page ``mode_shapes.png``: one panel a mode (:func:`mode_grid`)."""
    nr, nc = mode_grid(ident.n_modes)
    w, h = 7.0 * nc, 3.2 * nr
    fig = _figure((w, h))
    axes = fig.subplots(nr, nc, squeeze=False)
    fig.subplots_adjust(left=0.7 / w, right=1 - 0.9 / w, bottom=0.5 / h, top=1 - 0.35 / h, wspace=0.3, hspace=0.45)
    for k, ax in enumerate(axes.ravel()):
        plot_mode_shape(ident, k, ax)
    return fig


def _frf_fit_figure(ident):
    return frf_fit_figure(ident, figure=_figure)


#: the PNG files of ``modalid fit --plots DIR`` and the function drawing each (ident -> Figure)
FIT_FIGURES = {"stabilization.png": stabilization_figure, "frf_fit.png": _frf_fit_figure,
               "auto_mac.png": auto_mac_figure, "mode_shapes.png": mode_shapes_figure}


def prepare() -> None:
    """Import and warm up what :func:`render_fit_plots` needs (fonts, the Agg canvas): the helper process of
    ``modalid fit --plots`` runs it while the fit runs (:class:`modalid.workers.Prepared`)."""
    import io

    import matplotlib
    import matplotlib.collections  # noqa: F401
    import matplotlib.tri  # noqa: F401
    import modalid.identify.runs  # noqa: F401  (the classes of the fit, to unpickle it)
    with matplotlib.rc_context(FAST_RC):
        fig = _figure((2, 2))
        ax = fig.add_subplot()
        ax.semilogy([1, 2], [1, 10])
        _plain_log_axis(ax)
        ax.set_title("warm-up", fontsize=9)
        ax.text(1, 1, "0.1 Hz", fontsize=6.5)
        fig.savefig(io.BytesIO(), format="png", dpi=20)


def render_fit_plots(ident, names=None) -> list[tuple[str, bytes]]:
    """The PNG files ``names`` (default: every one of :data:`FIT_FIGURES`) as (file name, bytes), dpi 110,
    :data:`modalid.outputs.FAST_PNG`, fixed layouts (no tight_layout: it draws a figure once more to measure
    it)."""
    import io

    import matplotlib
    out = []
    with matplotlib.rc_context(FAST_RC):
        for name in FIT_FIGURES if names is None else names:
            buf = io.BytesIO()
            FIT_FIGURES[name](ident).savefig(buf, dpi=110, format="png", pil_kwargs=FAST_PNG)
            out.append((name, buf.getvalue()))
    return out


def write_rendered(rendered, folder, outs) -> list[Path]:
    """Write the (file name, bytes) of :func:`render_fit_plots` into ``folder`` via the OutputSet ``outs``."""
    written = []
    for name, data in rendered:
        path = Path(folder) / name
        with open(outs.add(path), "wb") as fh:
            fh.write(data)
        written.append(path)
    return written


def save_fit_plots(ident, folder, outs) -> list[Path]:
    """Write stabilization.png, frf_fit.png (every FRF, :mod:`modalid.identify.plots_frf`), auto_mac.png and
    mode_shapes.png into ``folder`` via an OutputSet."""
    return write_rendered(render_fit_plots(ident), folder, outs)
