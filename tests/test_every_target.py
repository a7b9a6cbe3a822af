"""Every target on every actuator designs, with honest messages and metrics (issue 7).

Damping targets (B_d > 0, M_d = 0) make D_yw rank deficient: e + tau_L = tau_d
is a noise-free measurement of the filtered hand motion, so the LMI solution
is unbounded and the plain solve fails; the regularized solve must return a
controller verified on the plant as given. Every returned controller is
re-checked here independently (lft, eigenvalues, dense sweep, Lyapunov), and
its metrics against a time simulation.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sea_impedance as si
from sea_impedance.cli import main
from sea_impedance.design.impedance_plant import build_impedance_plant
from sea_impedance.model.paper import paper_bounds

PAPER = si.SEAParameters.paper()
# An industrial SEA five orders of magnitude stiffer than the paper's cable SEA: K_s =
# 5000 Nm/rad, J_A = 1 kg m^2, a velocity loop of the same bandwidth ratios as Table 1
# (K_pv/J_A ~ 66 rad/s, K_iv/K_pv ~ 30 rad/s) and a motor limited to 3 rad/s.
INDUSTRIAL = PAPER.replace(J_A=1.0, b_f=5.0, K_s=5000.0, K_pv=66.0, K_iv=1950.0,
                           velocity_limit=3.0)


def _target(params, kd, bd=0.0, md=0.0):
    return si.ImpedanceTarget(K_d=kd * params.K_s, B_d=bd * params.b_f, M_d=md * params.J_A)


@pytest.mark.parametrize("kd, bd, gamma_e, gamma_u", [
    (0.9, 0.5, None, 43.4),    # the examples that raised SolverError
    (0.0, 1.0, None, 43.4),    # a pure virtual damper
    (0.6, 1.0, 2.0, None),     # the lowest H-infinity norm reachable is about 1.31
])
def test_damping_targets_design_on_the_paper_platform(recheck, kd, bd, gamma_e, gamma_u):
    target = _target(PAPER, kd, bd)
    res = si.design_impedance_controller(PAPER, target, gamma_e=gamma_e, gamma_u=gamma_u)
    plant = build_impedance_plant(PAPER, target)
    recheck(plant, res, hinf_bound=gamma_e or res.certified_hinf,
            h2_bound=gamma_u or res.certified_h2)
    assert any("regularized" in note for note in res.notes)
    # The H-infinity optimum of a damping target is set near the W_phi cutoff, where the
    # actuator cannot follow B_d s W_phi: |B_d s W_phi| peaks at B_d * 500 / 2 Nm/rad.
    assert res.hinf_norm >= 0.9 * target.B_d * 500 / 2


def test_damping_target_minimum_is_not_worse_than_any_tried_regularization():
    # The pure damper's H-infinity optimum under gamma_u = 43.4 (mixed, common Lyapunov
    # matrix): the regularized solves at eps = 1e-2 ... 1e-6 all reach 1.4853-1.4856, the
    # noise-free bound |B_d s W_phi| + K_s W_n W_e at high frequency is about 1.48.
    res = si.design_impedance_controller(PAPER, _target(PAPER, 0.0, 1.0), gamma_u=43.4)
    assert 1.47 <= res.hinf_norm <= 1.4856 * 1.002


@pytest.mark.slow
def test_damping_target_below_what_is_reachable_names_the_verified_best():
    with pytest.raises(si.InfeasibleSpecificationError,
                       match=r"no controller was found that meets gamma_e=0\.2 .*the lowest "
                             r"H-infinity norm found is [0-9.]+, reached by a verified "
                             r"controller .*Raise gamma_e\.") as info:
        si.design_impedance_controller(PAPER, _target(PAPER, 0.6, 1.0), gamma_e=0.2)
    best = info.value.best_achievable
    assert info.value.quantity == "gamma_e"
    assert best is not None and best > 0.2
    # Honest: the best value named is reached (and then met) by a design.
    res = si.design_impedance_controller(PAPER, _target(PAPER, 0.6, 1.0), gamma_e=2 * best)
    assert res.hinf_norm <= 2 * best * (1 + 1e-6)


@pytest.mark.parametrize("kd, bd, md", [(0.3, 0.0, 0.0), (0.9, 0.0, 0.0), (1.2, 0.0, 0.0),
                                        (0.9, 0.5, 0.1)])
def test_industrial_actuator_designs_with_derived_bounds(recheck, kd, bd, md):
    target = _target(INDUSTRIAL, kd, bd, md)
    # The bounds derived from the actuator (the bandwidth's fit to the loop rate, which
    # designs two or three times, is tests/test_loop_rate.py's)
    res = si.design_impedance_controller(INDUSTRIAL, target, rate_hz=None)
    recheck(build_impedance_plant(INDUSTRIAL, target, res.weights), res, hinf_bound=res.gamma_inf,
            h2_bound=res.certified_h2)
    assert res.notes[0].startswith("no bounds given: gamma_e = ")
    assert "lowest H-infinity norm this actuator and target reach" in res.notes[0]
    assert res.metrics is not None and res.metrics.stable


def test_paper_bounds_only_on_the_paper_platform():
    target = _target(PAPER, 0.6)
    assert paper_bounds(PAPER, target) == (0.033, 29.9)
    assert paper_bounds(PAPER.replace(K_s=0.1), _target(PAPER.replace(K_s=0.1), 0.6)) \
        is None
    res = si.design_impedance_controller(PAPER, target)
    assert res.notes[0] == "no bounds given: the paper's bounds for its case (gamma_e=0.033, " \
                           "gamma_u=29.9)"


def test_every_design_carries_metrics_that_match_a_simulation():
    target = _target(PAPER, 0.6)
    res = si.design_impedance_controller(PAPER, target, gamma_e=0.033, gamma_u=29.9)
    m = res.metrics
    sim = si.simulate(res, si.Sinusoid(), duration=20.0).metrics()   # the design alone
    np.testing.assert_allclose(m.tracking_error_Nm, sim.max_tracking_error, rtol=0.01)
    np.testing.assert_allclose(m.peak_velocity_rad_s, sim.max_velocity_command, rtol=0.01)
    text = res.summary()
    for piece in ("tracking error", "% of the", "worst over 0-5 Hz", "velocity command",
                  "limit 44 rad/s", "passivity margin"):
        assert piece in text


def test_a_design_that_breaks_passivity_says_so():
    res = si.design_impedance_controller(PAPER, _target(PAPER, 1.5), gamma_u=43.4)
    assert not res.metrics.passive_ok
    assert any("not passive in 0-5 Hz" in w for w in res.metrics.warnings())
    assert "warning: not passive" in res.summary()


# ------------------------------------------------------------------------- CLI


def test_cli_design_json_carries_the_metrics(tmp_path, capsys):
    out = tmp_path / "K.json"
    assert main(["design", "--kd-fraction", "0.9", "--bd-fraction", "0.5", "--gamma-u", "43.4",
                 "--out", str(out)]) == 0
    payload = json.loads(out.read_text())
    for key in ("tracking_error_Nm", "tracking_error_percent", "worst_band_error_Nm",
                "peak_velocity_rad_s", "passivity_margin_deg"):
        assert isinstance(payload["metrics"][key], float), key
    assert payload["bounds"]["gamma_u"] == 43.4
    assert "tracking error" in capsys.readouterr().out


def test_cli_strict_fails_a_design_with_warnings(capsys):
    assert main(["design", "--kd-fraction", "1.5", "--gamma-u", "43.4", "--strict"]) == 3
    captured = capsys.readouterr()
    assert "warning: not passive" in captured.out
    assert "--strict: 1 warning(s)" in captured.err


def test_cli_params_without_bounds_derives_them(tmp_path, capsys):
    toml = tmp_path / "my_sea.toml"
    toml.write_text("\n".join(f"{k} = {v!r}" for k, v in INDUSTRIAL.to_dict().items()) + "\n")
    assert main(["design", "--params", str(toml), "--kd-fraction", "0.6"]) == 0
    text = capsys.readouterr().out
    assert "note: no bounds given: gamma_e = 1.5 x the lowest H-infinity norm" in text
    assert "0.033" not in text


# ------------------------------------------------------------------------- properties


FACTOR = st.sampled_from([0.3, 1.0, 3.0])


@pytest.mark.slow
def test_random_actuators_and_targets_design_or_say_why(recheck):
    """Random actuators (Table 1 x 0.3..3 per field, or the industrial SEA) and targets
    with stiffness, damping and inertia: a verified controller or a package error with a
    reason, never anything else."""
    outcomes = []

    @settings(max_examples=10, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(base=st.sampled_from(["paper", "industrial"]), f=st.tuples(*[FACTOR] * 5),
           kd=st.sampled_from([0.0, 0.3, 0.9, 1.2]), bd=st.sampled_from([0.0, 0.5, 2.0]),
           md=st.sampled_from([0.0, 0.1]))
    def check(base, f, kd, bd, md):
        p0 = PAPER if base == "paper" else INDUSTRIAL
        p = p0.replace(J_A=p0.J_A * f[0], b_f=p0.b_f * f[1], K_s=p0.K_s * f[2],
                       K_pv=p0.K_pv * f[3], K_iv=p0.K_iv * f[4])
        target = _target(p, kd, bd, md)
        if target.K_d == target.B_d == target.M_d == 0.0:
            return
        weights = si.Weights.paper(p, target)
        try:
            res = si.design_impedance_controller(p, target, weights=weights)
        except si.SeaImpedanceError as exc:
            assert len(str(exc)) > 40, str(exc)
            outcomes.append(False)
            return
        recheck(build_impedance_plant(p, target, weights), res, hinf_bound=res.gamma_inf,
                h2_bound=res.certified_h2)
        assert res.metrics is not None
        outcomes.append(True)

    check()
    assert sum(outcomes) >= 0.8 * len(outcomes), outcomes
