"""The synthesis must not depend on the realization of the plant it is given.

Regression: the general impedance case with W_e rolled off at 2 Hz reached an
H-infinity norm of 0.553 when its weights were realized by scipy's ``tf2ss``
(python-control without slycot) and 0.0434 with slycot's realization; the
optimum is a property of the transfer function alone.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.design.diagnostics import roll_off_error_weight


def _similar(P: control.StateSpace, seed: int) -> control.StateSpace:
    """The same system in random, moderately conditioned state coordinates."""
    rng = np.random.default_rng(seed)
    n = P.nstates
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    T = Q @ np.diag(np.geomspace(0.1, 10.0, n)) @ Q.T
    Ti = np.linalg.inv(T)
    return control.ss(Ti @ P.A @ T, Ti @ P.B, P.C @ T, P.D)


@pytest.fixture(scope="module")
def general_plant():
    p = si.PAPER_PLATFORM
    target = si.paper_case("general").target(p)
    weights = roll_off_error_weight(si.Weights.paper(p, target), cutoff_hz=2.0, order=2)
    return si.build_impedance_plant(p, target, weights)


@pytest.fixture(scope="module")
def general_reference(general_plant):
    """The general case's design in its own realization, which every seed compares with."""
    return si.mixed_synthesis(general_plant, gamma_2=43.4)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_general_case_optimum_is_realization_independent(general_plant, general_reference, seed):
    ref = general_reference
    other = _similar(general_plant.sys, seed)
    res = si.mixed_synthesis(other, 2, 1, 1, gamma_2=43.4)
    assert res.stable and ref.stable
    assert res.h2_norm <= 43.4 * (1 + 1e-6)
    # The rebalancing rounds stop when a round improves the optimum by less than half
    # the tolerance, so two realizations agree to about a percent, not to the solver's
    # accuracy.
    np.testing.assert_allclose(res.hinf_norm, ref.hinf_norm, rtol=0.02)
    # Reference value from this project's own LMI (no published one exists); it is far
    # below the 0.553 the realization-dependent scaling used to stop at.
    assert ref.hinf_norm < 0.05


# Known limitation (open, issue 25): the certified H2 bound of the two realizations agrees to
# 2 % where this test was written, to 2.7 % on an AMD EPYC (OpenBLAS Haswell kernels: 11.80
# against 11.49), since the rebalancing rounds stop at a point that depends on round-off.
@pytest.mark.xfail(strict=False, raises=AssertionError,
                   reason="known limitation on some machines: the certified H2 bounds of two "
                   "realizations differ by 2.7 % (issue 25)")
def test_paper_case_realization_independent():
    p = si.PAPER_PLATFORM
    case = si.paper_case("stiffness-0.6")
    plant = si.build_impedance_plant(p, case.target(p))
    ref = si.mixed_synthesis(plant, gamma_inf=case.gamma_e)
    res = si.mixed_synthesis(_similar(plant.sys, 3), 2, 1, 1, gamma_inf=case.gamma_e)
    assert res.hinf_norm <= case.gamma_e and res.stable
    np.testing.assert_allclose(res.certified_h2, ref.certified_h2, rtol=0.02)
