"""Tests of sea_impedance.design.baselines.

Reference values and where they come from:

- closed forms derived by hand from the paper's G1, G2 (eq. 2-3, evaluated
  with python-control's transfer functions): the cascade's
  ``tau_L = [G1 (C + F) tau_d + G2 phi_L] / (1 + G1 C)`` and the DOB's
  ``tau_L (1 + G1n C) = G1n C tau_d + (1 - Q) G2 phi_L`` on the nominal plant,
  each compared with the physical loop of ``closed_loop_physical``;
- the real part of the rendered impedance of the PI cascade,
  ``K_s w^2 (c0 + c2 w^2) / |Q|^2`` (derived in ``baselines``), against the
  loop's own frequency response; the passivity rule it implies checked by the
  project's passivity test (``analysis.passivity``, ``design_metrics``):
  passive inside, not passive just outside;
- error messages pinned with ``match=``.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

import sea_impedance as si
from sea_impedance.analysis.frequency import frequency_response, passivity
from sea_impedance.design.baselines import (
    PassivityRuleGains,
    cascade_passivity_rule,
    cascade_pi,
    dob_torque,
    passivity_rule_coefficients,
    passivity_rule_gains,
    passivity_rule_ki_limit,
)
from sea_impedance.errors import InvalidParameterError

P = si.PAPER_PLATFORM
FRACTIONS = (0.3, 0.6, 0.9)
F_HZ = np.array([0.05, 0.5, 2.0, 5.0, 30.0])


def _at(sys, f_hz):
    return np.array([complex(sys(2j * np.pi * f)) for f in np.atleast_1d(f_hz)])


def _loop(K, params=P, target=None, weights=None):
    return si.closed_loop_physical(K, params=params, target=target, weights=weights)


def _tau_L(loop, f_hz):
    return frequency_response(loop, 2 * np.pi * np.asarray(f_hz), output="tau_L", input="phi_L")


# --------------------------------------------------------------------------- ports


@pytest.mark.parametrize("build", [
    lambda t: cascade_pi(P, t, kp=500.0, ki=5000.0),
    lambda t: cascade_passivity_rule(P, t),
    lambda t: dob_torque(P, t, q_bandwidth_hz=10.0, kp=700.0),
], ids=["cascade_pi", "cascade_passivity_rule", "dob_torque"])
def test_ports_and_make_design(build):
    target = si.ImpedanceTarget.stiffness(0.6, P)
    K = build(target)
    assert K.input_labels == ["tau_L", "e"] and K.output_labels == ["omega_d"]
    assert K.isctime()
    design = si.make_design(P, target, si.Weights.paper(P, target), K)
    assert design.stable and design.metrics.stable


# --------------------------------------------------------------------------- (a) cascade


@pytest.mark.parametrize("feedforward", ["none", "kinematic", "deflection"])
@pytest.mark.parametrize("fraction", FRACTIONS)
def test_cascade_matches_hand_derived_loop(fraction, feedforward):
    """tau_L = [G1 (C + F) tau_d + G2 phi_L] / (1 + G1 C), tau_d = -K_d phi_L (W_phi = 1)."""
    target = si.ImpedanceTarget.stiffness(fraction, P)
    kp, ki, fc = 500.0, 5000.0, 20.0
    K = cascade_pi(P, target, kp=kp, ki=ki, feedforward=feedforward, feedforward_cutoff_hz=fc)
    s = control.tf("s")
    C = kp + ki / s
    lowpass = 1 / (s / (2 * np.pi * fc) + 1)
    F = {"none": 0 * s, "deflection": s * lowpass / P.K_s,
         "kinematic": s * (1 / P.K_s - 1 / target.K_d) * lowpass}[feedforward]
    G1, G2 = si.G1(P), si.G2(P)
    num = _at(G1 * (C + F), F_HZ) * (-target.K_d) + _at(G2, F_HZ)
    expected = num / (1 + _at(G1 * C, F_HZ))
    loop = _loop(K, target=target)
    assert_allclose(_tau_L(loop, F_HZ), expected, rtol=1e-8, atol=0)
    e = frequency_response(loop, 2 * np.pi * F_HZ, output="e", input="phi_L")
    assert_allclose(e, -target.K_d - expected, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("feedforward", ["none", "kinematic"])
def test_cascade_torque_transfer_function(feedforward):
    """With phi_L = 0 the torque loop is tau_L / tau_d = G1 (C + F) / (1 + G1 C).

    The physical loop is driven by phi_L only; two stiffness targets share
    G2 phi_L, so their difference isolates the tau_d -> tau_L path:
    ``tau_L,a - tau_L,b = -(K_d,a - K_d,b) T phi_L`` with no feedforward.
    For the kinematic feedforward F depends on K_d, so it is checked per target
    against its own T.
    """
    kp, ki = 300.0, 3000.0
    s = control.tf("s")
    C = kp + ki / s
    G1, G2 = si.G1(P), si.G2(P)
    ta, tb = si.ImpedanceTarget.stiffness(0.3, P), si.ImpedanceTarget.stiffness(0.9, P)
    if feedforward == "none":
        la = _tau_L(_loop(cascade_pi(P, ta, kp=kp, ki=ki, feedforward=False), target=ta), F_HZ)
        lb = _tau_L(_loop(cascade_pi(P, tb, kp=kp, ki=ki, feedforward=False), target=tb), F_HZ)
        T = _at(G1 * C / (1 + G1 * C), F_HZ)
        assert_allclose((la - lb) / (-(ta.K_d - tb.K_d)), T, rtol=1e-8)
    else:
        for t in (ta, tb):
            lowpass = 1 / (s / (2 * np.pi * 20.0) + 1)
            F = s * (1 / P.K_s - 1 / t.K_d) * lowpass
            T = _at(G1 * (C + F) / (1 + G1 * C), F_HZ)
            loop = _tau_L(_loop(cascade_pi(P, t, kp=kp, ki=ki), target=t), F_HZ)
            disturbance = _at(G2 / (1 + G1 * C), F_HZ)
            assert_allclose((loop - disturbance) / (-t.K_d), T, rtol=1e-8)


def test_kinematic_feedforward_on_a_damping_target():
    """F = s (1/K_s - 1/P_d) L with tau_d = -P_d W_phi phi_L (W_phi of the paper's weights)."""
    target = si.ImpedanceTarget(K_d=0.6 * P.K_s, B_d=0.5 * P.b_f)
    weights = si.Weights.paper(P, target)
    kp, ki = 500.0, 5000.0
    K = cascade_pi(P, target, kp=kp, ki=ki)
    s = control.tf("s")
    C = kp + ki / s
    Pd = target.B_d * s + target.K_d
    F = s * (1 / P.K_s - 1 / Pd) / (s / (2 * np.pi * 20.0) + 1)
    W_phi = control.ss2tf(weights.W_phi)
    tau_d = -_at(Pd * W_phi, F_HZ)
    G1, G2 = si.G1(P), si.G2(P)
    expected = (_at(G1 * (C + F), F_HZ) * tau_d + _at(G2, F_HZ)) / (1 + _at(G1 * C, F_HZ))
    assert_allclose(_tau_L(_loop(K, target=target, weights=weights), F_HZ), expected, rtol=1e-7)


def test_kinematic_feedforward_removes_the_low_frequency_error():
    """The ideal motor motion phi_A = phi_L + tau_d / K_s: with it fed forward the 0.05 Hz
    error is an order of magnitude below the feedback-only one (P torque control, ki = 0)."""
    target = si.ImpedanceTarget.stiffness(0.6, P)
    errors = {}
    for ff in ("none", "kinematic"):
        loop = _loop(cascade_pi(P, target, kp=500.0, ki=0.0, feedforward=ff), target=target)
        errors[ff] = abs(frequency_response(loop, [2 * np.pi * 0.05], output="e",
                                            input="phi_L")[0])
    assert errors["kinematic"] < 0.1 * errors["none"]


# --------------------------------------------------------------------------- (b) passivity rule


@pytest.mark.parametrize("fraction", (0.0, 0.3, 0.9))
def test_real_part_of_rendered_impedance_matches_the_derivation(fraction):
    """Re Z(jw) = K_s w^2 (c0 + c2 w^2) / |Q(jw)|^2 for the PI cascade (no feedforward)."""
    target = si.ImpedanceTarget.stiffness(fraction, P)
    kp, ki = 400.0, 9000.0
    loop = _loop(cascade_pi(P, target, kp=kp, ki=ki, feedforward=False), target=target)
    w = 2 * np.pi * np.logspace(-2, 2, 9)
    Z = _tau_L(loop, w / (2 * np.pi)) / (-1j * w)
    c0, c2 = passivity_rule_coefficients(P, target, kp, ki)
    J, b, Ks, Kpv, Kiv = P.J_A, P.b_f, P.K_s, P.K_pv, P.K_iv
    Q = np.polyval([J, b + Kpv, Kiv + Ks + Ks * Kpv * kp, Ks * (Kiv * kp + Kpv * ki),
                    Ks * Kiv * ki], 1j * w)
    assert_allclose(Z.real, Ks * w ** 2 * (c0 + c2 * w ** 2) / np.abs(Q) ** 2,
                    rtol=1e-7, atol=1e-12 * np.abs(Z).max())


@pytest.mark.parametrize("kp", [50.0, 200.0, 2000.0])
def test_rule_for_the_torque_loop_alone(kp):
    """K_d = 0 (zero desired impedance): ki <= kp K_iv / b_f (low frequencies) and
    ki <= [(b_f + K_pv)(1 + K_pv kp) - J_A K_iv kp] / (J_A K_pv) (high frequencies)."""
    J, b, Kpv, Kiv = P.J_A, P.b_f, P.K_pv, P.K_iv
    expected = min(kp * Kiv / b, ((b + Kpv) * (1 + Kpv * kp) - J * Kiv * kp) / (J * Kpv))
    limit = passivity_rule_ki_limit(P, si.ImpedanceTarget(K_d=0.0), kp)
    assert_allclose(limit, expected, rtol=1e-12)


@pytest.mark.parametrize("kp", [100.0, 500.0, 3000.0])
@pytest.mark.parametrize("fraction", FRACTIONS)
def test_passivity_rule_reproduced(fraction, kp):
    """Inside the rule: passive at every frequency; 5 % outside it: not passive, and exactly
    where c0 + c2 w^2 < 0 (above sqrt(-c0/c2) when c2 < 0, below it when c0 < 0)."""
    target = si.ImpedanceTarget.stiffness(fraction, P)
    weights = si.Weights.paper(P, target)
    limit = passivity_rule_ki_limit(P, target, kp)
    inside = cascade_pi(P, target, kp=kp, ki=0.95 * limit, feedforward=False)
    outside = cascade_pi(P, target, kp=kp, ki=1.05 * limit, feedforward=False)
    report_in = passivity(_loop(inside, target=target))
    assert report_in.stable and report_in.passive, report_in.summary()
    margin = si.make_design(P, target, weights, inside).metrics.passivity_margin_deg
    assert margin >= -1e-6
    report_out = passivity(_loop(outside, target=target), tolerance_deg=0.0)
    assert report_out.stable and not report_out.passive, report_out.summary()
    c0, c2 = passivity_rule_coefficients(P, target, kp, 1.05 * limit)
    assert (c0 < 0) != (c2 < 0)
    edge_hz = math.sqrt(-c0 / c2) / (2 * math.pi)
    (lo, hi), = report_out.failing_bands_hz
    if c2 < 0:
        assert_allclose(lo, edge_hz, rtol=1e-6)
    else:
        assert_allclose(hi, edge_hz, rtol=1e-6)


@pytest.mark.parametrize("fraction", FRACTIONS)
def test_passivity_rule_gains_are_passive_and_stable(fraction):
    target = si.ImpedanceTarget.stiffness(fraction, P)
    gains = passivity_rule_gains(P, target)
    assert isinstance(gains, PassivityRuleGains)
    assert_allclose(gains.ki, 0.5 * gains.ki_limit, rtol=1e-12)
    assert_allclose(gains.kp * P.K_s / (2 * math.pi), gains.torque_bandwidth_hz, rtol=1e-12)
    K = cascade_passivity_rule(P, target)
    report = passivity(_loop(K, target=target))
    assert report.stable and report.passive, report.summary()


# --------------------------------------------------------------------------- (c) DOB


def _dob_parts(fq, kp, ki=0.0, nominal=P):
    s = control.tf("s")
    wq = 2 * np.pi * fq
    Q = wq ** 2 / (s + wq) ** 2
    C = kp + ki / s if ki else kp + 0 * s
    return Q, C, si.G1(nominal), si.G2(nominal)


@pytest.mark.parametrize("ki", [0.0, 2000.0])
@pytest.mark.parametrize("fraction", FRACTIONS)
def test_dob_nominal_model_cancellation(fraction, ki):
    """On the nominal plant: tau_L (1 + G1n C) = G1n C tau_d + (1 - Q) G2 phi_L, all frequencies."""
    target = si.ImpedanceTarget.stiffness(fraction, P)
    fq, kp = 10.0, 700.0
    K = dob_torque(P, target, q_bandwidth_hz=fq, kp=kp, ki=ki)
    Q, C, G1n, G2 = _dob_parts(fq, kp, ki)
    expected = ((_at(G1n * C, F_HZ) * (-target.K_d) + _at((1 - Q) * G2, F_HZ))
                / (1 + _at(G1n * C, F_HZ)))
    assert_allclose(_tau_L(_loop(K, target=target), F_HZ), expected, rtol=1e-7)


def test_dob_rejects_hand_motion_by_one_minus_q():
    """No outer controller (kp = 0) and tau_d = 0: tau_L = (1 - Q) G2 phi_L exactly, so the
    hand's torque is attenuated by |1 - Q| ~ 2 f / f_q below the Q bandwidth."""
    fq = 10.0
    target = si.ImpedanceTarget(K_d=0.0)
    loop = _loop(dob_torque(P, target, q_bandwidth_hz=fq, kp=0.0), target=target)
    f = np.array([0.05, 0.2, 1.0])
    Q, _, _, G2 = _dob_parts(fq, 0.0)
    ratio = _tau_L(loop, f) / _at(G2, f)
    assert_allclose(ratio, _at(1 - Q, f), rtol=1e-7)
    assert np.all(np.abs(ratio) <= 2.0 * f / fq * 1.001)      # |1-Q| <= 2 w / w_q


def test_dob_makes_a_perturbed_plant_look_nominal_in_the_q_band():
    """Actual plant: J_A x 1.5, b_f x 2, K_pv x 0.8; DOB on the paper's nominal model. Below
    the Q bandwidth the torque response keeps the nominal prediction to 2 %, without the DOB
    (the same P controller alone) it is off by far more."""
    actual = P.replace(J_A=1.5 * P.J_A, b_f=2.0 * P.b_f, K_pv=0.8 * P.K_pv)
    target = si.ImpedanceTarget.stiffness(0.6, P)
    fq, kp = 20.0, 700.0
    Q, C, G1n, G2n = _dob_parts(fq, kp)
    f = np.array([0.1, 0.5, 1.0])
    nominal = ((_at(G1n * C, f) * (-target.K_d) + _at((1 - Q) * G2n, f))
               / (1 + _at(G1n * C, f)))
    with_dob = _tau_L(_loop(dob_torque(P, target, q_bandwidth_hz=fq, kp=kp, nominal=P),
                            params=actual, target=target), f)
    assert_allclose(with_dob, nominal, rtol=0.02)
    # The P controller alone on the two plants differs by more than the DOB leaves.
    alone = [_tau_L(_loop(cascade_pi(p, target, kp=kp, ki=0.0, feedforward=False), params=p,
                          target=target), f) for p in (P, actual)]
    assert np.max(np.abs(alone[1] / alone[0] - 1)) > 5 * np.max(np.abs(with_dob / nominal - 1))


# --------------------------------------------------------------------------- bad input


TARGET = si.ImpedanceTarget.stiffness(0.6, P)


@pytest.mark.parametrize("call, match", [
    (lambda: cascade_pi(P, TARGET, kp=math.nan, ki=1.0), r"kp \(proportional torque gain.*finite"),
    (lambda: cascade_pi(P, TARGET, kp=1.0, ki=-2.0),
     r"ki \(integral torque gain, \(rad/s\^2\)/Nm\) must be zero or positive, got -2.0"),
    (lambda: cascade_pi(P, TARGET, kp="10", ki=1.0), r"kp .* got the string '10'"),
    (lambda: cascade_pi(P, TARGET, kp=0.0, ki=0.0), r"kp and ki are both 0"),
    (lambda: cascade_pi({"K_s": 1}, TARGET, kp=1.0, ki=1.0), r"params must be SEAParameters"),
    (lambda: cascade_pi(P, 0.03, kp=1.0, ki=1.0), r"target must be an ImpedanceTarget"),
    (lambda: cascade_pi(P, TARGET, kp=1.0, ki=1.0, feedforward="full"),
     r"feedforward must be True, False or one of"),
    (lambda: cascade_pi(P, TARGET, kp=1.0, ki=1.0, feedforward_cutoff_hz=0.0),
     r"feedforward_cutoff_hz \(Hz\) must be positive"),
    (lambda: cascade_pi(P, si.ImpedanceTarget(K_d=0.0, M_d=1e-4), kp=1.0, ki=1.0),
     r"pure inertia target .* feedforward='deflection'"),
    (lambda: dob_torque(P, TARGET, q_bandwidth_hz=-5.0, kp=1.0),
     r"q_bandwidth_hz \(Hz\) must be positive, got -5.0"),
    (lambda: dob_torque(P, TARGET, q_bandwidth_hz=2e5, kp=1.0), r"not rad/s"),
    (lambda: dob_torque(P, TARGET, q_bandwidth_hz=10.0, kp=1.0, nominal="paper"),
     r"nominal must be SEAParameters"),
    (lambda: passivity_rule_ki_limit(P, si.ImpedanceTarget.stiffness(0.99, P), 100.0),
     r"no PI torque gains render K_d = 0.04792 Nm/rad passively.*lower K_d"),
    (lambda: passivity_rule_ki_limit(P, si.ImpedanceTarget(K_d=0.03, B_d=0.001), 100.0),
     r"covers stiffness targets"),
    (lambda: passivity_rule_ki_limit(P, TARGET, 0.0), r"kp .* must be positive"),
    (lambda: passivity_rule_coefficients(P, TARGET, 1.0, math.nan), r"ki .* must be finite"),
    (lambda: passivity_rule_gains(P, TARGET, safety_factor=1.5), r"safety_factor .* above 1"),
    (lambda: passivity_rule_gains(P, TARGET, torque_bandwidth_hz=math.inf),
     r"torque_bandwidth_hz \(Hz\) must be finite"),
])
def test_bad_input_messages(call, match):
    with pytest.raises(InvalidParameterError, match=match):
        call()
