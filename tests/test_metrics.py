"""Tests of sea_impedance.analysis.metrics.

Reference values and where they come from:

- the steady state of a time simulation (``sea_impedance.simulate``, exact
  matrix-exponential propagation at 1 kHz, 40 s as in ``reproduce``) for the
  paper's three stiffness cases, and the README table of what today's code
  reaches there (0.0196 / 0.0109 / 0.0050 Nm, 16.11 / 8.85 / 1.70 rad/s);
- a closed form: with the static controller ``omega_d = k e`` and a stiffness
  target (W_phi = 1), ``e = -(K_d + G2) phi_L / (1 + k G1)`` with the paper's
  G1, G2 (eq. 2-3), evaluated by python-control's transfer functions;
- an independent dense frequency grid (python-control's ``frequency_response``)
  for the worst band error and the passivity margin;
- the issue that reported 0.045 / 0.025 / 0.013 Nm as the worst 0-5 Hz error
  of the three paper cases.
"""

from __future__ import annotations

import dataclasses
import json
import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

import sea_impedance as si
from sea_impedance.analysis.frequency import passivity
from sea_impedance.analysis.metrics import MAX_FREQUENCY_HZ, DesignMetrics, design_metrics
from sea_impedance.errors import InvalidParameterError

P = si.PAPER_PLATFORM
STIFFNESS_CASES = ("stiffness-0.3", "stiffness-0.6", "stiffness-0.9")
REQUIRED_KEYS = ("tracking_error_Nm", "tracking_error_percent", "worst_band_error_Nm",
                 "peak_velocity_rad_s", "passivity_margin_deg")

#: README table, "What make reproduce gives": max error (Nm) and max omega_d (rad/s), ours.
README = {"stiffness-0.3": (0.0196, 16.11), "stiffness-0.6": (0.0109, 8.85),
          "stiffness-0.9": (0.0050, 1.70)}
#: Worst steady-state error over 0-5 Hz reported in an issue, Nm.
ISSUE_WORST_BAND = {"stiffness-0.3": 0.045, "stiffness-0.6": 0.025, "stiffness-0.9": 0.013}


def _static_controller(k_tau: float, k_e: float) -> control.StateSpace:
    """omega_d = k_tau tau_L + k_e e, in (rad/s)/Nm, with no states."""
    return control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[k_tau, k_e]])


def _dense_amplitude(loop: control.StateSpace, output: str, frequency_hz: np.ndarray,
                     amplitude_rad: float) -> np.ndarray:
    """amplitude |G(j 2 pi f)| of one phi_L channel by python-control's own evaluation."""
    i = list(loop.output_labels).index(output)
    j = list(loop.input_labels).index("phi_L")
    response = control.frequency_response(loop[i, j], 2 * np.pi * frequency_hz)
    return amplitude_rad * np.asarray(response.magnitude).ravel()


@pytest.fixture(scope="module")
def paper_metrics(paper_designs):
    """Maps the case name to (target, weights, result, DesignMetrics) at the defaults."""
    out = {}
    for name in STIFFNESS_CASES:
        _case, target, weights, result = paper_designs[name]
        out[name] = (target, weights, result,
                     design_metrics(result, params=P, target=target, weights=weights))
    return out


@pytest.fixture(scope="module")
def stiff_design():
    """K_d = 1.5 K_s: stiffer than the spring. Designed with gamma_u = 43.4 alone (the H-infinity
    norm is minimized: 0.0333 under an H2 bound of 43.4; with the 0.3 K_s pair 0.058 / 43.4 the
    design also succeeds)."""
    target = si.ImpedanceTarget.stiffness(1.5, P)
    return target, si.design_impedance_controller(P, target, gamma_u=43.4)


@pytest.fixture(scope="module")
def soft_design():
    """K_d = 0.2 K_s, designed with gamma_u = 43.4 alone."""
    target = si.ImpedanceTarget.stiffness(0.2, P)
    return target, si.design_impedance_controller(P, target, gamma_u=43.4)


