"""Invariants of synthesis over catalogues of plants (hypothesis and seeded families)."""

from __future__ import annotations

import math

import control
import cvxpy as cp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from reference_plants import SGC_A, sgc_plant

from sea_impedance import (
    GeneralizedPlant,
    ImpedanceTarget,
    SeaImpedanceError,
    SEAParameters,
    build_impedance_plant,
    closed_loop,
    design_impedance_controller,
    h2_synthesis,
    hinf_synthesis,
    mixed_synthesis,
)
from sea_impedance.synthesis import hinf_floor

# ---------------------------------------------------------------- SEA designs (hypothesis)

TABLE_1 = SEAParameters.paper()
FACTOR = st.floats(min_value=-1.0, max_value=1.0).map(lambda e: 2.0**e)  # x0.5 .. x2


def scaled_params(f):
    p = TABLE_1
    return p.replace(J_A=p.J_A * f[0], b_f=p.b_f * f[1], K_s=p.K_s * f[2], K_pv=p.K_pv * f[3],
                     K_iv=p.K_iv * f[4], velocity_limit=p.velocity_limit * f[5])


def error_floor(plant: GeneralizedPlant) -> float:
    """||Dinf_w|| of the error channel, computed here: the floor for strictly proper controllers."""
    b = plant.blocks()
    return float(np.linalg.norm(b.Dinf_w, 2))


MODES = ("gamma_e", "gamma_e and gamma_u", "gamma_u")


