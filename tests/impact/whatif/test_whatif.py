"""impact whatif: point masses against the FE truth with the same masses; string tension; the CLI."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import linalg

from tests.support import whatif_truth as wt  # noqa: E402

from impact.cli import main as impact_main  # noqa: E402
from impact.whatif import apply_edits, check_masses, properties_with_masses, swingweight_kg_m2  # noqa: E402
from impact.whatif.sdm import extrapolated, modify  # noqa: E402
from modalid.errors import InputError, PhysicsWarning  # noqa: E402
from modalid.model.file import read_model, write_model  # noqa: E402

INTERPOLATED = ("12 o'clock, 10 g", "3 and 9 o'clock, 2 x 5 g", "handle, 20 g", "one piece at 10 o'clock, 6 g")


def _paired(new_modal, tr, xy):
    """For each SDM mode: (relative frequency error, MAC) against the best-matching truth mode."""
    ts = tr.mode_shapes(xy[:, 0], xy[:, 1])
    out = []
    for k in range(new_modal.n_modes):
        macs = [wt.mac(new_modal.mode_shape[:, k], ts[:, j]) for j in range(ts.shape[1])]
        j = int(np.argmax(macs))
        out.append((new_modal.natural_frequency_hz[k] / tr.frequency_hz[j] - 1, macs[j]))
    return np.array(out)


@pytest.mark.parametrize("folder", wt.FOLDERS)
def test_lead_tape_modes_against_the_fe_truth(folder):
    """Tape where the hammer test has points: first three modes within 1 %, all within 1.5 %, MAC > 0.95."""
    model = wt.identified_model(folder)
    xy = model.modal.point_xy_m
    for name in INTERPOLATED:
        masses = wt.placements(folder)[name]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)      # the CG off the axis (one piece)
            new, report = apply_edits(model, masses)
        tr = wt.truth(folder, masses)
        err = _paired(new.modal, tr, xy)
        assert np.all(np.abs(err[:3, 0]) < 0.01), (folder, name, err)
        assert np.all(np.abs(err[:, 0]) < 0.015), (folder, name, err)   # the top mode: truncation (docs)
        assert np.all(err[:, 1] > 0.95), (folder, name, err)
        # with the estimated residual flexibility the SDM is no longer a Rayleigh-Ritz upper bound, but the
        # estimate stays on the stiff side of the truth here (a factor 0.6-1.9 of the true residual)
        assert np.all(err[:, 0] > -2e-3), (folder, name, err)
        assert np.all(report.new_frequency_hz <= report.base_frequency_hz * (1 + 1e-12))  # mass lowers them


@pytest.mark.parametrize("folder", wt.FOLDERS)
def test_properties_exact(folder):
    """Mass, CG, I_GY, I_GX (about the long axis), I_GR: those of the FE truth's mass matrix with the masses."""
    model = wt.identified_model(folder)
    pd = wt.properties_dict(folder)
    x_grip = pd["grip_axis_from_butt_m"]
    fe0 = wt.fe_rigid_properties(folder, (), x_grip)
    for name, masses in wt.placements(folder).items():
        p = properties_with_masses(model.properties, check_masses(model.properties, masses))
        fe = wt.fe_rigid_properties(folder, masses, x_grip)
        for f in ("mass_kg", "cg_from_butt_m", "inertia_cg_kg_m2", "inertia_long_axis_kg_m2"):
            assert getattr(p, f) == pytest.approx(fe[f], rel=1e-11), (name, f)
        # I_GR: the measured one (off the parallel-axis rule by 6 % for IS-10) + the FE's change
        assert p.inertia_grip_kg_m2 - pd["inertia_grip_kg_m2"] == pytest.approx(
            fe["inertia_grip_kg_m2"] - fe0["inertia_grip_kg_m2"], rel=1e-10)
        sw = fe["inertia_cg_kg_m2"] + fe["mass_kg"] * (fe["cg_from_butt_m"] - 0.10) ** 2
        assert swingweight_kg_m2(p) == pytest.approx(sw, rel=1e-11)


