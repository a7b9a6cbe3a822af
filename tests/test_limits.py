"""The tracking-error bound (limits.py), checked against analytic values and real controllers.

Reference values and their sources:
- a plant with a transmission zero at the frequency: ``S = 1 - P Q = 1`` there for every
  feedback (algebra, no solver);
- a stable plant ``P = b z^-1`` with ``|Q| <= q`` at the frequency: ``|S| >= 1 - b q`` by the
  triangle inequality, reached by an all-pass ``Q`` of the right phase; with ``Q`` constant the
  best is ``|1 - b exp(-j w0 T)|`` (both by hand);
- the internal model principle (Francis and Wonham, Automatica 12(5), 1976): a feedback with
  poles at ``exp(+-j w0 T)`` gives ``S(z0) = 0``, so the floor on the SEA is zero; checked by
  rebuilding the controller and closing its loop with python-control;
- the error identity ``e = S (a - G F)`` against the sampled-data loop of
  ``deploy/sampled_data.py`` and the continuous physical loop of ``loop.py``, with the paper's
  designs (Yu and Zou 2017, Section 4.1) and a specification design.
"""

from __future__ import annotations

import doctest
import math

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.analysis import limits, sensitivity_floor
from sea_impedance.analysis.limits import min_sensitivity, sea_plant, tracking_error_bound
from sea_impedance.deploy import discretize
from sea_impedance.loop.sampled import sampled_frequency_response, sampled_sensitivity

P = si.PAPER_PLATFORM
SPEC = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1))
W0 = 2 * math.pi * 2.0
T = 1e-3


@pytest.fixture(scope="module")
def paper06(paper_designs):
    """The paper's K_d = 0.6 K_s design at its bounds (gamma_e = 0.033, gamma_u = 29.9)."""
    return paper_designs["stiffness-0.6"][3]


# -- the per-model program, analytic cases ------------------------------------------------

@pytest.mark.parametrize("discrete", [False, True])
def test_transmission_zero_at_the_frequency_leaves_S_at_one(discrete):
    # P(lam0) = 0, so S(lam0) = 1 - P Q = 1 whatever the feedback. The continuous plant has an
    # integrator (the program centres on a stabilizing gain), the discrete one is stable (k = 0).
    if discrete:
        c = math.cos(W0 * T)
        plant = control.tf([1.0, -2 * c, 1.0], np.polymul([1.0, 0.0, 0.0],
                                                          np.polymul([1.0, -0.999], [1.0, -0.5])), T)
    else:
        plant = control.tf([1.0, 0.0, W0**2], [1.0, 6.0, 11.0, 6.0, 0.0])
    floor = min_sensitivity(plant, 2.0, max_sensitivity=2.0, basis=8)
    assert (floor.gain == 0.0) == discrete
    np.testing.assert_allclose(floor.value, 1.0, rtol=0, atol=1e-6)


def test_gain_bound_at_the_frequency_gives_the_triangle_inequality_value():
    b, q = 0.5, 1.0
    plant = control.tf([b], [1.0, 0.0], T)                       # b z^-1, stable: k = 0
    kw = dict(max_sensitivity=2.0, max_gain=q, gain_band_hz=(1.0, 400.0), pole_hz=2.0)
    # constant Q = +-q: |1 - b exp(-j w0 T)| (by hand)
    only_constant = min_sensitivity(plant, 2.0, basis=0, **kw)
    np.testing.assert_allclose(only_constant.value, abs(1 - b * np.exp(-1j * W0 * T)), rtol=1e-6)
    values = [min_sensitivity(plant, 2.0, basis=n, **kw).value for n in (2, 4, 8, 16)]
    # never below 1 - b q (the hand frequency is a point of the gain grid), and reached
    assert min(values) >= 1 - b * q - 1e-7
    np.testing.assert_allclose(values, 1 - b * q, rtol=0, atol=1e-5)


