"""Tests of sea_impedance.analysis.

Reference values: hand-computed impedances with known phase (a spring and damper;
a spring plus an all-pass damper whose real part changes sign exactly at its corner;
a band-pass dip with analytic edges), python-control's own frequency-response
evaluation, the package's G2 (paper eq. 3) and, for the sensitivity, the bound
implied by the verified H-infinity norm.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

import sea_impedance as si
from sea_impedance.analysis.frequency import (
    DEFAULT_PASSIVITY_TOLERANCE_DEG,
    closed_loop_poles,
    desired_impedance,
    frequency_response,
    impedance_response,
    passivity,
    rendered_impedance,
    sensitivity_response,
)
from sea_impedance.analysis.simulation import simulate
from sea_impedance.errors import DimensionError, InvalidParameterError
from sea_impedance.loop import closed_loop_physical
from sea_impedance.model.motion import Sinusoid

P = si.PAPER_PLATFORM
STIFFNESS_CASES = ("stiffness-0.3", "stiffness-0.6", "stiffness-0.9")
K, B = 0.05, 0.01          # Nm/rad, Nm s/rad for the hand-computed impedances


@pytest.fixture(scope="module")
def designs(paper_designs):
    """The paper's stiffness cases at the paper's bounds, with their physical loops."""
    return {name: (case, target, weights, result,
                   closed_loop_physical(result, params=P, target=target, weights=weights))
            for name, (case, target, weights, result) in paper_designs.items()}


# --------------------------------------------------------------------------- passivity


def test_spring_and_damper_is_passive_with_the_analytic_margin():
    """Z = K/s + B: phase -atan(K/(B w)), so the margin is atan(B w / K), least at f_lo."""
    for Z in (lambda s: K / s + B, control.tf([B, K], [1.0, 0.0])):
        rep = passivity(Z, stable=True) if callable(Z) and not isinstance(Z, control.LTI) \
            else passivity(Z)
        assert rep.passive and rep.relaxed_passive and rep.stable
        f_lo = rep.frequency_range_hz[0]
        assert rep.worst_frequency_hz == pytest.approx(f_lo)
        assert_allclose(rep.worst_margin_deg, math.degrees(math.atan(B * 2 * math.pi * f_lo / K)),
                        rtol=1e-9)
        assert rep.failing_bands_hz == ()


def test_pure_spring_sits_on_the_boundary():
    """Z = K/s has phase exactly -90 degrees: margin 0, passive within the tolerance."""
    rep = passivity(control.tf([K], [1.0, 0.0]))
    assert rep.passive and abs(rep.worst_margin_deg) <= 1e-9
    assert rep.tolerance_deg == DEFAULT_PASSIVITY_TOLERANCE_DEG
    # A phase excess of 1e-3 degrees is a failure with the default tolerance, not with 0.01.
    tilt = np.exp(-1j * math.radians(1e-3))
    assert not passivity(lambda s: tilt * K / s, stable=True).passive
    assert passivity(lambda s: tilt * K / s, stable=True, tolerance_deg=0.01).passive


def test_allpass_damper_fails_exactly_above_its_corner():
    """Z = K/s + B (wc - s)/(wc + s): Re Z = B (1 - x^2)/(1 + x^2), x = w/wc.

    Relaxed passive on [0, 5] Hz with fc = 20 Hz, not passive: fails on (20 Hz, grid end].
    """
    fc = 20.0
    wc = 2 * math.pi * fc
    rep = passivity(lambda s: K / s + B * (wc - s) / (wc + s), stable=True, tolerance_deg=0.0)
    assert rep.relaxed_passive and not rep.passive
    assert len(rep.failing_bands_hz) == 1
    lo, hi = rep.failing_bands_hz[0]
    assert_allclose(lo, fc, rtol=1e-10)
    assert hi == pytest.approx(rep.frequency_range_hz[1])
    # With the default tolerance the edge moves to where the margin reaches -1e-6 deg:
    # d(margin)/df = -deg(B / (fc |Im Z|)) at fc, about -2.75 deg/Hz, i.e. 3.6e-7 Hz later.
    lo_tol = passivity(lambda s: K / s + B * (wc - s) / (wc + s), stable=True).failing_bands_hz[0][0]
    slope = math.degrees(B / (fc * (K / wc + B)))
    assert_allclose(lo_tol - fc, DEFAULT_PASSIVITY_TOLERANCE_DEG / slope, rtol=1e-3)
    f = rep.frequency_range_hz[1]
    x = f / fc
    re, im = B * (1 - x * x) / (1 + x * x), -K / (2 * math.pi * f) - 2 * B * x / (1 + x * x)
    assert_allclose(rep.worst_margin_deg, math.degrees(math.atan2(re, abs(im))), rtol=1e-9)
    assert not passivity(lambda s: K / s + B * (wc - s) / (wc + s), stable=True,
                         f_max_hz=25.0).relaxed_passive


def test_bandpass_dip_edges_are_found():
    """Z = K/s + B - C 2 z wn s / (s^2 + 2 z wn s + wn^2): Re Z < 0 on an analytic band.

    Re Z = B - C BP(w) with BP = 1 / (1 + ((wn^2 - w^2) / (2 z wn w))^2); with r = B/C
    and q = sqrt(1/r - 1) it fails for |wn^2 - w^2| < 2 z wn q w, i.e. between
    w = sqrt((z wn q)^2 + wn^2) -+ z wn q.
    """
    fn, zeta, C = 30.0, 0.3, 0.02
    wn = 2 * math.pi * fn
    Z = (control.tf([K], [1.0, 0.0]) + B
         - control.tf([C * 2 * zeta * wn, 0.0], [1.0, 2 * zeta * wn, wn * wn]))
    q = math.sqrt(C / B - 1)
    root = math.sqrt((zeta * wn * q) ** 2 + wn * wn)
    edges = ((root - zeta * wn * q) / (2 * math.pi), (root + zeta * wn * q) / (2 * math.pi))
    rep = passivity(Z, tolerance_deg=0.0)
    assert rep.stable and rep.relaxed_passive and not rep.passive
    assert len(rep.failing_bands_hz) == 1
    assert_allclose(rep.failing_bands_hz[0], edges, rtol=1e-9)
    # Above wn the dip's imaginary part cancels -K/w: there Z is real and negative, the
    # phase is 180 deg and the margin exactly -90 deg (a cusp). The refinement finds it
    # at least as well as a very dense local sweep.
    f = np.linspace(edges[0], edges[1], 200001)
    s = 2j * np.pi * f
    Zs = K / s + B - C * 2 * zeta * wn * s / (s**2 + 2 * zeta * wn * s + wn**2)
    dense = np.degrees(np.arctan2(Zs.real, np.abs(Zs.imag))).min()
    assert rep.worst_margin_deg <= dense + 1e-9
    assert rep.worst_margin_deg == pytest.approx(-90.0, abs=1e-4)
    assert fn < rep.worst_frequency_hz < edges[1]
    assert not passivity(Z, f_max_hz=25.0).relaxed_passive


def test_instability_defeats_passivity():
    rep = passivity(lambda s: K / s + B, stable=False)
    assert not rep.passive and not rep.relaxed_passive and rep.worst_margin_deg > 0
    rhp = passivity(control.tf([1.0, 1.0], [1.0, -1.0]))     # pole at s = +1
    assert not rhp.stable and not rhp.passive


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_paper_designs_are_relaxed_passive(designs, name):
    """The paper (Section 4.2): for K_d <= K_s relaxed passivity holds on [0, 5] Hz."""
    _, _, _, _, cl = designs[name]
    rep = passivity(cl)
    print(f"\n{name}:\n{rep.summary()}")
    assert rep.stable and rep.relaxed_passive
    assert rep.band_worst_margin_deg >= 0.0
    for lo, hi in rep.failing_bands_hz:                 # failures only above the band...
        assert lo > rep.f_max_hz
        mid = math.sqrt(lo * hi)                         # ...and real where reported
        Z = rendered_impedance(cl, np.array([2 * math.pi * mid]))[0]
        assert Z.real < 0


def test_stiffest_paper_design_is_passive_everywhere_softer_ones_not(designs):
    """Measured: 0.9 K_s keeps |phase| <= 90 deg on the whole grid; 0.3 K_s dips near 30 Hz."""
    assert passivity(designs["stiffness-0.9"][4]).passive
    soft = passivity(designs["stiffness-0.3"][4])
    assert not soft.passive
    assert 10.0 < soft.failing_bands_hz[0][0] < 50.0
    assert soft.worst_margin_deg < -1.0


def test_passivity_validation(designs):
    cl = designs["stiffness-0.9"][4]
    with pytest.raises(InvalidParameterError, match="pass stable=True or False"):
        passivity(lambda s: K / s)
    with pytest.raises(InvalidParameterError, match="do not pass it with a loop"):
        passivity(cl, stable=True)
    with pytest.raises(InvalidParameterError, match=r"f_max_hz = 1e\+06 Hz must lie inside"):
        passivity(cl, f_max_hz=1e6)
    with pytest.raises(InvalidParameterError, match="tolerance_deg"):
        passivity(cl, tolerance_deg=-1.0)
    with pytest.raises(InvalidParameterError, match="0 < f_lo < f_hi"):
        passivity(cl, frequency_range_hz=(10.0, 1.0))
    with pytest.raises(InvalidParameterError, match="points_per_decade"):
        passivity(cl, points_per_decade=3)
    with pytest.raises(DimensionError, match="must be SISO"):
        passivity(control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)),
                             np.zeros((1, 2))))
    with pytest.raises(InvalidParameterError, match="got str"):
        passivity("K/s")


# --------------------------------------------------------------------------- impedance


def test_rendered_impedance_against_python_control(designs):
    """Z = tau_L / (-jw phi_L) from the batched solve vs python-control's evaluation."""
    cl = designs["stiffness-0.6"][4]
    w = np.array([0.3, 3.0, 12.566, 100.0, 3000.0])
    ref = np.array([cl(1j * x)[0, 0] for x in w]) / (-1j * w)
    assert_allclose(rendered_impedance(cl, w), ref, rtol=1e-10)
    assert_allclose(frequency_response(cl, w, output="omega_d", input="d"),
                    [cl(1j * x)[3, 1] for x in w], rtol=1e-10)