def test_extrapolated_shapes_are_warned_about():
    """Tape on a side of the rim with no hammer-test point: the measured side's mirror image stands for it
    when every mode is even or odd across the long axis (impact.mirror); when a mode is neither, the user
    is told the shapes there are extrapolated."""
    import dataclasses
    model = wt.identified_model("is10")
    masses = wt.placements("is10")["2 and 10 o'clock, 2 x 4 g"]
    xy = np.array([[m[1], m[2]] for m in masses])
    # the campaign has frame points on +y only there: the -y piece takes the mirror image of the +y point
    assert extrapolated(model.modal, xy).tolist() == [False, False]
    # a mode of no clear parity (an asymmetric racket): the measured points alone, and a warning
    m = model.modal
    phi = m.mode_shape.copy()
    phi[:, 1] += 0.5 * np.abs(phi[:, 1]).max() * (m.point_xy_m[:, 1] > 0)
    skew = dataclasses.replace(model, modal=dataclasses.replace(m, mode_shape=phi))
    assert extrapolated(skew.modal, xy).tolist() == [False, True]
    with pytest.warns(PhysicsWarning, match="extrapolated"):
        apply_edits(skew, masses)


def test_zero_mass_changes_nothing():
    model = wt.identified_model("tsl")
    new, report = apply_edits(model, [(0.0, 0.69, 0.0), (0.0, 0.05, 0.0)])
    for f in ("mass_kg", "cg_from_butt_m", "inertia_cg_kg_m2", "inertia_long_axis_kg_m2", "inertia_grip_kg_m2"):
        assert getattr(new.properties, f) == getattr(model.properties, f)
    assert np.array_equal(new.modal.natural_frequency_hz, model.modal.natural_frequency_hz)
    assert np.array_equal(new.modal.mode_shape, model.modal.mode_shape)
    assert np.array_equal(new.modal.damping_ratio, model.modal.damping_ratio)


def test_new_modes_are_mass_normalised_and_orthogonal_to_the_new_rigid_body():
    """With the masses, phi'^T M' phi' = I and the flexible modes carry no rigid-body momentum.

    The racket's mass matrix in its own modal coordinates is the identity, and in the residual's
    pseudo-coordinates the mass of the fitted rod's left-out modes (mass-orthogonal to the rest), so with
    the basis psi at the masses and the new modes' coordinates V: V^T (diag(I, M_r) + sum m psi psi^T) V
    = I; the rigid-body momentum of mode k is the racket's (sqrt(M) V_0k; zero for the old modes and for
    the left-out ones') plus m_i psi(x_i) V_k.
    """
    model = wt.identified_model("eos120a")
    masses = wt.placements("eos120a")["3 and 9 o'clock, 2 x 5 g"]
    mod = modify(model.modal, model.properties, check_masses(model.properties, masses), warn=False)
    from impact.whatif.sdm import N_RIGID, modification_basis
    xy = np.array([[m[1], m[2]] for m in masses])
    mk = np.array([m[0] for m in masses])
    psi, at_points, _, pseudo_mass = modification_basis(model.modal, model.properties, xy, mass_kg=mk)
    V = mod.coordinates
    n = model.modal.n_modes
    assert psi.shape[1] == V.shape[0] > N_RIGID + n             # the residual's pseudo-coordinates are in
    np.testing.assert_allclose(at_points @ V, mod.modal.mode_shape, atol=1e-12 * np.abs(mod.modal.mode_shape).max())
    assert mod.twist_tail == "rod" and np.abs(pseudo_mass).max() > 0
    structure = linalg.block_diag(np.eye(N_RIGID + n), pseudo_mass)
    gram = V.T @ (structure + (psi.T * mk) @ psi) @ V
    np.testing.assert_allclose(gram, np.eye(len(gram)), atol=1e-9)
    # momentum in translation: integral of rho phi' (= V[0] sqrt(M); the pseudo-coordinates' static shapes
    # carry none) plus the masses' share
    momentum = V[0] * np.sqrt(model.properties.mass_kg) + (mk[:, None] * (psi @ V)).sum(axis=0)
    np.testing.assert_allclose(momentum, 0.0, atol=1e-9)


