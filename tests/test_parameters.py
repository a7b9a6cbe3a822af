"""SEAParameters and ImpedanceTarget: the paper's values, validation, TOML input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import (
    PAPER_PLATFORM,
    ImpedanceTarget,
    InvalidParameterError,
    SeaImpedanceError,
    SEAParameters,
)

FIELDS = ["J_A", "b_f", "K_s", "K_pv", "K_iv", "r", "K_g", "velocity_limit"]
STRICTLY_POSITIVE = [f for f in FIELDS if f != "b_f"]


def paper_mapping() -> dict[str, float]:
    return dict(SEAParameters.paper().to_dict())


# ---------------------------------------------------------------- reference values


def test_paper_preset_matches_table_1():
    # Yu and Zou (2017), Table 1; the motor velocity threshold of 44 rad/s from Section 4.
    p = SEAParameters.paper()
    expected = {"J_A": 6.90e-4, "b_f": 0.0059, "K_s": 2 * 0.0242, "K_pv": 0.0457,
                "K_iv": 1.3455, "r": 7.25e-3, "K_g": 14.0, "velocity_limit": 44.0}
    assert_allclose([getattr(p, k) for k in expected], list(expected.values()), rtol=1e-15, atol=0)
    assert PAPER_PLATFORM == p


def test_fields_are_floats_with_units():
    p = SEAParameters(**{**paper_mapping(), "K_g": 14})  # an int is accepted and converted
    assert isinstance(p.K_g, float)
    for f in dataclasses.fields(SEAParameters):
        assert f.metadata["unit"] and f.metadata["doc"]


def test_frozen():
    p = SEAParameters.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.K_s = 1.0  # type: ignore[misc]


def test_zero_damping_is_allowed():
    assert SEAParameters(**{**paper_mapping(), "b_f": 0.0}).b_f == 0.0


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("bad, what", [(math.nan, "finite"), (math.inf, "finite"),
                                       (-math.inf, "finite")])
def test_non_finite_value_names_the_field(name, bad, what):
    with pytest.raises(InvalidParameterError, match=rf"SEAParameters\.{name} .*must be {what}"):
        SEAParameters(**{**paper_mapping(), name: bad})


@pytest.mark.parametrize("name", STRICTLY_POSITIVE)
@pytest.mark.parametrize("bad", [0.0, -1e-3])
def test_non_positive_value_names_the_field(name, bad):
    with pytest.raises(InvalidParameterError,
                       match=rf"SEAParameters\.{name} .*must be positive, got {bad!r}"):
        SEAParameters(**{**paper_mapping(), name: bad})


def test_negative_damping_names_the_field():
    with pytest.raises(InvalidParameterError,
                       match=r"SEAParameters\.b_f .*must be zero or positive, got -0\.1"):
        SEAParameters(**{**paper_mapping(), "b_f": -0.1})


@pytest.mark.parametrize("bad, match", [
    (True, "boolean"), ([1.0], "real number"),
    ("0.1", "real number, got the string '0.1'; write it without quotes"),
])
def test_wrong_type_names_the_field(bad, match):
    with pytest.raises(InvalidParameterError, match=rf"SEAParameters\.K_s .*{match}"):
        SEAParameters(**{**paper_mapping(), "K_s": bad})


@pytest.mark.parametrize("bad, match", [
    # Each message names the field, its unit and the value, and gives the fix for that case.
    (math.nan, r"SEAParameters\.K_s \(spring stiffness, Nm/rad\) must be finite, got nan; give a "
               r"finite number\.$"),
    (0.0, r"SEAParameters\.K_s \(spring stiffness, Nm/rad\) must be positive, got 0.0; give the "
          r"spring stiffness of your actuator, in Nm/rad\.$"),
    ("stiff", r"SEAParameters\.K_s \(spring stiffness, Nm/rad\) must be a real number, got the "
              r"string 'stiff', which is not a number; give a number such as 0.5"),
    ("nan", r"got the string 'nan'; give a finite number"),
    (True, r"got the boolean True; give a number, not True or False"),
    ([0.05], r"got \[0.05\] of type list; give a single real number"),
])
def test_parameter_message_fits_the_case(bad, match):
    with pytest.raises(InvalidParameterError, match=match):
        SEAParameters(**{**paper_mapping(), "K_s": bad})


def test_dimensionless_field_says_so():
    with pytest.raises(InvalidParameterError, match=r"SEAParameters\.K_g \(gear ratio, dimensionless\) "
                                                    r"must be positive, got -14.0; give the gear ratio "
                                                    r"of your actuator, e.g. 14 for 14:1"):
        SEAParameters(**{**paper_mapping(), "K_g": -14.0})


def test_message_quotes_the_unit():
    with pytest.raises(InvalidParameterError, match=r"K_s \(spring stiffness, Nm/rad\)"):
        SEAParameters(**{**paper_mapping(), "K_s": -1.0})


def test_replace_validates_again():
    with pytest.raises(InvalidParameterError, match=r"SEAParameters\.J_A .*finite"):
        SEAParameters.paper().replace(J_A=math.nan)
    assert SEAParameters.paper().replace(K_s=1.0).K_s == 1.0


def test_errors_are_value_errors_of_the_package():
    with pytest.raises(ValueError):
        SEAParameters(**{**paper_mapping(), "K_s": 0.0})
    assert issubclass(InvalidParameterError, SeaImpedanceError)


# ---------------------------------------------------------------- mappings and TOML


def test_from_mapping_round_trip():
    p = SEAParameters.paper()
    assert SEAParameters.from_mapping(p.to_dict()) == p


def test_from_mapping_unknown_key():
    with pytest.raises(InvalidParameterError,
                       match=r"unknown SEA parameter key\(s\) \['K_x'\]; the accepted keys are"):
        SEAParameters.from_mapping({**paper_mapping(), "K_x": 1.0})


def test_from_mapping_missing_keys():
    values = paper_mapping()
    del values["K_iv"], values["J_A"]
    with pytest.raises(InvalidParameterError, match=r"missing \['J_A', 'K_iv'\]"):
        SEAParameters.from_mapping(values)


def test_from_mapping_not_a_mapping():
    with pytest.raises(InvalidParameterError, match="table of name = value pairs, got list"):
        SEAParameters.from_mapping([1.0, 2.0])  # type: ignore[arg-type]


def _toml(values: dict[str, float], table: str | None = None) -> str:
    head = f"[{table}]\n" if table else ""
    return head + "".join(f"{k} = {v!r}\n" for k, v in values.items())


@pytest.mark.parametrize("table", [None, "sea"])
def test_from_toml(tmp_path, table):
    path = tmp_path / "sea.toml"
    path.write_text(_toml(paper_mapping(), table), encoding="utf-8")
    assert SEAParameters.from_toml(path) == SEAParameters.paper()


def test_from_toml_unknown_key(tmp_path):
    path = tmp_path / "sea.toml"
    path.write_text(_toml({**paper_mapping(), "stiffnes": 1.0}, "sea"), encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=r"unknown SEA parameter key\(s\) \['stiffnes'\]"):
        SEAParameters.from_toml(path)


def test_from_toml_missing_key(tmp_path):
    values = paper_mapping()
    del values["velocity_limit"]
    path = tmp_path / "sea.toml"
    path.write_text(_toml(values), encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=r"missing \['velocity_limit'\]"):
        SEAParameters.from_toml(path)


def test_from_toml_bad_value_names_the_field(tmp_path):
    path = tmp_path / "sea.toml"
    path.write_text(_toml(paper_mapping()).replace("K_pv = 0.0457", "K_pv = -0.0457"),
                    encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=r"SEAParameters\.K_pv .*must be positive"):
        SEAParameters.from_toml(path)


def test_from_toml_nan_value(tmp_path):
    path = tmp_path / "sea.toml"
    path.write_text(_toml(paper_mapping()).replace("K_s = 0.0484", "K_s = nan"), encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=r"SEAParameters\.K_s .*must be finite"):
        SEAParameters.from_toml(path)


def test_from_toml_missing_file(tmp_path):
    with pytest.raises(InvalidParameterError, match="does not exist"):
        SEAParameters.from_toml(tmp_path / "nope.toml")


def test_from_toml_invalid_syntax(tmp_path):
    path = tmp_path / "sea.toml"
    path.write_text("J_A = = 1\n", encoding="utf-8")
    with pytest.raises(InvalidParameterError, match="is not valid TOML"):
        SEAParameters.from_toml(path)


# ---------------------------------------------------------------- ImpedanceTarget


def test_target_transfer_functions():
    # P_d = M_d s^2 + B_d s + K_d (eq. 6) and Z_d = P_d / s (eq. 7), evaluated on jw.
    t = ImpedanceTarget(K_d=0.04, B_d=0.003, M_d=7e-5)
    w = np.logspace(-1, 3, 9)
    s = 1j * w
    assert_allclose(t.P_d(s), 7e-5 * s**2 + 0.003 * s + 0.04, rtol=1e-12, atol=0)
    assert_allclose(t.Z_d(s), 7e-5 * s + 0.003 + 0.04 / s, rtol=1e-12, atol=0)


def test_target_stiffness_fraction(paper_params):
    t = ImpedanceTarget.stiffness(0.6, paper_params)
    assert_allclose(t.K_d, 0.6 * 0.0484, rtol=1e-15, atol=0)
    assert t.is_stiffness and t.relative_degree_needed == 0


@pytest.mark.parametrize("target, degree", [(ImpedanceTarget(1.0), 0),
                                            (ImpedanceTarget(1.0, B_d=0.1), 1),
                                            (ImpedanceTarget(1.0, M_d=0.1), 2),
                                            (ImpedanceTarget(1.0, 0.1, 0.1), 2)])
def test_relative_degree_needed(target, degree):
    assert target.relative_degree_needed == degree
    assert target.is_stiffness == (degree == 0)


@pytest.mark.parametrize("name", ["K_d", "B_d", "M_d"])
@pytest.mark.parametrize("bad, match", [(-1.0, "zero or positive"), (math.nan, "finite"),
                                        (math.inf, "finite")])
def test_target_validation_names_the_field(name, bad, match):
    values = {"K_d": 1.0, "B_d": 0.0, "M_d": 0.0, name: bad}
    with pytest.raises(InvalidParameterError, match=rf"ImpedanceTarget\.{name} .*{match}"):
        ImpedanceTarget(**values)


@pytest.mark.parametrize("name, what, unit", [("K_d", "stiffness", "Nm/rad"),
                                             ("B_d", "damping", r"Nm/\(rad/s\)"),
                                             ("M_d", "inertia", "kg m\\^2")])
def test_target_messages_fit_the_case(name, what, unit):
    label = rf"ImpedanceTarget\.{name} \(virtual {what}, {unit}\)"
    # Only a negative value gets the passivity advice ...
    with pytest.raises(InvalidParameterError,
                       match=rf"{label} must be zero or positive, got -1.0; give {name} >= 0 .*"
                             rf"since a negative virtual {what} is not passive\.$"):
        ImpedanceTarget(**{"K_d": 1.0, name: -1.0})
    # ... NaN, infinity and strings get the fix for their own case.
    for bad, match in ((math.nan, "must be finite, got nan; give a finite number."),
                       (math.inf, "must be finite, got inf; give a finite number."),
                       ("0.1", "got the string '0.1'; write it without quotes."),
                       (None, "must be a real number, got None; give a number.")):
        with pytest.raises(InvalidParameterError) as info:
            ImpedanceTarget(**{"K_d": 1.0, name: bad})
        message = str(info.value)
        assert message.endswith(match), message
        assert "passive" not in message, message


def test_target_negative_fraction(paper_params):
    with pytest.raises(InvalidParameterError, match="stiffness fraction of K_s must be zero or "
                                                    "positive, got -0.3; give a fraction >= 0.*not "
                                                    "passive"):
        ImpedanceTarget.stiffness(-0.3, paper_params)
    with pytest.raises(InvalidParameterError, match=r"stiffness fraction of K_s must be finite, got "
                                                    r"nan; give a finite number\.$"):
        ImpedanceTarget.stiffness(math.nan, paper_params)


def test_missing_field_is_named():
    with pytest.raises(InvalidParameterError, match=r"SEAParameters is missing \['K_s'\]"):
        SEAParameters(**{**paper_mapping(), "K_s": None})