# --------------------------------------------------------------------------- reference values


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_error_and_velocity_equal_the_simulated_steady_state(paper_metrics, name):
    target, weights, result, m = paper_metrics[name]
    sim = si.simulate(result, si.Sinusoid(), params=P, target=target, weights=weights,
                      duration=40.0).metrics()
    assert m.stable
    assert_allclose(m.tracking_error_Nm, sim.max_tracking_error, rtol=1e-2, atol=0.0)
    assert_allclose(m.peak_velocity_rad_s, sim.max_velocity_command, rtol=1e-2, atol=0.0)
    assert_allclose(m.desired_torque_Nm, sim.peak_desired_torque, rtol=1e-2, atol=0.0)
    # A sampled peak can only fall short of the true one: 1 kHz sampling of a 2 Hz
    # sinusoid misses at most 1 - cos(pi * 2e-3) = 2e-5 of the amplitude.
    assert sim.max_tracking_error <= m.tracking_error_Nm * (1 + 1e-9)
    assert m.tracking_error_Nm <= sim.max_tracking_error * (1 + 1e-4)


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_paper_cases_agree_with_the_readme_table(paper_metrics, name):
    _target, _weights, _result, m = paper_metrics[name]
    error, velocity = README[name]
    assert_allclose(m.tracking_error_Nm, error, rtol=0.0, atol=5e-5)      # README: 3-4 digits
    # The README gives 2 decimals (8.8505 rad/s at 0.6 K_s as 8.85), hence 1e-2.
    assert_allclose(m.peak_velocity_rad_s, velocity, rtol=0.0, atol=1e-2)
    assert_allclose(m.desired_torque_Nm, 2.0 * si.paper_case(name).K_d_fraction * P.K_s,
                    rtol=1e-12)
    assert_allclose(m.tracking_error_percent, 100 * m.tracking_error_Nm / m.desired_torque_Nm,
                    rtol=1e-12)
    assert m.velocity_limit_rad_s == P.velocity_limit == 44.0
    assert m.passive_ok and m.velocity_ok
    # The paper's own designs track the 2 Hz tone within 68 / 19 / 10 % at 0.3 / 0.6 / 0.9 K_s
    # (its Fig. 6: 0.0233 / 0.0130 / 0.0060 Nm): above the 10 % threshold the design says so.
    assert m.tracks == (m.tracking_error_percent < 10.0)
    assert m.warnings() == (() if m.tracks else (
        f"the design does not track: the tracking error {m.tracking_error_Nm:.4g} Nm is "
        f"{m.tracking_error_percent:.3g} % of the {m.desired_torque_Nm:.4g} Nm peak desired "
        "torque for the hand motion 2 rad at 2 Hz (the warning's threshold is 10 %).",))
    assert m.scenario == "2 rad at 2 Hz"
    assert m.passivity_band_hz == (0.0, 5.0)


def test_analytic_static_controller():
    """omega_d = k e on a stiffness target: e = -(K_d + G2) phi_L / (1 + k G1) (eq. 2-3)."""
    target = si.ImpedanceTarget.stiffness(0.6, P)
    k = 20.0                                   # (rad/s)/Nm
    m = design_metrics(_static_controller(0.0, k), params=P, target=target)
    s = 2j * np.pi * 2.0
    G1, G2 = complex(si.G1(P)(s)), complex(si.G2(P)(s))
    e = abs((-target.K_d - G2) / (1 + k * G1)) * 2.0
    assert m.stable
    assert_allclose(m.tracking_error_Nm, e, rtol=1e-9, atol=0.0)
    assert_allclose(m.peak_velocity_rad_s, k * e, rtol=1e-9, atol=0.0)
    assert_allclose(m.desired_torque_Nm, target.K_d * 2.0, rtol=1e-12, atol=0.0)


