"""Physical properties TOML: every field checked, catalogue inputs, the parallel-axis warning."""
from __future__ import annotations

import math
import warnings

import pytest

from modalid.errors import InputError, PhysicsWarning
from modalid.model.properties import properties_from_mapping, read_properties
from tests.support.paths import SAMPLE

GOOD = dict(name="T", length_m=0.70, face_area_m2=0.0740, mass_kg=0.241, cg_from_butt_m=0.382,
            inertia_cg_kg_m2=0.0112, inertia_long_axis_kg_m2=0.00151, head_center_from_butt_m=0.5089,
            head_semi_axis_long_m=0.175, head_semi_axis_cross_m=0.1346)


def toml(d):
    out = []
    for k, v in d.items():
        out.append(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"')
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("field, value, message", [
    ("mass_kg", -0.2, "must be positive"),
    ("inertia_cg_kg_m2", 0.0, "must be positive"),
    ("inertia_long_axis_kg_m2", "heavy", "must be a number"),
    ("cg_from_butt_m", 0.75, "lies outside the racket"),
    ("face_area_m2", 0.090, "differs by more than 5%"),
    ("length_m", float("nan"), "must be finite"),
])
def test_each_error_names_its_field(field, value, message):
    d = dict(GOOD, **{field: value})
    with pytest.raises(InputError, match=message) as e:
        properties_from_mapping(d, file="r.toml")
    assert f"field '{field}'" in str(e.value) and str(e.value).startswith("r.toml: ")


def test_head_ellipse_outside_racket_named():
    with pytest.raises(InputError, match=r"field 'head_center_from_butt_m': head ellipse .* outside the racket"):
        properties_from_mapping(dict(GOOD, head_center_from_butt_m=0.60), file="r.toml")


@pytest.mark.parametrize("field", ["name", "mass_kg", "head_semi_axis_cross_m"])
def test_missing_field_named(field):
    d = dict(GOOD)
    del d[field]
    with pytest.raises(InputError, match=f"field '{field}': missing required field"):
        properties_from_mapping(d, file="r.toml")


def test_unknown_field_named():
    with pytest.raises(InputError, match="field 'mass_g': unknown field"):
        properties_from_mapping(dict(GOOD, mass_g=241), file="r.toml")


def test_invalid_toml_refused(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("mass_kg = = 3\n")
    with pytest.raises(InputError, match="bad.toml: not valid TOML"):
        read_properties(p)


def test_catalogue_inputs_converted():
    d = {k: v for k, v in GOOD.items() if k not in ("mass_kg", "cg_from_butt_m", "inertia_cg_kg_m2",
                                                       "face_area_m2", "inertia_long_axis_kg_m2")}
    d["catalogue"] = {"mass_g": 241.0, "balance_point_cm": 38.2, "swingweight_kg_cm2": 312.0,
                      "twistweight_kg_cm2": 15.1, "head_size_sq_in": 114.7, "string_tension_lb": 55}
    p = properties_from_mapping(d)
    assert p.mass_kg == pytest.approx(0.241)
    assert p.cg_from_butt_m == pytest.approx(0.382)
    # I_GY = SW - M (x_G - 0.10)^2 = 0.0312 - 0.241 * 0.282^2
    assert p.inertia_cg_kg_m2 == pytest.approx(0.0312 - 0.241 * 0.282 ** 2)
    assert p.inertia_long_axis_kg_m2 == pytest.approx(0.00151)
    assert p.face_area_m2 == pytest.approx(114.7 * 0.0254 ** 2)
    assert p.string_tension_n == pytest.approx(55 * 4.4482216152605)


def test_catalogue_value_given_twice_refused():
    with pytest.raises(InputError, match="given twice: as 'mass_kg' and as 'catalogue.mass_g'"):
        properties_from_mapping(dict(GOOD, catalogue={"mass_g": 241}))


def test_parallel_axis_warning_names_rule_and_both_numbers():
    with pytest.warns(PhysicsWarning, match=r"I_GR = 36.70 g m\^2 .* parallel-axis rule I_GY \+ M \(x_G - x_grip\)\^2 "
                                            r"= 34.66 g m\^2"):
        p = read_properties(SAMPLE / "is10" / "properties.toml")
    assert p.inertia_grip_kg_m2 == 0.0367        # the seed's value is kept


@pytest.mark.parametrize("racket, reduced_mass_g", [("is10", 179), ("tsl", 152), ("eos120a", 206)])
def test_sample_properties_reproduce_table_1_reduced_mass(racket, reduced_mass_g):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        p = read_properties(SAMPLE / racket / "properties.toml")
    mr = 1 / (1 / p.mass_kg + (p.head_center_from_butt_m - p.cg_from_butt_m) ** 2 / p.inertia_cg_kg_m2)
    assert mr * 1e3 == pytest.approx(reduced_mass_g, abs=0.5)
    assert p.face_area_m2 == pytest.approx(math.pi * p.head_semi_axis_long_m * p.head_semi_axis_cross_m, rel=1e-3)


@pytest.mark.parametrize("field, value, message", [
    ("length_m", 700.0, "700 m is no racket length .*: mm given as m\\? \\(0.7 m if so\\)"),
    ("length_m", 70.0, "70 m is no racket length .*: cm given as m\\? \\(0.7 m if so\\)"),
    ("mass_kg", 241.0, "241 kg is no racket mass .*: grams given as kg\\? \\(0.241 kg if so\\)"),
    ("face_area_m2", 740.0, "740 m\\^2 is no string-face area .*: cm\\^2 given as m\\^2\\? \\(0.074"),
    ("face_area_m2", 115.0, "115 m\\^2 is no string-face area .*: sq in given as m\\^2\\?"),
    ("inertia_cg_kg_m2", 11.2, "11.2 kg m\\^2 is no inertia I_GY .*: g m\\^2 given as kg m\\^2\\? \\(0.0112"),
    ("inertia_cg_kg_m2", 112.0, "kg cm\\^2 given as kg m\\^2\\? \\(0.0112 kg m\\^2 if so\\)"),
    ("inertia_long_axis_kg_m2", 1.51, "g m\\^2 given as kg m\\^2\\? \\(0.00151"),
    ("cg_from_butt_m", 38.2, "38.2 m is no balance point .*: cm given as m\\?"),
    ("string_tension_n", 25.0, "25 N is no string tension .*: kilograms given as N\\? \\(245"),
    ("string_tension_n", 800.0, "800 N is no string tension"),
    ("mass_kg", True, "must be a number, got True"),
])
def test_impossible_values_are_refused_with_the_likely_unit_mistake(field, value, message):
    with pytest.raises(InputError, match=message) as e:
        properties_from_mapping(dict(GOOD, **{field: value}), file="r.toml")
    assert str(e.value).startswith(f"r.toml: field '{field}': ")


def test_a_properties_file_in_mm_is_refused_at_its_first_field(tmp_path):
    d = dict(GOOD, length_m=700.0, head_center_from_butt_m=508.9, head_semi_axis_long_m=175.0,
             head_semi_axis_cross_m=134.6, face_area_m2=74000.0)
    p = tmp_path / "mm.toml"
    p.write_text(toml(d))
    with pytest.raises(InputError, match=r"mm.toml: field 'length_m': 700 m is no racket length .* mm given as m\?"):
        read_properties(p)


def test_a_catalogue_field_in_the_wrong_unit_is_named():
    d = {k: v for k, v in GOOD.items() if k != "mass_kg"}
    with pytest.raises(InputError, match=r"field 'catalogue.mass_g': 0.000241 kg is no racket mass"):
        properties_from_mapping(dict(d, catalogue={"mass_g": 0.241}), file="r.toml")


def test_unusual_but_possible_values_are_warned_and_kept(tmp_path):
    p = tmp_path / "light.toml"
    p.write_text(toml(dict(GOOD, name="junior", mass_kg=0.16, string_tension_n=100.0)))
    with pytest.warns(PhysicsWarning) as rec:
        props = read_properties(p)
    text = " | ".join(str(w.message) for w in rec)
    assert props.mass_kg == 0.16 and "0.16 kg is unusual for a racket mass (tennis rackets 180-450 g" in text
    assert "100 N is unusual for a string tension (30-80 lb (130-360 N)): pounds given as N? (444.8" in text


@pytest.mark.parametrize("over, message", [
    (dict(inertia_cg_kg_m2=0.04), r"I_GY = 40 g m\^2 is more than any racket of 241 g, 70 cm long, balanced at "
                                  r"38.2 cm can have: M x_G \(L - x_G\) = 29.28 g m\^2"),
    (dict(inertia_long_axis_kg_m2=0.0075), r"I_GX = 7.5 g m\^2 is more than a racket of 241 g can have"),
    (dict(inertia_grip_kg_m2=0.010), r"I_GR = 10 g m\^2 is below I_GY = 11.2 g m\^2: impossible"),
])
def test_inertias_beyond_what_the_mass_and_length_allow_are_refused(over, message):
    with pytest.raises(InputError, match=message):
        properties_from_mapping(dict(GOOD, **over), file="r.toml")


def test_sample_rackets_are_plausible():
    from modalid.model.properties import plausibility_warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        for r in ("is10", "tsl", "eos120a", "wood"):
            assert plausibility_warnings(read_properties(SAMPLE / r / "properties.toml")) == []
