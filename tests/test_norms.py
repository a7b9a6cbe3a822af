"""hinf_norm and h2_norm: analytic values, SLICOT (ab13dd), frequency sweeps, Gramians."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as la
from numpy.testing import assert_allclose

from sea_impedance import h2_norm, hinf_norm
from sea_impedance.synthesis import is_stable, peak_frequency


def second_order(zeta: float, wn: float = 1.0) -> control.StateSpace:
    return control.ss(control.tf([wn**2], [1.0, 2 * zeta * wn, wn**2]))


# ---------------------------------------------------------------- analytic values


@pytest.mark.parametrize("zeta", [0.7, 0.5, 0.2, 0.1, 1e-2, 1e-3, 1e-4, 1e-5])
@pytest.mark.parametrize("wn", [1.0, 250.0])
def test_second_order_peak(zeta, wn):
    # |wn^2/(s^2 + 2 zeta wn s + wn^2)| peaks at 1/(2 zeta sqrt(1 - zeta^2)) for zeta < 1/sqrt(2),
    # at w = wn sqrt(1 - 2 zeta^2).
    value, w_peak = peak_frequency(second_order(zeta, wn))
    assert_allclose(value, 1 / (2 * zeta * np.sqrt(1 - zeta**2)), rtol=1e-9)
    assert_allclose(w_peak, wn * np.sqrt(1 - 2 * zeta**2), rtol=1e-3)
    assert_allclose(hinf_norm(second_order(zeta, wn)), value, rtol=0, atol=0)


@pytest.mark.parametrize("zeta", [0.71, 1.0, 3.0])
def test_second_order_without_resonance(zeta):
    assert_allclose(hinf_norm(second_order(zeta, 7.0)), 1.0, rtol=1e-9)  # peak at DC


@pytest.mark.parametrize("a", [1e-3, 0.3, 1.0, 60.0, 1e5])
def test_first_order(a):
    # ||1/(s + a)||_inf = 1/a (at DC), ||1/(s + a)||_2 = 1/sqrt(2a).
    sys = control.ss([[-a]], [[1.0]], [[1.0]], [[0.0]])
    assert_allclose(hinf_norm(sys), 1 / a, rtol=1e-12)
    assert_allclose(h2_norm(sys), 1 / np.sqrt(2 * a), rtol=1e-12)


@pytest.mark.parametrize("zeta, wn", [(0.1, 1.0), (0.5, 10.0), (2.0, 3.0)])
def test_second_order_h2(zeta, wn):
    # ||wn^2/(s^2 + 2 zeta wn s + wn^2)||_2^2 = wn / (4 zeta).
    assert_allclose(h2_norm(second_order(zeta, wn)), np.sqrt(wn / (4 * zeta)), rtol=1e-10)


def test_peak_at_infinity_and_allpass():
    # (2s + 1)/(s + 1) rises from 1 at DC to 2 at infinity (a supremum that is not reached);
    # (s - 1)/(s + 1) is all-pass.
    assert_allclose(hinf_norm(control.ss(control.tf([2.0, 1.0], [1.0, 1.0]))), 2.0, rtol=1e-12)
    assert_allclose(hinf_norm(control.ss(control.tf([1.0, -1.0], [1.0, 1.0]))), 1.0, rtol=1e-12)


def test_mimo_diagonal_and_static():
    # diag(G1, G2): H-infinity norm is the larger, the H2 norm adds in squares.
    g1, g2 = second_order(0.05, 2.0), control.ss([[-4.0]], [[2.0]], [[1.0]], [[0.0]])
    sys = control.append(g1, g2)
    assert_allclose(hinf_norm(sys), 1 / (2 * 0.05 * np.sqrt(1 - 0.05**2)), rtol=1e-9)
    assert_allclose(h2_norm(sys), np.sqrt(2.0 / (4 * 0.05) + 4.0 / 8.0), rtol=1e-10)
    # A static gain: the H-infinity norm is its largest singular value.
    D = np.array([[3.0, 1.0], [0.0, 2.0]])
    assert_allclose(hinf_norm(control.ss([], [], [], D)), la.svdvals(D)[0], rtol=1e-14)
    assert h2_norm(control.ss([], [], [], D)) == np.inf


def test_mimo_rank_one_coupling():
    # G(s) = u v^T / (s + 1): the norm is |u| |v| at DC.
    u, v = np.array([[1.0], [2.0], [-2.0]]), np.array([[3.0, 4.0]])
    sys = control.ss([[-1.0]], v, u, np.zeros((3, 2)))
    assert_allclose(hinf_norm(sys), 3.0 * 5.0, rtol=1e-12)
    assert_allclose(h2_norm(sys), 15.0 / np.sqrt(2.0), rtol=1e-12)


def test_unstable_and_marginal_systems_have_infinite_norms():
    for sys in (control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]]),
                control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]]),
                control.ss(control.tf([1.0], [1.0, 0.0, 4.0]))):
        assert hinf_norm(sys) == np.inf
        assert h2_norm(sys) == np.inf
        assert not is_stable(sys)


def test_feedthrough_makes_h2_infinite():
    assert h2_norm(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.5]])) == np.inf


def test_rounding_residue_in_d_is_not_a_feedthrough():
    # Regression: a rounding residue of 1e-17 in D used to make the H2 norm infinite.
    sys = control.ss([[-1.0]], [[1.0]], [[1.0]], [[5.55e-17]])
    assert_allclose(h2_norm(sys), np.sqrt(0.5), rtol=1e-12)


def test_zero_system():
    assert hinf_norm(control.ss([[-1.0]], [[0.0]], [[1.0]], [[0.0]])) == 0.0
    assert h2_norm(control.ss([[-1.0]], [[0.0]], [[1.0]], [[0.0]])) == 0.0


# ---------------------------------------------------------------- random systems vs SLICOT


def random_stable(seed: int) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    n, m, p = int(rng.integers(1, 11)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + rng.uniform(1e-3, 1.0)) * np.eye(n)
    # Spread the time scales by a diagonal similarity (same norm, harder numbers).
    T = np.diag(10.0 ** rng.uniform(-2, 2, n))
    A = np.linalg.solve(T, A @ T)
    B = np.linalg.solve(T, rng.standard_normal((n, m)))
    C = rng.standard_normal((p, n)) @ T
    D = rng.standard_normal((p, m)) if seed % 2 else np.zeros((p, m))
    return control.ss(A, B, C, D)


SEEDS = list(range(40))


@pytest.mark.parametrize("seed", SEEDS)
def test_hinf_norm_matches_slicot_ab13dd(seed, sigma_max_sweep, slycot):
    sys = random_stable(seed)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n, m = B.shape
    p = C.shape[0]
    # SLICOT AB13DD directly (the routine behind control.linfnorm), with its own tolerance.
    reference, _ = slycot.ab13dd("C", "I", "N", "D", n, m, p, A, np.eye(n), B, C, D, tol=1e-12)
    value, w_peak = peak_frequency(sys)
    assert_allclose(value, reference, rtol=1e-8, atol=0)
    # A dense sweep is a lower bound; the reported peak frequency reaches the norm.
    omega = np.concatenate([[0.0], np.logspace(-5, 6, 3000)])
    # (hinf_norm is a lower bound within its rtol=1e-10 of the true norm)
    assert value >= np.max(sigma_max_sweep(A, B, C, D, omega)) * (1 - 1e-9)
    at_peak = (np.linalg.norm(D, 2) if np.isinf(w_peak)
               else sigma_max_sweep(A, B, C, D, np.array([w_peak]))[0])
    assert_allclose(at_peak, value, rtol=1e-9)


@pytest.mark.parametrize("seed", SEEDS[::2])
def test_h2_norm_matches_observability_gramian(seed):
    # An independent formula: ||G||_2^2 = trace(B^T Wo B), A^T Wo + Wo A + C^T C = 0.
    sys = random_stable(seed)
    A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
    Wo = la.solve_continuous_lyapunov(A.T, -C.T @ C)
    assert_allclose(h2_norm(sys), np.sqrt(np.trace(B.T @ Wo @ B)), rtol=1e-8)


def test_h2_norm_matches_frequency_integral():
    # ||G||_2^2 = (1/pi) int_0^inf ||G(jw)||_F^2 dw, by quadrature on a substitution w = tan(t).
    sys = random_stable(4)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    t = np.linspace(0.0, np.pi / 2, 200001)[:-1]
    w = np.tan(t)
    M = 1j * w[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    G = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (w.size, *B.shape)))
    integrand = np.sum(np.abs(G) ** 2, axis=(1, 2)) / np.cos(t) ** 2
    integral = np.trapezoid(integrand, t) / np.pi
    assert_allclose(h2_norm(sys), np.sqrt(integral), rtol=1e-4)


def test_non_normal_realization_regression(slycot):
    # Found by a random search (control.rss): a realization with entries ~1e4 and poles ~7
    # rad/s. hinf_norm was 3.5e-7 below SLICOT before commit 0c5996e (dense-grid start and
    # golden-section polish); the crossing test alone missed the flat top.
    A = np.array([
        [-8004.741273814096, 9033.527327760725, -11056.188901850828, -6142.18196447195,
         -2497.6655056639734],
        [-1138.6382529294165, 1282.4832087211244, -1571.81096810339, -873.5755963952055,
         -356.33267036524995],
        [2546.4701402279484, -2879.75986275081, 3517.617492689245, 1954.7063674018684,
         792.6815831078005],
        [2109.5914388906976, -2374.178160838965, 2915.138377322637, 1615.136794293554,
         660.5172574582408],
        [5074.103392080236, -5718.4044730980995, 7010.695747227878, 3888.7524757191736,
         1585.7803910756948]])
    B = np.array([[-0.6489491904641872, -0.09926897375464382], [-0.4959317245968613, 0.0],
                  [-2.070093391150329, -0.2260826073202667], [-0.540357363380724,
                                                               0.1347606914218516],
                  [0.0, 1.1159965567049963]])
    C = np.array([[-0.3433091935267173, 0.5241201840513948, 0.12894787878399208, 0.0, 0.0]])
    D = np.zeros((1, 2))
    reference, _ = slycot.ab13dd("C", "I", "N", "D", 5, 2, 1, A, np.eye(5), B, C, D, tol=1e-13)
    assert_allclose(hinf_norm(control.ss(A, B, C, D)), reference, rtol=1e-8)
