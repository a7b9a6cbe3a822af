"""Plants whose minimal part has no states: z and y see none of the states, or none is excited.

The closed loop is then the constant matrix ``D_zw + D_zu D_k (I - D_yu D_k)^-1 D_yw`` at
every frequency, so the optimal H-infinity level is Parrott's floor of ``(D_zw, D_zu, D_yw)``
(Parrott 1978; Doyle, Glover, Khargonekar and Francis 1989, Lemma 3.3; ``D_yu`` is shifted out
of the loop), reached by a static gain, and the H2 norm is 0 once the H2 channel's
feedthrough is cancelled. Before this path existed the LMI route crashed inside cvxpy on such
plants, and a plant with no states at all was refused. The reference values are the
closed-form floor (``hinf_floor``, Parrott's formula, independent of any solver) and the
closed loop written out here by hand.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from sea_impedance.errors import AssumptionError, InfeasibleSpecificationError
from sea_impedance.synthesis import h2_synthesis, hinf_synthesis, mixed_synthesis
from sea_impedance.synthesis.assumptions import hinf_floor

RNG = np.random.default_rng(7)


def _unseen_plant(n: int, n_w: int, n_u: int, n_z: int, n_y: int, *, n_z2: int = 0):
    """A stable plant whose states drive nothing (C = 0). The last ``n_z2`` outputs of z get a
    feedthrough from w that some controller gain cancels (else their H2 norm is infinite)."""
    A = -np.diag(RNG.uniform(0.5, 5.0, n))
    B = RNG.standard_normal((n, n_w + n_u))
    C = np.zeros((n_z + n_y, n))
    D = RNG.standard_normal((n_z + n_y, n_w + n_u))
    D[n_z:, n_w:] = 0.0                      # D_yu = 0
    if n_z2:
        some_gain = RNG.standard_normal((n_u, n_y))
        D[n_z - n_z2:n_z, :n_w] = -D[n_z - n_z2:n_z, n_w:] @ some_gain @ D[n_z:, :n_w]
    return control.ss(A, B, C, D), D[:n_z, :n_w], D[:n_z, n_w:], D[n_z:, :n_w]


@pytest.mark.parametrize(("n_w", "n_u", "n_z", "n_y"), [(1, 1, 1, 1), (3, 1, 2, 1), (3, 2, 3, 2)])
def test_the_level_is_parrotts_floor_and_the_controller_is_static(n_w, n_u, n_z, n_y):
    P, D11, D12, D21 = _unseen_plant(3, n_w, n_u, n_z, n_y)
    r = hinf_synthesis(P, n_y, n_u)
    floor = hinf_floor(D11, D12, D21)
    assert r.controller.nstates == 0
    Dk = np.asarray(r.controller.D)
    by_hand = float(np.linalg.norm(D11 + D12 @ Dk @ D21, 2))
    assert by_hand == pytest.approx(floor, rel=1e-6, abs=1e-9)
    assert r.hinf_norm == pytest.approx(by_hand, rel=1e-9, abs=1e-12)
    assert r.stable and "no states" in " ".join(r.notes)


def test_a_bound_below_the_floor_is_refused_naming_it():
    P, D1, D12, D21 = _unseen_plant(2, 3, 1, 3, 1, n_z2=1)
    # with one control and one measurement the H2 cancellation fixes D_k: the floor is its norm
    dk = -D1[2:] @ np.linalg.pinv(D12[2:] @ D21)
    floor = float(np.linalg.norm(D1[:2] + D12[:2] @ dk @ D21, 2))
    assert floor > 0.1
    with pytest.raises(InfeasibleSpecificationError, match=r"cannot be met") as err:
        mixed_synthesis(P, 1, 1, 1, gamma_inf=0.9 * floor)
    assert err.value.best_achievable == pytest.approx(floor, rel=1e-6)
    r = mixed_synthesis(P, 1, 1, 1, gamma_inf=1.1 * floor)   # and one above it is met
    assert r.controller.nstates == 0 and r.hinf_norm <= 1.1 * floor


def test_the_h2_channel_feedthrough_is_cancelled_and_the_floor_taken_over_the_rest():
    # z = [z_inf (1); z_2 (1)], u 2 controls, y 1 measurement: D_k (2x1) has one free
    # direction left after cancelling the H2 feedthrough, over which the H-infinity
    # feedthrough is minimized.
    n_w, n_u, n_zi, n_z2, n_y = 2, 2, 1, 1, 1
    P, D1, D12, D21 = _unseen_plant(2, n_w, n_u, n_zi + n_z2, n_y, n_z2=n_z2)
    r = mixed_synthesis(P, n_y, n_u, n_z2)
    Dk = np.asarray(r.controller.D)
    closed = D1 + D12 @ Dk @ D21
    assert np.abs(closed[n_zi:]).max() < 1e-9          # H2 channel: no feedthrough left
    assert r.h2_norm == pytest.approx(0.0, abs=1e-9)
    # the best over the affine set, found by brute force along its one free direction
    rows = D12[n_zi:]                                   # 1 x 2: d2 + rows @ dk * D21 = 0
    null = np.array([-rows[0, 1], rows[0, 0]]) / np.linalg.norm(rows)
    ts = np.linspace(-20, 20, 400001)
    dks = Dk[:, 0][None] + ts[:, None] * null[None]
    values = [np.linalg.norm(D1[:n_zi] + D12[:n_zi] @ dk[:, None] @ D21, 2) for dk in dks[::50]]
    assert r.hinf_norm <= min(values) * (1 + 1e-6)


def test_a_feedthrough_from_u_to_y_is_taken_out_of_the_loop():
    # y = D_yw w + D_yu u: the closed loop is D_zw + D_zu (I - D_k D_yu)^-1 D_k D_yw, and the
    # level is still Parrott's floor of (D_zw, D_zu, D_yw) (loop shifting).
    P, D11, D12, D21 = _unseen_plant(2, 3, 2, 2, 2)
    D = np.asarray(P.D).copy()
    Dyu = RNG.standard_normal((2, 2))
    D[2:, 3:] = Dyu
    P = control.ss(P.A, P.B, P.C, D)
    r = hinf_synthesis(P, 2, 2)
    Dk = np.asarray(r.controller.D)
    by_hand = D11 + D12 @ np.linalg.solve(np.eye(2) - Dk @ Dyu, Dk) @ D21
    assert float(np.linalg.norm(by_hand, 2)) == pytest.approx(hinf_floor(D11, D12, D21),
                                                               rel=1e-6, abs=1e-9)
    assert r.hinf_norm == pytest.approx(float(np.linalg.norm(by_hand, 2)), rel=1e-9, abs=1e-12)


def _with_dyu(P, n_w, n_z, Dyu):
    D = np.asarray(P.D).copy()
    D[n_z:, n_w:] = Dyu
    return control.ss(P.A, P.B, P.C, D)


def _closed(D, n_w, n_z, Dk):
    """D_zw + D_zu D_k (I - D_yu D_k)^-1 D_yw, written out."""
    D11, D12, D21, D22 = D[:n_z, :n_w], D[:n_z, n_w:], D[n_z:, :n_w], D[n_z:, n_w:]
    return D11 + D12 @ Dk @ np.linalg.solve(np.eye(D22.shape[0]) - D22 @ Dk, D21)


def test_h2_and_mixed_with_a_feedthrough_from_u_to_y_end_with_a_zero_h2_norm():
    # z = [z_inf (1); z_2 (1)], 2 controls, 2 measurements, D_yu != 0
    n_w, n_zi, n_z2 = 2, 1, 1
    P, *_ = _unseen_plant(2, n_w, 2, n_zi + n_z2, 2, n_z2=n_z2)
    P = _with_dyu(P, n_w, n_zi + n_z2, 0.5 * RNG.standard_normal((2, 2)))
    D = np.asarray(P.D)
    mixed = mixed_synthesis(P, 2, 2, n_z2)
    closed = _closed(D, n_w, n_zi + n_z2, np.asarray(mixed.controller.D))
    assert np.abs(closed[n_zi:]).max() < 1e-9 and mixed.h2_norm < 1e-9
    assert mixed.hinf_norm == pytest.approx(float(np.linalg.norm(closed[:n_zi], 2)), rel=1e-9)
    # pure H2 on the H2 rows alone: the same cancellation
    only_h2 = control.ss(P.A, P.B, np.asarray(P.C)[n_zi:], D[n_zi:])
    r = h2_synthesis(only_h2, 2, 2)
    closed = _closed(D[n_zi:], n_w, n_z2, np.asarray(r.controller.D))
    assert r.controller.nstates == 0 and np.abs(closed[:n_z2]).max() < 1e-9
    assert r.h2_norm < 1e-9


def test_a_plant_without_states_gets_the_static_optimum():
    D = RNG.standard_normal((3, 3))
    D[2:, 2:] = 0.0                                       # w 2, u 1; z 2, y 1
    P = control.ss(np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((3, 0)), D)
    r = hinf_synthesis(P, 1, 1)
    closed = _closed(D, 2, 2, np.asarray(r.controller.D))
    assert float(np.linalg.norm(closed, 2)) == pytest.approx(
        hinf_floor(D[:2, :2], D[:2, 2:], D[2:, :2]), rel=1e-6)


def test_a_hidden_unstable_mode_is_refused_with_a_message():
    A = np.array([[1.0]])                                # unstable, not seen by z or y
    P = control.ss(A, [[1.0, 1.0]], [[0.0], [0.0]], [[1.0, 1.0], [1.0, 0.0]])
    with pytest.raises(AssumptionError, match=r"detectable|stabilizable"):
        hinf_synthesis(P, 1, 1)
