"""Issue 24's industrial actuator: what a user with their own SEA met, designed for again.

K_s = 300 Nm/rad, J_A = 0.05 kg m^2, b_f = 0.5, K_pv = 10, K_iv = 200, velocity limit
6 rad/s: a joint four decades stiffer and seven times slower than the paper's. On it the
specification design failed its own loop-rate rule, every design was judged on the paper's
2 rad at 2 Hz (25 rad/s, beyond the actuator), and compare aborted on the one baseline that
cannot render the stiffness. Each test is minutes of design: the exhaustive tier.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.deploy import sampled_data_check

P = si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01, K_g=50.0,
                     velocity_limit=6.0)


@pytest.mark.slow
def test_the_loop_rate_is_a_constraint_of_the_design_on_an_industrial_actuator():
    # At K_d = 0.5 K_s, on the paper's preset motion and gain bound: the structure's poles
    # met the loop-rate rule (rate >= 2 x 5 x pole), but
    # the realized and reduced controller had a pole at 124 Hz, and the design ended in
    # "loop rate 1000 Hz is too low ... needs 1239 Hz". The rule is now a constraint of the
    # design: the round whose controller breaks it lowers the structure's poles.
    from sea_impedance.lti.discretize import NYQUIST_MARGIN

    p = P
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
                            verification_samples=8)
    messages: list[str] = []
    design = si.design_for_spec(p, si.ImpedanceTarget.stiffness(0.5, p), spec,
                                progress=messages.append)
    fastest_hz = float(np.max(np.abs(np.linalg.eigvals(np.asarray(design.controller.A))))) / (
        2 * math.pi)
    assert fastest_hz <= spec.rate_hz / (2 * NYQUIST_MARGIN)
    r = design.metrics.robust
    assert r["all_stable"] and r["all_passive"] and r["rate_hz"] == 1000.0
    assert r["worst_peak_velocity_rad_s"] <= p.velocity_limit
    # it runs at the rate: discretized by the package's rule, and stable in the sampled loop
    check = sampled_data_check(design, spec.rate_hz)
    assert check.stable
    # Whether a round's realized controller breaks the rule depends on the optimizer's path
    # (it did on 41 models, and on these 13 with multithreaded BLAS): either way the design
    # returned holds the rule.
    assert messages[-1].startswith("design round ")


@pytest.mark.slow
def test_with_the_actuators_defaults_it_is_designed_for_a_broadband_motion_it_can_make():
    # The defaults from the actuator: the paper's motion and gain bound scaled to its 6 rad/s
    # and 300 Nm/rad (amplitude 0.273 rad, gain <= 1.61 (rad/s)/Nm above 20 Hz), and, off the
    # paper's platform, a broadband 1/f motion over 0.1-5 Hz: the design minimizes its worst
    # RMS error. On the paper's 2 rad at 2 Hz (25 rad/s) the tone's error was 13-19 %.
    spec = si.ImpedanceSpec.for_actuator(
        P, uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
        verification_samples=8)
    design = si.design_for_spec(P, si.ImpedanceTarget.stiffness(0.5, P), spec)
    m, r = design.metrics, design.metrics.robust
    assert m.amplitude_rad == pytest.approx(0.2727, rel=1e-3) and r["motion_band_hz"] == [0.1, 5.0]
    # 1.98 % measured (BLAS- and path-dependent: a margin to 2.5 %)
    assert r["worst_motion_error_percent"] < 2.5, m.summary()
    assert r["all_stable"] and r["all_passive"]
    assert r["worst_motion_velocity_rad_s"] <= P.velocity_limit
    assert "broadband motion 0.1-5 Hz (1/f): worst RMS error" in m.summary()
    # the tone is reported beside it
    assert m.tracking_error_percent < 5.0


@pytest.mark.slow
def test_compare_keeps_every_row_and_the_reason_of_a_controller_it_cannot_make():
    from sea_impedance.cli.design_commands import comparison_table
    from sea_impedance.workflows.compare import compare_controllers

    target = si.ImpedanceTarget.stiffness(0.5, P)
    spec = si.ImpedanceSpec.for_actuator(
        P, uncertainty=si.ParameterUncertainty.uniform(0.1, ("K_s",)), verification_samples=2)
    rows = compare_controllers(P, target, spec)
    by = {r.controller: r for r in rows}
    # K_d = 150 Nm/rad is above K_s K_iv / (K_iv + K_s) = 120: the passivity rule has no gains
    for name in ("PI cascade, passivity-rule gains",
                 "PI cascade, passivity-rule gains, tuned for the spec"):
        assert math.isnan(by[name].tracking_error_Nm)
        assert by[name].note.startswith("not designed: no PI torque gains render K_d = 150")
    spec_row = by["specification design"]
    assert spec_row.all_stable and spec_row.all_passive
    assert spec_row.worst_model_velocity_rad_s <= P.velocity_limit
    # the design minimizes the worst RMS error on the broadband motion: the best of the
    # controllers that are passive on every model
    assert spec_row.worst_motion_error_Nm == min(
        r.worst_motion_error_Nm for r in rows if r.kind != "limit" and r.all_passive)
    text = comparison_table(rows, spec, P.velocity_limit, "K_d=0.5K_s")
    assert "0.272727 rad at 2 Hz" in text and text.count("not designed: no PI torque gains") == 2
