"""loop_rate_needed: the lowest loop rate at which a controller keeps its continuous figures.

Checked against an independent path: ``sampled_data_check`` closes the sampled-data loop
(exact ZOH discretization of the SEA, one sample of computation delay) and gives the 2 Hz
error and velocity peaks and the loop's spectral radius. At the rate returned the criteria
hold there; at the candidate rate just below they do not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.analysis.robust import LOOP_RATES_HZ
from sea_impedance.design import baselines
from sea_impedance.design.value import make_design
from sea_impedance.errors import InvalidParameterError
from sea_impedance.loop.sampled import sampled_data_check
from sea_impedance.lti.discretize import minimum_rate_hz

P = si.PAPER_PLATFORM


@pytest.fixture(scope="module")
def cascade():
    """The PI torque cascade with kinematic feedforward, practitioner's gains, at 0.3 K_s: a
    controller whose figures, not the Nyquist rule, set the rate."""
    target = si.paper_case("stiffness-0.3").target(P)
    kp = 0.5 * P.K_pv / P.J_A / P.K_s
    K = baselines.cascade_pi(P, target, kp=kp, ki=10 * kp, feedforward=True)
    return make_design(P, target, si.Weights.paper(P, target), K, solver_name="baseline",
                       solver_status="given")


@pytest.fixture(scope="module")
def paper_design():
    case = si.paper_case("stiffness-0.6")
    return si.design_impedance_controller(P, case.target(P), gamma_e=case.gamma_e,
                                          gamma_u=case.gamma_u)


def _keeps(design, rate: float) -> bool:
    """The criteria of loop_rate_needed, from sampled_data_check (passivity left to the
    robust tests: these controllers stay passive at every rate tried)."""
    c = sampled_data_check(design, rate, computation_delay=True)
    desired = 2.0 * design.target.K_d      # |K_d/s * s phi| for a pure stiffness, 2 rad
    return (c.stable and c.discrete_max_error <= c.continuous_max_error + 0.01 * desired
            and c.discrete_max_velocity_command <= 1.1 * c.continuous_max_velocity_command)


def test_the_rate_returned_keeps_the_figures_and_the_one_below_does_not(paper_design):
    rate = si.loop_rate_needed(paper_design)
    assert rate in LOOP_RATES_HZ and rate >= minimum_rate_hz(paper_design.controller)
    assert _keeps(paper_design, rate)
    below = [r for r in LOOP_RATES_HZ if minimum_rate_hz(paper_design.controller) <= r < rate]
    if below:
        assert not _keeps(paper_design, below[-1])


def test_on_a_fine_ladder_the_rate_is_where_the_figures_start_to_hold(cascade):
    ladder = tuple(float(r) for r in range(100, 4000, 20))
    rate = si.loop_rate_needed(cascade, rates_hz=ladder)
    assert minimum_rate_hz(cascade.controller) + 20 < rate < 4000
    assert _keeps(cascade, rate)
    assert not _keeps(cascade, rate - 20)


def test_a_looser_tolerance_never_needs_a_faster_loop(paper_design):
    strict = si.loop_rate_needed(paper_design, error_tolerance=0.001)
    loose = si.loop_rate_needed(paper_design, error_tolerance=0.05)
    assert loose <= si.loop_rate_needed(paper_design) <= strict


def test_no_candidate_fast_enough_gives_infinity(paper_design):
    """A rate below the controller's Nyquist rule is skipped, not tried."""
    slow = 0.5 * minimum_rate_hz(paper_design.controller)
    assert si.loop_rate_needed(paper_design, rates_hz=(slow,)) == math.inf


@pytest.mark.parametrize("kwargs, message", [
    ({"rates_hz": ()}, r"rates_hz must be a non-empty tuple of loop rates in Hz"),
    ({"rates_hz": (1000.0, -5.0)}, r"rates_hz"),
    ({"rates_hz": (np.nan,)}, r"rates_hz"),
    ({"error_tolerance": -0.1}, r"error_tolerance"),
    ({"velocity_tolerance": np.inf}, r"velocity_tolerance"),
])
def test_bad_input_is_named(paper_design, kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        si.loop_rate_needed(paper_design, **kwargs)


# -- the paper's method off the paper's platform: W_e's bandwidth fitted to the loop rate --

SEA_300 = P.replace(J_A=0.05, b_f=0.5, K_s=300.0, K_pv=10.0, K_iv=200.0, velocity_limit=6.0,
                    r=0.05, K_g=1.0)


@pytest.fixture(scope="module")
def fitted_and_first():
    """K_d = 0.6 K_s on a 300 Nm/rad SEA: the default design (fitted to 1 kHz) and the first
    one, with Table 1 scaled to the actuator and no fitting (rate_hz=None)."""
    target = si.ImpedanceTarget(K_d=0.6 * SEA_300.K_s)
    return (si.design_impedance_controller(SEA_300, target),
            si.design_impedance_controller(SEA_300, target, rate_hz=None))


def test_the_default_mixed_design_runs_at_its_loop_rate_and_tracks_better(fitted_and_first):
    fitted, first = fitted_and_first
    # The first design needs about 600 Hz: the rate leaves room, and the fitted bandwidth
    # uses it (the error goes about as one over W_e's bandwidth).
    assert minimum_rate_hz(first.controller) < 700.0
    assert 0.8 * 1000.0 <= minimum_rate_hz(fitted.controller) <= 1000.0
    assert fitted.metrics.tracking_error_Nm < 0.85 * first.metrics.tracking_error_Nm
    assert fitted.metrics.stable and fitted.metrics.passivity_margin_deg >= 0.0
    note = fitted.notes[-1]
    assert note.startswith("W_e's bandwidth fitted to the 1000 Hz loop") and "kept" in note
    # its weights are Table 1's but for the bandwidth: the design file carries them
    w0 = -float(np.asarray(fitted.weights.W_e.A)[0, 0]) / 0.005     # pole at eps * omega_0
    assert w0 > 1.2 * -float(np.asarray(first.weights.W_e.A)[0, 0]) / 0.005


def test_a_slower_loop_gets_a_slower_controller():
    target = si.ImpedanceTarget(K_d=0.6 * SEA_300.K_s)
    slow = si.design_impedance_controller(SEA_300, target, rate_hz=400.0)
    assert minimum_rate_hz(slow.controller) <= 400.0
    assert "fitted to the 400 Hz loop" in slow.notes[-1]
