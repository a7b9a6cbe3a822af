"""The SEA model against the paper's G1, G2 (Yu and Zou 2017, eq. 2-3), written out here."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from sea_impedance import G1, G2, SEAParameters, sea_state_space

OMEGA = np.logspace(-3, 5, 400)  # rad/s


def paper_G1(p: SEAParameters, s: np.ndarray) -> np.ndarray:
    """G1 = (K_pv s + K_iv) K_s / (J_A s^3 + (b_f + K_pv) s^2 + (K_iv + K_s) s), eq. (2)."""
    num = np.polyval([p.K_pv * p.K_s, p.K_iv * p.K_s], s)
    den = np.polyval([p.J_A, p.b_f + p.K_pv, p.K_iv + p.K_s, 0.0], s)
    return num / den


def paper_G2(p: SEAParameters, s: np.ndarray) -> np.ndarray:
    """G2 = -(J_A s^2 + (b_f + K_pv) s + K_iv) K_s / (J_A s^2 + (b_f + K_pv) s + K_iv + K_s)."""
    num = np.polyval([p.J_A, p.b_f + p.K_pv, p.K_iv], s) * p.K_s
    den = np.polyval([p.J_A, p.b_f + p.K_pv, p.K_iv + p.K_s], s)
    return -num / den


def response(sys, omega: np.ndarray) -> np.ndarray:
    """Frequency response as an array (outputs, inputs, frequencies), from the matrices."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    M = 1j * omega[:, None, None] * np.eye(n)[None] - A[None]
    G = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (omega.size, *B.shape))) + D[None]
    return np.moveaxis(G, 0, -1)


def _scaled(factors: tuple[float, ...]) -> SEAParameters:
    p = SEAParameters.paper()
    names = ("J_A", "b_f", "K_s", "K_pv", "K_iv")
    return p.replace(**{n: getattr(p, n) * f for n, f in zip(names, factors, strict=True)})


PARAMS = [
    pytest.param(SEAParameters.paper(), id="table-1"),
    pytest.param(_scaled((2.0, 0.5, 1.7, 0.6, 1.9)), id="scaled-a"),
    pytest.param(_scaled((0.5, 2.0, 0.5, 2.0, 0.5)), id="scaled-b"),
    pytest.param(SEAParameters.paper().replace(b_f=0.0), id="no-damping"),
]


@pytest.mark.parametrize("params", PARAMS)
def test_state_space_reproduces_G1_and_G2(params):
    sys = sea_state_space(params)
    H = response(sys, OMEGA)
    s = 1j * OMEGA
    assert sys.input_labels == ["v", "phi_s"]
    assert sys.output_labels == ["tau_L", "omega_A", "phi_A"]
    assert_allclose(H[0, 0], paper_G1(params, s), rtol=1e-9, atol=0)
    assert_allclose(H[0, 1], paper_G2(params, s), rtol=1e-9, atol=0)


@pytest.mark.parametrize("params", PARAMS)
def test_transfer_functions_reproduce_the_paper(params):
    s = 1j * OMEGA
    assert_allclose(G1(params)(s), paper_G1(params, s), rtol=1e-9, atol=0)
    assert_allclose(G2(params)(s), paper_G2(params, s), rtol=1e-9, atol=0)


def test_outputs_are_consistent(paper_params):
    # tau_L = K_s (phi_A - phi_s) and omega_A = d phi_A / dt, for both inputs.
    H = response(sea_state_space(paper_params), OMEGA)
    tau, omega_A, phi_A = H
    Ks = paper_params.K_s
    assert_allclose(tau[0], Ks * phi_A[0], rtol=1e-10, atol=0)
    assert_allclose(tau[1], Ks * (phi_A[1] - 1.0), rtol=1e-10, atol=1e-15)
    assert_allclose(omega_A, 1j * OMEGA * phi_A, rtol=1e-9, atol=1e-14)


def test_physical_limits(paper_params):
    # At low frequency the velocity loop holds the motor: G2 -> -K_s K_iv / (K_iv + K_s);
    # at high frequency the motor cannot follow: G2 -> -K_s (the bare spring).
    p = paper_params
    assert_allclose(G2(p)(1e-9j), -p.K_s * p.K_iv / (p.K_iv + p.K_s), rtol=1e-7, atol=0)
    assert_allclose(G2(p)(1e9j), -p.K_s, rtol=1e-6, atol=0)
    # G1 has the integrator of the velocity source: |s G1(s)| -> K_iv K_s / (K_iv + K_s).
    assert_allclose(abs(1e-6j * G1(p)(1e-6j)), p.K_iv * p.K_s / (p.K_iv + p.K_s), rtol=1e-6)


