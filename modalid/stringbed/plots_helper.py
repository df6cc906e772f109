"""The helper process of ``modalid stringbed --plots``: what it prepares while the fit runs.

:func:`prepare` imports matplotlib and the classes of a string-bed fit (to unpickle the fit it
is handed) and draws a tiny figure, in the helper of :class:`modalid.workers.Prepared`, on the
other core while the command fits; then the helper draws :func:`modalid.stringbed.plots.render_plots`
in two processes (docs/identification_plots.rst).
"""
from __future__ import annotations

import modalid.stringbed.fit  # noqa: F401  (the classes of the fit, to unpickle it)
from modalid.outputs import FAST_PNG


def prepare() -> None:
    """Import and warm up what :func:`modalid.stringbed.plots.render_plots` draws with: ``modalid stringbed
    --plots`` runs it in its helper process while the fit runs (:class:`modalid.workers.Prepared`,
    docs/identification_plots.rst)."""
    import io

    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    ax = fig.add_subplot()
    ax.plot([1, 2], [1, 2], "o", mfc="none", label="a")
    ax.fill_between([1, 2], [0, 1], [1, 2], alpha=0.2)
    ax.legend(fontsize=8)
    ax.set_title("warm-up")
    fig.tight_layout()
    fig.savefig(io.BytesIO(), format="png", dpi=20, pil_kwargs=FAST_PNG)