@pytest.mark.slow
def test_sea_designs_pass_the_independent_recheck(recheck):
    outcomes: list[tuple[str, bool]] = []

    @settings(max_examples=15, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(factors=st.tuples(*[FACTOR] * 6), fraction=st.floats(0.2, 1.0),
           gamma_u=st.sampled_from([50.0, 200.0]))
    def check(factors, fraction, gamma_u):
        params = scaled_params(factors)
        target = ImpedanceTarget.stiffness(fraction, params)
        plant = build_impedance_plant(params, target)
        gamma_e = 1.7 * error_floor(plant)
        bounds = {"gamma_e": (gamma_e, None), "gamma_e and gamma_u": (gamma_e, gamma_u),
                  "gamma_u": (None, 1.0)}
        for mode in MODES:
            ge, gu = bounds[mode]
            try:
                res = design_impedance_controller(params, target, gamma_e=ge, gamma_u=gu)
            except SeaImpedanceError as exc:
                assert str(exc).strip(), f"empty message from {type(exc).__name__}"
                outcomes.append((mode, False))
                continue
            # Any other exception type propagates and fails the test.
            recheck(plant, res, hinf_bound=ge if ge is not None else res.certified_hinf,
                    h2_bound=gu if gu is not None else res.certified_h2)
            assert res.hinf_norm <= res.certified_hinf * (1 + 1e-6)
            assert res.h2_norm <= res.certified_h2 * (1 + 1e-6)
            assert res.hinf_norm >= res.hinf_floor * (1 - 1e-9)
            outcomes.append((mode, True))

    check()
    for mode in MODES:
        results = [ok for m, ok in outcomes if m == mode]
        assert len(results) >= 15
        # Not vacuous: the bounds are chosen from the problem so that (nearly) all are met.
        assert sum(results) >= 0.9 * len(results), (mode, sum(results), len(results))


# ---------------------------------------------------------------- generic plants

def optimum(kind: str, P: control.StateSpace) -> float:
    if kind == "h2":
        return h2_synthesis(P, 1, 1).h2_norm
    return hinf_synthesis(P, 1, 1).hinf_norm


@pytest.fixture(scope="module")
def sgc_optima():
    return {kind: optimum(kind, sgc_plant(kind)) for kind in ("hinf", "h2")}


def transformed(P: control.StateSpace, T: np.ndarray) -> control.StateSpace:
    Ti = np.linalg.inv(T)
    return control.ss(Ti @ np.asarray(P.A) @ T, Ti @ np.asarray(P.B), np.asarray(P.C) @ T, P.D)


@pytest.mark.parametrize("kind", ["hinf", "h2"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_state_coordinates_do_not_matter(sgc_optima, kind, seed):
    rng = np.random.default_rng(seed)
    while True:
        T = rng.standard_normal((3, 3))
        if np.linalg.cond(T) < 20:
            break
    assert_allclose(optimum(kind, transformed(sgc_plant(kind), T)), sgc_optima[kind], rtol=0.01)


@pytest.mark.parametrize("kind", ["hinf", "h2"])
@pytest.mark.parametrize("scales", [(1e-1, 1.0, 1e1), (1e-3, 1.0, 1e3)])
def test_state_units_do_not_matter(sgc_optima, kind, scales):
    # The same plant with its states in other units (a diagonal change of coordinates).
    P = transformed(sgc_plant(kind), np.diag(scales))
    assert_allclose(optimum(kind, P), sgc_optima[kind], rtol=0.01)


def scaled_performance(P: control.StateSpace, n_z: int, k: float) -> control.StateSpace:
    C, D = np.array(P.C, dtype=float), np.array(P.D, dtype=float)
    C[:n_z] *= k
    D[:n_z] *= k
    return control.ss(P.A, P.B, C, D)


OUTPUT_SCALE_BUG = "bug: the first LMI solve is not normalized when no bound is given " \
                   "(c1 = 1 when the floor is 0, c2 = 1), so plants whose optimal norm is " \
                   "far from 1 fail or stop early: "


def _scale_case(kind, k, reason=None):
    marks = [pytest.mark.xfail(strict=True, reason=OUTPUT_SCALE_BUG + reason)] if reason else []
    return pytest.param(kind, k, marks=marks, id=f"{kind}-{k:g}")


@pytest.mark.parametrize("kind, k", [
    _scale_case("hinf", 1e-3), _scale_case("hinf", 1e-1), _scale_case("hinf", 10.0),
    _scale_case("hinf", 100.0), _scale_case("hinf", 1000.0),
    _scale_case("h2", 1e-3), _scale_case("h2", 1e-1),
    _scale_case("h2", 10.0), _scale_case("h2", 100.0),
])
def test_norms_scale_with_the_performance_outputs(sgc_optima, kind, k):
    # Scaling z by k scales every closed-loop norm by k: the optimum is k times the original.
    n_z = 3 if kind == "h2" else 2
    value = optimum(kind, scaled_performance(sgc_plant(kind), n_z, k))
    assert_allclose(value / k, sgc_optima[kind], rtol=0.01)


@pytest.mark.parametrize("kind", ["hinf", "h2"])
@pytest.mark.parametrize("su, sy", [(1e3, 1.0), (1.0, 1e3), (1e-3, 1e-2)])
def test_control_and_measurement_units_do_not_matter(sgc_optima, kind, su, sy):
    B, C, D = (np.array(M, dtype=float) for M in (sgc_plant(kind).B, sgc_plant(kind).C,
                                                   sgc_plant(kind).D))
    B[:, -1] *= su
    D[:, -1] *= su
    C[-1] *= sy
    D[-1] *= sy
    P = control.ss(SGC_A, B, C, D)
    assert_allclose(optimum(kind, P), sgc_optima[kind], rtol=0.01)


@pytest.mark.parametrize("kind", ["hinf", "h2"])
def test_d_yu_does_not_change_the_optimum(sgc_optima, kind):
    # With y = Ch2 x + Dh2_w w + Dh2_u u, K = K0 (I + Dh2_u K0)^-1 maps controllers one to one.
    P = sgc_plant(kind)
    D = np.array(P.D, dtype=float)
    D[-1, -1] = 0.7
    P22 = control.ss(P.A, P.B, P.C, D)
    res = h2_synthesis(P22, 1, 1) if kind == "h2" else hinf_synthesis(P22, 1, 1)
    value = res.h2_norm if kind == "h2" else res.hinf_norm
    assert_allclose(value, sgc_optima[kind], rtol=0.01)
    # The package's closed loop equals python-control's lower LFT.
    gp = GeneralizedPlant.from_statespace(P22, n_meas=1, n_ctrl=1)
    ours, theirs = closed_loop(gp, res.controller), P22.lft(res.controller, 1, 1)
    w = np.logspace(-2, 3, 60)
    assert_allclose(ours(1j * w), theirs(1j * w), rtol=1e-9, atol=1e-12)


# ---------------------------------------------------------------- the feedthrough floor


@pytest.mark.parametrize("seed", range(8))
def test_hinf_floor_is_parrott_minimum(seed):
    # min over D_k of ||Dinf_w + Dinf_u D_k Dyw||, by convex optimization here, equals the formula.
    rng = np.random.default_rng(seed)
    nz, nw, nu, ny = (int(v) for v in rng.integers(1, 4, 4))
    nu, ny = min(nu, nz), min(ny, nw)
    Dinf_w = rng.standard_normal((nz, nw))
    Dinf_u, Dyw = rng.standard_normal((nz, nu)), rng.standard_normal((ny, nw))
    if seed % 3 == 0:
        Dinf_u[:, 0] = 0.0  # rank deficient
    Dk = cp.Variable((nu, ny))
    problem = cp.Problem(cp.Minimize(cp.sigma_max(Dinf_w + Dinf_u @ Dk @ Dyw)))
    problem.solve(solver="CLARABEL")
    assert_allclose(hinf_floor(Dinf_w, Dinf_u, Dyw), problem.value, rtol=1e-5, atol=1e-7)
    assert_allclose(hinf_floor(Dinf_w, Dinf_u, Dyw, strictly_proper=True), np.linalg.norm(Dinf_w, 2),
                    rtol=1e-12)


def test_floor_of_the_paper_plant_is_the_error_feedthrough(paper_params):
    plant = build_impedance_plant(paper_params, ImpedanceTarget.stiffness(0.6, paper_params))
    b = plant.blocks()
    res = mixed_synthesis(plant, gamma_inf=0.033)
    assert_allclose(res.hinf_floor, error_floor(plant), rtol=1e-9)
    assert_allclose(res.hinf_floor, paper_params.K_s * math.hypot(0.4, 0.1), rtol=1e-9)
    # With a free D_k the floor of the error channel alone would be lower (Parrott):
    assert hinf_floor(b.Dinf_w, b.Dinf_u, b.Dyw) <= res.hinf_floor
