"""The interactive stabilisation diagram (stabilisation.html): every pole, why it was kept or rejected, in a browser."""
from __future__ import annotations

import numpy as np
import pytest

from tests.modalid.identify.test_pipeline import racket_truth
from tests.support.browser import run_page

from modalid.identify.pipeline import identify  # noqa: E402
from modalid.identify.plots_html import pole_explanations, write_stabilisation_html  # noqa: E402

pytest.importorskip("plotly")


@pytest.fixture(scope="module")
def ident():
    s, _ = racket_truth()
    return identify(s, (60.0, 1000.0), max_order=30, progress=False)


def test_every_pole_is_explained_and_the_selected_clusters_are_the_modes(ident):
    cluster_of, words, info = pole_explanations(ident)
    d, sel = ident.diagram, ident.selection
    assert cluster_of.shape == d.frequency_hz.shape and len(words) == d.frequency_hz.size
    kept = [k for k, c in enumerate(info) if c["kept"]]
    assert len(kept) == ident.n_modes == len(sel.clusters)
    for k, i in enumerate(sel.index):          # every selected pole: in a kept cluster, its mode named
        assert info[cluster_of[i]]["kept"] and f"kept: mode {k + 1} at" in words[i]
        assert "the selected pole of its mode" in words[i]
    for i in np.flatnonzero(cluster_of < 0):   # a pole in no cluster says why
        assert words[i].startswith("in no cluster: ")
    unstable = np.flatnonzero(~np.isin(d.status, ("s", "v")))
    assert all("not stable enough" in words[i] for i in unstable)
    for c in info:
        assert c["kept"] or c["why"].startswith(("rejected", "outside the band"))


JS = """
const gd = document.getElementById("stabilisation");
out.poles = [];
gd._fullData.forEach(t => {
  if (!t.meta || t.meta.role !== "poles") return;
  const x = Array.from(t.x), y = Array.from(t.y);
  for (let k = 0; k < x.length; k++) out.poles.push([x[k], y[k], t.customdata[k][4], t.meta.status]);
});
const sel = gd._fullData.findIndex(t => t.meta && t.meta.role === "selected");
Plotly.Fx.hover(gd, [{curveNumber: sel, pointNumber: 0}]);
await new Promise(r => setTimeout(r, 50));
out.selectedHover = Array.from(document.querySelectorAll(".hovertext")).map(e => e.textContent).join(" | ");
const st = gd._fullData.findIndex(t => t.meta && t.meta.role === "poles" && t.meta.status === "s");
Plotly.Fx.hover(gd, [{curveNumber: st, pointNumber: 0}]);
await new Promise(r => setTimeout(r, 50));
out.poleHover = Array.from(document.querySelectorAll(".hovertext")).map(e => e.textContent).join(" | ");
out.frf = gd._fullData.filter(t => t.meta && t.meta.role === "frf").map(t => t.x.length);
"""


def _opened(write, ident, name, js, tmp_path) -> dict:
    """The page ``name`` written by ``write(ident, path)``, run in Chromium with ``js``: its report, which
    must hold no exception and no console error."""
    page = tmp_path / name
    write(ident, page)
    out = run_page(page, js, tmp_path / "browser")
    assert "exception" not in out, out.get("exception")
    assert out["errors"] == []
    return out


def test_the_page_holds_every_pole_of_the_diagram(ident, tmp_path):
    out = _opened(write_stabilisation_html, ident, "stabilisation.html", JS, tmp_path)
    d = ident.diagram
    got = sorted(out["poles"], key=lambda p: p[2])
    assert [int(p[2]) for p in got] == list(range(d.frequency_hz.size))     # every pole, once
    np.testing.assert_allclose([p[0] for p in got], d.frequency_hz, rtol=1e-12)
    np.testing.assert_array_equal([p[1] for p in got], np.asarray(d.orders)[d.order_index])
    assert [p[3] for p in got] == list(d.status)
    assert "mode 1:" in out["selectedHover"] and f"{ident.natural_frequency_hz[0]:.3f} Hz" in out["selectedHover"]
    assert "Hz, damping" in out["poleHover"] and "MPC" in out["poleHover"] and "cluster" in out["poleHover"]
    assert out["frf"] == [ident.residue_fit.frequency_hz.size]


FRF_JS = """
const gd = document.getElementById("frf_fit");
const traces = () => gd.data.filter(t => t.meta && t.meta.pair !== undefined);   // every trace, shown or not
const shown = () => traces().filter(t => t.visible === true).map(t => [t.meta.pair, t.meta.role, t.meta.part]);
out.n = traces().length;
out.first = shown();
out.data = traces().map(t => [t.meta.pair, t.meta.role, t.meta.part, Array.from(t.x), Array.from(t.y)]);
out.buttons = gd.layout.updatemenus[0].buttons.map(b => b.label);
const b = gd.layout.updatemenus[0].buttons[3];                 // the menu's fourth FRF, as a click would
await Plotly.update(gd, b.args[0], b.args[1]);
out.fourth = shown();
out.title = gd.layout.title.text;
"""


def test_the_frf_page_holds_every_frf_and_its_synthesis_and_the_menu_shows_each(ident, tmp_path):
    from modalid.identify.plots import frf_fit_pairs
    from modalid.identify.plots_html import write_frf_fit_html
    out = _opened(write_frf_fit_html, ident, "frf_fit.html", FRF_JS, tmp_path)
    pairs = frf_fit_pairs(ident.frf_set)
    rf, s = ident.residue_fit, ident.frf_set
    mask = np.isin(s.frequency_hz, rf.frequency_hz)
    assert out["n"] == 4 * len(pairs) and len(out["buttons"]) == len(pairs)     # every FRF, 4 traces each
    for k, role, part, x, y in out["data"]:
        o, i = pairs[k]
        h = s.frf[mask, o, i] if role == "measured" else rf.synthesized[:, o, i]
        want = np.abs(h) if part == "magnitude" else np.degrees(np.angle(h))
        np.testing.assert_allclose(x, rf.frequency_hz, rtol=1e-12)
        np.testing.assert_allclose(y, want, rtol=1e-9, atol=1e-9 if part == "phase" else 0)
    assert sorted(out["first"]) == sorted([[0, r, p] for r in ("measured", "synthesised")
                                           for p in ("magnitude", "phase")])       # the driving point first
    assert {t[0] for t in out["fourth"]} == {3} and len(out["fourth"]) == 4
    assert out["title"].startswith("FRF fit: out ") and out["buttons"][3] in out["title"]