def test_zero_output_controller_is_not_stable():
    """omega_d = 0: tau_L = G2 phi_L, but the motor's PI loop keeps a neutral mode at s = 0
    (a constant velocity disturbance d makes the motor run away), so the loop is not
    asymptotically stable and no steady state is reported."""
    target = si.ImpedanceTarget.stiffness(0.6, P)
    m = design_metrics(_static_controller(0.0, 0.0), params=P, target=target)
    assert not m.stable
    assert abs(m.spectral_abscissa_rad_s) < 1e-9
    assert m.tracking_error_Nm == m.peak_velocity_rad_s == m.worst_band_error_Nm == math.inf
    assert m.passivity_margin_deg == -math.inf
    assert not (m.velocity_ok or m.passive_ok or m.tracks)
    # tau_d depends only on W_phi, so it is still known: K_d * amplitude.
    assert_allclose(m.desired_torque_Nm, target.K_d * 2.0, rtol=1e-12)
    (warning,) = m.warnings()
    assert_matches(r"^the physical closed loop is not stable \(spectral abscissa .* rad/s >= 0\): "
                   r"tracking error, velocity and passivity are undefined", warning)


def test_unstable_loop_reports_inf_and_does_not_raise():
    """Positive feedback of tau_L: the constant term of the characteristic polynomial turns
    negative, so a real pole lies in the right half plane."""
    target = si.ImpedanceTarget.stiffness(0.6, P)
    m = design_metrics(_static_controller(10.0, 0.0), params=P, target=target)
    assert not m.stable and m.spectral_abscissa_rad_s > 0.1
    assert math.isinf(m.tracking_error_Nm) and math.isinf(m.tracking_error_percent)
    assert math.isnan(m.worst_band_error_frequency_hz)
    assert len(m.warnings()) == 1
    assert_matches(r"not stable \(spectral abscissa 0\.\d+ rad/s >= 0\)", m.warnings()[0])
    d = m.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["tracking_error_Nm"] is None and d["stable"] is False
    assert "NOT stable" in m.summary()


# --------------------------------------------------------------------------- the band error


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_worst_band_error_bounds_a_dense_grid(paper_metrics, name):
    target, weights, result, m = paper_metrics[name]
    loop = si.closed_loop_physical(result, params=P, target=target, weights=weights)
    f = np.linspace(0.0, 5.0, 50001)
    dense = _dense_amplitude(loop, "e", f, 2.0)
    assert m.worst_band_error_Nm >= m.tracking_error_Nm
    assert m.worst_band_error_Nm >= dense.max() * (1 - 1e-12)
    assert m.worst_band_error_Nm <= dense.max() * (1 + 1e-6)     # and it is not inflated
    assert 0.0 <= m.worst_band_error_frequency_hz <= 5.0
    # What the issue reported (two digits); today's code: 0.04536 / 0.02516 / 0.01292 Nm at 5 Hz.
    assert_allclose(m.worst_band_error_Nm, ISSUE_WORST_BAND[name], rtol=0.02)
    assert_allclose(m.worst_band_error_frequency_hz, 5.0, rtol=1e-9)


@pytest.mark.parametrize("band_hz", [5.0, 20.0, 50.0, 100.0])
def test_worst_band_error_finds_an_interior_peak(paper_metrics, band_hz):
    """Beyond 5 Hz the 0.6 K_s error peaks near 20.56 Hz, between grid points."""
    target, weights, result, _m = paper_metrics["stiffness-0.6"]
    m = design_metrics(result, params=P, target=target, weights=weights, band_hz=band_hz)
    loop = si.closed_loop_physical(result, params=P, target=target, weights=weights)
    f = np.concatenate([np.linspace(0.0, band_hz, 100001), [band_hz]])
    dense = _dense_amplitude(loop, "e", f, 2.0)
    assert dense.max() * (1 - 1e-12) <= m.worst_band_error_Nm <= dense.max() * (1 + 1e-6)
    assert m.band_hz == band_hz
    if band_hz > 21.0:
        assert_allclose(m.worst_band_error_frequency_hz, f[np.argmax(dense)], rtol=1e-3)
        assert 20.0 < m.worst_band_error_frequency_hz < 21.0


