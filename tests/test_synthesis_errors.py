"""Synthesis errors: each failure raises a package error whose message is pinned here."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import (
    AssumptionError,
    DimensionError,
    GeneralizedPlant,
    ImpedanceTarget,
    InfeasibleSpecificationError,
    InvalidParameterError,
    build_impedance_plant,
    closed_loop,
    design_impedance_controller,
    h2_synthesis,
    hinf_synthesis,
    mixed_synthesis,
)


def static(gain: float) -> control.StateSpace:
    return control.ss([], [], [], [[gain]])


INTEGRATOR = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]])


@pytest.fixture(scope="module")
def plant_06(paper_params):
    return build_impedance_plant(paper_params, ImpedanceTarget.stiffness(0.6, paper_params))


def floor_of_stiffness_case(params, fraction, W_n=0.1, M=1.0):
    # At infinite frequency G2 -> -K_s and G1 -> 0, so z_e -> (1/M)[(1 - f) K_s, 0, -K_s W_n] w:
    # no strictly proper controller (forced by D_yw of full row rank and a finite H2 norm)
    # can change that row, whose norm is the floor.
    return params.K_s * math.hypot(1.0 - fraction, W_n) / M


def sgc_h2_plant(d11: float = 0.0, scale: float = 1.0) -> control.StateSpace:
    """Scherer, Gahinet and Chilali (1997), Example 7, H2 channel (see test_synthesis_reference);
    ``d11`` adds a feedthrough from w to the third output, which the controller must cancel;
    ``scale`` multiplies the performance outputs."""
    A = np.array([[0.0, 10.0, 2.0], [-1.0, 1.0, 0.0], [0.0, 2.0, -5.0]])
    B = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    D = np.array([[0.0, 0.0], [0.0, 0.0], [d11, 1.0], [2.0, 0.0]])
    C[:3] *= scale
    D[:3] *= scale
    return control.ss(A, B, C, D)


# ---------------------------------------------------------------- infeasible bounds


def test_gamma_inf_below_the_feedthrough_floor(plant_06, paper_params):
    floor = floor_of_stiffness_case(paper_params, 0.6)
    assert_allclose(floor, 0.01995583, rtol=1e-6)
    with pytest.raises(InfeasibleSpecificationError,
                       match=r"gamma_inf=0\.019 cannot be met: the direct feedthrough of the z_inf "
                             r"channel alone gives an H-infinity norm of 0\.0199558 for every "
                             r"admissible controller\. Ask for gamma_inf > 0\.0199558") as info:
        mixed_synthesis(plant_06, gamma_inf=0.019)
    assert info.value.quantity == "gamma_inf"
    assert_allclose(info.value.best_achievable, floor, rtol=1e-9)
    with pytest.raises(InfeasibleSpecificationError, match="cannot be met") as info:
        design_impedance_controller(paper_params, ImpedanceTarget.stiffness(0.6, paper_params),
                                    gamma_e=0.019, gamma_u=29.9)
    assert_allclose(info.value.best_achievable, floor, rtol=1e-9)


def test_gamma_inf_exactly_at_the_floor_is_infeasible(plant_06, paper_params):
    floor = floor_of_stiffness_case(paper_params, 0.6)
    with pytest.raises(InfeasibleSpecificationError, match="cannot be met"):
        mixed_synthesis(plant_06, gamma_inf=floor)


def test_infeasible_gamma_2_names_the_best_achievable(plant_06):
    with pytest.raises(InfeasibleSpecificationError,
                       match=r"no controller was found that meets gamma_inf=0\.033 and gamma_2=1 "
                             r"\(the LMIs are infeasible at these bounds\)\. With gamma_inf=0\.033 "
                             r"the lowest H2 norm found is [0-9.]+, reached by a verified "
                             r"controller \(H-infinity norm [0-9.]+; the LMI certifies [0-9.]+\); "
                             r"with gamma_2=1 the lowest H-infinity norm found is [0-9.]+, reached "
                             r"by a verified controller .*\. Raise gamma_2 or the other bound\.") as info:
        mixed_synthesis(plant_06, gamma_inf=0.033, gamma_2=1.0)
    best = info.value.best_achievable
    assert info.value.quantity == "gamma_2"
    assert best is not None and best > 1.0
    assert f"{best:.6g}" in str(info.value)
    # The best achievable value is honest: a little above it, the specification is met.
    res = mixed_synthesis(plant_06, gamma_inf=0.033, gamma_2=1.02 * best)
    assert res.stable and res.hinf_norm <= 0.033 * (1 + 1e-6)
    assert res.h2_norm <= 1.02 * best * (1 + 1e-6)


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9])
def test_gamma_inf_just_above_the_floor(paper_params, recheck, fraction):
    # Above the floor a controller exists (the H2 norm grows without bound as gamma_inf falls
    # to the floor). Just above it the error channel alone is a singular (cheap-control)
    # problem; the regularized solve must still return a verified controller.
    plant = build_impedance_plant(paper_params,
                                  ImpedanceTarget.stiffness(fraction, paper_params))
    gamma = 1.02 * floor_of_stiffness_case(paper_params, fraction)
    res = mixed_synthesis(plant, gamma_inf=gamma)
    recheck(plant, res, hinf_bound=gamma, h2_bound=res.certified_h2)


def test_gamma_inf_just_above_the_floor_is_met_at_small_stiffness(paper_params, recheck):
    plant = build_impedance_plant(paper_params, ImpedanceTarget.stiffness(0.3, paper_params))
    gamma = 1.1 * floor_of_stiffness_case(paper_params, 0.3)
    res = mixed_synthesis(plant, gamma_inf=gamma)
    recheck(plant, res, hinf_bound=gamma, h2_bound=res.certified_h2)
    assert res.h2_norm > 100.0  # the price of a bound near the floor


# ---------------------------------------------------------------- bad options


@pytest.mark.parametrize("solver", ["FOO", "clarabel ", 3])
def test_unknown_solver(plant_06, solver):
    with pytest.raises(InvalidParameterError,
                       match=r"unknown solver .*; choose one of \['CLARABEL', 'SCS', 'CVXOPT', "
                             r"'MOSEK'\] \(CLARABEL is the default\)"):
        mixed_synthesis(plant_06, gamma_inf=0.033, solver=solver)


def test_solver_name_is_case_insensitive(plant_06):
    assert mixed_synthesis(plant_06, gamma_inf=0.033, solver="clarabel").stable


@pytest.mark.parametrize("tolerance, match", [(0.5, "tolerance must be below 0.5"),
                                              (0.0, "tolerance must be positive"),
                                              (math.nan, "tolerance must be finite")])
def test_bad_tolerance(plant_06, tolerance, match):
    with pytest.raises(InvalidParameterError, match=match):
        hinf_synthesis(plant_06, tolerance=tolerance)


@pytest.mark.parametrize("name", ["gamma_inf", "gamma_2"])
@pytest.mark.parametrize("value, match", [(-1.0, "must be positive"), (0.0, "must be positive"),
                                          (math.nan, "must be finite"), ("x", "must be a real number")])
def test_bad_bounds_name_the_bound(plant_06, name, value, match):
    with pytest.raises(InvalidParameterError, match=rf"^{name} .*{match}"):
        mixed_synthesis(plant_06, **{name: value})


def test_design_without_bounds_says_which_it_used(paper_params):
    res = design_impedance_controller(paper_params, ImpedanceTarget.stiffness(0.6, paper_params))
    assert res.notes[0] == ("no bounds given: the paper's bounds for its case (gamma_e=0.033, "
                            "gamma_u=29.9)")
    assert (res.gamma_e, res.gamma_u) == (0.033, 29.9)


# ---------------------------------------------------------------- partitions


def test_plain_statespace_needs_partition_sizes(plant_06):
    with pytest.raises(DimensionError, match="give n_meas and n_ctrl for a plain StateSpace"):
        hinf_synthesis(plant_06.sys)
    with pytest.raises(DimensionError, match=r"give n_z2 \(the number of H2-channel outputs\)"):
        mixed_synthesis(plant_06.sys, n_meas=2, n_ctrl=1, gamma_inf=0.033)
    with pytest.raises(DimensionError, match="mixed synthesis needs both channels, got "
                                             "n_zinf=2, n_z2=0"):
        mixed_synthesis(plant_06.sys, n_meas=2, n_ctrl=1, n_z2=0, gamma_inf=0.033)


def test_statespace_with_partition_sizes_equals_the_plant(plant_06):
    a = mixed_synthesis(plant_06.sys, n_meas=2, n_ctrl=1, n_z2=1, gamma_inf=0.033)
    b = mixed_synthesis(plant_06, gamma_inf=0.033)
    assert_allclose(a.h2_norm, b.h2_norm, rtol=1e-6)


def test_contradicting_partition(plant_06):
    with pytest.raises(DimensionError, match=r"n_meas=1 contradicts the plant's partition \(2\)"):
        hinf_synthesis(plant_06, n_meas=1)
    with pytest.raises(DimensionError, match=r"n_z2=2 contradicts the plant's partition \(1\)"):
        mixed_synthesis(plant_06, n_z2=2, gamma_inf=0.033)


def test_plant_of_the_wrong_type():
    with pytest.raises(DimensionError, match="must be a control.StateSpace or GeneralizedPlant, "
                                             "got TransferFunction"):
        hinf_synthesis(control.tf([1.0], [1.0, 1.0]), 1, 1)


def test_closed_loop_checks_the_controller(plant_06):
    with pytest.raises(DimensionError, match="the controller maps 1 inputs to 1 outputs; the plant "
                                             "needs 2 measurements to 1 controls"):
        closed_loop(plant_06, static(1.0))
    # u = K y with D_yu = 1 and D_k = 1: I - D_k D_yu = 0, the loop is ill posed.
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 1.0]])
    gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    with pytest.raises(AssumptionError, match=r"ill posed: I - D_k D_yu is singular"):
        closed_loop(gp, static(1.0))


# ---------------------------------------------------------------- assumptions


def test_weight_with_a_pole_at_zero_on_the_disturbance_is_not_stabilizable(plant_06):
    # W_d = 1/s (refused by Weights, so applied here to the plant's d input): its integrator
    # is driven by d only and cannot be moved by u.
    inputs = control.append(static(1.0), INTEGRATOR, static(1.0), static(1.0))
    gp = GeneralizedPlant(plant_06.sys * inputs, 3, 1, 1, 1, 2)
    with pytest.raises(AssumptionError, match=r"not stabilizable from the control input: mode\(s\) "
                                              r".*0\+0j.* cannot be moved by u"):
        mixed_synthesis(gp, gamma_inf=0.033)
    with pytest.raises(AssumptionError, match="not stabilizable"):
        hinf_synthesis(gp)


def test_weight_with_a_pole_at_zero_on_the_error_is_not_detectable(plant_06):
    # W_e with an integrator: it filters e into z_e, which is not measured.
    outputs = control.append(INTEGRATOR, static(1.0), static(1.0), static(1.0))
    gp = GeneralizedPlant(outputs * plant_06.sys, 3, 1, 1, 1, 2)
    with pytest.raises(AssumptionError, match=r"not detectable from the measurements: mode\(s\) "
                                              r".*0\+0j.* are not asymptotically stable and "
                                              r"invisible in y"):
        mixed_synthesis(gp, gamma_inf=0.033)


def test_unstable_mode_outside_the_control_channel():
    # x1' = x1 + w: unstable and not reachable from u.
    P = control.ss(np.diag([1.0, -1.0]), [[1.0, 0.0], [0.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]],
                   [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError, match=r"not stabilizable .* mode\(s\) 1\+0j"):
        hinf_synthesis(P, 1, 1)


def test_h2_channel_with_unavoidable_feedthrough(plant_06):
    # h2_synthesis puts all of z = [z_e, z_u] in the H2 channel; z_e has a direct feedthrough
    # from phi_L and n (W_e(inf) = 1), which no controller can cancel.
    with pytest.raises(AssumptionError, match=r"the H2 channel'?s? (has direct )?feedthrough"
                                              r".*H2 norm is infinite"):
        h2_synthesis(plant_06)


def test_h2_feedthrough_that_no_controller_reaches():
    # z = x + w with D12 = 0 on that row: D21 != 0 and D22 D_k D_yw = 0 for every D_k.
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError, match=r"direct feedthrough from w \(D_z2w = \[\[1\.?\]\]\) "
                                              r"that no controller can cancel"):
        h2_synthesis(P, 1, 1)


# ---------------------------------------------------------------- only package errors


def test_a_badly_scaled_h2_plant_reaches_its_scaled_optimum():
    # Regression: this used to fail (and formatting gamma_inf=None in the message raised a
    # TypeError). The SGC H2 plant with its performance outputs scaled by 1e4: the optimum
    # scales with them, 1e4 x 7.748350599360575 (the published value, Scherer, Gahinet and
    # Chilali 1997, Example 7; see test_synthesis_reference.py).
    res = h2_synthesis(sgc_h2_plant(scale=1e4), 1, 1)
    assert res.stable
    assert res.h2_norm == pytest.approx(7.748350599360575e4, rel=0.01)


def test_h2_feedthrough_the_controller_cancels():
    # Regression: the 5.6e-17 left in the closed-loop feedthrough used to read as infinite H2.
    # D11 = 0.3 on the u-weighted output: D_k = -0.15 cancels it (D12 = 1, D21 = 2).
    res = h2_synthesis(sgc_h2_plant(d11=0.3), 1, 1)
    assert_allclose(res.controller.D, [[-0.15]], rtol=1e-9)
    assert np.isfinite(res.h2_norm) and res.stable