def test_desired_impedance_and_weight_influence():
    """Z_d = M_d jw + B_d + K_d/(jw) (eq. 7) and Z_2 / Z_1 = W_phi (Fig. 7b)."""
    target = si.paper_case("general").target(P)
    w = np.array([1.0, 31.4, 500.0])
    s = 1j * w
    Z1 = desired_impedance(target, w)
    assert_allclose(Z1, target.M_d * s + target.B_d + target.K_d / s, rtol=1e-14)
    Z2 = desired_impedance(target, w, W_phi=si.lowpass(500.0, 2))
    assert_allclose(Z2 / Z1, (500 / (s + 500)) ** 2, rtol=1e-12)
    # "little deviation at the specified low frequency range": within 1 % and 8 deg to 5 Hz
    wb = 2 * np.pi * np.linspace(0.01, 5.0, 50)
    ratio = desired_impedance(target, wb, W_phi=si.lowpass(500.0, 2)) / desired_impedance(
        target, wb)
    assert np.all(np.abs(np.abs(ratio) - 1) < 0.01)
    assert np.all(np.abs(np.degrees(np.angle(ratio))) < 8.0)


def test_impedance_error_equals_simulated_tracking_error(designs):
    """For a stiffness target e = (-jw phi_L)(Z_d - Z), so |Z - Z_d|/|Z_d| at 2 Hz is the
    steady-state ratio of the error and desired-torque amplitudes in simulation."""
    _, target, weights, result, cl = designs["stiffness-0.9"]
    resp = impedance_response(cl, target, frequency_hz=np.array([2.0]))
    sim = simulate(result, Sinusoid(), params=P, target=target, weights=weights, duration=14.0, settle=10.0)
    m = sim.metrics()
    assert_allclose(resp.relative_error[0], m.max_tracking_error / m.peak_desired_torque,
                    rtol=1e-4)
    assert resp.omega[0] == pytest.approx(4 * math.pi)


