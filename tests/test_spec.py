"""The specification and the uncertainty set: values, defaults, models and messages."""

from __future__ import annotations

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.errors import InvalidParameterError

P = si.PAPER_PLATFORM


def test_defaults_are_the_papers_scenario_and_the_actuators_limit():
    spec = si.ImpedanceSpec()
    assert (spec.amplitude_rad, spec.frequency_hz, spec.tracking_band_hz) == (2.0, 2.0, 5.0)
    assert spec.passivity_band_hz == (0.1, 5.0) and spec.passivity_margin_deg == 0.0
    assert spec.rate_hz == 1000.0 and spec.computation_delay
    assert (spec.max_sensitivity, spec.max_controller_gain, spec.gain_band_hz) == (2.0, 1e4, 20.0)
    assert spec.uncertainty.is_empty
    # the velocity cap comes from the actuator, and never exceeds its limit
    other = P.replace(velocity_limit=12.0)
    assert spec.velocity_cap(other) == 12.0
    assert si.ImpedanceSpec(max_velocity_rad_s=30.0).velocity_cap(other) == 12.0
    assert si.ImpedanceSpec(max_velocity_rad_s=9.811).velocity_cap(P) == 9.811
    # hold (half a sample) plus one sample of computation delay at 1 kHz
    assert spec.delay_s == pytest.approx(1.5e-3)
    assert si.ImpedanceSpec(rate_hz=None).delay_s == 0.0


def test_spec_round_trips_through_a_dict():
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty({"K_s": 0.2, "J_A": 0.1}),
                            passivity_band_hz=(0.2, 4.0), rate_hz=2000.0, seed=3)
    assert si.ImpedanceSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(InvalidParameterError, match=r"unknown ImpedanceSpec field\(s\) \['gamma'\]"):
        si.ImpedanceSpec.from_dict({"gamma": 1.0})


