"""The generalized plant against the sixteen entries of the paper's transfer matrix (eq. 10).

Every entry is written out here from G1, G2 (eq. 2-3, as polynomials), P_d (eq. 6) and the
weights, and compared with ``build_impedance_plant(...).sys`` on a logarithmic grid.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import (
    DimensionError,
    GeneralizedPlant,
    ImpedanceTarget,
    InvalidParameterError,
    SEAParameters,
    WeightError,
    Weights,
    build_impedance_plant,
    lowpass,
    makeweight,
)

OMEGA = np.logspace(-3, 5, 300)  # rad/s


def G1(p, s):
    return (p.K_pv * s + p.K_iv) * p.K_s / (p.J_A * s**3 + (p.b_f + p.K_pv) * s**2
                                             + (p.K_iv + p.K_s) * s)


def G2(p, s):
    return -(p.J_A * s**2 + (p.b_f + p.K_pv) * s + p.K_iv) * p.K_s / (
        p.J_A * s**2 + (p.b_f + p.K_pv) * s + p.K_iv + p.K_s)


def paper_matrix(p, target, weights: dict, s):
    """Eq. (10): rows [e~, u~, tau_L, e], columns [phi_L, d, n, omega_d]."""
    We, Wu, Wd, Wn, Wphi = (weights[k](s) for k in ("W_e", "W_u", "W_d", "W_n", "W_phi"))
    Pd = target.M_d * s**2 + target.B_d * s + target.K_d
    g1, g2 = G1(p, s), G2(p, s)
    zero = np.zeros_like(s)
    return {
        "A11": -(Pd + g2) * Wphi * We, "A12": -g1 * Wd * We, "A13": g2 * Wn * We, "Bw": -g1 * We,
        "A21": zero, "A22": zero, "A23": zero, "Bu": Wu * np.ones_like(s),
        "C11": g2 * Wphi, "C12": g1 * Wd, "C13": -g2 * Wn, "D1": g1,
        "C21": -(Pd + g2) * Wphi, "C22": -g1 * Wd, "C23": g2 * Wn, "D2": -g1,
    }


NAMES = [["A11", "A12", "A13", "Bw"], ["A21", "A22", "A23", "Bu"],
         ["C11", "C12", "C13", "D1"], ["C21", "C22", "C23", "D2"]]


def response(sys, omega):
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    M = 1j * omega[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    return C[None] @ np.linalg.solve(M, np.broadcast_to(B, (omega.size, *B.shape))) + D[None]


def paper_weight_functions(p, general: bool) -> dict:
    """Table 1 weights, as functions of s written out here."""
    return {"W_e": lambda s: (s / 1.0 + 60.0) / (s + 60.0 * 0.005),
            "W_u": lambda s: 1.0 / p.velocity_limit + 0 * s,
            "W_d": lambda s: 0.1 + 0 * s, "W_n": lambda s: 0.1 + 0 * s,
            "W_phi": (lambda s: (500.0 / (s + 500.0)) ** 2) if general else (lambda s: 1.0 + 0 * s)}


def check_all_entries(plant, p, target, weight_functions):
    H = response(plant.sys, OMEGA)
    F = paper_matrix(p, target, weight_functions, 1j * OMEGA)
    for i, row in enumerate(NAMES):
        for j, name in enumerate(row):
            expected = F[name]
            scale = float(np.max(np.abs(expected)))
            if scale == 0.0:
                assert_allclose(H[:, i, j], 0.0, rtol=0, atol=1e-14, err_msg=name)
            else:
                assert_allclose(H[:, i, j], expected, rtol=1e-9, atol=1e-13 * scale,
                                err_msg=name)


STIFFNESS_FRACTIONS = [0.2, 0.3, 0.6, 0.9, 1.0]


@pytest.mark.parametrize("fraction", STIFFNESS_FRACTIONS)
def test_stiffness_targets_reproduce_eq_10(paper_params, fraction):
    target = ImpedanceTarget.stiffness(fraction, paper_params)
    plant = build_impedance_plant(paper_params, target)
    check_all_entries(plant, paper_params, target, paper_weight_functions(paper_params, False))


@pytest.mark.parametrize("target_fractions", [(0.9, 0.5, 0.1), (0.3, 0.0, 0.5), (0.6, 1.0, 0.0)])
def test_general_target_reproduces_eq_10(paper_params, target_fractions):
    # The paper's general case is K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A with
    # W_phi = (500/(s+500))^2 (Section 4 and Fig. 7b).
    kf, bf, mf = target_fractions
    p = paper_params
    target = ImpedanceTarget(K_d=kf * p.K_s, B_d=bf * p.b_f, M_d=mf * p.J_A)
    plant = build_impedance_plant(p, target)  # the paper's weights for a general target
    check_all_entries(plant, p, target, paper_weight_functions(p, True))


def test_other_parameters_and_weights():
    p = SEAParameters.paper().replace(J_A=1.3e-3, K_s=0.09, K_iv=0.8, b_f=0.01)
    target = ImpedanceTarget(K_d=0.05, B_d=0.002)
    weights = Weights(W_e=makeweight(100.0, (20.0, 1.0), 0.5), W_u=0.05, W_d=0.2, W_n=0.03,
                      W_phi=lowpass(300.0, 1))
    a = np.sqrt((1.0 - 0.25) / (1e4 - 1.0)) * 20.0  # makeweight's pole, order 1
    functions = {"W_e": lambda s: (0.5 * s + 100.0 * a) / (s + a), "W_u": lambda s: 0.05 + 0 * s,
                 "W_d": lambda s: 0.2 + 0 * s, "W_n": lambda s: 0.03 + 0 * s,
                 "W_phi": lambda s: 300.0 / (s + 300.0)}
    check_all_entries(build_impedance_plant(p, target, weights), p, target, functions)


def pbh_minimal(sys) -> bool:
    A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
    n = A.shape[0]
    for lam in np.linalg.eigvals(A):
        for M in (np.hstack([lam * np.eye(n) - A, B]), np.vstack([lam * np.eye(n) - A, C])):
            if np.linalg.svd(M, compute_uv=False)[-1] <= 1e-10 * np.linalg.norm(M, 2):
                return False
    return True


@pytest.mark.parametrize("general, states", [(False, 4), (True, 6)])
def test_minimal_realization(paper_params, general, states):
    # 3 SEA states + 1 for W_e, plus 2 for the second-order W_phi.
    p = paper_params
    target = (ImpedanceTarget(0.9 * p.K_s, 0.5 * p.b_f, 0.1 * p.J_A) if general
              else ImpedanceTarget.stiffness(0.6, p))
    plant = build_impedance_plant(p, target)
    assert plant.nstates == states
    assert pbh_minimal(plant.sys)
    assert control.minreal(plant.sys, verbose=False).nstates == states  # SLICOT tb01pd


def test_a_redundant_realization_is_detected():
    # The PBH check above can fail: two copies of one mode are not minimal.
    sys = control.ss(np.diag([-1.0, -1.0]), [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    assert not pbh_minimal(sys)


def test_partitions_and_names(paper_params):
    plant = build_impedance_plant(paper_params, ImpedanceTarget.stiffness(0.3, paper_params))
    assert (plant.n_w, plant.n_u, plant.n_zinf, plant.n_z2, plant.n_y) == (3, 1, 1, 1, 2)
    assert plant.input_names == ["phi_L", "d", "n", "omega_d"]
    assert plant.output_names == ["z_e", "z_u", "tau_L", "e"]
    assert plant.measurement_names() == ["tau_L", "e"]
    assert plant.control_names() == ["omega_d"]
    b = plant.blocks()
    sys = plant.sys
    assert_allclose(np.hstack([b.Bw, b.Bu]), sys.B, rtol=0, atol=0)
    assert_allclose(np.vstack([b.Cinf, b.Ch2, b.Cy]), sys.C, rtol=0, atol=0)
    D = np.block([[b.Dinf_w, b.Dinf_u], [b.Dh2_w, b.Dh2_u], [b.Dyw, b.Dyu]])
    assert_allclose(D, sys.D, rtol=0, atol=0)
    # Facts the synthesis relies on (DESIGN.md): D_yw has full row rank, D_yu = 0, D_zu(z_2) != 0.
    assert np.linalg.matrix_rank(b.Dyw) == 2
    assert not np.any(b.Dyu)
    assert np.all(b.Dh2_u != 0)


def test_improper_desired_torque_is_refused(paper_params):
    p = paper_params
    stiffness_weights = Weights.paper(p, ImpedanceTarget.stiffness(0.9, p))  # W_phi = 1
    with pytest.raises(WeightError, match=r"P_d W_phi is improper: .*needs W_phi of relative "
                                          r"degree 2.*lowpass\(cutoff, order=2\)"):
        build_impedance_plant(p, ImpedanceTarget(0.9 * p.K_s, 0.0, 0.1 * p.J_A), stiffness_weights)
    first_order = stiffness_weights.replace(W_phi=lowpass(500.0, 1))
    with pytest.raises(WeightError, match="relative degree 2"):
        build_impedance_plant(p, ImpedanceTarget(0.9 * p.K_s, 0.5 * p.b_f, 0.1 * p.J_A),
                              first_order)
    with pytest.raises(WeightError, match="relative degree 1"):
        build_impedance_plant(p, ImpedanceTarget(0.9 * p.K_s, 0.5 * p.b_f), stiffness_weights)
    # A first-order W_phi is enough for damping alone.
    assert build_impedance_plant(p, ImpedanceTarget(0.9 * p.K_s, 0.5 * p.b_f),
                                 first_order).nstates == 5


def test_builder_type_errors(paper_params):
    target = ImpedanceTarget.stiffness(0.3, paper_params)
    # Bad input is a package error and a ValueError (was TypeError before the review).
    with pytest.raises(InvalidParameterError, match="params must be SEAParameters, got dict"):
        build_impedance_plant({}, target)  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="target must be an ImpedanceTarget, got float"):
        build_impedance_plant(paper_params, 0.3)  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="weights must be a Weights value, got dict"):
        build_impedance_plant(paper_params, target, {})  # type: ignore[arg-type]


# ---------------------------------------------------------------- GeneralizedPlant shapes


def small_sys(n_in=3, n_out=3):
    return control.ss([[-1.0]], np.ones((1, n_in)), np.ones((n_out, 1)), np.zeros((n_out, n_in)))


@pytest.mark.parametrize("sizes, match", [
    ((1, 1, 1, 1, 1), r"n_w \+ n_u = 1 \+ 1 does not match the plant's 3 inputs; inputs must be "
                      r"ordered \[w; u\]"),
    ((2, 1, 1, 0, 1), r"n_zinf \+ n_z2 \+ n_y = 1 \+ 0 \+ 1 does not match the plant's 3 outputs"),
    ((2, 1, 1, 1, 1.0), r"n_y must be a non-negative integer, got 1\.0"),
    ((2, 1, -1, 3, 1), r"n_zinf must be a non-negative integer, got -1"),
    ((2, True, 1, 1, 1), r"n_u must be a non-negative integer, got True"),
    ((3, 0, 1, 1, 1), r"at least one control and one measurement, got n_u=0, n_y=1"),
    ((2, 1, 2, 1, 0), r"at least one control and one measurement, got n_u=1, n_y=0"),
])
def test_generalized_plant_checks_block_sizes(sizes, match):
    with pytest.raises(DimensionError, match=match):
        GeneralizedPlant(small_sys(), *sizes)


def test_generalized_plant_checks_type_time_and_values():
    with pytest.raises(DimensionError, match="must be a control.StateSpace, got TransferFunction"):
        GeneralizedPlant(control.tf([1.0], [1.0, 1.0]), 0, 1, 0, 0, 1)
    with pytest.raises(DimensionError, match=r"continuous-time \(dt=0\)"):
        GeneralizedPlant(control.ss([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], np.zeros((2, 2)),
                                    dt=0.1), 1, 1, 1, 0, 1)
    with pytest.raises(DimensionError, match=r"non-finite entries \(NaN or inf\)"):
        GeneralizedPlant(control.ss([[np.nan]], [[1.0, 1.0]], [[1.0], [1.0]], np.zeros((2, 2))),
                         1, 1, 1, 0, 1)


def test_from_statespace():
    gp = GeneralizedPlant.from_statespace(small_sys(4, 5), n_meas=2, n_ctrl=1, n_z2=1)
    assert (gp.n_w, gp.n_u, gp.n_zinf, gp.n_z2, gp.n_y) == (3, 1, 2, 1, 2)
    with pytest.raises(DimensionError, match="n_ctrl=3 leaves no disturbance input"):
        GeneralizedPlant.from_statespace(small_sys(3, 3), n_meas=1, n_ctrl=3)
    with pytest.raises(DimensionError, match="n_meas=3 leaves no performance output"):
        GeneralizedPlant.from_statespace(small_sys(3, 3), n_meas=3, n_ctrl=1)
    with pytest.raises(DimensionError, match=r"n_meas \+ n_z2 = 5 exceeds the plant's 3 outputs"):
        GeneralizedPlant.from_statespace(small_sys(3, 3), n_meas=2, n_ctrl=1, n_z2=3)
    with pytest.raises(DimensionError, match="n_meas must be a non-negative integer, got -1"):
        GeneralizedPlant.from_statespace(small_sys(3, 3), n_meas=-1, n_ctrl=1)
    with pytest.raises(DimensionError, match="expected a control.StateSpace plant, got list"):
        GeneralizedPlant.from_statespace([], n_meas=1, n_ctrl=1)  # type: ignore[arg-type]