def test_band_error_scales_with_the_amplitude(paper_metrics):
    target, weights, result, m = paper_metrics["stiffness-0.3"]
    half = design_metrics(result, params=P, target=target, weights=weights, amplitude_rad=1.0)
    assert_allclose(half.tracking_error_Nm, m.tracking_error_Nm / 2, rtol=1e-12)
    assert_allclose(half.worst_band_error_Nm, m.worst_band_error_Nm / 2, rtol=1e-9)
    assert_allclose(half.peak_velocity_rad_s, m.peak_velocity_rad_s / 2, rtol=1e-12)
    assert_allclose(half.tracking_error_percent, m.tracking_error_percent, rtol=1e-12)
    assert half.scenario == "1 rad at 2 Hz"


# --------------------------------------------------------------------------- passivity


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_passivity_margin_is_that_of_the_analysis_module(paper_metrics, name):
    target, weights, result, m = paper_metrics[name]
    loop = si.closed_loop_physical(result, params=P, target=target, weights=weights)
    report = passivity(loop)                       # default: relaxed band up to 5 Hz
    assert_allclose(m.passivity_margin_deg, report.band_worst_margin_deg, rtol=0.0, atol=1e-6)
    assert m.passivity_margin_deg >= 0.0 and m.passive_ok


def test_stiffer_than_the_spring_is_not_passive(stiff_design):
    """K_d = 1.5 K_s: an SEA cannot passively render a stiffness above its spring's.

    The issue reported about -56 deg at 4 Hz and ~72 rad/s; today's design
    (gamma_u = 43.4 alone) gives -11.4 deg at 5 Hz (-9.7 deg at 4 Hz) and 12.85 rad/s
    at 2 Hz, i.e. about |1 - K_d/K_s| * 2 rad * 2 pi 2 Hz = 12.6 rad/s, as a spring that
    is to feel 1.5 times stiffer needs the motor to move half the hand motion the other way.
    """
    target, result = stiff_design
    m = design_metrics(result, params=P, target=target)
    loop = si.closed_loop_physical(result, params=P, target=target)
    f = np.linspace(1e-3, 5.0, 20001)
    i = list(loop.output_labels).index("tau_L")
    Z = control.frequency_response(loop[i, 0], 2 * np.pi * f).complex.ravel() / (-2j * np.pi * f)
    dense_margin = np.degrees(np.arctan2(Z.real, np.abs(Z.imag)))
    assert m.stable and not m.passive_ok
    assert m.passivity_margin_deg <= dense_margin.min() + 1e-9
    assert_allclose(m.passivity_margin_deg, -11.44, atol=0.05)
    assert_allclose(m.passivity_worst_frequency_hz, 5.0, rtol=1e-6)
    assert_allclose(m.peak_velocity_rad_s, 12.85, atol=0.01)
    assert m.velocity_ok and m.tracks
    (warning,) = m.warnings()
    assert_matches(r"^not passive in 0-5 Hz: the passivity margin of the rendered impedance is "
                   r"-11\.4 deg at 5 Hz", warning)
    # Inside a band that stops at 4 Hz the worst point moves to its edge.
    at4 = design_metrics(result, params=P, target=target, passivity_band_hz=(0.0, 4.0))
    assert_allclose(at4.passivity_worst_frequency_hz, 4.0, rtol=1e-6)
    assert at4.passivity_margin_deg > m.passivity_margin_deg
    assert_matches(r"not passive in 0-4 Hz: .* is -9\.\d+ deg at 4 Hz", at4.warnings()[0])
    # A band away from 0 Hz.
    high = design_metrics(result, params=P, target=target, passivity_band_hz=(3.0, 5.0))
    assert_allclose(high.passivity_margin_deg, m.passivity_margin_deg, atol=1e-6)
    assert high.passivity_band_hz == (3.0, 5.0)


