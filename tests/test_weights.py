"""Weighting functions: the paper's W_e (eq. 20), low-pass W_phi, makeweight, validation."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import (
    ImpedanceTarget,
    InvalidParameterError,
    SEAParameters,
    WeightError,
    Weights,
    lowpass,
    makeweight,
    performance_weight,
)
from sea_impedance.model.weights import as_weight

OMEGA = np.logspace(-4, 6, 300)


def freq(sys, omega=OMEGA) -> np.ndarray:
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.shape[0] == 0:
        return np.full(omega.shape, D[0, 0], dtype=complex)
    M = 1j * omega[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    return (C[None] @ np.linalg.solve(M, np.broadcast_to(B, (omega.size, *B.shape))))[:, 0, 0] \
        + D[0, 0]


def poles(sys) -> np.ndarray:
    A = np.asarray(sys.A, dtype=float)
    return np.linalg.eigvals(A) if A.size else np.array([])


# ---------------------------------------------------------------- W_e, eq. (16)


@pytest.mark.parametrize("eps, M, w0", [(0.005, 1.0, 60.0), (0.01, 2.0, 10.0), (0.1, 0.5, 1e3)])
def test_performance_weight_is_eq_16(eps, M, w0):
    s = 1j * OMEGA
    We = performance_weight(eps, M, w0)
    assert_allclose(freq(We), (s / M + w0) / (s + w0 * eps), rtol=1e-10, atol=0)
    # |W_e(0)| = 1/eps, |W_e(inf)| = 1/M, pole at -w0 eps.
    assert_allclose(abs(freq(We, np.array([0.0]))[0]), 1 / eps, rtol=1e-12)
    assert_allclose(np.asarray(We.D)[0, 0], 1 / M, rtol=1e-12)
    assert_allclose(poles(We), [-w0 * eps], rtol=1e-12)


def test_paper_weights(paper_params):
    # Table 1: M = 1, omega_0 = 60 rad/s, eps = 0.005, W_u = 1/44, W_d = W_n = 0.1,
    # W_phi = 1 (stiffness) or (500/(s+500))^2 (general impedance).
    stiff = Weights.paper(paper_params, ImpedanceTarget.stiffness(0.6, paper_params))
    s = 1j * OMEGA
    assert_allclose(freq(stiff.W_e), (s + 60.0) / (s + 0.3), rtol=1e-10, atol=0)
    assert_allclose(freq(stiff.W_u), 1 / 44, rtol=1e-15, atol=0)
    assert_allclose(freq(stiff.W_d), 0.1, rtol=1e-15, atol=0)
    assert_allclose(freq(stiff.W_n), 0.1, rtol=1e-15, atol=0)
    assert_allclose(freq(stiff.W_phi), 1.0, rtol=1e-15, atol=0)
    general = Weights.paper(paper_params, ImpedanceTarget(0.9 * paper_params.K_s,
                                                          0.5 * paper_params.b_f,
                                                          0.1 * paper_params.J_A))
    assert_allclose(freq(general.W_phi), (500 / (s + 500)) ** 2, rtol=1e-10, atol=0)


def test_paper_weights_follow_velocity_limit():
    p = SEAParameters.paper().replace(velocity_limit=20.0)
    assert_allclose(freq(Weights.paper(p).W_u), 1 / 20, rtol=1e-15, atol=0)


@pytest.mark.parametrize("name, value", [("epsilon", 0.0), ("M", -1.0), ("omega_0", math.nan)])
def test_performance_weight_validation(name, value):
    args = {"epsilon": 0.005, "M": 1.0, "omega_0": 60.0, name: value}
    with pytest.raises(InvalidParameterError, match=rf"^{name} \("):
        performance_weight(args["epsilon"], args["M"], args["omega_0"])


@pytest.mark.parametrize("name, value, match", [
    # Each case gets its own fix: the paper's value for a zero or negative one, "finite" for NaN.
    ("epsilon", 0.0, r"epsilon \(W_e low-frequency error ratio, dimensionless\) must be positive, "
                     r"got 0.0; give a small positive ratio, e.g. 0.005 as in the paper"),
    ("M", -1.0, r"M \(W_e peak sensitivity, dimensionless\) must be positive, got -1.0; give the "
                r"allowed peak, e.g. 1.0 as in the paper \(\|W_e\(inf\)\| = 1/M\)"),
    ("omega_0", 0.0, r"omega_0 \(W_e bandwidth, rad/s\) must be positive, got 0.0; give the "
                     "bandwidth in rad/s, e.g. 60 as in the paper"),
    ("omega_0", math.nan, r"omega_0 \(W_e bandwidth, rad/s\) must be finite, got nan; give a finite "
                          r"number\.$"),
    ("epsilon", "x", r"got the string 'x', which is not a number; give a number such as 0.5"),
])
def test_performance_weight_messages_fit_the_case(name, value, match):
    args = {"epsilon": 0.005, "M": 1.0, "omega_0": 60.0, name: value}
    with pytest.raises(InvalidParameterError, match=match):
        performance_weight(args["epsilon"], args["M"], args["omega_0"])


# ---------------------------------------------------------------- lowpass, makeweight


@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_lowpass(order):
    s = 1j * OMEGA
    assert_allclose(freq(lowpass(500.0, order)), (500 / (s + 500)) ** order, rtol=1e-10, atol=0)


@pytest.mark.parametrize("order", [-1, 1.5, True, "2"])
def test_lowpass_bad_order(order):
    with pytest.raises(WeightError, match="low-pass order must be an integer from 0 to 8"):
        lowpass(500.0, order)  # type: ignore[arg-type]


def test_lowpass_bad_cutoff():
    with pytest.raises(InvalidParameterError, match=r"low-pass cutoff \(rad/s\) must be positive, "
                                                    r"got -1.0; give the cutoff in rad/s, e.g. 500"):
        lowpass(-1.0)
    with pytest.raises(InvalidParameterError, match=r"low-pass cutoff \(rad/s\) must be finite, "
                                                    r"got inf; give a finite number\.$"):
        lowpass(math.inf)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("low, cross, high", [(100.0, (10.0, 1.0), 0.5),
                                              (0.01, (50.0, 1.0), 20.0),
                                              (2.0, (3.0, 1.5), 1.1)])
def test_makeweight_meets_its_specification(order, low, cross, high):
    W = makeweight(low, cross, high, order=order)
    assert W.nstates == order
    assert np.all(poles(W).real < 0)
    assert_allclose(abs(freq(W, np.array([0.0]))[0]), low, rtol=1e-10)
    assert_allclose(abs(freq(W, np.array([1e12]))[0]), high, rtol=1e-6)
    assert_allclose(abs(freq(W, np.array([cross[0]]))[0]), cross[1], rtol=1e-10)
    magnitude = np.abs(freq(W))
    assert np.all(np.diff(magnitude) <= 1e-12) or np.all(np.diff(magnitude) >= -1e-12)


@pytest.mark.parametrize("args, match", [
    ((10.0, (1.0, 20.0), 0.1), "must lie strictly between dc_gain 10.0 and hf_gain 0.1"),
    ((10.0, (1.0, 10.0), 0.1), "must lie strictly between"),
    ((10.0, 1.0, 0.1), r"crossover must be a pair \(frequency_rad_s, gain\)"),
    ((10.0, (-1.0, 1.0), 0.1), "makeweight crossover frequency"),
    ((0.0, (1.0, 1.0), 0.1), r"makeweight dc_gain \(\|W\(0\)\|\) must be positive, got 0.0; give "
                             r"an absolute gain greater than zero \(not in dB\)"),
    ((10.0, (1.0, -3.0), 0.1), r"makeweight crossover gain must be positive, got -3.0; give an "
                               "absolute gain"),
    ((10.0, (1.0, 1.0), math.nan), r"makeweight hf_gain \(\|W\(inf\)\|\) must be finite, got nan; "
                                   "give a finite number"),
])
def test_makeweight_validation(args, match):
    with pytest.raises(InvalidParameterError, match=match):
        makeweight(*args)


def test_makeweight_order():
    with pytest.raises(WeightError, match="order must be an integer from 1 to 4, got 5"):
        makeweight(10.0, (1.0, 1.0), 0.1, order=5)


# ---------------------------------------------------------------- weight validation


@pytest.mark.parametrize("value, match", [
    (control.tf([1.0, 0.0], [1.0]), r"weight W_e is improper \(numerator degree 1 > denominator "
                                    r"degree 0\); add poles, e.g. multiply by lowpass"),
    (control.tf([1.0, 1.0, 1.0], [1.0, 10.0]), "weight W_e is improper"),
    (control.tf([1.0], [1.0, -2.0]), r"weight W_e is not stable: pole at 2 rad/s"),
    (control.tf([1.0, 60.0], [1.0, 0.0]), r"weight W_e is not stable: pole at -?0 rad/s.*"
                                          r"s \+ 1e-3 instead of s"),
    (control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]]), "weight W_e is not stable"),
    (0.0, r"weight W_e \(on the impedance error e, 1/Nm\) is zero; .* Give a positive gain"),
    (math.nan, r"weight W_e \(on the impedance error e, 1/Nm\) must be finite, got nan; give a "
               "finite number"),
    (math.inf, r"weight W_e \(.*\) must be finite, got inf; give a finite number"),
    (True, r"weight W_e \(.*\) must be a number or an LTI system, got True; give a gain such as "
           "0.1, not True or False"),
    ("1", "must be a number, control.TransferFunction or control.StateSpace, got the string '1'; "
          "write it without quotes"),
    ("one", "got the string 'one'; give a gain such as 0.1, or an LTI system"),
    (None, "got None; give a gain such as 0.1, or an LTI system"),
    (1j, r"got the complex number 1j; give a real gain"),
    ([1.0], r"got \[1.0\] of type list; give a single gain such as 0.1, or a SISO LTI system"),
    (control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]), "weight W_e must be SISO, got 1x2"),
    (control.tf([1.0], [1.0, 0.5], dt=0.01), "weight W_e must be continuous-time"),
    (control.tf([math.nan], [1.0, 1.0]), r"weight W_e has non-finite coefficients \(numerator "
                                         r"\[nan\], denominator \[1.0, 1.0\]\); give finite ones"),
    (control.ss([[-1.0]], [[1.0]], [[0.0]], [[0.0]]), "weight W_e is identically zero"),
])
def test_weight_validation(value, match):
    with pytest.raises(WeightError, match=match):
        as_weight("W_e", value)
    with pytest.raises(WeightError, match=match):
        Weights(W_e=value, W_u=1.0, W_d=1.0, W_n=1.0)


def test_weights_name_the_offending_weight():
    with pytest.raises(WeightError, match=r"weight W_phi is not stable"):
        Weights(W_e=1.0, W_u=1.0, W_d=1.0, W_n=1.0, W_phi=control.tf([1.0], [1.0, 0.0]))


def test_stable_after_cancellation_is_accepted():
    # (s - 1)/((s - 1)(s + 2)) is 1/(s + 2): a cancelled unstable pole is not a pole.
    W = as_weight("W_u", control.tf([1.0, -1.0], np.polymul([1.0, -1.0], [1.0, 2.0])))
    assert_allclose(freq(W), 1 / (1j * OMEGA + 2), rtol=1e-8, atol=0)


def test_weights_replace():
    w = Weights(W_e=2.0, W_u=1.0, W_d=1.0, W_n=1.0)
    assert_allclose(freq(w.replace(W_u=0.5).W_u), 0.5, rtol=0, atol=0)
    with pytest.raises(WeightError, match=r"unknown weight\(s\) \['W_x'\]"):
        w.replace(W_x=1.0)
    with pytest.raises(WeightError, match=r"weight W_d \(scale of the disturbance d, rad/s\) is zero"):
        w.replace(W_d=0.0)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_weight_gain_is_refused(value):
    with pytest.raises(InvalidParameterError, match=r"weight W_n \(scale of the sensor noise n, rad\) "
                                                    "must be finite.*; give a finite number"):
        Weights(W_e=1.0, W_u=1.0, W_d=1.0, W_n=value)


def test_weight_errors_are_value_errors():
    assert issubclass(WeightError, ValueError)