def test_impedance_response_validation(designs):
    cl = designs["stiffness-0.9"][4]
    with pytest.raises(DimensionError, match=r"no channel 'phi_L' -> 'torque'"):
        frequency_response(cl, [1.0], output="torque", input="phi_L")
    with pytest.raises(InvalidParameterError, match="omega > 0"):
        rendered_impedance(cl, np.array([0.0, 1.0]))
    with pytest.raises(InvalidParameterError, match="positive frequencies"):
        impedance_response(cl, designs["stiffness-0.9"][1], frequency_hz=[-1.0])


# --------------------------------------------------------------------------- poles, S


def test_closed_loop_poles_sorted_and_stable(designs):
    cl = designs["stiffness-0.3"][4]
    poles = closed_loop_poles(cl)
    assert_allclose(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(cl.A)))
    assert np.all(np.diff(poles.real) <= 0)
    assert np.all(poles.real < 0)


@pytest.mark.parametrize("name", STIFFNESS_CASES)
def test_sensitivity_definition_and_design_bound(designs, name):
    """S = e/e_open with e_open = -(K_d + G2) phi_L (eq. 3), and |S| <= gamma_e/|W_e e_open|.

    The bound follows from the verified ||W_e T_{phi_L -> e}||_inf <= hinf_norm; it is
    independent of how S is computed.
    """
    case, target, weights, result, _ = designs[name]
    f = np.logspace(-2, 3, 400)
    sr = sensitivity_response(result, params=P, target=target, weights=weights, frequency_hz=f)
    s = 2j * np.pi * f
    G2 = si.G2(P)
    assert_allclose(sr.e_open, -(target.K_d + np.array([G2(x) for x in s])), rtol=1e-10)
    assert np.all(np.abs(sr.S) <= sr.design_bound(result.hinf_norm) * (1 + 1e-6))
    assert_allclose(np.abs(sr.S[-1]), 1.0, atol=1e-2)         # no control authority at 1 kHz
    assert np.all(np.abs(sr.S[f < 0.1]) < 0.05)                # the error is removed at DC
    assert_allclose(sr.inverse_weight, 1 / np.abs(sr.W_e))