def test_stiffer_than_the_spring_exceeds_the_velocity_limit_at_10_hz(stiff_design):
    target, result = stiff_design
    m = design_metrics(result, params=P, target=target, frequency_hz=10.0)
    assert m.peak_velocity_rad_s > m.velocity_limit_rad_s and not m.velocity_ok
    velocity, passive, *tracks = m.warnings()
    assert len(tracks) == 1 and tracks[0].startswith("the design does not track")
    assert_matches(r"^the velocity command peaks at 49\.\d+ rad/s, above the motor velocity limit "
                   r"of 44 rad/s, for the hand motion 2 rad at 10 Hz", velocity)
    assert passive.startswith("not passive in 0-5 Hz")
    assert "warning: the velocity command peaks" in m.summary()


def test_soft_target_does_not_track(soft_design):
    """K_d = 0.2 K_s with gamma_u = 43.4: the error (0.0227 Nm) exceeds the desired torque."""
    target, result = soft_design
    m = design_metrics(result, params=P, target=target)
    assert m.stable and m.passive_ok and m.velocity_ok and not m.tracks
    assert_allclose(m.desired_torque_Nm, 0.2 * P.K_s * 2.0, rtol=1e-12)
    assert 110.0 < m.tracking_error_percent < 125.0
    (warning,) = m.warnings()
    assert_matches(r"^the design does not track: the tracking error 0\.02\d+ Nm is 11\d % of the "
                   r"0\.01936 Nm peak desired torque for the hand motion 2 rad at 2 Hz \(the "
                   r"warning's threshold is 10 %\)\.$", warning)
    # the threshold is the user's: at 150 % this design tracks, at 0.1 % the paper's do not
    assert dataclasses.replace(m, track_warning_percent=150.0).tracks


def test_transparent_target_has_no_percentage():
    """K_d = B_d = M_d = 0: tau_d = 0, so the error is reported in Nm only."""
    target = si.ImpedanceTarget(K_d=0.0)
    m = design_metrics(_static_controller(0.0, 20.0), params=P, target=target)
    assert m.stable and m.desired_torque_Nm == 0.0 and m.tracking_error_Nm > 0.0
    assert math.isnan(m.tracking_error_percent) and m.tracks
    assert m.to_dict()["tracking_error_percent"] is None
    assert_matches(r"tracking error +[0-9.]+ Nm peak \(- of the 0 Nm desired torque\)", m.summary())


# --------------------------------------------------------------------------- the value type


def test_to_dict_is_json_and_has_the_required_keys(paper_metrics):
    _t, _w, _r, m = paper_metrics["stiffness-0.6"]
    d = m.to_dict()
    text = json.dumps(d, allow_nan=False)
    assert set(REQUIRED_KEYS) <= set(d)
    back = json.loads(text)
    assert back == d
    for f in dataclasses.fields(DesignMetrics):
        assert f.name in d
    assert d["passivity_band_hz"] == [0.0, 5.0]
    assert d["tracking_error_Nm"] == m.tracking_error_Nm
    # 18.8 % of the desired torque (the paper's Fig. 6: 0.0130 Nm): above the 10 % threshold
    assert d["velocity_ok"] is True and d["track_warning_percent"] == 10.0
    assert [w[:26] for w in d["warnings"]] == ["the design does not track:"]
    assert d["robust"] is None          # no robust check was made for a gamma design
    for key, value in d.items():
        if key != "robust":
            assert isinstance(value, float | bool | list | str), (key, value)


