"""Feedthrough-floor diagnostics and the W_e roll-off that removes the floor."""

from __future__ import annotations

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.design.diagnostics import feedthrough_floor, roll_off_error_weight


@pytest.fixture(scope="module")
def params():
    return si.SEAParameters.paper()


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.9])
def test_stiffness_floor_matches_hand_derivation(params, fraction):
    # With W_phi = 1 and W_e(inf) = 1/M = 1 the error row at s = inf is
    # [K_s - K_d, 0, -K_s W_n] (paper eq. 10 with G1(inf) = 0, G2(inf) = -K_s),
    # so the floor is its Euclidean norm.
    report = feedthrough_floor(params, si.ImpedanceTarget.stiffness(fraction, params))
    expected = np.hypot(params.K_s * (1 - fraction), params.K_s * 0.1)
    assert report.floor == pytest.approx(expected, rel=1e-12)
    assert report.spring_feedthrough == pytest.approx(-params.K_s)


def test_general_case_floor_is_inertia_feedthrough(params):
    target = si.paper_case("general").target(params)
    report = feedthrough_floor(params, target)
    # (P_d W_phi)(inf) = M_d * 500^2 for W_phi = (500/(s+500))^2.
    assert report.desired_torque_feedthrough == pytest.approx(target.M_d * 500.0**2, rel=1e-9)
    # The noise row keeps G2(inf) W_n = -K_s W_n since n enters after W_phi.
    assert report.floor == pytest.approx(np.hypot(target.M_d * 500.0**2, 0.1 * params.K_s),
                                         rel=1e-9)
    assert "roll_off_error_weight" in report.explain()


def test_explain_writes_the_terms_as_a_plain_sum(params):
    # The spring term is -K_s with W_phi = 1: a minus sign, not "+ (-0.0484)".
    stiffness = feedthrough_floor(params, si.ImpedanceTarget.stiffness(0.6, params)).explain()
    assert "(P_d W_phi)(inf) + (G2 W_phi)(inf) = 0.02904 - 0.0484 Nm/rad from the hand motion" \
        in stiffness
    # With the low-pass W_phi the spring term is zero and left out, not "+ (0)".
    general = feedthrough_floor(params, si.paper_case("general").target(params)).explain()
    assert "(G2 W_phi)(inf) = 17.25 Nm/rad from the hand motion" in general
    for text in (stiffness, general):
        assert "(0)" not in text and "+ (-" not in text


def test_general_case_infeasible_with_paper_weights_names_floor(params):
    target = si.paper_case("general").target(params)
    with pytest.raises(si.InfeasibleSpecificationError, match=r"gamma_e=1 cannot be met.*17\.25") as info:
        si.design_impedance_controller(params, target, gamma_e=1.0, gamma_u=43.4)
    assert info.value.best_achievable == pytest.approx(17.25, rel=1e-6)
    assert info.value.quantity == "gamma_e"


def test_explain_advises_nothing_when_there_is_no_floor(params):
    """A W_e already rolled off has no floor; the advice to roll it off would be wrong."""
    target = si.paper_case("general").target(params)
    weights = roll_off_error_weight(si.Weights.paper(params, target), cutoff_hz=2.0, order=2)
    report = feedthrough_floor(params, target, weights)
    assert report.floor == 0.0
    text = report.explain()
    assert text.startswith("No H-infinity floor from feedthrough: ")
    assert "roll_off_error_weight" not in text and "no controller can do better" not in text


@pytest.mark.slow
def test_roll_off_removes_floor_and_gives_verified_design(params):
    target = si.paper_case("general").target(params)
    weights = roll_off_error_weight(si.Weights.paper(params, target), cutoff_hz=3.0, order=2)
    assert feedthrough_floor(params, target, weights).floor == pytest.approx(0.0, abs=1e-12)
    res = si.design_impedance_controller(params, target, weights=weights, gamma_u=43.4)
    assert res.stable and res.h2_norm <= 43.4
    assert res.hinf_norm <= res.certified_hinf * (1 + 1e-6)
    # Independent dense sweep of the verified norm (lower bound of the true norm).
    w = np.logspace(-3, 4, 3000)
    resp = res.closed_loop[0, :].frequency_response(w)
    row = np.asarray(resp.complex).reshape(3, -1)        # 1x3 row at each frequency
    sweep = np.sqrt(np.sum(np.abs(row) ** 2, axis=0))   # its largest singular value
    assert np.max(sweep) <= res.hinf_norm * (1 + 1e-6)


def test_roll_off_rejects_bad_cutoff(params):
    with pytest.raises(si.InvalidParameterError, match="cutoff .* must be positive"):
        roll_off_error_weight(si.Weights.paper(params), cutoff_hz=-1.0)