def test_poles_and_minimality(paper_params):
    p = paper_params
    sys = sea_state_space(p)
    assert sys.nstates == 3
    poles = np.sort_complex(np.linalg.eigvals(np.asarray(sys.A)))
    expected = np.sort_complex(np.roots([p.J_A, p.b_f + p.K_pv, p.K_iv + p.K_s, 0.0]))
    assert_allclose(poles, expected, rtol=1e-9, atol=1e-12)
    A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
    for lam in poles:  # PBH tests, relative to the size of the pencil
        M = np.hstack([lam * np.eye(3) - A, B])
        assert np.linalg.svd(M, compute_uv=False)[-1] > 1e-8 * np.linalg.norm(M, 2)
        M = np.vstack([lam * np.eye(3) - A, C])
        assert np.linalg.svd(M, compute_uv=False)[-1] > 1e-8 * np.linalg.norm(M, 2)


def _motion_case():
    """A period-by-period case that exercises every branch: friction, saturation, a moving hand."""
    from sea_impedance.model.plant import SeaMotion
    p = SEAParameters.paper()
    m, dt, n = 10, 1e-3, 3000
    sea = SeaMotion(p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv, h=dt / m, substeps=m,
                    coulomb_friction=0.05, coulomb_velocity=0.01, velocity_limit=20.0)
    t = np.arange(n) * dt
    cmd = 30.0 * np.sin(2 * np.pi * 3.0 * t)  # beyond the limit at the peaks
    phi = 0.2 * np.sin(2 * np.pi * 0.7 * np.arange(2 * n * m + 1) * dt / (2 * m))
    return sea, cmd, phi


def test_a_run_of_periods_is_the_closed_loop_step_repeated(monkeypatch):
    # SeaMotion.run (a whole command at once, as the open-loop stand-in and the friction fit
    # use it) against advance (one period at a time, as the closed loop uses it).
    monkeypatch.setenv("SEA_IMPEDANCE_JIT", "0")
    sea, cmd, phi = _motion_case()
    states = sea.run(cmd, phi)
    step, _, _ = _motion_case()
    phi_list = phi.tolist()
    for k, u in enumerate(cmd.tolist()):
        assert (step.phiA, step.omega) == tuple(states[k]), k
        step.advance(u, phi_list, 2 * k * step.m)
    assert (step.phiA, step.omega, step.xi) == (sea.phiA, sea.omega, sea.xi)
    assert np.max(np.abs(states[:, 1])) > 5.0  # it moved (and the friction acted)


def test_the_compiled_integration_agrees_with_the_python_one(monkeypatch):
    pytest.importorskip("numba")
    from sea_impedance.model import rk4
    assert rk4.compiled() is not None
    sea, cmd, phi = _motion_case()
    fast = sea.run(cmd, phi)
    monkeypatch.setenv("SEA_IMPEDANCE_JIT", "0")
    assert rk4.compiled() is None
    slow_sea, _, _ = _motion_case()
    slow = slow_sea.run(cmd, phi)
    # The same operations in the same order (no fast-math): equal to rounding.
    assert_allclose(fast, slow, rtol=1e-12, atol=1e-12 * np.max(np.abs(slow)))
    assert_allclose((sea.phiA, sea.omega, sea.xi), (slow_sea.phiA, slow_sea.omega, slow_sea.xi),
                    rtol=1e-12, atol=1e-15)


def test_the_integration_matches_the_linear_model_without_friction(monkeypatch):
    # Without friction and saturation the SEA is linear: the RK4 periods against the exact
    # zero-order-hold solution (scipy's matrix exponential) of sea_state_space's matrices.
    from scipy.linalg import expm

    from sea_impedance.model.plant import SeaMotion, sea_matrices
    p = SEAParameters.paper()
    m, dt, n = 10, 1e-3, 2000
    sea = SeaMotion(p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv, h=dt / m, substeps=m)
    cmd = np.sin(2 * np.pi * 2.0 * np.arange(n) * dt)
    states = sea.run(cmd, np.zeros(2 * n * m + 1))
    A, B, _, _ = sea_matrices(p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv)
    big = expm(np.block([[A, B[:, :1]], [np.zeros((1, 4))]]) * dt)
    Phi, Gam = big[:3, :3], big[:3, 3]
    x, exact = np.zeros(3), np.empty((n, 2))
    for k in range(n):
        exact[k] = x[0], x[1]
        x = Phi @ x + Gam * cmd[k]
    for j in (0, 1):  # RK4 at 0.1 ms substeps: its error is far below 1e-9 of the motion
        assert_allclose(states[:, j], exact[:, j], rtol=0, atol=1e-9 * np.max(np.abs(exact[:, j])))
