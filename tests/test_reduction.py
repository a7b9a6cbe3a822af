"""reduce_controller: minimal realization and balanced truncation, checked by frequency sweeps."""

from __future__ import annotations

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.lti.reduction import reduce_controller


def _response(K, f):
    return np.array([np.asarray(K(2j * np.pi * x)).reshape(-1) for x in f])


def test_a_first_order_system_has_the_analytic_hankel_value():
    # G = b/(s + a): controllability Gramian b^2/(2a), observability 1/(2a), so the Hankel
    # singular value is |b|/(2a) (Glover 1984, or by hand from the two Lyapunov equations).
    a, b = 3.0, 5.0
    r = reduce_controller(control.ss([[-a]], [[b]], [[1.0]], [[0.0]]))
    np.testing.assert_allclose(r.hankel_values, [b / (2 * a)], rtol=1e-12)
    assert r.controller.nstates == 1 and r.error_bound == 0.0


def test_duplicated_states_are_removed_without_changing_the_response():
    # two parallel copies of the same block with an integrator: minimal order is that of one
    one = control.ss(control.tf([1.0, 2.0], [1.0, 3.0, 5.0]) * control.tf([1.0, 1.0], [1.0, 0.0]))
    twice = control.parallel(one, one)
    assert twice.nstates == 2 * one.nstates
    r = reduce_controller(twice)
    assert r.controller.nstates == one.nstates == r.minimal_order
    f = np.logspace(-2, 2, 200)
    np.testing.assert_allclose(_response(r.controller, f), _response(twice, f), rtol=1e-8)
    # the integrator is kept exactly
    assert np.min(np.abs(np.linalg.eigvals(np.asarray(r.controller.A)))) < 1e-9


def test_truncation_error_is_within_twice_the_discarded_hankel_values():
    rng = np.random.default_rng(7)
    G = control.rss(10, 2, 2, strictly_proper=False)
    G = control.ss(np.asarray(G.A) - 0.1 * np.eye(10), G.B, G.C, G.D)     # well inside the LHP
    integ = control.ss([[0.0]], rng.normal(size=(1, 2)), rng.normal(size=(2, 1)), np.zeros((2, 2)))
    K = control.parallel(G, integ)
    for order in (9, 7, 5, 3):
        r = reduce_controller(K, order)
        assert r.controller.nstates == order
        f = np.logspace(-2, 3, 600)
        diff = _response(r.controller, f) - _response(K, f)
        worst = max(np.linalg.svd(d.reshape(2, 2), compute_uv=False)[0] for d in diff)
        assert worst <= r.error_bound * (1 + 1e-6) + 1e-12
        assert r.error_bound == pytest.approx(2 * r.hankel_values[order - 1:].sum(), rel=1e-12)


def test_a_spec_design_controller_is_minimal_and_reducible():
    design = si.load_design(__file__.rsplit("/", 1)[0] + "/data/spec-design-0.3Ks.json")
    K = design.controller
    r = reduce_controller(K)
    assert r.controller.nstates <= K.nstates
    f = np.logspace(-1, 2.6, 200)
    np.testing.assert_allclose(_response(r.controller, f), _response(K, f), rtol=1e-5)


def test_bad_orders_are_refused():
    K = control.ss(control.tf([1.0], [1.0, 0.0]))
    for bad in (0, -1, 2.5, "3", True):
        with pytest.raises(si.InvalidParameterError, match=r"order must be a positive integer"):
            reduce_controller(K, bad)  # type: ignore[arg-type]
    two = control.ss(control.tf([1.0], [1.0, 0.0, 0.0]))
    with pytest.raises(si.InvalidParameterError, match=r"below the 2 marginally stable state"):
        reduce_controller(two, 1)
