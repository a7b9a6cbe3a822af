"""The hardware stand-in and the experiments (sea_impedance.deploy.hardware, .experiment).

Reference: with every non-ideality off, the stand-in (RK4 substeps of the
continuous physics, the compiled runtime step) must reproduce the linear
sampled-data loop of ``discrete_loop`` (exact matrix exponentials, the
DiscreteController's own matrices), an independent route to the same loop.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import sea_impedance as si
from sea_impedance.cli.deploy_commands import add_deploy_commands
from sea_impedance.deploy import (
    DiscreteImpedanceController,
    HardwareConfig,
    discrete_loop,
    discretize,
    plot_experiments,
    run_experiments,
    simulate_hardware,
)
from sea_impedance.deploy.experiment import HAND_MOTION_OPTIONS
from sea_impedance.errors import InvalidParameterError


@pytest.fixture(scope="module")
def setup(paper_designs):
    """The paper's K_d = 0.6 K_s design at its bounds, discretized at 1 kHz (Tustin)."""
    params = si.PAPER_PLATFORM
    _case, target, _weights, result = paper_designs["stiffness-0.6"]
    dc = discretize(result, 1000.0, velocity_limit=params.velocity_limit)
    return params, target, result, dc


def _linear_loop(dc, params, target, n: int, delay: bool) -> np.ndarray:
    """[e, omega_d, omega_A, tau_L] of the linear sampled-data loop for 2 sin(2 pi 2 t)."""
    F, Gq, Cout, Dq = discrete_loop(dc, params=params, target=target, hand_frequency_hz=2.0,
                                    computation_delay=delay)
    s = np.zeros(F.shape[0])
    out = []
    for k in range(n):
        q = 2.0 * np.array([math.sin(4 * math.pi * k * dc.dt), math.cos(4 * math.pi * k * dc.dt)])
        out.append(Cout @ s + Dq @ q)
        s = F @ s + Gq @ q
    return np.array(out)


@pytest.mark.parametrize("delay", [False, True], ids=["no-delay", "one-sample-delay"])
def test_ideal_stand_in_matches_the_linear_sampled_data_loop(setup, delay):
    params, target, _result, dc = setup
    run = simulate_hardware(DiscreteImpedanceController(dc), params, target, si.Sinusoid(),
                            1.5, config=HardwareConfig.ideal(computation_delay=delay))
    ref = _linear_loop(dc, params, target, run.t.size, delay)
    assert_allclose(run.error, ref[:, 0], rtol=0, atol=1e-9)       # Nm
    assert_allclose(run.omega_d, ref[:, 1], rtol=0, atol=1e-9)     # rad/s
    assert_allclose(run.omega_A, ref[:, 2], rtol=0, atol=1e-9)     # rad/s
    assert_allclose(run.tau_L, ref[:, 3], rtol=0, atol=1e-9)       # Nm
    assert_allclose(run.tau_L_measured, run.tau_L, rtol=0, atol=0)
    assert np.max(np.abs(run.omega_d)) > 5.0  # a real excitation, far from zero


def test_the_delay_changes_the_loop(setup):
    """The comparison above can fail: the two loops differ by far more than its tolerance."""
    params, target, _result, dc = setup
    a = _linear_loop(dc, params, target, 1500, False)
    b = _linear_loop(dc, params, target, 1500, True)
    assert np.max(np.abs(a[:, 1] - b[:, 1])) > 1e-3


def test_quantization_and_noise(setup):
    params, target, _result, dc = setup
    ctrl = DiscreteImpedanceController(dc)
    cfg = HardwareConfig.ideal().with_changes(counts_per_revolution=28_000)
    run = simulate_hardware(ctrl, params, target, si.Sinusoid(), 0.5, config=cfg)
    q = 2 * math.pi / 28_000
    counts = run.tau_L_measured / (params.K_s * q)
    assert_allclose(counts, np.round(counts), rtol=0, atol=1e-6)
    assert_allclose(run.phi_L_measured / q, np.round(run.phi_L_measured / q), rtol=0, atol=1e-6)
    assert np.max(np.abs(run.tau_L_measured - run.tau_L)) <= params.K_s * q / 2 * (1 + 1e-9)
    noisy = HardwareConfig.ideal().with_changes(deflection_noise_std=1e-3, hand_noise_std=1e-3)
    r1 = simulate_hardware(ctrl, params, target, si.Sinusoid(), 0.5, config=noisy, seed=4)
    r2 = simulate_hardware(ctrl, params, target, si.Sinusoid(), 0.5, config=noisy, seed=4)
    r3 = simulate_hardware(ctrl, params, target, si.Sinusoid(), 0.5, config=noisy, seed=5)
    assert_allclose(r1.tau_L_measured, r2.tau_L_measured, rtol=0, atol=0)  # seeded
    assert np.max(np.abs(r1.tau_L_measured - r3.tau_L_measured)) > 1e-5
    resid = (r1.tau_L_measured - r1.tau_L) / params.K_s
    assert np.std(resid) == pytest.approx(1e-3, rel=0.15)


