"""The one frequency response (lti.freqresp) and the loop's figures written once (loop.figures).

References: python-control's own frequency response as the peer for ``freqresp``; the
physical loop's state space (loop.physical, assembled independently of the transfer-function
formulas) for ``close_loop``; the passivity margin's values at analytic points.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from sea_impedance import ImpedanceTarget, SEAParameters
from sea_impedance.errors import DimensionError, InvalidParameterError
from sea_impedance.loop import (
    close_loop,
    closed_loop_physical,
    passivity_margin_deg,
    rendered_impedance_of,
    sensitivity,
)
from sea_impedance.lti import freqresp, siso_response, state_matrices
from sea_impedance.model.plant import G1, G2

OMEGA = np.logspace(-2, 3, 37)


def _random_system(seed: int, n: int, p: int, m: int, dt: float | bool = 0) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) - (n + 1.0) * np.eye(n)
    if dt:
        A = 0.5 * A / max(np.max(np.abs(np.linalg.eigvals(A))), 1.0)
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                      rng.standard_normal((p, m)), dt)


@pytest.mark.parametrize("seed", range(4))
def test_freqresp_matches_python_control_in_continuous_time(seed):
    sys = _random_system(seed, 5, 2, 3)
    ours = freqresp(sys, 1j * OMEGA)
    peer = control.frequency_response(sys, OMEGA)
    peer = np.moveaxis(np.asarray(peer.complex).reshape(2, 3, OMEGA.size), -1, 0)
    np.testing.assert_allclose(ours, peer, rtol=1e-11, atol=1e-13)


def test_freqresp_at_z_points_matches_python_control_for_a_discrete_system():
    dt = 1e-3
    sys = _random_system(7, 4, 1, 2, dt)
    w = np.linspace(1.0, 0.9 * np.pi / dt, 25)
    ours = freqresp(sys, np.exp(1j * w * dt))
    peer = np.asarray(control.frequency_response(sys, w).complex).reshape(1, 2, w.size)
    np.testing.assert_allclose(ours, np.moveaxis(peer, -1, 0), rtol=1e-10, atol=1e-12)


def test_siso_response_is_one_channel_and_a_transfer_function_is_accepted():
    sys = _random_system(3, 3, 2, 2)
    np.testing.assert_allclose(siso_response(sys, 1j * OMEGA, output=1, input=0),
                               freqresp(sys, 1j * OMEGA)[:, 1, 0], rtol=1e-12)
    g = siso_response(control.tf([2.0], [1.0, 4.0]), [2j])      # 2 / (2j + 4)
    np.testing.assert_allclose(g, [2.0 / (4.0 + 2j)], rtol=1e-14)


def test_a_static_gain_and_many_points_in_chunks():
    static = (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[3.0, -1.0]]))
    out = freqresp(static, 1j * OMEGA)
    assert out.shape == (OMEGA.size, 1, 2)
    np.testing.assert_array_equal(out[:, 0, 0], 3.0)
    sys = _random_system(1, 2, 1, 1)
    w = np.logspace(-1, 2, 10_000)                  # more points than one batched solve takes
    one_by_one = np.array([freqresp(sys, [1j * x])[0, 0, 0] for x in w[::997]])
    np.testing.assert_allclose(freqresp(sys, 1j * w)[::997, 0, 0], one_by_one, rtol=1e-13)


def test_bad_systems_are_named():
    with pytest.raises(DimensionError, match=r"tuple \(A, B, C, D\), got 3 items"):
        state_matrices((np.eye(2), np.ones((2, 1)), np.ones((1, 2))))
    with pytest.raises(DimensionError, match=r"do not fit together: A \(2, 2\), B \(3, 1\)"):
        state_matrices((np.eye(2), np.ones((3, 1)), np.ones((1, 2)), np.zeros((1, 1))))
    with pytest.raises(InvalidParameterError, match="got list"):
        freqresp([[1.0]], [1j])
    with pytest.raises(DimensionError, match=r"channel \(2, 0\) does not exist"):
        siso_response(_random_system(0, 2, 1, 1), [1j], output=2)


def test_passivity_margin_at_analytic_points():
    Z = np.array([1.0, 1.0 - 1.0j, -1.0j, 2.0j, -1.0 + 1e-9j, 1e-12 - 1.0j])
    # 90 - |phase|: a damper, a damper-spring at 45 deg, a spring, a mass, a negative
    # damper, and a spring with a minute damping (exact where 90 - |angle| would round)
    expected = np.array([90.0, 45.0, 0.0, 0.0, -90.0 + np.degrees(1e-9), np.degrees(1e-12)])
    np.testing.assert_allclose(passivity_margin_deg(Z), expected, rtol=1e-9, atol=1e-15)
    assert sensitivity(np.array([1.0]))[0] == 0.5


def test_close_loop_agrees_with_the_state_space_of_the_physical_loop():
    """Two derivations of the same loop: the transfer-function formulas of loop.figures and
    the state space assembled by loop.physical, on a bare two-channel controller."""
    params = SEAParameters.paper()
    target = ImpedanceTarget.stiffness(0.6, params)
    K = control.ss([[-40.0, 3.0], [0.0, -900.0]], [[0.2, 1.5], [0.0, 40.0]], [[25.0, 1.0]],
                   [[0.01, 0.3]])
    s = 1j * OMEGA
    k = freqresp(K, s)[:, 0, :]
    fig = close_loop(siso_response(G1(params), s), siso_response(G2(params), s), k[:, 0],
                     k[:, 1], -target.K_d)
    loop = freqresp(closed_loop_physical(K, params=params, target=target), s)
    outputs = ["tau_L", "tau_d", "e", "omega_d", "omega_A"]
    for name, ours in (("tau_L", fig.tau_L), ("e", fig.e), ("omega_d", fig.omega_d)):
        np.testing.assert_allclose(ours, loop[:, outputs.index(name), 0], rtol=1e-9,
                                   err_msg=name)
    np.testing.assert_allclose(rendered_impedance_of(fig.tau_L, s), loop[:, 0, 0] / (-s),
                               rtol=1e-9)
    # the exact feedback gives the same loop as the difference of the channels
    exact = close_loop(siso_response(G1(params), s), siso_response(G2(params), s), k[:, 0],
                       k[:, 1], -target.K_d, feedback=k[:, 1] - k[:, 0])
    np.testing.assert_allclose(exact.S, fig.S, rtol=1e-13)


def test_rational_arithmetic_and_realization_match_python_control():
    from sea_impedance.lti.rational import Rational, flat_lowpass, rational_of

    a = control.tf([1.0, 3.0], [1.0, 2.0, 5.0])
    b = control.tf([2.0], [0.1, 1.0])
    ra, rb = rational_of(a), rational_of(b)
    s = 1j * OMEGA
    for ours, peer in ((ra * rb, a * b), (ra + rb, a + b)):
        np.testing.assert_allclose(ours(s), siso_response(peer, s), rtol=1e-11)
        # the balanced realization at a frequency scale is the same function
        mats = ours.statespace(scale=10.0)
        np.testing.assert_allclose(freqresp(mats, s)[:, 0, 0], siso_response(peer, s), rtol=1e-9)
    low = flat_lowpass(50.0, 4)                 # unity to order s^2, relative degree 2
    assert abs(low(np.array([0.0]))[0] - 1.0) < 1e-15
    assert low.den.size - low.num.size == 2
    with pytest.raises(InvalidParameterError, match=r"improper \(numerator degree 2 above the "
                                                    r"denominator's 1\)"):
        Rational([1.0, 0.0, 1.0], [1.0, 1.0]).statespace(scale=1.0)


@pytest.mark.parametrize("degree", [0, 1, 2, 5])
def test_the_realization_is_scipys_controllable_form(degree):
    """``Rational.statespace`` builds ``scipy.signal.tf2ss``'s realization itself (it runs in
    the specification design's inner loop): the same matrices, before the balancing."""
    from scipy.signal import tf2ss

    from sea_impedance.lti import rational

    rng = np.random.default_rng(degree)
    den = np.concatenate([[1.0], rng.uniform(0.5, 3.0, degree)])
    num = rng.standard_normal(degree + 1)
    for got, want in zip(rational._controllable_form(num, den), tf2ss(num, den), strict=True):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("seed", range(3))
def test_the_bilinear_map_is_scipys(seed):
    """``lti.discretize.bilinear`` is ``cont2discrete(..., method="bilinear")`` without its
    validation (the peer: scipy)."""
    from scipy.signal import cont2discrete

    from sea_impedance.lti.discretize import bilinear

    sys = _random_system(seed, 4, 1, 1)
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    want = cont2discrete((A, B, C, D), 1e-3, method="bilinear")[:4]
    for got, ref in zip(bilinear(A, B, C, D, 1e-3), want, strict=True):
        np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-15)


def test_rational_evaluation_is_numpys_polyval():
    """``Rational.__call__`` evaluates by Horner's rule in place: numpy's ``polyval`` values
    to the last bit."""
    from sea_impedance.lti.rational import Rational

    rng = np.random.default_rng(7)
    s = 1j * np.logspace(-2, 4, 301)
    for degree in (0, 1, 4, 9):
        num, den = rng.standard_normal(degree + 1), np.concatenate([[1.0], rng.random(degree)])
        np.testing.assert_array_equal(Rational(num, den)(s), np.polyval(num, s) / np.polyval(den, s))
