"""H-infinity synthesis by Riccati gamma-iteration (``algorithm="riccati"``, the default route
for regular plants).

References used here:

- SLICOT SB10AD through python-control's ``hinfsyn`` (a peer library, test-only): on seeded
  random regular plants with general ``D11``, non-normalized ``D12``/``D21`` and ``D22 = 0``
  its optimal level must agree with ours. SB10AD reports the level of its bisection (an
  upper bound of the optimum within its tolerance), so ours may not be far below it, nor
  more than our back-off above it.
- The LMI route of this package, an independent algorithm (Scherer's change of variables,
  interior point), on the same plants.
- Loop shifting (Safonov, Limebeer, Chiang 1989): ``D22`` does not change the optimum, so a
  plant with ``D22 != 0`` must give the same level as with ``D22 = 0``.
- Every controller is re-checked without the package (``check_hinf_result`` of
  ``test_compleib.py``: closed loop written out, stability, a dense frequency sweep), or for
  ``D22 != 0`` on the closed loop formed here.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from test_compleib import Blocks, ClosedLoop, check_hinf_result, swept_hinf_norm

from sea_impedance import InvalidParameterError, SolverError, hinf_synthesis


def random_regular(seed: int, d22: bool = False) -> Blocks:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    nw, nu = int(rng.integers(1, 4)), int(rng.integers(1, 3))
    nz, ny = nu + int(rng.integers(0, 3)), int(rng.integers(1, nw + 1))
    return Blocks(A=rng.normal(size=(n, n)), B1=rng.normal(size=(n, nw)),
                  B2=rng.normal(size=(n, nu)), C1=rng.normal(size=(nz, n)),
                  Cy=rng.normal(size=(ny, n)), D11=0.3 * rng.normal(size=(nz, nw)),
                  D12=rng.normal(size=(nz, nu)), D21=rng.normal(size=(ny, nw)),
                  D22=(0.5 * rng.normal(size=(ny, nu)) if d22 else np.zeros((ny, nu))))


SEEDS = range(1, 9)


@pytest.mark.parametrize("seed", SEEDS)
def test_riccati_optimum_agrees_with_slicot_and_with_the_lmis(seed):
    b = random_regular(seed)
    P = b.statespace()
    res = hinf_synthesis(P, n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="riccati")
    check_hinf_result(b, res)
    assert res.solver_info.name == "RICCATI" and res.stable
    _, _, slicot, _ = control.hinfsyn(P, b.n_meas, b.n_ctrl)
    # Our default tolerance 0.002: the level is bracketed to 0.05 % and the controller built
    # 0.1 % above; SB10AD's own level is within its bisection tolerance of the optimum.
    assert slicot * (1 - 0.005) <= res.hinf_norm <= slicot * (1 + 0.005), (res.hinf_norm, slicot)
    lmi = hinf_synthesis(P, n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="lmi")
    assert lmi.solver_info.name == "CLARABEL"
    assert abs(res.hinf_norm - lmi.hinf_norm) <= 0.005 * lmi.hinf_norm, (res.hinf_norm,
                                                                         lmi.hinf_norm)


def _closed_loop_with_d22(b: Blocks, K: control.StateSpace) -> ClosedLoop:
    """w -> z for u = K y with D22 != 0, solved for the algebraic loop here."""
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    nu = b.B2.shape[1]
    # u = Ck xk + Dk (Cy x + D21 w + D22 u)  =>  u = E (Ck xk + Dk Cy x + Dk D21 w)
    E = np.linalg.inv(np.eye(nu) - Dk @ b.D22)
    Ux = E @ Dk @ b.Cy
    Uk = E @ Ck
    Uw = E @ Dk @ b.D21
    Yx, Yk, Yw = b.Cy + b.D22 @ Ux, b.D22 @ Uk, b.D21 + b.D22 @ Uw
    A = np.block([[b.A + b.B2 @ Ux, b.B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    B = np.vstack([b.B1 + b.B2 @ Uw, Bk @ Yw])
    C = np.hstack([b.C1 + b.D12 @ Ux, b.D12 @ Uk])
    D = b.D11 + b.D12 @ Uw
    return ClosedLoop(A, B, C, D)


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_d22_is_shifted_out_of_the_loop(seed):
    with_d22 = random_regular(seed, d22=True)
    without = with_d22._replace(D22=np.zeros_like(with_d22.D22))
    res = hinf_synthesis(with_d22.statespace(), n_meas=with_d22.n_meas,
                         n_ctrl=with_d22.n_ctrl, algorithm="riccati")
    ref = hinf_synthesis(without.statespace(), n_meas=without.n_meas, n_ctrl=without.n_ctrl,
                         algorithm="riccati")
    cl = _closed_loop_with_d22(with_d22, res.controller)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    sweep = swept_hinf_norm(cl, [res.peak_frequency])
    assert sweep == pytest.approx(res.hinf_norm, rel=1e-3)
    assert res.hinf_norm == pytest.approx(ref.hinf_norm, rel=2e-3)


def test_singular_plant_is_left_to_the_lmis():
    # D12 = 0 in its second row only: z = [x; 0 u] gives D_zu of rank 0 (singular).
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]],
                   [[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    assert res.solver_info.name == "CLARABEL"
    with pytest.raises(SolverError, match=r'Riccati route .*singular.*algorithm="lmi"'):
        hinf_synthesis(P, n_meas=1, n_ctrl=1, algorithm="riccati")


@pytest.mark.filterwarnings("error::RuntimeWarning")   # NaN from the degenerate AREs is quiet
def test_imaginary_axis_zero_is_left_to_the_lmis():
    # x' = u, z = [x; u], y = x + w: the disturbance does not excite the integrator, so
    # [A - jwI, B_w; C_y, D_yw] loses rank at w = 0 and no Riccati level passes.
    P = control.ss([[0.0]], [[0.0, 1.0]], [[1.0], [0.0], [1.0]],
                   [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(SolverError, match="imaginary axis"):
        hinf_synthesis(P, n_meas=1, n_ctrl=1, algorithm="riccati")
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    assert res.solver_info.name == "CLARABEL" and res.stable


def test_unknown_algorithm_is_named():
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(InvalidParameterError, match=r"unknown algorithm 'newton'.*'auto'"):
        hinf_synthesis(P, n_meas=1, n_ctrl=1, algorithm="newton")


def test_result_states_its_bracket():
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    assert res.solver_info.name == "RICCATI"
    (stage,) = res.solver_info.stages
    assert stage.purpose.startswith("gamma-iteration") and stage.iterations > 5
    # The infimum of this plant is 0 (the disturbance is measured exactly): the note states
    # only what passed and failed the numerical test, not a bracket of the optimum.
    assert any("the lowest level that passed the Riccati test" in note for note in res.notes)
    assert not any("optimum lies" in note for note in res.notes)
    assert res.hinf_norm <= res.certified_hinf


def test_tiny_tolerance_ends():
    """A tolerance below the resolution of floating point stops the bisection (200 tests at
    most) instead of spinning."""
    P = control.ss([[-2.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [0.5, 0.0]])
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1, tolerance=1e-17, algorithm="riccati")
    assert res.stable and res.solver_info.stages[0].iterations <= 210


def test_units_of_the_control_do_not_make_a_plant_singular():
    # z = 1e-9 (x + u): D_zu = 1e-9 is of full rank; in other units of u it is 1.
    Q = control.ss([[-1.0]], [[1.0, 1.0]], [[1e-9], [1.0]], [[0.0, 1e-9], [1.0, 0.0]])
    res = hinf_synthesis(Q, n_meas=1, n_ctrl=1, algorithm="riccati")
    assert res.solver_info.name == "RICCATI" and res.stable


def badly_scaled(seed: int) -> Blocks:
    """A random regular plant with inputs and outputs scaled over 1e-4..1e4 and its states
    over 1e-2..1e2 (a review found the Riccati route failing on such plants before the
    states were balanced)."""
    b = random_regular(seed)
    rng = np.random.default_rng(seed + 1000)
    n, nw, nu, nz, ny = b.A.shape[0], b.B1.shape[1], b.B2.shape[1], b.C1.shape[0], b.n_meas
    s_in = rng.permutation(np.logspace(4, -4, nw + nu))
    s_out = rng.permutation(np.logspace(-4, 4, nz + ny))
    t = np.logspace(-2, 2, n)
    B = np.hstack([b.B1, b.B2]) * s_in[None, :] / t[:, None]
    C = np.vstack([b.C1, b.Cy]) * s_out[:, None] * t[None, :]
    D = np.block([[b.D11, b.D12], [b.D21, b.D22]]) * s_out[:, None] * s_in[None, :]
    A = b.A * t[None, :] / t[:, None]
    return Blocks(A=A, B1=B[:, :nw], B2=B[:, nw:], C1=C[:nz], Cy=C[nz:], D11=D[:nz, :nw],
                  D12=D[:nz, nw:], D21=D[nz:, :nw], D22=D[nz:, nw:])


@pytest.mark.parametrize("seed", range(100, 106))
def test_badly_scaled_plants_and_their_state_coordinates(seed):
    """The level does not depend on the states' coordinates (a diagonal similarity of
    condition 1e6 here), and each controller passes the check made without the package."""
    b = badly_scaled(seed)
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="riccati")
    check_hinf_result(b, res)
    t = np.logspace(-3, 3, b.A.shape[0])
    moved = b._replace(A=b.A * t[None, :] / t[:, None], B1=b.B1 / t[:, None],
                       B2=b.B2 / t[:, None], C1=b.C1 * t[None, :], Cy=b.Cy * t[None, :])
    again = hinf_synthesis(moved.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl,
                           algorithm="riccati")
    check_hinf_result(moved, again)
    assert again.hinf_norm == pytest.approx(res.hinf_norm, rel=3e-3)