def test_motor_velocity_saturation(setup):
    params, target, _result, dc = setup
    cfg = HardwareConfig.ideal().with_changes(velocity_limit=3.0)
    run = simulate_hardware(DiscreteImpedanceController(dc), params, target,
                            si.Sinusoid(), 1.0, config=cfg)
    free = simulate_hardware(DiscreteImpedanceController(dc), params, target,
                             si.Sinusoid(), 1.0, config=HardwareConfig.ideal())
    assert run.max_velocity_command > 3.0                       # the controller asks for more
    assert run.max_motor_velocity < 0.6 * free.max_motor_velocity  # than the servo lets through
    # The servo clips its set-point: the same as a controller clipping its own output at
    # 3 rad/s without anti-windup (its state then ignores the clipping).
    clipped = DiscreteImpedanceController(dc, velocity_limit=3.0, antiwindup_bandwidth=0.0)
    same = simulate_hardware(clipped, params, target, si.Sinusoid(), 1.0,
                             config=HardwareConfig.ideal())
    assert_allclose(same.omega_A, run.omega_A, rtol=0, atol=1e-12)
    assert_allclose(same.tau_L, run.tau_L, rtol=0, atol=1e-12)


def test_friction_degrades_tracking(setup):
    params, target, _result, dc = setup
    ctrl = DiscreteImpedanceController(dc)
    ideal = simulate_hardware(ctrl, params, target, si.Sinusoid(), 1.0,
                              config=HardwareConfig.ideal())
    rough = simulate_hardware(ctrl, params, target, si.Sinusoid(), 1.0,
                              config=HardwareConfig.ideal().with_changes(coulomb_friction=0.02))
    assert np.max(np.abs(rough.error_true - ideal.error_true)) > 1e-4


def test_typical_defaults_stay_stable_and_close(setup):
    params, target, _result, dc = setup
    run = simulate_hardware(dc, params, target, si.Sinusoid(), 2.0)
    ideal = simulate_hardware(dc, params, target, si.Sinusoid(), 2.0,
                              config=HardwareConfig.ideal())
    assert not run.fault.any()
    assert run.max_tracking_error < 1.5 * ideal.max_tracking_error
    assert run.max_velocity_command < params.velocity_limit


def test_config_validation():
    with pytest.raises(InvalidParameterError, match=r"counts_per_revolution must be an integer"):
        HardwareConfig(counts_per_revolution=-1)
    with pytest.raises(InvalidParameterError, match=r"Use math.inf to switch the saturation off"):
        HardwareConfig(velocity_limit=-2.0)
    with pytest.raises(InvalidParameterError, match=r"unknown HardwareConfig field\(s\) \['noise'\]"):
        HardwareConfig().with_changes(noise=1.0)
    with pytest.raises(TypeError):
        HardwareConfig.ideal(True)  # type: ignore[misc]  # keyword-only


def test_default_hand_motion_of_the_experiments():
    """The experiments' multisine: peak as asked, within 0.2-5 Hz, from rest, seeded."""
    m = si.Multisine.with_peak(2.0, 5.0, seed=3, **HAND_MOTION_OPTIONS)
    t = np.linspace(0, 5.0, 20001)
    assert np.max(np.abs(m.phi_L(t))) == pytest.approx(2.0, rel=1e-3)
    assert max(m.frequencies_hz) <= 5.0 and min(m.frequencies_hz) > 0.2
    start = m.derivatives(np.array([0.0]))
    assert [float(v[0]) for v in start] == [0.0, 0.0, 0.0]   # fade-in: starts at rest
    # equal velocity per component: a_k f_k is the same for every k
    assert_allclose(m.amplitudes_rad * m.frequencies_hz,
                    m.amplitudes_rad[0] * m.frequencies_hz[0], rtol=1e-12)
    assert si.Multisine.with_peak(2.0, 5.0, seed=3, **HAND_MOTION_OPTIONS) == m
    assert si.Multisine.with_peak(2.0, 5.0, seed=4, **HAND_MOTION_OPTIONS) != m
    with pytest.raises(InvalidParameterError, match=r"spectrum must be one of"):
        si.Multisine(spectrum="pink")


