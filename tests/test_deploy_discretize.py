"""Discretization and the sampled-data check (sea_impedance.lti.discretize).

Reference values: the ZOH invariant (step response equal at the sample
instants) is checked against an independent ODE integration (scipy's DOP853);
the Tustin pre-warp identity against the continuous frequency response; the
continuous 2 Hz metrics against python-control's own LFT of the generalized
plant; the discrete steady state against a time-domain run of the loop.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.signal import dlsim

import sea_impedance as si
from sea_impedance.deploy import (
    DiscreteController,
    discrete_loop,
    discretize,
    minimum_rate_hz,
    sampled_data_check,
)
from sea_impedance.errors import DiscretizationError, InvalidParameterError, SeaImpedanceError


@pytest.fixture(scope="module")
def design(paper_designs):
    """The paper's K_d = 0.6 K_s design at its bounds (gamma_e = 0.033, gamma_u = 29.9)."""
    _case, target, _weights, result = paper_designs["stiffness-0.6"]
    return si.PAPER_PLATFORM, target, result


def _random_stable(seed: int, n: int = 4, m: int = 2, p: int = 1) -> control.StateSpace:
    """A random stable continuous system with poles between -1 and -150 rad/s."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    S = rng.normal(size=(n, n)) * 20.0
    # symmetric negative definite plus skew-symmetric: A + A^T < 0, so A is stable
    A = Q @ (np.diag(-np.geomspace(1.0, 150.0, n)) + S - S.T) @ Q.T
    return control.ss(A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m)))


def _continuous_step(sys: control.StateSpace, t: np.ndarray, channel: int) -> np.ndarray:
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    sol = solve_ivp(lambda _t, x: A @ x + B[:, channel], (0.0, t[-1]), np.zeros(A.shape[0]),
                    t_eval=t, method="DOP853", rtol=1e-12, atol=1e-14)
    return (C @ sol.y).T + D[:, channel]


def _discrete_step(dc: DiscreteController, n: int, channel: int) -> np.ndarray:
    x = np.zeros(dc.nstates)
    out = []
    for _ in range(n):
        out.append(dc.Cd @ x + dc.Dd[:, channel])
        x = dc.Ad @ x + dc.Bd[:, channel]
    return np.array(out)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_zoh_is_step_invariant_on_random_systems(seed):
    sys = _random_stable(seed)
    dc = discretize(sys, 2000.0, method="zoh")
    t = np.arange(200) * dc.dt
    for channel in range(2):
        assert_allclose(_discrete_step(dc, t.size, channel), _continuous_step(sys, t, channel),
                        rtol=1e-8, atol=1e-10)


def test_zoh_is_step_invariant_on_the_design(design):
    _params, _target, result = design
    dc = discretize(result, 1000.0, method="zoh")
    assert_allclose(dc.Dd, 0.0, atol=0.0)  # strictly proper stays strictly proper
    t = np.arange(300) * dc.dt
    for channel in range(2):
        ref = _continuous_step(result.controller, t, channel)
        assert_allclose(_discrete_step(dc, t.size, channel), ref, rtol=1e-8,
                        atol=1e-9 * np.max(np.abs(ref)))


def test_tustin_matches_the_continuous_response_at_the_prewarp_frequency(design):
    _params, _target, result = design
    K = result.controller
    for prewarp_hz in (2.0, 26.0, 100.0):
        dc = discretize(K, 1000.0, method="tustin", prewarp_hz=prewarp_hz)
        w = 2 * math.pi * prewarp_hz
        Gc = K(1j * w)
        Gd = dc.to_statespace()(np.exp(1j * w * dc.dt))
        assert_allclose(Gd, Gc, rtol=1e-9)
        # away from the pre-warp frequency the bilinear map is not exact: the test can fail
        w2 = 2 * math.pi * 150.0
        assert np.max(np.abs(dc.to_statespace()(np.exp(1j * w2 * dc.dt)) - K(1j * w2))) > 1e-6


def test_tustin_default_prewarp_is_the_fastest_pole(design):
    _params, _target, result = design
    fastest = np.max(np.abs(result.controller_poles))
    dc = discretize(result, 1000.0)
    assert dc.method == "tustin"
    assert dc.prewarp_hz == pytest.approx(fastest / (2 * math.pi), rel=1e-12)
    assert dc.source is result.controller
    assert np.all(np.abs(dc.poles) < 1.0)


def test_too_low_rate_is_refused_naming_the_fastest_pole():
    K = control.ss(control.tf([1000.0], [1.0, 1000.0]))  # pole at 1000 rad/s = 159.2 Hz
    with pytest.raises(DiscretizationError, match=(
            r"^loop rate 1000 Hz is too low for this controller: its fastest pole is at 1000 "
            r"rad/s \(159\.2 Hz\), and the rule rate >= 2 x 5 x 159\.2 Hz \(Nyquist with a "
            r"margin factor of 5\) needs at least 1592 Hz\. Run the loop at 1592 Hz or faster")):
        discretize(K, 1000.0)
    assert minimum_rate_hz(K) == pytest.approx(10 * 1000.0 / (2 * math.pi))
    discretize(K, 1592.0)  # just above the rule: accepted
    discretize(K, 1000.0, nyquist_margin=2.0)  # a looser rule, on request


def test_too_low_rate_for_the_design(design):
    _params, _target, result = design
    with pytest.raises(DiscretizationError, match=r"fastest pole is at 1\d\d(\.\d)? rad/s \(2\d\.\d+ Hz\)"):
        discretize(result, 100.0)
    assert issubclass(DiscretizationError, SeaImpedanceError)
    assert issubclass(DiscretizationError, ValueError)


def test_bad_options_are_refused(design):
    _params, _target, result = design
    with pytest.raises(DiscretizationError, match=r"prewarp_hz=600 Hz is not below the Nyquist"):
        discretize(result, 1000.0, prewarp_hz=600.0)
    with pytest.raises(InvalidParameterError, match=r"unknown discretization method 'euler'"):
        discretize(result, 1000.0, method="euler")
    with pytest.raises(InvalidParameterError, match=r"prewarp_hz applies to method='tustin' only"):
        discretize(result, 1000.0, method="zoh", prewarp_hz=5.0)
    with pytest.raises(InvalidParameterError, match=r"rate_hz \(loop rate, Hz\) must be positive"):
        discretize(result, -5.0)
    with pytest.raises(InvalidParameterError, match=r"must be continuous-time"):
        discretize(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.01), 1000.0)
    with pytest.raises(InvalidParameterError, match=r"got str"):
        discretize("K", 1000.0)
    with pytest.raises(TypeError):
        discretize(result, 1000.0, "zoh")  # options are keyword-only
    with pytest.raises(TypeError):
        discretize(result, 1000.0, methd="zoh")  # unknown options are rejected


def test_discrete_controller_is_immutable(design):
    dc = discretize(design[2], 1000.0)
    with pytest.raises(ValueError):
        dc.Ad[0, 0] = 1.0
    with pytest.raises(AttributeError):
        dc.dt = 0.1  # type: ignore[misc]


def test_static_gain_controller():
    dc = discretize(control.ss([], [], [], [[2.0, -1.0]]), 500.0)
    assert dc.nstates == 0 and dc.prewarp_hz is None
    assert_allclose(dc.Dd, [[2.0, -1.0]])


def test_desired_torque_filter():
    params = si.PAPER_PLATFORM
    stiff = si.desired_torque_filter(si.ImpedanceTarget(K_d=0.03), 1.0)
    assert stiff.nstates == 0 and float(stiff.D[0, 0]) == -0.03
    general = si.ImpedanceTarget(K_d=0.9 * params.K_s, B_d=0.5 * params.b_f, M_d=0.1 * params.J_A)
    filt = si.desired_torque_filter(general, si.Weights.paper(params, general))
    s = 2j * math.pi * 3.0
    expected = -(general.M_d * s**2 + general.B_d * s + general.K_d) * (500 / (s + 500)) ** 2
    assert_allclose(filt(s), expected, rtol=1e-10)
    with pytest.raises(InvalidParameterError, match=r"P_d W_phi is improper"):
        si.desired_torque_filter(general, si.Weights.paper(params, None))
    with pytest.raises(InvalidParameterError, match=r"P_d W_phi is improper"):
        si.desired_torque_filter(general, si.lowpass(500.0, 1))   # M_d > 0 needs order 2


def test_sampled_data_check_at_1khz(design):
    params, target, result = design
    check = sampled_data_check(result, 1000.0, params=params, target=target)
    assert check.stable and check.continuous_stable
    assert check.spectral_radius < 1.0
    # This design's steady state on the paper's 2 rad, 2 Hz motion, as in the README's
    # reproduction table (0.0109 Nm, 8.85 rad/s; the paper reports 0.0130 Nm and 9.81 rad/s
    # for its own controller), and the same from a time simulation of the continuous loop.
    assert check.continuous_max_error == pytest.approx(0.0109, rel=0.01)
    assert check.continuous_max_velocity_command == pytest.approx(8.85, rel=0.01)
    sim = si.simulate(result, si.Sinusoid(), duration=20.0).metrics()
    assert check.continuous_max_error == pytest.approx(sim.max_tracking_error, rel=2e-3)
    assert check.continuous_max_velocity_command == pytest.approx(sim.max_velocity_command,
                                                                  rel=2e-3)
    # at 1 kHz the discrete loop stays within 1 % of the continuous design
    assert abs(check.error_change) < 0.01
    assert abs(check.velocity_command_change) < 0.01
    assert abs(check.motor_velocity_change) < 0.01
    assert "stable" in check.summary()


def test_continuous_metrics_agree_with_python_control_lft(design):
    """For a stiffness target the loop is the generalized plant closed with K."""
    params, target, result = design
    check = sampled_data_check(result, 1000.0, params=params, target=target)
    weights = si.Weights.paper(params, target)
    plant = si.build_impedance_plant(params, target, weights)
    cl = plant.sys.lft(result.controller, nu=1, ny=2)  # w -> [z_e, z_u]
    s = 2j * math.pi * 2.0
    G = cl(s)
    err = 2.0 * abs(G[0, 0]) / abs(weights.W_e(s))
    vel = 2.0 * abs(G[1, 0]) * params.velocity_limit  # W_u = 1/44
    assert check.continuous_max_error == pytest.approx(err, rel=1e-9)
    assert check.continuous_max_velocity_command == pytest.approx(vel, rel=1e-9)


def test_discrete_steady_state_agrees_with_a_time_domain_run(design):
    params, target, result = design
    dc = discretize(result, 1000.0)
    check = sampled_data_check(dc, 1000.0, params=params, target=target, computation_delay=True)
    F, Gq, Cout, Dq = discrete_loop(dc, params=params, target=target, hand_frequency_hz=2.0,
                                    computation_delay=True)
    n = 30_000  # 30 s: the slowest closed-loop mode (radius ~0.999) has decayed by e^-30
    k = np.arange(n)
    q = 2.0 * np.column_stack([np.sin(2 * np.pi * 2.0 * k * dc.dt),
                               np.cos(2 * np.pi * 2.0 * k * dc.dt)])
    _, y, _ = dlsim((F, Gq, Cout, Dq, dc.dt), q)
    last = y[-500:]  # one period of the 2 Hz motion
    assert np.max(np.abs(last[:, 0])) == pytest.approx(check.discrete_max_error, rel=1e-3)
    assert np.max(np.abs(last[:, 1])) == pytest.approx(check.discrete_max_velocity_command,
                                                       rel=1e-3)


def test_sampled_data_converges_to_continuous_with_rate(design):
    params, target, result = design
    changes = [abs(sampled_data_check(result, rate, params=params, target=target).error_change)
               for rate in (500.0, 1000.0, 4000.0)]
    assert changes[0] > changes[1] > changes[2]


def test_sampled_data_check_detects_an_unstable_loop(design):
    params, target, result = design
    check = sampled_data_check(result, 40.0, params=params, target=target, nyquist_margin=0.5,
                               computation_delay=True)
    assert not check.stable and check.spectral_radius > 1.0
    assert check.continuous_stable
    assert math.isinf(check.discrete_max_error)


def test_sampled_data_check_input_errors(design):
    params, target, result = design
    dc = discretize(result, 1000.0)
    with pytest.raises(InvalidParameterError, match=r"runs at 1000 Hz but rate_hz=2000"):
        sampled_data_check(dc, 2000.0, params=params, target=target)
    with pytest.raises(InvalidParameterError, match=r"hand_frequency_hz=600 Hz is not below"):
        sampled_data_check(result, 1000.0, params=params, target=target, hand_frequency_hz=600.0)
    with pytest.raises(InvalidParameterError, match=r"params must be SEAParameters"):
        sampled_data_check(result, 1000.0, params="paper", target=target)  # type: ignore[arg-type]
    # a discrete controller does not carry its actuator and target: they must be given
    with pytest.raises(InvalidParameterError, match=r"needs params= and target="):
        sampled_data_check(dc, 1000.0)
    general = si.ImpedanceTarget(K_d=0.9 * params.K_s, B_d=0.5 * params.b_f)
    with pytest.raises(InvalidParameterError, match=r"needs the design's W_phi"):
        sampled_data_check(dc, 1000.0, params=params, target=general)