def test_laguerre_state_space_matches_the_formula():
    theta = np.random.default_rng(1).normal(size=7)
    for dt, pole in ((None, 40.0), (T, 0.9)):
        f = np.array([0.3, 2.0, 30.0, 300.0])
        lam = np.exp(2j * np.pi * f * dt) if dt else 2j * np.pi * f
        ss = sensitivity_floor._laguerre_ss(theta, pole, dt)
        np.testing.assert_allclose(np.asarray(ss(lam)).ravel(),
                                   sensitivity_floor._laguerre(lam, 6, pole, dt) @ theta, rtol=1e-10,
                                   atol=1e-12)


# -- the SEA: no floor on |S| at one frequency ---------------------------------------------

def test_internal_model_leaves_no_sensitivity_floor_on_the_sea():
    plant = sea_plant(P, SPEC)
    q_max = 2 * SPEC.max_controller_gain * SPEC.max_sensitivity
    band = (SPEC.gain_band_hz, limits.gain_band_top_hz(SPEC))
    values = []
    for n in (4, 8, 16):
        floor = min_sensitivity(plant, 2.0, max_sensitivity=2.0, max_gain=q_max,
                                gain_band_hz=band, basis=n)
        values.append(floor.value)
        assert floor.peak_sensitivity <= 2.0 * 1.01 and floor.peak_gain <= q_max * 1.01
    assert max(values) < 1e-6
    # The feedback behind the last value, rebuilt and closed with python-control.
    C = floor.controller()
    loop = control.feedback(plant * C, 1)
    assert np.max(np.abs(loop.poles())) < 1.0
    one = control.ss([], [], [], [[1.0]], T)
    S = control.feedback(one, plant * C)
    f = np.concatenate([[2.0], np.geomspace(1e-2, 499.0, 3000)])
    s = np.abs(np.asarray(S(np.exp(2j * np.pi * f * T))).ravel())
    np.testing.assert_allclose(s[0], floor.value, rtol=0, atol=1e-6)
    assert s[1:].max() <= 2.0 * 1.01


def test_any_feedback_bound_is_zero_also_with_the_vertices():
    target = si.ImpedanceTarget.stiffness(0.6, P)
    bound = tracking_error_bound(P, target, SPEC, basis=4)
    assert len(bound.models) == 33 and bound.feedback == "any" and bound.basis == 4
    assert bound.models[0] == P
    assert np.all(bound.sensitivity < 1e-6)
    assert bound.bound_Nm < 1e-6 * abs(bound.desired_torque) * SPEC.amplitude_rad
    np.testing.assert_allclose(bound.errors_Nm.max(), bound.bound_Nm, rtol=1e-12)


# -- the error identity against the project's loops ------------------------------------------

def _controller_at(dc, z):
    return (dc.Cd @ np.linalg.solve(z * np.eye(dc.nstates) - dc.Ad, dc.Bd) + dc.Dd)[0]


@pytest.mark.parametrize("damping", [False, True])
def test_error_identity_matches_the_sampled_data_loop(paper06, damping):
    # A damping target exercises T_d = -P_d W_phi by Tustin's map; the feedback is the paper
    # design's (the loop's stability does not depend on the target).
    target = (si.ImpedanceTarget(K_d=0.6 * P.K_s, B_d=P.b_f) if damping else paper06.target)
    weights = si.Weights.paper(P, target)
    models = [P, *SPEC.uncertainty.vertices(P)[::8]]
    bound = tracking_error_bound(P, target, SPEC, models=models, feedback=paper06.controller,
                                 weights=weights)
    dc = discretize(paper06.controller, 1000.0)
    z0 = np.exp(1j * W0 * T)
    k_tau, _ = _controller_at(dc, z0)
    F = k_tau * bound.desired_torque / z0                    # z0^-1 K_tau T_d
    own = bound.sensitivity * (bound.open_loop_error - bound.actuation * F)
    loop = np.array([sampled_frequency_response(dc, [2.0], params=m, target=target,
                                                weights=weights, computation_delay=True)[0, 0]
                     for m in models])
    np.testing.assert_allclose(own, loop, rtol=1e-9, atol=0)
    S = [sampled_sensitivity(dc, [2.0], params=m, computation_delay=True)[0] for m in models]
    np.testing.assert_allclose(bound.sensitivity, S, rtol=1e-9, atol=0)
    # the best feedforward for this feedback does at least as well as the design's own
    assert bound.bound_Nm <= np.max(np.abs(loop)) * SPEC.amplitude_rad * (1 + 1e-9)