def test_hardware_takes_any_scenario_or_callable(setup):
    params, target, _result, dc = setup
    ideal = HardwareConfig.ideal()
    by_scenario = simulate_hardware(dc, params, target, si.Sinusoid(), 0.2, config=ideal)
    by_callable = simulate_hardware(dc, params, target, si.Sinusoid().phi_L, 0.2, config=ideal)
    assert_allclose(by_scenario.tau_L, by_callable.tau_L, rtol=0, atol=0)
    with pytest.raises(InvalidParameterError, match=r"hand_motion must be a Scenario"):
        simulate_hardware(dc, params, target, 2.0, 0.2)  # type: ignore[arg-type]


def test_simulate_hardware_errors(setup):
    params, target, _result, dc = setup
    with pytest.raises(InvalidParameterError, match=r"shorter than one sample"):
        simulate_hardware(dc, params, target, si.Sinusoid(), 1e-5)
    with pytest.raises(InvalidParameterError, match=r"one finite value per time"):
        simulate_hardware(dc, params, target, lambda t: np.full_like(t, np.nan), 0.01)
    with pytest.raises(InvalidParameterError, match=r"controller must be"):
        simulate_hardware("K", params, target, si.Sinusoid(), 0.1)  # type: ignore[arg-type]


# -- experiments ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def report(setup):
    _params, target, result, _dc = setup
    return run_experiments(duration=0.6, seed=1,
                           extra_cases=[("custom-0.6", result)])


def test_experiment_smoke(report):
    names = [r.name for r in report.runs]
    assert names == ["stiffness-0.3", "stiffness-0.6", "stiffness-0.9", "custom-0.6"]
    for r in report.runs:
        m = r.metrics()
        assert all(np.isfinite(v) and v > 0 for v in m.values())
        assert m["max_velocity"] <= report.params.velocity_limit
        assert r.run.t.size == 600
    table = report.table()
    assert "0.0915" in table and "14.5953" in table and "0.0079" in table  # the paper's figures
    assert "custom-0.6" in table and r.paper_metrics() is None
    data = json.loads(json.dumps(report.to_dict()))
    assert data["runs"][1]["paper"]["max_velocity"] == 10.1295
    # more stiffness, less motor motion (the trend of the paper's experiments)
    v = [r.metrics()["max_velocity"] for r in report.runs[:3]]
    assert v[0] > v[1] > v[2]


def test_experiment_plot(report):
    fig = plot_experiments(report)
    axes = fig.get_axes()
    assert len(axes) == 3 * len(report.runs)
    labels = {ax.get_ylabel() for ax in axes} | {ax.get_xlabel() for ax in axes}
    assert {"torque (Nm)", "velocity (rad/s)", "hand position phi_L (rad)", "time (s)"} <= labels
    assert axes[0].get_title() == "stiffness-0.3"


def test_experiment_rejects_the_general_case_without_a_design():
    with pytest.raises(InvalidParameterError, match=r"pass it in extra_cases"):
        run_experiments(duration=0.1, cases=("general",))
    with pytest.raises(InvalidParameterError, match=r"each extra case must be a pair"):
        run_experiments(duration=0.1, cases=(), extra_cases=[("x", 1, 2)])  # type: ignore[list-item]
    with pytest.raises(InvalidParameterError, match=r"needs an ImpedanceDesign"):
        run_experiments(duration=0.1, cases=(), extra_cases=[("x", 1)])  # type: ignore[list-item]


@pytest.mark.slow
def test_experiment_command(tmp_path, capsys, monkeypatch, general_case_once):
    # The general case's W_e roll-off sweep is designed once per test run, for this and for
    # reproduce (conftest.general_case_once).
    monkeypatch.setattr("sea_impedance.workflows.reproduce.design_general_case", general_case_once)
    parser = argparse.ArgumentParser(prog="sea-impedance")
    add_deploy_commands(parser.add_subparsers(dest="command"), lambda p: None)
    args = parser.parse_args(["experiment", "--out", str(tmp_path), "--duration", "0.3",
                              "--seed", "2", "--rate", "1000"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "stiffness-0.6" in out and "stand-in / paper" in out
    for name in ("experiments.png", "experiment_stiffness-0.3.png", "experiments.json"):
        assert (tmp_path / name).stat().st_size > 1000
    data = json.loads((tmp_path / "experiments.json").read_text())
    # The three stiffness cases and the general case (designed by the W_e roll-off sweep).
    assert data["seed"] == 2 and len(data["runs"]) == 4
    assert "general" in out and (tmp_path / "experiment_general.png").stat().st_size > 1000


def test_experiment_command_without_general_case(tmp_path, capsys):
    parser = argparse.ArgumentParser(prog="sea-impedance")
    add_deploy_commands(parser.add_subparsers(dest="command"), lambda p: None)
    args = parser.parse_args(["experiment", "--out", str(tmp_path), "--duration", "0.2",
                              "--no-general", "--hand-peak", "3.0"])
    assert args.func(args) == 0
    data = json.loads((tmp_path / "experiments.json").read_text())
    assert len(data["runs"]) == 3