def test_refusals_in_one_line(tmp_path, capsys):
    from modalid.stringbed.default import default_stringbed
    model = wt.identified_model("is10").replace(stringbed=default_stringbed())   # no ball law
    src = tmp_path / "is10.h5"
    write_model(src, model)
    cases = [
        (["--add-mass", "-0.003", "0.69", "0"], "cannot be negative"),
        (["--add-mass", "0.003", "0.75", "0"], "off the racket"),
        (["--add-mass", "0.003", "0.5", "0.3"], "off the racket"),
        (["--add-mass", "3", "0.69", "0"], "grams given as kilograms"),
        (["--add-mass", "nan", "0.69", "0"], "finite"),
        ([], "nothing to edit"),
        (["--string-tension-n", "250"], "no ball law"),
        (["--string-tension-n", "600"], "more than a factor of 2"),
        (["--string-tension-n", "-1"], "must be > 0"),
    ]
    for extra, msg in cases:
        out = tmp_path / "v.h5"
        rc = impact_main(["whatif", str(src), *extra, "-o", str(out)])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and msg in err and "\n" not in err and "Traceback" not in err, (extra, err)
        assert not out.exists()
    rc = impact_main(["whatif", str(src), "--add-mass", "0.003", "0.69", "0", "-o", str(src)])
    err = capsys.readouterr().err
    assert rc == 2 and ("is the input model" in err or "is an input of this command" in err), err


def test_cli_writes_the_variant_with_provenance(tmp_path, capsys):
    model = wt.identified_model("is10")
    src, out = tmp_path / "is10.h5", tmp_path / "tape.h5"
    write_model(src, model)
    rc = impact_main(["whatif", str(src), "--add-mass", "0.004", "0.69", "0", "--name", "IS-10 tape", "-o", str(out)])
    text = capsys.readouterr().out
    assert rc == 0
    for word in ("mass", "balance", "swingweight", "twistweight", "mode 1", "->", "residual flexibility", "4 identified"):
        assert word in text, word
    v = read_model(out, require=("properties", "modal"))
    assert v.name == "IS-10 tape"
    assert v.properties.mass_kg == pytest.approx(0.245, rel=1e-12)
    (edit,) = v.provenance.edits
    assert edit["add_mass_kg_m_m"] == [[0.004, 0.69, 0.0]] and len(edit["base_sha256"]) == 64
    # a second edit on the variant keeps the first one's record
    rc = impact_main(["whatif", str(out), "--add-mass", "0.002", "0.05", "0", "-o", str(tmp_path / "t2.h5")])
    assert rc == 0
    assert len(read_model(tmp_path / "t2.h5", require=()).provenance.edits) == 2
    # modalid show lists the edits, oldest first
    from modalid.model.show import describe_file
    shown = describe_file(tmp_path / "t2.h5")
    assert "edit 1: whatif; 1 point mass(es), 4.00 g: 4 g at (0.69, 0) m; of 'IS-10'" in shown
    assert "edit 2: whatif; 1 point mass(es), 2.00 g: 2 g at (0.05, 0) m; of 'IS-10 tape'" in shown
    # a record of another shape is shown as it is, not a traceback
    from modalid.model.show import _edit_words
    assert _edit_words({"edit": "whatif", "add_mass_kg_m_m": [[0.003]]}) == '{"edit": "whatif", "add_mass_kg_m_m": [[0.003]]}'
    assert "a" in _edit_words({"add_mass_kg_m_m": [["a", 1, 2]]})


def test_rigid_racket_gets_the_properties_only():
    model = wt.identified_model("wood").replace(modal=None)
    new, report = apply_edits(model, [(0.005, 0.6, 0.0)])
    assert new.modal is None and new.properties.mass_kg == pytest.approx(0.380)
    assert any("no /modal group" in n for n in report.notes)


# --------------------------------------------------------------------------- string tension

def _stringbed_with_ball_law():
    from modalid.data import StringBed
    return StringBed(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="constant",
                     e_bg_intercept=0.83, e_bg_slope_s_per_m=0.0, speed_min_m_per_s=20.0, speed_max_m_per_s=30.0,
                     ball_law="exponential", ball_params={"alpha_n": 139.0, "beta_per_m": 70.0},
                     standard_errors={"e_bg_intercept": 0.01, "alpha_n": 3.0}, source="fit")