def test_error_identity_matches_the_continuous_loop(paper06):
    spec = si.ImpedanceSpec(rate_hz=None, uncertainty=si.ParameterUncertainty.uniform(0.1))
    models = [P, *spec.uncertainty.vertices(P)[::16]]
    bound = tracking_error_bound(P, paper06.target, spec, models=models,
                                 feedback=paper06.controller)
    K = paper06.controller
    k_tau = np.asarray(K(1j * W0)).reshape(2)[0]
    own = bound.sensitivity * (bound.open_loop_error
                               - bound.actuation * k_tau * bound.desired_torque)
    loop = [np.asarray(si.closed_loop_physical(paper06, params=m)(1j * W0))[2, 0] for m in models]
    np.testing.assert_allclose(own, loop, rtol=1e-9, atol=0)


def test_a_single_model_has_no_bound(paper06):
    # F = a_0 / G_0 cancels the error (and keeps Z = -T_d / (j w0) passive).
    for feedback in (None, paper06.controller):
        bound = tracking_error_bound(P, paper06.target, SPEC, models=[P], feedback=feedback,
                                     basis=4)
        assert bound.bound_Nm < 1e-9
        np.testing.assert_allclose(bound.feedforward,
                                   bound.open_loop_error[0] / bound.actuation[0], rtol=1e-6)


def test_more_models_never_lower_the_bound(paper06):
    vertices = SPEC.uncertainty.vertices(P)
    rng = np.random.default_rng(7)
    picks = rng.permutation(len(vertices))
    values = []
    for n in (2, 6, 18):
        values.append(tracking_error_bound(P, paper06.target, SPEC, feedback=paper06.controller,
                                           models=[P, *(vertices[i] for i in picks[:n])]).bound_Nm)
    assert values[0] > 0 and np.all(np.diff(values) >= -1e-12 * values[-1])


def test_passivity_at_the_hand_frequency_raises_the_bound(paper06):
    # The passivity cone is a constraint of the feedforward program: it can only raise the value;
    # a stiffness target is passive at the margin, so it does raise it.
    on = tracking_error_bound(P, paper06.target, SPEC, feedback=paper06.controller)
    band = si.ImpedanceSpec(uncertainty=SPEC.uncertainty, passivity_band_hz=(3.0, 5.0))
    off = tracking_error_bound(P, paper06.target, band, feedback=paper06.controller)
    assert on.passivity_imposed and not off.passivity_imposed
    assert on.bound_Nm > off.bound_Nm * 1.05
    e = on.sensitivity * (on.open_loop_error - on.actuation * on.feedforward)
    assert np.all(e.imag >= -1e-9 * np.abs(e).max())       # Re Z >= 0 for K_d / s + e / (s phi)


@pytest.mark.slow
def test_bound_is_below_a_specification_design():
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1),
                            verification_samples=8)
    target = si.ImpedanceTarget.stiffness(0.3, P)
    design = si.design_for_spec(P, target, spec)
    worst = design.metrics.robust["worst_tracking_error_Nm"]
    anyf = tracking_error_bound(P, target, spec, basis=8)
    given = tracking_error_bound(P, target, spec, feedback=design)
    dc = discretize(design.controller, 1000.0)
    own_S = np.array([sampled_sensitivity(dc, [2.0], params=m, computation_delay=True)[0]
                      for m in anyf.models])
    assert np.all(anyf.sensitivity <= np.abs(own_S))
    np.testing.assert_allclose(given.sensitivity, own_S, rtol=1e-9)
    assert anyf.bound_Nm <= given.bound_Nm <= worst
    # the design's own feedforward, through the identity, gives its own errors on these models
    k_tau, _ = _controller_at(dc, np.exp(1j * W0 * T))
    own = np.abs(given.sensitivity * (given.open_loop_error - given.actuation * k_tau
                                      * given.desired_torque / np.exp(1j * W0 * T))) * 2.0
    assert given.bound_Nm <= own.max() <= worst * (1 + 1e-9)


