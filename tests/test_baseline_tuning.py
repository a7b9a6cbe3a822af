"""tune_baseline: the baselines' gains chosen under the specification, checked independently."""

from __future__ import annotations

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.design import baselines as bl
from sea_impedance.design.tuning import BASELINE_KINDS, tune_baseline

P = si.PAPER_PLATFORM
TARGET = si.ImpedanceTarget.stiffness(0.6, P)
# the issue-9 platform spec: +-10 %, 1 kHz with one sample of delay, the paper's velocity
SPEC = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1),
                        max_velocity_rad_s=9.811, verification_samples=0)


@pytest.fixture(scope="module", params=sorted(BASELINE_KINDS))
def tuned(request):
    return tune_baseline(request.param, P, TARGET, SPEC)


def test_the_tuned_gains_meet_the_spec_on_every_design_model(tuned):
    assert tuned.feasible and tuned.violation == 0.0
    design = si.make_design(P, TARGET, si.Weights.paper(P, TARGET), tuned.controller)
    report = si.robust_analysis(design, spec=SPEC)       # independent of the tuner's grid
    assert report.all_stable and report.all_passive
    assert report.worst("peak_sensitivity")[0] <= 2.0 * 1.01
    assert report.nominal.worst("peak_velocity_rad_s") <= 9.811 * 1.001
    worst = report.worst("tracking_error_Nm")[0]
    assert worst == pytest.approx(tuned.worst_error_Nm, rel=0.02)


def test_the_passivity_rule_gains_stay_inside_the_rule(tuned):
    if tuned.kind != "passivity-rule":
        pytest.skip("the rule bounds the passivity-rule baseline only")
    g = tuned.gains
    kp = 2 * np.pi * g["torque_bandwidth_hz"] / P.K_s
    limit = bl.passivity_rule_ki_limit(P, TARGET, kp)
    ki = bl.passivity_rule_gains(P, TARGET, torque_bandwidth_hz=g["torque_bandwidth_hz"],
                                 safety_factor=g["safety_factor"]).ki
    assert 0.0 < ki <= limit and 0.0 < g["safety_factor"] < 1.0


def test_bad_input_is_refused():
    with pytest.raises(si.InvalidParameterError, match=r"unknown baseline kind 'lqr'"):
        tune_baseline("lqr", P, TARGET)
    with pytest.raises(si.InvalidParameterError, match=r"spec must be an ImpedanceSpec"):
        tune_baseline("dob", P, TARGET, {"rate_hz": 1000})  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"unknown tuning method 'bfgs'"):
        tune_baseline("dob", P, TARGET, method="bfgs")


def test_the_global_search_is_no_better_than_the_local_one_it_checks(tuned):
    """The fairness check of the comparison, cut short: differential evolution over the
    whole box (a few generations) finds no gains more than 5 % better than Nelder-Mead's
    (benchmarks/bench_tuning_fairness.py runs it to convergence on every case)."""
    if tuned.kind != "passivity-rule":
        pytest.skip("two free numbers: the cheapest global search")
    glob = tune_baseline(tuned.kind, P, TARGET, SPEC, method="global", max_evaluations=4)
    assert glob.evaluations > 40 + 1
    assert glob.worst_error_Nm >= 0.95 * tuned.worst_error_Nm or not glob.feasible