@pytest.mark.parametrize("kwargs,message", [
    ({"amplitude_rad": 0.0}, r"ImpedanceSpec.amplitude_rad \(hand-motion amplitude, rad\) must be "
                             r"positive"),
    ({"frequency_hz": float("nan")}, r"ImpedanceSpec.frequency_hz .* must be finite"),
    ({"frequency_hz": 8.0}, r"frequency_hz=8 Hz lies above the tracking band \(5 Hz\); raise "
                            r"tracking_band_hz"),
    ({"passivity_band_hz": (5.0, 1.0)}, r"passivity_band_hz must have lo < hi, got \(5, 1\) Hz"),
    ({"passivity_band_hz": 5.0}, r"passivity_band_hz must be a pair \(lo, hi\) in Hz, got 5.0"),
    ({"passivity_margin_deg": 95.0}, r"leaves no phase for an impedance; give a margin below 90"),
    ({"passivity_margin_deg": -1.0}, r"passivity_margin_deg \(deg\) must be zero or positive"),
    ({"max_sensitivity": 1.0}, r"no feedback loop keeps \|S\| <= 1 at every frequency"),
    ({"max_velocity_rad_s": -3.0}, r"max_velocity_rad_s \(rad/s\) must be positive"),
    ({"rate_hz": 0.0}, r"ImpedanceSpec.rate_hz \(Hz\) must be positive"),
    ({"rate_hz": 30.0}, r"gain_band_hz=20 Hz is not below the Nyquist frequency 15 Hz"),
    ({"computation_delay": 1}, r"computation_delay must be True or False, got 1"),
    ({"verification_samples": -1}, r"verification_samples must be an integer >= 0, got -1"),
    ({"uncertainty": 0.1}, r"uncertainty must be a ParameterUncertainty, e.g. "
                           r"ParameterUncertainty.uniform\(0.1\); got float"),
])
def test_bad_specifications_are_refused_naming_the_value(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        si.ImpedanceSpec(**kwargs)


def test_uncertainty_models():
    u = si.ParameterUncertainty.uniform(0.1)
    vertices = u.vertices(P)
    assert len(vertices) == 32
    for name in ("J_A", "b_f", "K_s", "K_pv", "K_iv"):
        values = sorted({getattr(v, name) for v in vertices})
        assert values == pytest.approx([0.9 * getattr(P, name), 1.1 * getattr(P, name)])
    # the fields that do not enter the dynamics are untouched
    assert {v.velocity_limit for v in vertices} == {P.velocity_limit}
    samples = u.samples(P, 200, seed=5)
    ratios = np.array([[getattr(s, n) / getattr(P, n) for n in u.relative] for s in samples])
    assert np.all(np.abs(ratios - 1.0) <= 0.1 + 1e-12)
    assert ratios.min() < 0.92 and ratios.max() > 1.08          # they fill the box
    assert u.samples(P, 3, seed=5) == samples[:3]                 # seeded
    assert u.samples(P, 3, seed=6) != samples[:3]
    assert si.ParameterUncertainty().vertices(P) == [] and si.ParameterUncertainty().is_empty
    # zero entries are dropped: a single uncertain field has two vertices
    single = si.ParameterUncertainty({"K_s": 0.2, "J_A": 0.0})
    assert single.relative == {"K_s": 0.2} and len(single.vertices(P)) == 2


@pytest.mark.parametrize("relative,message", [
    ({"velocity_limit": 0.1}, r"unknown uncertain parameter 'velocity_limit'; the parameters "
                              r"that enter the SEA dynamics are"),
    ({"K_s": 1.0}, r"uncertainty of K_s is \+-1 relative, which allows zero or negative values"),
    ({"K_s": -0.1}, r"uncertainty of K_s \(relative\) must be zero or positive"),
    ({"K_s": "ten"}, r"uncertainty of K_s \(relative\) must be a real number"),
])
def test_bad_uncertainties_are_refused(relative, message):
    with pytest.raises(InvalidParameterError, match=message):
        si.ParameterUncertainty(relative)


def test_uncertainty_table_in_the_parameter_file(tmp_path):
    path = tmp_path / "sea.toml"
    lines = [f"{k} = {v!r}" for k, v in P.to_dict().items()]
    path.write_text("\n".join(lines) + "\n\n[uncertainty]\nK_s = 0.2\nJ_A = 0.05\n")
    assert si.SEAParameters.from_toml(path) == P        # the table does not disturb the actuator
    assert si.ParameterUncertainty.from_toml(path).relative == {"J_A": 0.05, "K_s": 0.2}
    plain = tmp_path / "plain.toml"
    plain.write_text("\n".join(lines) + "\n")
    assert si.ParameterUncertainty.from_toml(plain) is None
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n\n[uncertainty]\nK_g = 0.1\n")
    with pytest.raises(InvalidParameterError, match=r"unknown uncertain parameter 'K_g'"):
        si.ParameterUncertainty.from_toml(bad)


def test_every_declared_request_option_reaches_its_field_and_shows_its_default(capsys, tmp_path):
    # The specification options of `design` are generated from ImpedanceSpec's fields: each
    # sets its field, and its help shows the field's default (written nowhere else).
    from sea_impedance.cli.main import build_parser
    from sea_impedance.cli.options import impedance_spec_from_args
    from sea_impedance.model.spec import request_defaults, request_options

    given = {"max_band_error_Nm": ["0.5"], "motion_band_hz": ["0.2", "3"], "max_velocity_rad_s": ["7"],
             "passivity_band_hz": ["0.2", "4"], "passivity_margin_deg": ["1.5"],
             "uncertainty": ["0.1"], "rate_hz": ["500"], "max_sensitivity": ["1.5"],
             "max_controller_gain": ["5000"], "max_order": ["6"], "verification_samples": ["3"],
             "amplitude_rad": ["0.5"], "frequency_hz": ["1.5"], "motion_components": ["7"],
             "motion_shape": ["chirp"], "motion_file": [str(tmp_path / "hand.csv")]}
    t = np.linspace(0.0, 10.0, 1001)
    np.savetxt(tmp_path / "hand.csv", np.column_stack([t, 0.3 * np.sin(2 * np.pi * 0.5 * t)]),
               delimiter=",", header="time,phi_L", comments="")
    options = request_options()
    assert {o.field for o in options} == set(given)
    parser = build_parser()
    for option in options:
        spec = impedance_spec_from_args(parser.parse_args(
            ["design", option.flag, *given[option.field]]))
        value = getattr(spec, option.field)
        if option.field == "uncertainty":
            assert value == si.ParameterUncertainty.uniform(0.1)
        elif option.nargs:
            assert value == tuple(float(v) for v in given[option.field])
        elif option.field == "motion_file":
            assert value == given[option.field][0]
        else:
            assert value == option.kind(given[option.field][0])
        # every other field keeps its default
        defaults = request_defaults()
        for other in options:
            if other.field != option.field:
                assert getattr(spec, other.field) == defaults[other.field], (option, other)
    with pytest.raises(SystemExit):
        parser.parse_args(["design", "--help"])
    page = " ".join(capsys.readouterr().out.split())
    defaults = request_defaults()
    for option in options:
        assert " ".join(option.help_text(defaults).split()) in page, option.flag
    assert "(default 1000)" in page and "above 20 Hz" in page


# -- defaults from the actuator (issue 24): the paper's scenario only on the paper's platform --

def test_the_defaults_come_from_the_actuator_and_are_the_papers_on_its_platform():
    from sea_impedance.model.spec import default_amplitude_rad, default_controller_gain

    paper = si.SEAParameters.paper()
    assert si.ImpedanceSpec.for_actuator(paper) == si.ImpedanceSpec()
    # issue 24's industrial SEA: 300 Nm/rad, 6 rad/s
    p = paper.replace(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0,
                      velocity_limit=6.0)
    spec = si.ImpedanceSpec.for_actuator(p, rate_hz=2000.0)
    # 2 rad x 6 / 44 (the paper's motion asks 25.1 of 44 rad/s; this one 3.4 of 6)
    assert spec.amplitude_rad == pytest.approx(2.0 * 6.0 / 44.0, rel=1e-15)
    assert 2 * np.pi * 2.0 * spec.amplitude_rad / p.velocity_limit == pytest.approx(
        2 * np.pi * 2.0 * 2.0 / 44.0)
    # 1e4 x 0.0484 / 300: the loop gain |C| K_s / omega at 20 Hz bounded where the paper's is
    assert spec.max_controller_gain == pytest.approx(1e4 * 0.0484 / 300.0, rel=1e-15)
    assert spec.rate_hz == 2000.0
    given = si.ImpedanceSpec.for_actuator(p, amplitude_rad=0.1, max_controller_gain=5.0)
    assert (given.amplitude_rad, given.max_controller_gain) == (0.1, 5.0)
    assert default_amplitude_rad(paper) == 2.0 and default_controller_gain(paper) == 1e4
    with pytest.raises(si.InvalidParameterError, match="params must be SEAParameters, got dict"):
        si.ImpedanceSpec.for_actuator({"K_s": 1.0})


def test_a_design_is_judged_on_a_motion_its_actuator_can_make():
    # A given controller on the industrial SEA: its metrics use the actuator's default motion
    # (2 rad x 6 / 44 = 0.273 rad at 2 Hz), not the paper's 2 rad (25 rad/s > its 6 rad/s).
    from sea_impedance.design.baselines import cascade_pi

    p = si.SEAParameters.paper().replace(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0,
                                         velocity_limit=6.0)
    target = si.ImpedanceTarget.stiffness(0.5, p)
    m = si.design_metrics(cascade_pi(p, target, kp=0.01, ki=0.1), params=p, target=target)
    assert m.amplitude_rad == pytest.approx(2.0 * 6.0 / 44.0) and m.scenario.startswith("0.2727")
    assert m.desired_torque_Nm == pytest.approx(150.0 * 2.0 * 6.0 / 44.0, rel=1e-6)


def test_a_broadband_motion_is_part_of_the_request():
    p = si.SEAParameters.paper().replace(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0,
                                         velocity_limit=6.0)
    spec = si.ImpedanceSpec.for_actuator(p)
    # off the paper's platform the default motion is broadband: a 1/f multisine over the
    # human hand's band whose amplitudes sum to the actuator's default amplitude
    assert spec.motion_band_hz == (0.1, 5.0) and spec.motion_components == 10
    f, a = spec.motion_lines()
    assert f.size == 10 and f[0] > 0.1 and f[-1] == pytest.approx(5.0)
    assert a.sum() == pytest.approx(spec.amplitude_rad) and np.allclose(a * f, (a * f)[0])
    motion = spec.motion()
    assert isinstance(motion, si.Multisine) and motion.spectrum == "1/f"
    # the paper's platform keeps the paper's tone
    paper = si.ImpedanceSpec.for_actuator(si.SEAParameters.paper())
    assert paper.motion_band_hz is None and isinstance(paper.motion(), si.Sinusoid)
    assert paper.motion_lines()[0].tolist() == [2.0]
    # it is a field like the others: saved and read back
    assert si.ImpedanceSpec.from_dict(spec.to_dict()) == spec


@pytest.mark.parametrize("fields, message", [
    ({"motion_band_hz": (0.1, 8.0)}, r"motion_band_hz reaches 8 Hz, above the tracking band "
                                     r"\(5 Hz\); raise tracking_band_hz or narrow"),
    ({"motion_band_hz": (3.0, 1.0)}, r"motion_band_hz must have lo < hi, got \(3, 1\) Hz"),
    ({"motion_band_hz": (0.1, 5.0), "motion_components": 0},
     r"motion_components must be an integer from 1 to 200 \(lines of the broadband motion\), "
     r"got 0"),
])
def test_a_bad_motion_is_refused_with_the_fix(fields, message):
    with pytest.raises(InvalidParameterError, match=message):
        si.ImpedanceSpec(**fields)