# -- error messages --------------------------------------------------------------------------

def test_bad_inputs_are_refused_with_the_fix():
    t = si.ImpedanceTarget.stiffness(0.6, P)
    cases = [
        (lambda: tracking_error_bound("paper", t, SPEC), "params must be SEAParameters, got str"),
        (lambda: tracking_error_bound(P, 0.03, SPEC), "target must be an ImpedanceTarget, got float"),
        (lambda: tracking_error_bound(P, t, {"rate_hz": 1e3}), "spec must be an ImpedanceSpec, got dict"),
        (lambda: tracking_error_bound(P, si.ImpedanceTarget(K_d=0.0), SPEC), r"the target is zero"),
        (lambda: tracking_error_bound(P, t, SPEC, models=P), "models must be a sequence of SEAParameters"),
        (lambda: tracking_error_bound(P, t, SPEC, models=[P, "x"]), r"models\[1\] is a str"),
        (lambda: tracking_error_bound(P, t, SPEC, models=[]), "models is empty"),
        (lambda: tracking_error_bound(P, t, SPEC, basis=True), "basis must be the number of Laguerre"),
        (lambda: tracking_error_bound(P, t, SPEC, basis=8.0), r"integer >= 0 such as 16; got 8.0"),
        (lambda: tracking_error_bound(P, t, SPEC, basis=-1), r"got -1"),
        (lambda: tracking_error_bound(P, t, SPEC, pole_hz=math.nan),
         r"pole_hz \(Laguerre pole, Hz\) must be finite, got nan"),
        (lambda: tracking_error_bound(P, t, SPEC, weights=1.0), "weights must be Weights, got float"),
        (lambda: tracking_error_bound(P, t, SPEC, feedback="K"), "controller must be a control.StateSpace"),
    ]
    for call, match in cases:
        with pytest.raises(si.InvalidParameterError, match=match):
            call()


def test_bad_inputs_of_the_sensitivity_program_are_refused():
    plant = sea_plant(P, SPEC)
    with pytest.raises(si.InvalidParameterError, match=r"frequency_hz \(Hz\) must be finite, got nan"):
        min_sensitivity(plant, math.nan, max_sensitivity=2.0)
    with pytest.raises(si.InvalidParameterError, match="not below the Nyquist frequency 500 Hz"):
        min_sensitivity(plant, 600.0, max_sensitivity=2.0)
    with pytest.raises(si.InvalidParameterError, match="max_gain and gain_band_hz go together"):
        min_sensitivity(plant, 2.0, max_sensitivity=2.0, max_gain=1e4)
    with pytest.raises(si.InvalidParameterError, match=r"gain_band_hz must have lo < hi, got \(30, 20\)"):
        min_sensitivity(plant, 2.0, max_sensitivity=2.0, max_gain=1e4, gain_band_hz=(30.0, 20.0))
    with pytest.raises(si.InvalidParameterError, match="plant must be a control.StateSpace or "
                                                       "TransferFunction, got list"):
        min_sensitivity([1.0], 2.0, max_sensitivity=2.0)
    with pytest.raises(si.InfeasibleSpecificationError, match=r"keeps \|S\| <= 1.01 and \|Q\|"):
        # |S| near 1 everywhere and almost no gain over 1-400 Hz cannot hold with the integrator
        min_sensitivity(plant, 2.0, max_sensitivity=1.01, max_gain=1e-6, gain_band_hz=(0.5, 400.0),
                        basis=4)


def test_docstring_examples():
    result = doctest.testmod(limits, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
