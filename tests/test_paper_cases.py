"""The design cases of Yu and Zou (2017), Section 4, designed and re-checked independently."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import (
    PAPER_CASES,
    ImpedanceTarget,
    InfeasibleSpecificationError,
    InvalidParameterError,
    build_impedance_plant,
    design_impedance_controller,
    mixed_synthesis,
    paper_case,
)

# Transcribed from the paper, Section 4.1 ("Simulation and results"): the stiffness fraction,
# the bounds (gamma_e, gamma_u), and the reported worst tracking error (Nm), maximum control
# input (rad/s) and maximum desired torque (Nm, not given for 0.3 K_s).
PAPER_SIMULATIONS = {
    "stiffness-0.3": (0.3, 0.0580, 43.4, 0.0233, 16.9859, None),
    "stiffness-0.6": (0.6, 0.0330, 29.9, 0.0130, 9.8110, 0.0580),
    "stiffness-0.9": (0.9, 0.0222, 0.685, 0.0060, 2.4232, 0.0870),
}
# Section 4.3 ("Experiment and results"): maximum interaction torque (Nm), maximum velocity
# (rad/s), worst tracking error (Nm); the last experiment renders K_d = 0.9 K_s,
# B_d = 0.5 b_f, M_d = 0.1 J_A.
PAPER_EXPERIMENTS = {
    "stiffness-0.3": (0.0565, 14.5953, 0.0180),
    "stiffness-0.6": (0.0915, 10.1295, 0.0128),
    "stiffness-0.9": (0.1346, 3.1241, 0.0079),
    "general": (0.1153, 13.0338, 0.0727),
}
HAND_AMPLITUDE = 2.0  # rad, "a sinusoidal signal with the frequency of 2 Hz and magnitude of 2 rad"


# ---------------------------------------------------------------- the paper as data


@pytest.mark.parametrize("name", list(PAPER_SIMULATIONS))
def test_paper_case_data_simulations(name):
    case = paper_case(name)
    fraction, ge, gu, err, vel, torque = PAPER_SIMULATIONS[name]
    assert (case.K_d_fraction, case.B_d_fraction, case.M_d_fraction) == (fraction, 0.0, 0.0)
    assert (case.gamma_e, case.gamma_u) == (ge, gu)
    assert (case.sim_max_error, case.sim_max_velocity, case.sim_max_desired_torque) == \
        (err, vel, torque)
    assert case.is_stiffness


@pytest.mark.parametrize("name", list(PAPER_EXPERIMENTS))
def test_paper_case_data_experiments(name):
    case = paper_case(name)
    assert (case.exp_max_torque, case.exp_max_velocity, case.exp_max_error) == \
        PAPER_EXPERIMENTS[name]


def test_general_case_target(paper_params):
    case = paper_case("general")
    target = case.target(paper_params)
    assert not case.is_stiffness and case.gamma_e is None and case.gamma_u is None
    assert_allclose([target.K_d, target.B_d, target.M_d],
                    [0.9 * 0.0484, 0.5 * 0.0059, 0.1 * 6.90e-4], rtol=1e-12)
    assert [c.name for c in PAPER_CASES] == [*PAPER_SIMULATIONS, "general"]


def test_unknown_case():
    with pytest.raises(InvalidParameterError, match=r"unknown paper case 'stiffness-0\.5'; choose "
                                                     r"one of \['stiffness-0\.3'"):
        paper_case("stiffness-0.5")


@pytest.mark.parametrize("name", ["stiffness-0.6", "stiffness-0.9"])
def test_desired_torque_is_consistent_with_table_1(paper_params, name):
    # tau_d = -K_d phi_L peaks at K_d x 2 rad: 0.6 x 0.0484 x 2 = 0.0581 Nm (paper: 0.0580),
    # 0.9 x 0.0484 x 2 = 0.0871 Nm (paper: 0.0870).
    case = paper_case(name)
    peak = case.target(paper_params).K_d * HAND_AMPLITUDE
    assert_allclose(peak, case.sim_max_desired_torque, rtol=2e-3)


# ---------------------------------------------------------------- the designs


def stiffness_floor(params, fraction):
    # z_e at infinite frequency: W_e(inf) [(1 - f) K_s, 0, -K_s W_n] with W_e(inf) = 1/M = 1.
    return params.K_s * math.hypot(1.0 - fraction, 0.1)


@pytest.fixture(scope="module")
def designs(paper_params):
    out = {}
    for name in PAPER_SIMULATIONS:
        case = paper_case(name)
        target = case.target(paper_params)
        plant = build_impedance_plant(paper_params, target)
        out[name] = {
            "plant": plant,
            "both": mixed_synthesis(plant, gamma_inf=case.gamma_e, gamma_2=case.gamma_u),
            "design": design_impedance_controller(paper_params, target, gamma_e=case.gamma_e,
                                                  gamma_u=case.gamma_u),
            "gamma_e only": mixed_synthesis(plant, gamma_inf=case.gamma_e),
            "gamma_u only": mixed_synthesis(plant, gamma_2=case.gamma_u),
        }
    return out


CASES = list(PAPER_SIMULATIONS)


@pytest.mark.parametrize("name", CASES)
def test_paper_bounds_are_above_the_floor(paper_params, designs, name):
    case = paper_case(name)
    floor = stiffness_floor(paper_params, case.K_d_fraction)
    res = designs[name]["both"]
    assert_allclose(res.hinf_floor, floor, rtol=1e-9)
    assert case.gamma_e > floor


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("how", ["both", "design"])
def test_paper_design_meets_the_paper_bounds(designs, name, how, recheck):
    case = paper_case(name)
    res = designs[name][how]
    assert res.stable and res.method == "mixed"
    assert (res.gamma_inf, res.gamma_2) == (case.gamma_e, case.gamma_u)
    assert res.hinf_norm <= case.gamma_e * (1 + 1e-6)
    assert res.h2_norm <= case.gamma_u * (1 + 1e-6)
    assert res.certified_hinf <= case.gamma_e * (1 + 1e-9)
    assert res.certified_h2 <= case.gamma_u * (1 + 1e-9)
    assert res.controller.input_labels == ["tau_L", "e"]
    assert res.controller.output_labels == ["omega_d"]
    assert res.controller.nstates == designs[name]["plant"].nstates  # full order, 4
    assert not np.any(np.asarray(res.controller.D))  # strictly proper: finite H2 norm
    recheck(designs[name]["plant"], res, hinf_bound=case.gamma_e, h2_bound=case.gamma_u)


@pytest.mark.parametrize("name", CASES)
def test_minimum_h2_under_the_paper_gamma_e(designs, name, recheck):
    # The paper's gamma_u is met, with margin, by the controller of least H2 bound.
    case = paper_case(name)
    res = designs[name]["gamma_e only"]
    checked = recheck(designs[name]["plant"], res, hinf_bound=case.gamma_e,
                      h2_bound=res.certified_h2)
    assert checked["h2"] <= case.gamma_u
    assert res.h2_norm <= designs[name]["both"].certified_h2 * (1 + 1e-6)


@pytest.mark.parametrize("name", CASES)
def test_minimum_hinf_under_the_paper_gamma_u(designs, name, recheck):
    # ... and the paper's gamma_e by the controller of least H-infinity bound under gamma_u.
    case = paper_case(name)
    res = designs[name]["gamma_u only"]
    checked = recheck(designs[name]["plant"], res, hinf_bound=res.certified_hinf,
                      h2_bound=case.gamma_u)
    assert checked["hinf"] <= case.gamma_e


@pytest.mark.slow
@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9])
def test_effort_falls_as_gamma_e_is_relaxed(paper_params, fraction):
    plant = build_impedance_plant(paper_params, ImpedanceTarget.stiffness(fraction, paper_params))
    floor = stiffness_floor(paper_params, fraction)
    bounds = [mixed_synthesis(plant, gamma_inf=k * floor).certified_h2 for k in (1.3, 1.7, 3.0)]
    assert bounds[0] >= bounds[1] * (1 - 1e-3) >= bounds[2] * (1 - 2e-3)


# ---------------------------------------------------------------- the general case


def test_general_case_floor(paper_params):
    # With W_phi = (500/(s+500))^2, P_d W_phi has the feedthrough M_d 500^2 = 17.25 Nm/rad; with
    # W_e(inf) = 1 it is a floor on ||T_{w z_e}||_inf, so the general case of the paper cannot
    # be designed with gamma_e of the order of the stiffness cases.
    p = paper_params
    target = paper_case("general").target(p)
    plant = build_impedance_plant(p, target)
    floor = math.hypot(target.M_d * 500.0**2, p.K_s * 0.1)
    assert_allclose(floor, 17.25, rtol=1e-6)
    with pytest.raises(InfeasibleSpecificationError,
                       match=r"gamma_inf=1 cannot be met: .* 17\.25 for every admissible") as info:
        mixed_synthesis(plant, gamma_inf=1.0)
    assert_allclose(info.value.best_achievable, floor, rtol=1e-9)
