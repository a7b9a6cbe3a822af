"""The judge's grid (loop.ModelGrid) against the loops it stands for, built independently.

The specification design and the baseline tuner optimize ModelGrid's figures; the
verification judges with the physical loop's state space (continuous) and the
sampled-data loop's state space with the hand as an exosystem (loop/sampled.py). Here
the grid's two loops must equal those, frequency by frequency, to 1e-9: the design
optimizes exactly what it is judged on. The last test feeds one controller through
every consumer (robust analysis, the design value's metrics, compare's row, the
specification design's objective; the tuner's is the test above it) and gets the same
figures to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import ImpedanceTarget, SEAParameters, Weights
from sea_impedance.design.baselines import cascade_pi
from sea_impedance.design.tuning import tune_baseline
from sea_impedance.loop import ModelGrid, closed_loop_physical
from sea_impedance.loop.sampled import (
    sampled_frequency_response,
    sampled_response_function,
    sampled_sensitivity,
    sampled_sensitivity_function,
)
from sea_impedance.lti import freqresp
from sea_impedance.lti.discretize import discretize
from sea_impedance.model.spec import ImpedanceSpec, ParameterUncertainty

P = SEAParameters.paper()
TARGETS = [
    pytest.param(ImpedanceTarget.stiffness(0.6, P), id="stiffness"),
    # W_phi = (500 / (s + 500))^2: the desired torque is filtered, continuous and discrete.
    pytest.param(ImpedanceTarget(M_d=0.002, B_d=0.05, K_d=0.3 * P.K_s), id="mass-spring-damper"),
]


def _controller(target):
    return cascade_pi(P, target, kp=400.0, ki=4000.0)


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("delay", [True, False], ids=["delay", "no-delay"])
def test_the_grid_is_the_sampled_data_loop_and_the_continuous_one(target, delay):
    spec = ImpedanceSpec(rate_hz=1000.0, computation_delay=delay,
                         uncertainty=ParameterUncertainty.uniform(0.1))
    weights = Weights.paper(P, target)
    models = [P, P.replace(J_A=1.1 * P.J_A, K_s=0.9 * P.K_s)]
    grid = ModelGrid(models, target, weights, spec)
    K = _controller(target)
    sampled, continuous = grid.loops(*grid.controller_responses(K))
    dc = discretize(K, spec.rate_hz)
    for m, p in enumerate(models):
        # rows [e, omega_d, omega_A, tau_L] per unit phasor at the sample instants
        ref = sampled_frequency_response(dc, grid.f, params=p, target=target, weights=weights,
                                         computation_delay=delay)
        for got, col in ((sampled.e[m], 0), (sampled.omega_d[m], 1), (sampled.tau_L[m], 3)):
            assert_allclose(got, ref[:, col], rtol=1e-9, atol=1e-9 * np.max(np.abs(ref[:, col])))
        cl = closed_loop_physical(K, params=p, target=target, weights=weights)
        G = freqresp(cl, grid.s)[:, :, 0]   # from phi_L to [tau_L, tau_d, e, omega_d, omega_A]
        for got, col in ((continuous.tau_L[m], 0), (continuous.e[m], 2),
                         (continuous.omega_d[m], 3)):
            assert_allclose(got, G[:, col], rtol=1e-9, atol=1e-9 * np.max(np.abs(G[:, col])))
    # The delay matters at the top of the band, so the check above is not vacuous.
    assert np.max(np.abs(sampled.tau_L[0] - continuous.tau_L[0])) > 1e-3 * np.max(
        np.abs(continuous.tau_L[0]))


def test_the_loop_assembled_once_answers_point_by_point_as_on_the_grid():
    """The robust judge's refinements call the assembled loop (and the sampled sensitivity) one
    frequency at a time: each answer is the vectorized call's, and a frequency at or above
    Nyquist is refused."""
    from sea_impedance.errors import InvalidParameterError
    target = ImpedanceTarget(M_d=0.002, B_d=0.05, K_d=0.3 * P.K_s)
    weights = Weights.paper(P, target)
    dc = discretize(_controller(target), 1000.0)
    f = np.array([0.1, 2.0, 37.0, 480.0])
    whole = sampled_frequency_response(dc, f, params=P, target=target, weights=weights,
                                       computation_delay=True)
    respond = sampled_response_function(dc, params=P, target=target, weights=weights,
                                        computation_delay=True)
    for k, fk in enumerate(f):
        assert_allclose(respond(fk)[0], whole[k], rtol=1e-10, atol=1e-12 * np.max(np.abs(whole[k])))
    with pytest.raises(InvalidParameterError, match=r"below the Nyquist frequency 500 Hz, got "
                                                    r"500\.0"):
        respond(500.0)
    S_whole = sampled_sensitivity(dc, f, params=P, computation_delay=True)
    S = sampled_sensitivity_function(dc, params=P, computation_delay=True)
    for k, fk in enumerate(f):
        assert_allclose(S(fk)[0], S_whole[k], rtol=1e-10)


def test_the_design_models_are_the_nominal_the_vertices_and_interior_draws():
    spec = ImpedanceSpec(uncertainty=ParameterUncertainty.uniform(0.1, ("J_A", "K_s")))
    target = ImpedanceTarget.stiffness(0.6, P)
    grid = ModelGrid.for_design(P, target, Weights.paper(P, target), spec)
    assert grid.models[0] == P and len(grid.models) == 1 + 4 + 8
    corners = {(round(p.J_A / P.J_A, 9), round(p.K_s / P.K_s, 9)) for p in grid.models[1:5]}
    assert corners == {(a, b) for a in (0.9, 1.1) for b in (0.9, 1.1)}
    assert all(0.9 <= p.J_A / P.J_A <= 1.1 and 0.9 <= p.K_s / P.K_s <= 1.1
               for p in grid.models[5:])


@pytest.mark.parametrize("band", [(0.1, 5.0), (0.37, 2.9), (0.0, 5.0)])
def test_the_passivity_band_edges_are_grid_points(band):
    """The judge reads the margin from the band's lower edge up; the design's grid must
    hold that edge too. Its first band point was 0.1023 Hz for a 0.1-5 Hz band (the edge
    was dropped), so on a stiffness target, whose margin is least at the lowest frequency,
    a margin asked for came out 0.977 times itself and the design could not meet it."""
    spec = ImpedanceSpec(passivity_band_hz=band)
    target = ImpedanceTarget.stiffness(0.6, P)
    grid = ModelGrid([P], target, Weights.paper(P, target), spec)
    in_band = grid.f[grid.band]
    assert in_band[0] == pytest.approx(max(band[0], 1e-3), rel=1e-12)
    assert in_band[-1] == pytest.approx(band[1], rel=1e-12)


def test_the_tuner_judges_on_the_grid_it_reports():
    # The tuned baseline's reported worst error is the grid's figure for its controller, on
    # the design models (nominal, vertices and interior draws) of the same specification.
    target = ImpedanceTarget.stiffness(0.6, P)
    spec = ImpedanceSpec(uncertainty=ParameterUncertainty.uniform(0.05, ("K_s",)))
    tuned = tune_baseline("cascade", P, target, spec, scales=(1.0,), screen=0,
                          max_evaluations=15)
    grid = ModelGrid.for_design(P, target, Weights.paper(P, target), spec)
    fig = grid.controller_figures(tuned.controller, spec.passivity_margin_deg)
    assert tuned.worst_error_Nm == pytest.approx(float(np.max(fig.error_Nm)), rel=1e-12)
    assert tuned.evaluations > 1


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("delay", [True, False], ids=["delay", "no-delay"])
def test_the_grid_poles_are_the_loops_poles(target, delay):
    # Against the physical loop's state space (continuous) and the sampled-data loop's
    # transition matrix (loop/sampled.py), whose other poles (the desired-torque filter's)
    # are faster: the slowest decay is the same.
    from sea_impedance.loop.sampled import sampled_spectral_radius

    spec = ImpedanceSpec(rate_hz=1000.0, computation_delay=delay)
    weights = Weights.paper(P, target)
    models = [P, P.replace(J_A=1.1 * P.J_A, K_s=0.9 * P.K_s), P.replace(K_pv=0.5 * P.K_pv)]
    grid = ModelGrid(models, target, weights, spec)
    radii = []
    for kp in (400.0, 40000.0):            # a stable loop, and an unstable one
        K = cascade_pi(P, target, kp=kp, ki=10 * kp)
        real, radius = grid.controller_poles(K)
        radii.append(radius)
        dc = discretize(K, spec.rate_hz)
        for m, p in enumerate(models):
            cl = closed_loop_physical(K, params=p, target=target, weights=weights)
            want = float(np.max(np.linalg.eigvals(np.asarray(cl.A)).real))
            assert real[m] == pytest.approx(want, rel=1e-9, abs=1e-9)
            want = sampled_spectral_radius(dc, params=p, target=target, weights=weights,
                                           computation_delay=delay)
            assert radius[m] == pytest.approx(want, rel=1e-9)
    assert np.max(radii[0]) < 1.0 < np.max(radii[1])


@pytest.mark.parametrize("rate_hz", [None, 1000.0], ids=["continuous", "1kHz"])
def test_one_controller_through_every_path_gives_the_same_figures(rate_hz):
    # The one judge: a controller's error and velocity at the hand tone, per model, are the
    # same figures whichever consumer asks: the robust analysis (the worse of its
    # continuous loop and its sampled-data loop, each built by state space), the metrics of
    # the design value (the continuous physical loop), compare's table row, and the
    # objective the specification design optimizes for its own structure's controller.
    from sea_impedance.analysis.robust import robust_analysis
    from sea_impedance.design.spec import _STARTS, _Problem
    from sea_impedance.design.value import make_design
    from sea_impedance.workflows.compare import _row

    target = ImpedanceTarget.stiffness(0.6, P)
    weights = Weights.paper(P, target)
    spec = ImpedanceSpec(rate_hz=rate_hz, uncertainty=ParameterUncertainty.uniform(
        0.1, ("J_A", "K_s")), verification_samples=3)
    K = _controller(target)
    design = make_design(P, target, weights, K, kind="baseline")
    report = robust_analysis(design, spec=spec)
    models = [c.params for c in report.models]
    grid = ModelGrid(models, target, weights, spec)
    fig = grid.controller_figures(K)
    assert len(models) == 1 + 4 + 3
    assert_allclose(fig.error_Nm, [c.worst("tracking_error_Nm") for c in report.models],
                    rtol=1e-9)
    assert_allclose(fig.velocity_rad_s, [c.worst("peak_velocity_rad_s") for c in report.models],
                    rtol=1e-9)
    nominal = ModelGrid(models[:1], target, weights, ImpedanceSpec(rate_hz=None))
    assert design.metrics.tracking_error_Nm == pytest.approx(
        float(nominal.controller_figures(K).error_Nm[0]), rel=1e-9)
    row = _row("cascade", "baseline", design, spec, 0.0, None)
    assert row.worst_model_error_Nm == pytest.approx(float(np.max(fig.error_Nm)), rel=1e-9)
    assert row.tracking_error_Nm == design.metrics.tracking_error_Nm
    # the broadband motion's figures (RMS error, peak-velocity bound over its lines) too
    broad = ImpedanceSpec(rate_hz=rate_hz, uncertainty=spec.uncertainty, verification_samples=3,
                          motion_band_hz=(0.1, 5.0), amplitude_rad=0.5)
    report_b = robust_analysis(design, spec=broad)
    fig_b = ModelGrid(models, target, weights, broad).controller_figures(K)
    assert [c.params for c in report_b.models] == models
    assert_allclose(fig_b.motion_error_Nm, [c.worst("motion_error_Nm") for c in report_b.models],
                    rtol=1e-9)
    assert_allclose(fig_b.motion_velocity_rad_s,
                    [c.worst("motion_velocity_rad_s") for c in report_b.models], rtol=1e-9)
    assert report_b.motion_torque_Nm == pytest.approx(fig_b.motion_torque_Nm, rel=1e-9)
    assert fig_b.broadband and np.array_equal(fig_b.objective_error_Nm, fig_b.motion_error_Nm)
    # the specification design's objective is the judge's figure of the controller it realizes
    problem = _Problem(P, target, spec, grid)
    start = _STARTS[0]
    x = np.array([np.log(v) for v in start[:5]] + [start[5], np.log(start[6])])
    rows, _, _ = problem.responses(x)
    judged = grid.controller_figures(problem.controller(x))
    assert_allclose(rows[:, 0], judged.error_Nm, rtol=1e-9)
    assert_allclose(rows[:, 3], judged.velocity_rad_s, rtol=1e-9)


@pytest.mark.parametrize("rate", [0, -1000.0, float("nan")])
def test_the_held_sea_refuses_a_rate_that_is_not_positive(rate):
    from sea_impedance.errors import InvalidParameterError
    from sea_impedance.loop.sampled import held_sea

    with pytest.raises(InvalidParameterError, match=r"rate_hz \(Hz\) must be (positive|finite)"):
        held_sea(P, rate)