@pytest.mark.parametrize("new_tension", [180.0, 244.65, 300.0, 400.0])
def test_restrung_strings_deflect_in_inverse_proportion_to_the_tension(new_tension):
    from modalid.physics.laws import LAWS
    from impact.whatif.tension import _force_range, retension
    sb = _stringbed_with_ball_law()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)          # 400 N is above 65 lb
        new, err = retension(sb, 244.65, new_tension)
    F = np.linspace(1.0, _force_range(sb), 50)
    law, ball = LAWS["exponential"], LAWS["exponential"]
    x_ball = ball.deflection(F, **sb.ball_params)
    strings_old = law.deflection(F, **sb.params) - x_ball
    strings_new = law.deflection(F, **new.params) - x_ball
    total_new = law.deflection(F, **new.params)
    assert err < 0.02
    # the rule, to the refit's accuracy (its error is relative to the whole deflection)
    np.testing.assert_allclose(strings_new, strings_old * 244.65 / new_tension, atol=err * total_new.max() * 1.01)
    assert new.e_bg_intercept == sb.e_bg_intercept and new.ball_params == sb.ball_params
    if new_tension == 244.65:
        assert new is sb and err == 0.0
    else:                   # the law's standard errors were of the old fit; e_BG's still hold
        assert "alpha_n" not in new.standard_errors and new.standard_errors["e_bg_intercept"] == 0.01


def test_tighter_strings_shorten_the_contact(tmp_path, capsys):
    from impact.chain import predict
    from impact.conditions import Conditions
    model = wt.identified_model("is10").replace(stringbed=_stringbed_with_ball_law())
    centre = [[model.properties.head_center_from_butt_m, 0.0]]
    cond = Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=0.0)
    tc = []
    for t in (200.0, 244.65, 280.0):
        new, report = apply_edits(model, (), string_tension_n=t)
        assert new.properties.string_tension_n == t
        tc.append(float(predict(new, centre, cond)["contact_time_s"][0]))
    assert tc[0] > tc[1] > tc[2]
    src = tmp_path / "m.h5"
    write_model(src, model)
    assert impact_main(["whatif", str(src), "--string-tension-n", "222.4", "-o", str(tmp_path / "v.h5")]) == 0
    assert "string tension             244.7 -> 222.4 N" in capsys.readouterr().out


def test_tension_refused_without_the_model_tension():
    model = wt.identified_model("is10")
    model = model.replace(stringbed=_stringbed_with_ball_law(),
                          properties=__import__("dataclasses").replace(model.properties, string_tension_n=None))
    with pytest.raises(InputError, match="no string_tension_n"):
        apply_edits(model, (), string_tension_n=250.0)
    with pytest.warns(PhysicsWarning, match="outside 25-65 lb"):
        m2 = model.replace(properties=__import__("dataclasses").replace(model.properties, string_tension_n=300.0))
        apply_edits(m2, (), string_tension_n=320.0)


def test_the_measured_rackets_replicas_are_not_carried_into_a_variant_with_masses():
    """The modal bootstrap replicas are the measured racket's modes: a variant with masses has other modes, so
    they are dropped with a note (its predictions then have no modal intervals), not kept unchanged."""
    from modalid.data.replicas import ModalReplicas
    model = wt.identified_model("is10")
    m = model.modal
    rng = np.random.default_rng(0)
    f = m.natural_frequency_hz * (1 + 0.01 * rng.normal(size=(8, m.n_modes)))
    reps = ModalReplicas(f, np.tile(m.damping_ratio, (8, 1)), np.tile(np.asarray(m.mode_shape), (8, 1, 1)),
                         np.ones((8, m.n_modes), bool), np.ones((8, m.n_modes)), m.natural_frequency_hz,
                         m.damping_ratio)
    model = model.replace(modal_replicas=reps)
    new, report = apply_edits(model, [(0.005, 0.69, 0.0)], warn=False)
    assert new.modal_replicas is None
    assert any("modal bootstrap replicas describe the measured racket" in n for n in report.notes)
    assert "residual flexibility" in new.provenance.edits[-1]["modal_method"]
