"""``impact explore``: the numbers behind the page, and the page itself in a real browser (headless Chromium).

The browser tests load the page from its file with the network off and check
that it raises no error, that every racket is on it, that the menu switches the
quantity, that a scripted hover returns at a grid node the values ``impact
predict`` gives there (to the float32 rounding of the page's data), intervals
included, and that the page's sweet area equals :func:`impact.analysis.maps.sweet_area_m2`.
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

from tests.support.browser import run_page
from tests.support.impact_models import is10, modal_from_fields

from impact.analysis.explore_data import QUANTITIES, explore_data, quantity_values  # noqa: E402
from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from impact.analysis.maps import sweet_area_m2  # noqa: E402
from impact.restitution import initial_energy  # noqa: E402
from modalid.model.file import write_model  # noqa: E402
from modalid.data.replicas import ModalReplicas, StringBedReplicas  # noqa: E402

# the test rackets' face points stop short of the rim (no frame points): the shapes there are extrapolated
pytestmark = pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")

STEP = 0.008
R = 12
SCALE = {q.key: q.scale for q in QUANTITIES}


def flexible(name="flex", e_bg=None):
    props = is10().properties
    modal = modal_from_fields(props, [205.0, 420.0], [lambda x, y: 20.0 * (x - 0.45), lambda x, y: 8.0 * y + 0.3])
    m = is10(modal=modal, name=name)
    if e_bg is not None:
        m = m.replace(stringbed=dataclasses.replace(m.stringbed, e_bg_intercept=e_bg))
    return m


def with_replicas(model, seed=0):
    """Replicas: frequencies +-1 %, shapes +-3 %, string-bed numbers +-2 %."""
    rng = np.random.default_rng(seed)
    m, sb = model.modal, model.stringbed
    f = m.natural_frequency_hz * (1 + 0.01 * rng.normal(size=(R, m.n_modes)))
    z = m.damping_ratio * (1 + 0.05 * rng.normal(size=(R, m.n_modes)))
    phi = np.asarray(m.mode_shape)[None] * (1 + 0.03 * rng.normal(size=(R, 1, m.n_modes)))
    names = [f"params.{k}" for k in sb.params] + ["e_bg_intercept"]
    nominal = [sb.params[k] for k in sb.params] + [sb.e_bg_intercept]
    vals = np.array(nominal)[None] * (1 + 0.02 * rng.normal(size=(R, len(names))))
    return model.replace(modal_replicas=ModalReplicas(f, z, phi, np.ones((R, m.n_modes), bool),
                                                      np.ones((R, m.n_modes)), m.natural_frequency_hz,
                                                      m.damping_ratio),
                         stringbed_replicas=StringBedReplicas(tuple(names), vals, np.zeros(R, bool)))


def light():
    """A lighter rigid racket (TSL-like mass properties)."""
    return is10(name="light", mass_kg=0.205, cg_from_butt_m=0.372, inertia_cg_kg_m2=0.0093,
                inertia_grip_kg_m2=None, inertia_long_axis_kg_m2=0.00131)


def test_the_grid_values_are_the_chain_at_the_grid_points():
    cond = Conditions()
    model = flexible()
    data = explore_data([model, light()], cond, [10.0, 25.0], step_m=STEP)
    assert [r.name for r in data.rackets] == ["flex", "light"] and data.reference == "flex"
    for r, m in zip(data.rackets, (model, light())):
        for v, sd in zip((10.0, 25.0), r.speeds):
            p = predict(m, r.grid.points(), dataclasses.replace(cond, ball_speed_m_per_s=v))
            e0 = initial_energy(p["approach_speed_m_per_s"], m.ball.mass_kg, p["reduced_mass_kg"])
            want = {"V_B": p["V_B"], "e": p["e"], "e_r": p["e_r"], "Tc": p["contact_time_s"],
                    "F_max": p["peak_force_n"], "twist": p["twist_angle_rad"],
                    "E1/E0": p["vibration_energy_j"] / e0}
            for k, w in want.items():
                np.testing.assert_allclose(sd.values[k][r.grid.needed], w, rtol=1e-12, atol=0, err_msg=k)
                assert np.all(np.isnan(sd.values[k][~r.grid.needed]))
            assert sd.lo == {} and sd.hi == {}
    # a faster ball: a faster V_B at the centre
    assert data.rackets[0].speeds[1].locations["centre"]["V_B"] > data.rackets[0].speeds[0].locations["centre"]["V_B"]
    rigid = data.rackets[1].speeds[0]
    assert np.nanmax(np.abs(rigid.values["E1/E0"])) == 0.0          # a rigid frame keeps no vibration energy


def test_intervals_bracket_the_replicas_and_a_separate_reference_comes_first():
    model = with_replicas(flexible())
    data = explore_data([model], Conditions(), reference=light(), step_m=STEP, confidence=0.9)
    assert [r.name for r in data.rackets] == ["light", "flex"] and data.reference == "light"
    assert data.rackets[0].confidence is None and data.rackets[1].confidence == 0.9
    r = data.rackets[1]
    from impact.analysis.uncertainty import predict_replicas
    rp = predict_replicas(model, r.grid.points(), Conditions())
    lo, hi = rp.interval("ball_exit_speed_m_per_s", 0.9)
    np.testing.assert_allclose(r.speeds[0].lo["V_B"][r.grid.needed], lo, rtol=1e-12)
    np.testing.assert_allclose(r.speeds[0].hi["V_B"][r.grid.needed], hi, rtol=1e-12)
    s = r.speeds[0]
    for k in s.lo:
        ok = r.grid.needed
        assert np.all(s.lo[k][ok] <= s.hi[k][ok] + 1e-15), k
    # E1/E0: E0 holds no fitted number, so its interval is E1's over E0
    q_lo = quantity_values({**{c: rp.interval(c, 0.9)[0] for c in rp.columns},
                            "approach_speed_m_per_s": rp.columns["approach_speed_m_per_s"][0],
                            "reduced_mass_kg": rp.columns["reduced_mass_kg"][0]}, model.ball.mass_kg)
    np.testing.assert_allclose(s.lo["E1/E0"][r.grid.needed], q_lo["E1/E0"], rtol=1e-12)


def test_bad_ball_speeds_and_a_missing_extra_are_refused_in_one_line(tmp_path, capsys, monkeypatch):
    f = write_model(tmp_path / "a.h5", flexible())
    out = tmp_path / "e.html"
    assert main(["explore", str(f), "--ball-speeds", "10,10", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "given twice" in err[0]
    assert main(["explore", str(f), "--ball-speeds", "10,-3", "-o", str(out)]) == 2
    assert "positive" in capsys.readouterr().err
    assert main(["explore", str(f), "--ball-speeds", "10,900", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "option --ball-speeds: ball speed 900 m/s" in err[0], err
    assert main(["explore", str(f), "-o", str(tmp_path / "e.png")]) == 2
    assert ".html" in capsys.readouterr().err
    import builtins
    real = builtins.__import__

    def no_plotly(name, *a, **kw):
        if name.startswith("plotly"):
            raise ImportError("no plotly")
        return real(name, *a, **kw)
    monkeypatch.setattr(builtins, "__import__", no_plotly)
    assert main(["explore", str(f), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "modalid-impact[explore]" in err[0], err
    assert not out.exists()


# ---------------------------------------------------------------------------------------------- in the browser

HOVER_JS = """
const gd = document.getElementById("maps");
const ready = document.body.dataset.ready === "yes";
out.ready = ready;
out.names = EXPLORER.data.rackets.map(r => r.name);
out.annotations = gd.layout.annotations.map(a => a.text);
out.mapTraces = gd.data.filter(t => t.meta && t.meta.role === "map").map(t => t.name);
function cells() {
  const o = {};
  document.querySelectorAll("#hover-table td[data-quantity]").forEach(td => {
    const r = td.dataset.racket; o[r] = o[r] || {};
    o[r][td.dataset.quantity] = td.dataset.value === undefined ? null : {v: Number(td.dataset.value),
      lo: td.dataset.lo === undefined ? null : Number(td.dataset.lo), hi: td.dataset.hi === undefined ? null : Number(td.dataset.hi),
      x_m: Number(td.dataset.xM), y_m: Number(td.dataset.yM)};
  });
  return o;
}
async function hover(k, dx_cm, y_cm) {
  const sub = (k === 0 ? "x" : "x" + (k + 1)) + (k === 0 ? "y" : "y" + (k + 1));
  Plotly.Fx.hover(gd, {xval: y_cm, yval: dx_cm, target: gd}, sub);   // a target: the event is emitted
  await new Promise(r => setTimeout(r, 50));
  return cells();
}
const P = JSON.parse(document.getElementById("test-points").textContent);
out.hover = {};
for (const [k, dx, y] of P.points) out.hover[k] = await hover(k, dx, y);
// the menu: another quantity
out.titleBefore = gd.layout.coloraxis.colorbar.title.text;
const sel = document.getElementById("quantity");
sel.value = "e"; sel.dispatchEvent(new Event("change"));
await new Promise(r => setTimeout(r, 50));
out.titleAfter = gd.layout.coloraxis.colorbar.title.text;
out.quantityAfter = document.body.dataset.quantity;
const z = gd.data.find(t => t.meta && t.meta.role === "map").z;
out.zAfter = z;
// sweet areas at a given threshold of V_B
EXPLORER.state.q = "V_B";
out.areas = EXPLORER.data.rackets.map(r => EXPLORER.sweetArea(r, "V_B", P.threshold));
// the second ball speed from its menu
const sp = document.getElementById("speed");
sp.value = "1"; sp.dispatchEvent(new Event("change"));
await new Promise(r => setTimeout(r, 50));
out.speedAfter = document.body.dataset.speed;
out.hover2 = await hover(P.points[0][0], P.points[0][1], P.points[0][2]);
// a click pins the point in the table
const t0 = gd.data.find(t => t.meta && t.meta.role === "map");
gd.emit("plotly_click", {points: [{x: P.points[0][2], y: P.points[0][1], data: t0}]});
await new Promise(r => setTimeout(r, 50));
out.pinned = document.querySelectorAll("#pinned table").length;
out.notes = document.getElementById("notes").textContent;
out.areaTable = Array.from(document.querySelectorAll("#areas-table tr[data-racket]")).map(tr => tr.dataset.racket);
"""


def _predict_csv(path, x, y, speed, tmp_path):
    csv = tmp_path / f"p_{abs(hash((str(path), x, y, speed)))}.csv"
    assert main(["predict", str(path), "--at", f"{x!r},{y!r}", "--ball-speed-m-per-s", f"{speed!r}",
                 "--confidence", "0.95", "-o", str(csv)] if "reps" in str(path) else
                ["predict", str(path), "--at", f"{x!r},{y!r}", "--ball-speed-m-per-s", f"{speed!r}",
                 "-o", str(csv)]) == 0
    return pd.read_csv(csv).iloc[0]


def _want(row, ball_mass_kg):
    e0 = initial_energy(row["approach_speed_m_per_s"], ball_mass_kg, row["reduced_mass_kg"])
    return {"V_B": row["ball_exit_speed_m_per_s"], "e": row["rebound_power"], "e_r": row["cor"],
            "Tc": row["contact_time_s"], "F_max": row["peak_force_n"], "twist": row["twist_angle_rad"],
            "E1/E0": row["vibration_energy_j"] / e0}


def _close(got, want, what):
    # float32 on the page (relative 6e-8) and 9 digits in the CSV; zero stays zero
    assert got == pytest.approx(want, rel=3e-6, abs=1e-12), what


def test_the_page_in_a_browser_shows_every_racket_and_the_predicted_values(tmp_path, capsys):
    reps = with_replicas(flexible(name="reps"))
    files = [write_model(tmp_path / "reps.h5", reps), write_model(tmp_path / "light.h5", light())]
    ref = write_model(tmp_path / "ref.h5", flexible(name="ref", e_bg=0.75))
    page = tmp_path / "explore.html"
    assert main(["explore", *map(str, files), "--reference", str(ref), "--ball-speeds", "10,25",
                 "--grid-step-m", str(STEP), "-o", str(page)]) == 0
    printed = capsys.readouterr().out
    assert "wrote" in printed and "95 % intervals from 12 replicas" in printed
    text = page.read_text(encoding="utf-8")
    # a node inside the face, off the axis, of each racket: (racket index, dx cm, y cm)
    data = explore_data([ref, *files], Conditions(), [10.0, 25.0], step_m=STEP, confidence=0.95)
    points = []
    for k, r in enumerate(data.rackets):
        g = r.grid
        i = int(np.argmin(np.abs(g.x_m - (g.center_x_m + 0.45 * g.semi_axis_long_m))))
        j = int(np.argmin(np.abs(g.y_m - 0.4 * g.semi_axis_cross_m)))
        assert g.inside[j, i]
        points.append([k, 100 * (g.x_m[i] - g.center_x_m), 100 * g.y_m[j]])
    T = 0.97 * data.rackets[0].speeds[0].locations["centre"]["V_B"]
    block = f'<script id="test-points" type="application/json">{json.dumps({"points": points, "threshold": T})}</script>'
    page.write_text(text.replace("</body>", block + "</body>"), encoding="utf-8")
    out = run_page(page, HOVER_JS, tmp_path / "browser")
    assert "exception" not in out, out.get("exception")
    assert out["errors"] == [] and out["ready"] is True
    names = ["ref", "reps", "light"]
    assert out["names"] == names and out["mapTraces"] == names
    assert all(n in a for n, a in zip(names, out["annotations"]))
    assert out["areaTable"] == names
    # the scripted hover reads impact predict's values at the node, for every racket on the page
    models = {"ref": ref, "reps": files[0], "light": files[1]}
    masses = {"ref": flexible().ball.mass_kg, "reps": reps.ball.mass_kg, "light": light().ball.mass_kg}
    for k, dx, y in points:
        name = names[k]
        got = out["hover"][str(k)][name]
        x_m, y_m = got["V_B"]["x_m"], got["V_B"]["y_m"]
        assert x_m == pytest.approx(data.rackets[k].grid.center_x_m + dx / 100, abs=1e-12)
        row = _predict_csv(models[name], x_m, y_m, 10.0, tmp_path)
        for q, w in _want(row, masses[name]).items():
            _close(got[q]["v"], w, f"{name} {q}")
        if name == "reps":        # the interval of impact predict --confidence
            _close(got["V_B"]["lo"], row["ball_exit_speed_m_per_s_lo"], "V_B lo")
            _close(got["V_B"]["hi"], row["ball_exit_speed_m_per_s_hi"], "V_B hi")
            _close(got["e"]["lo"], row["rebound_power_lo"], "e lo")
        else:
            assert got["V_B"]["lo"] is None
        # every racket is in the hover table at that point (on its face or said to be off it)
        assert set(out["hover"][str(k)]) == set(names)
    # the menu switched the colour scale's quantity and the map's values
    assert "V_B" in out["titleBefore"] and "rebound power" in out["titleAfter"] and out["quantityAfter"] == "e"
    r0 = data.rackets[0]
    e_map = np.array([[np.nan if v is None else v for v in row] for row in out["zAfter"]])
    np.testing.assert_allclose(e_map, r0.speeds[0].values["e"].T, rtol=1e-6, atol=1e-12)
    # the page's sweet area is impact.analysis.maps.sweet_area_m2 on the same nodes (float32 values)
    for got, r in zip(out["areas"], data.rackets):
        v32 = r.speeds[0].values["V_B"].astype(np.float32).astype(float)
        want = sweet_area_m2(r.grid, v32, T, "above", 4)
        sub = (r.grid.step_m / 4) ** 2
        assert abs(got - want) <= max(1e-9 * want, 1e-3 * sub), (r.name, got, want)
    assert out["areas"][0] > 0
    # the second ball speed
    assert out["speedAfter"] == "1"
    k, dx, y = points[0]
    got = out["hover2"][names[k]]
    row = _predict_csv(models[names[k]], got["V_B"]["x_m"], got["V_B"]["y_m"], 25.0, tmp_path)
    _close(got["V_B"]["v"], row["ball_exit_speed_m_per_s"], "V_B at 25 m/s")
    assert out["pinned"] == 1
    # the notes say on which grid the sweet areas are, and impact map's / compare's default beside it
    assert f"{1000 * STEP:.1f} mm grid" in out["notes"] and "use 2.5 mm by default" in out["notes"], out["notes"]


def test_four_rackets_at_three_ball_speeds_weigh_at_most_ten_megabytes(tmp_path, capsys):
    """The page's budget of 10 MB (docs/explore.rst), at the default grid step, one racket with intervals (the demo's page is 7.8 MB)."""
    big = dict(head_semi_axis_long_m=0.175, head_semi_axis_cross_m=0.135)       # EOS120A's head, the largest
    models = [with_replicas(flexible(name="reps")), light(), flexible(name="f2", e_bg=0.75),
              is10(name="big", **big)]
    files = [write_model(tmp_path / f"{m.name}.h5", m) for m in models]
    page = tmp_path / "four.html"
    assert main(["explore", *map(str, files), "--ball-speeds", "10,20,30", "-o", str(page)]) == 0
    size = page.stat().st_size
    import plotly.offline
    assert size <= 10e6, size
    assert size > len(plotly.offline.get_plotlyjs())           # plotly.js is inlined, whole
    assert f"({size / 1e6:.1f} MB)" in capsys.readouterr().out