def test_frozen_and_controller_forms_agree(paper_metrics):
    target, weights, result, m = paper_metrics["stiffness-0.9"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.tracking_error_Nm = 0.0                          # type: ignore[misc]
    again = design_metrics(result.controller, params=P, target=target, weights=weights)
    assert again == m


def test_summary_has_units(paper_metrics):
    _t, _w, _r, m = paper_metrics["stiffness-0.3"]
    text = m.summary()
    for pattern in (r"tracking error +0\.01961 Nm peak \(67\.\d % of the 0\.02904 Nm",
                    r"worst over 0-5 Hz +0\.04524 Nm at 5 Hz",
                    r"velocity command +16\.11 rad/s peak \(limit 44 rad/s\)",
                    r"passivity margin +[0-9.e-]+ deg over 0-5 Hz"):
        assert_matches(pattern, text)
    assert text.count("warning:") == 1 and "warning: the design does not track" in text


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"amplitude_rad": -1.0},
     r"amplitude_rad \(hand-motion amplitude, rad\) must be positive, got -1\.0; give the "
     r"amplitude in rad, e\.g\. 2 rad as in the paper\.$"),
    ({"amplitude_rad": 0.0}, r"amplitude_rad .* must be positive, got 0\.0"),
    ({"amplitude_rad": math.nan}, r"amplitude_rad .* must be finite, got nan"),
    ({"amplitude_rad": "2"}, r"amplitude_rad .* must be a real number, got the string '2'"),
    ({"frequency_hz": 0.0},
     r"frequency_hz \(hand-motion frequency, Hz\) must be positive, got 0\.0; give a frequency "
     r"in Hz, e\.g\. 2 Hz as in the paper\.$"),
    ({"frequency_hz": math.inf}, r"frequency_hz .* must be finite, got inf"),
    ({"frequency_hz": 628.0},
     r"frequency_hz \(hand-motion frequency, Hz\) = 628 Hz is above 100 Hz, far beyond hand "
     r"motion .* give the frequency in Hz, not rad/s"),
    ({"band_hz": -5.0}, r"band_hz \(upper end of the tracking band, Hz\) must be positive, got -5\.0"),
    ({"band_hz": 1e4}, r"band_hz .* = 10000 Hz is above 100 Hz"),
    ({"passivity_band_hz": 5.0}, r"passivity_band_hz must be a pair \(lo, hi\) in Hz, got 5\.0"),
    ({"passivity_band_hz": (5.0, 1.0)},
     r"passivity_band_hz must have lo < hi, got \(5, 1\) Hz"),
    ({"passivity_band_hz": (-1.0, 5.0)},
     r"passivity_band_hz\[0\] \(lower band edge, Hz\) must be zero or positive, got -1\.0; "
     r"a band starts at 0 Hz or above\.$"),
    ({"passivity_band_hz": (0.0, 500.0)},
     r"passivity_band_hz\[1\] \(upper band edge, Hz\) = 500 Hz is above 100 Hz"),
])
def test_invalid_options_are_refused(paper_metrics, kwargs, message):
    target, weights, result, _m = paper_metrics["stiffness-0.6"]
    with pytest.raises(InvalidParameterError, match=message):
        design_metrics(result, params=P, target=target, weights=weights, **kwargs)


def test_invalid_controller_and_unknown_option(paper_metrics):
    target, weights, result, _m = paper_metrics["stiffness-0.6"]
    with pytest.raises(InvalidParameterError, match=r"controller must be a control\.StateSpace"):
        design_metrics("K", params=P, target=target, weights=weights)
    with pytest.raises(InvalidParameterError, match=r"params must be SEAParameters"):
        design_metrics(result, params="paper", target=target)  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match=r"needs params= and target="):
        design_metrics(result.controller)
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'amplitude'"):
        design_metrics(result, params=P, target=target, weights=weights, amplitude=2.0)   # type: ignore[call-arg]
    assert MAX_FREQUENCY_HZ == 100.0


def test_docstring_examples():
    """The example in design_metrics' docstring runs and gives what it says."""
    import doctest

    import sea_impedance.analysis.metrics as module

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def assert_matches(pattern: str, text: str) -> None:
    """``re.search`` with a readable failure, the counterpart of ``pytest.raises(match=)``."""
    import re

    assert re.search(pattern, text), f"{pattern!r} not found in {text!r}"
