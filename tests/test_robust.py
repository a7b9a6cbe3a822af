"""Robust analysis and the sampled-data responses it rests on, checked independently.

References used here, none of them the code under test:
- the continuous physical loop written out in this module from the paper's G1, G2 (eq. 2-3)
  and the controller's own matrices;
- python-control's zero-order-hold sampling (``control.c2d``) for the sampled sensitivity;
- the nonlinear stand-in's time-domain run (RK4 between samples, no non-ideality) for the
  sampled steady state.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.deploy import DiscreteImpedanceController, HardwareConfig, discretize, simulate_hardware
from sea_impedance.loop.sampled import (
    sampled_frequency_response,
    sampled_sensitivity,
    sampled_spectral_radius,
)

P = si.PAPER_PLATFORM


@pytest.fixture(scope="module")
def paper09(paper_designs):
    """The paper's K_d = 0.9 K_s design at its bounds (gamma_e = 0.0222, gamma_u = 0.685)."""
    return paper_designs["stiffness-0.9"][3]


def _g12(p, s):
    """The paper's G1 = tau_L/omega_d and G2 = tau_L/phi_L (eq. 2-3), written out here."""
    J, b, Ks, Kp, Ki = p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv
    q = J * s**2 + (b + Kp) * s + Ki + Ks
    return Ks * (Kp * s + Ki) / (s * q), -Ks * (J * s**2 + (b + Kp) * s + Ki) / q


def _controller_response(K, s):
    A, B, C, D = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    return np.array([(C @ np.linalg.solve(x * np.eye(A.shape[0]) - A, B) + D)[0] for x in s])


def _continuous_tau(K, p, Kd, s):
    """tau_L per unit phi_L of the continuous loop of a stiffness target (tau_d = -K_d phi_L)."""
    g1, g2 = _g12(p, s)
    k = _controller_response(K, s)
    kt, ke = k[:, 0], k[:, 1]
    return (g1 * ke * (-Kd) + g2) / (1.0 + g1 * (ke - kt))


def test_sampled_response_converges_to_the_continuous_loop(paper09):
    target = paper09.target
    f = np.array([0.1, 1.0, 2.0, 5.0, 20.0])
    cont = _continuous_tau(paper09.controller, P, target.K_d, 2j * np.pi * f)
    errors = []
    for rate in (1000.0, 20000.0):
        dc = discretize(paper09, rate)
        tau = sampled_frequency_response(dc, f, params=P, target=target)[:, 3]
        errors.append(np.max(np.abs(tau - cont) / np.abs(cont)))
    # the sampled loop lags by about half a sample (hold): 20x the rate, ~20x closer
    assert errors[1] < 1e-3 and errors[0] > 10 * errors[1]


def test_sampled_response_equals_a_time_domain_run_with_delay(paper09):
    target = paper09.target
    dc = discretize(paper09, 1000.0)
    resp = sampled_frequency_response(dc, [2.0], params=P, target=target,
                                      computation_delay=True)[0]
    cfg = HardwareConfig.ideal(computation_delay=True)
    run = simulate_hardware(DiscreteImpedanceController(dc, velocity_limit=1e6), P, target,
                            lambda t: 2.0 * np.cos(4 * np.pi * t), 30.0, config=cfg)
    last = slice(-500, None)                  # the last second: two periods, steady state
    k = np.arange(run.t.size)[last]
    basis = np.column_stack([np.cos(4 * np.pi * run.t[k]), -np.sin(4 * np.pi * run.t[k])])
    for series, column in ((run.tau_L, 3), (run.error, 0), (run.omega_d, 1)):
        coef, *_ = np.linalg.lstsq(basis, series[last], rcond=None)
        assert complex(*coef) == pytest.approx(2.0 * resp[column], rel=2e-3, abs=1e-9)


def test_sampled_sensitivity_equals_python_control_sampling(paper09):
    dc = discretize(paper09, 1000.0)
    f = np.array([0.5, 5.0, 20.0, 80.0, 300.0])
    ours = sampled_sensitivity(dc, f, params=P, computation_delay=True)
    T = dc.dt
    g1d = control.c2d(si.G1(P), T, method="zoh")
    Kd = control.ss(dc.Ad, dc.Bd, dc.Cd, dc.Dd, T)
    z = np.exp(2j * np.pi * f * T)
    k = np.array([np.asarray(Kd(x)).reshape(2) for x in z])
    ref = 1.0 / (1.0 + (k[:, 1] - k[:, 0]) * np.array([complex(g1d(x)) for x in z]) / z)
    np.testing.assert_allclose(ours, ref, rtol=1e-8)


def test_robust_analysis_of_the_paper_design(paper09):
    """The paper-bound 0.9 K_s design loses band passivity on part of a +-10 % box."""
    u = si.ParameterUncertainty.uniform(0.1)
    report = si.robust_analysis(paper09, u, samples=12, seed=3)
    assert len(report.models) == 1 + 32 + 12
    assert [m.kind for m in report.models[:2]] == ["nominal", "vertex"]
    nominal = report.nominal
    assert nominal.tracking_error_Nm == pytest.approx(paper09.metrics.tracking_error_Nm,
                                                      rel=1e-9)
    assert report.all_stable
    margin, worst = report.worst("passivity_margin_deg")
    assert margin < 0 and not report.all_passive
    # The worst model's continuous margin, recomputed here from the paper's G1, G2.
    f = np.logspace(-1, math.log10(5.0), 3000)
    s = 2j * np.pi * f
    Z = _continuous_tau(paper09.controller, worst.params, paper09.target.K_d, s) / (-s)
    own = float(np.min(90.0 - np.abs(np.degrees(np.angle(Z)))))
    assert worst.passivity_margin_deg == pytest.approx(own, abs=0.02)
    # the sampled figures of the nominal model equal the sampled-data check's (exosystem path)
    check = si.deploy.sampled_data_check(paper09, 1000.0, computation_delay=True)
    assert nominal.sampled_tracking_error_Nm == pytest.approx(check.discrete_max_error, rel=1e-9)
    assert nominal.sampled_peak_velocity_rad_s == pytest.approx(
        check.discrete_max_velocity_command, rel=1e-9)
    # each model: the sampled loop is stable and its error near the continuous one
    for m in report.models:
        assert m.sampled_stable and m.sampled_tracking_error_Nm == pytest.approx(
            m.tracking_error_Nm, rel=0.15)
    data = report.to_dict()
    assert data["models"] == 45 and data["all_passive"] is False
    assert data["worst_passivity_margin_deg"] == margin
    assert "all stable True, all passive over 0.1-5 Hz False" in report.summary()


def test_spectral_radius_detects_an_unstable_sampled_loop(paper09):
    # at 20 Hz the loop is stable without the computation delay and unstable with it
    slow = discretize(paper09, 20.0, nyquist_margin=0.1)
    assert sampled_spectral_radius(slow, params=P, target=paper09.target,
                                   computation_delay=False) < 1.0
    assert sampled_spectral_radius(slow, params=P, target=paper09.target,
                                   computation_delay=True) > 1.0
    fast = discretize(paper09, 1000.0)
    assert sampled_spectral_radius(fast, params=P, target=paper09.target,
                                   computation_delay=True) < 1.0


def test_robust_analysis_refuses_bad_input(paper09):
    with pytest.raises(si.InvalidParameterError, match=r"uncertainty must be a "
                                                       r"ParameterUncertainty"):
        si.robust_analysis(paper09, 0.1)  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"spec must be an ImpedanceSpec"):
        si.robust_analysis(paper09, spec="fast")  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"needs params= and target="):
        si.robust_analysis(paper09.controller)
