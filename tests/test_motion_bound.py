"""The best feedforward for a controller's feedback on the user's motion (issue 24, item 4).

Checked against what it must be: zero on a single model (a feedforward cancels one model's
error line by line), never above the controller's own figure, and, without the passivity
constraints, the minimum an independent optimizer (scipy's Nelder-Mead and Powell on the same
convex max of RMS errors, from the controller's own feedforward) reaches.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

import sea_impedance as si
from sea_impedance.analysis.motion_bound import motion_error_bound
from sea_impedance.design.baselines import cascade_pi
from sea_impedance.errors import InvalidParameterError
from sea_impedance.loop import ModelGrid

P = si.PAPER_PLATFORM
TARGET = si.ImpedanceTarget.stiffness(0.6, P)
WEIGHTS = si.Weights.for_actuator(P, TARGET)
K = cascade_pi(P, TARGET, kp=200.0, ki=2000.0)


def _grid(uncertain: tuple[str, ...], lines: int = 4) -> ModelGrid:
    spec = si.ImpedanceSpec(motion_band_hz=(0.1, 5.0), amplitude_rad=0.5, motion_components=lines,
                            uncertainty=si.ParameterUncertainty.uniform(0.1, uncertain))
    return ModelGrid.for_design(P, TARGET, WEIGHTS, spec)


def test_one_model_leaves_the_feedforward_nothing_to_miss():
    grid = ModelGrid([P], TARGET, WEIGHTS, si.ImpedanceSpec(motion_band_hz=(0.1, 5.0),
                                                            amplitude_rad=0.5))
    b = motion_error_bound(K, grid)
    assert b.models == 1 and b.achieved_Nm > 1e-5
    assert b.bound_Nm < 1e-6 * b.achieved_Nm


def test_the_bound_is_the_minimum_an_independent_optimizer_finds():
    grid = _grid(("K_s", "J_A"))
    b = motion_error_bound(K, grid, passive=False)
    assert b.models == 1 + 4 + 8
    # keeping every model passive at the lines in the band can only raise it
    assert b.bound_Nm < motion_error_bound(K, grid).bound_Nm <= b.achieved_Nm
    # the controller's own figure is the judge's (its sampled loop is the worse one here)
    assert b.achieved_Nm == pytest.approx(float(np.max(grid.controller_figures(K)
                                                       .motion_error_Nm)), rel=1e-9)
    assert 0.0 < b.bound_Nm < b.achieved_Nm and b.ratio > 1.0
    il = grid.i_lines
    _, sampled = grid.controller_responses(K)
    g, T = grid.g1_sampled[:, il], grid.tau_d_sampled[il]
    a = T - grid.g2[:, il]
    S = 1.0 / (1.0 + g * (sampled[1][il] - sampled[0][il]))
    amp = grid.lines.amplitudes_rad / math.sqrt(2.0)

    def worst(v):
        F = v[:il.size] + 1j * v[il.size:]
        return float(np.max(np.sqrt(np.sum((amp * np.abs(S * (a - g * F))) ** 2, axis=1))))

    F0 = sampled[0][il] * T                   # the controller's own feedforward
    v = np.concatenate([F0.real, F0.imag])
    assert worst(v) == pytest.approx(b.achieved_Nm, rel=1e-9)
    for method in ("Nelder-Mead", "Powell"):
        for _ in range(4):                    # restarts: the max is not smooth
            v = minimize(worst, v, method=method,
                         options={"maxiter": 20000, "xatol": 1e-12, "fatol": 1e-14}
                         if method == "Nelder-Mead" else {"maxiter": 20000}).x
    assert worst(v) >= b.bound_Nm * (1 - 1e-6)           # nothing below the bound
    assert worst(v) == pytest.approx(b.bound_Nm, rel=2e-2)  # and it is reached


def test_a_specification_design_reports_its_ratio_to_the_bound():
    p = si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01,
                         K_g=50.0, velocity_limit=6.0)
    target = si.ImpedanceTarget.stiffness(0.6, p)
    spec = si.ImpedanceSpec.for_actuator(
        p, uncertainty=si.ParameterUncertainty.uniform(0.1, ("J_A", "K_s")),
        verification_samples=2)
    design = si.design_for_spec(p, target, spec)
    b = design.spec_info.feedforward_bound
    assert b is not None and b.models == design.spec_info.design_models
    assert 1.0 <= b.ratio < 10.0
    assert f"{b.ratio:.3g} x the best any feedforward reaches" in " ".join(design.notes)
    assert "ratio" in b.summary() and "%" in b.summary()


def test_a_controller_that_is_not_two_input_is_refused():
    import control

    with pytest.raises(InvalidParameterError, match=r"two inputs, one output"):
        motion_error_bound(control.ss([], [], [], [[1.0]]), _grid(("K_s",)))
