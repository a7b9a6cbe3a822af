"""The convex correction of the specification design's feedforward (design/feedforward.py).

Checked independently of its algebra: the Laguerre basis against its defining integrals, and
the corrected controller, realized and judged by the judge's grid (ModelGrid, which knows
nothing of the correction), against the program's own figures: its worst error is the one the
program claims, below the uncorrected design's, and every constraint the design holds still
holds (passivity with the margin, velocity, gain).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import sea_impedance as si
from sea_impedance.design import spec as design_spec
from sea_impedance.design.feedforward import laguerre
from sea_impedance.loop import ModelGrid

INDUSTRIAL = si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01,
                              K_g=50.0, velocity_limit=6.0)


def test_the_laguerre_functions_are_orthonormal_on_the_imaginary_axis():
    phi = laguerre(3.0, 3)
    for i in range(3):
        for j in range(3):
            def integrand(w, i=i, j=j):
                s = np.array([1j * w])
                return float((phi[i](s) * np.conj(phi[j](s))).real[0]) / (2 * math.pi)
            value = 2 * quad(integrand, 0.0, np.inf, limit=400)[0]
            assert value == pytest.approx(1.0 if i == j else 0.0, abs=1e-6)


def test_the_corrected_feedforward_is_what_the_judge_sees():
    p = INDUSTRIAL
    target = si.ImpedanceTarget.stiffness(0.6, p)
    spec = si.ImpedanceSpec.for_actuator(
        p, uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")))
    grid = ModelGrid.for_design(p, target, si.Weights.for_actuator(p, target), spec)
    problem = design_spec._Problem(p, target, spec, grid)
    margins = {"sensitivity": spec.max_sensitivity * 0.97, "passivity_buffer_deg": 0.1,
               "velocity": 0.995, "band_error": 0.97, "gain": spec.max_controller_gain * 0.97,
               "pole": 0.98}
    found = problem.optimize(margins)
    assert found is not None
    x, _ = found
    plain = grid.controller_figures(problem.controller(x))
    correction = problem.corrected(x, margins)
    assert correction is not None
    factor, before, after = correction
    assert after < 0.995 * before
    assert before == pytest.approx(float(np.max(plain.objective_error_Nm)), rel=1e-6)
    problem.correction = factor
    fig = grid.controller_figures(problem.controller(x), spec.passivity_margin_deg
                                  + margins["passivity_buffer_deg"] * problem.buffer_shape)
    # the judge's figures of the realized controller are the program's
    assert float(np.max(fig.objective_error_Nm)) == pytest.approx(after, rel=1e-6)
    assert np.min(fig.margin_deg) >= -1e-6                      # passive with the buffer
    caps = margins["velocity"] * grid.velocity_limits
    assert np.all(fig.objective_velocity_rad_s <= caps * (1 + 1e-6))
    assert fig.objective_velocity_rad_s[0] <= margins["velocity"] * problem.velocity_cap * (
        1 + 1e-6)
    assert fig.gain <= margins["gain"] * (1 + 1e-6)
    # the feedback, hence the loop's sensitivity, is untouched
    np.testing.assert_allclose(fig.peak_sensitivity, plain.peak_sensitivity, rtol=1e-9)
