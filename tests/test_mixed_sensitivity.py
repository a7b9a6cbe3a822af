"""The textbook mixed-sensitivity designs, with integrator-like performance weights.

A performance weight ``W1 = (s/M + w_b) / (s + w_b A)`` with its pole at ``w_b A`` far
below the bandwidth (1e-2 to 1e-5 rad/s here) is how a designer asks for integral
action. It gives the plant a slow pole that the disturbance reaches only through the
measurement (``y = w - G u``), so the filter Riccati solution ``Y`` is zero and comes
out of the Schur solve as rounding magnified by that slow pole: taken for an
indefinite ``Y``, it made the Riccati route's bisection stop 5 to 20 % above the optimum
on such plants (a verified controller, so nothing flagged it).

References
----------
- SLICOT SB10AD through python-control's ``hinfsyn`` (a peer library, test-only): the
  optimal level of each plant; ours may not be more than 0.5 % above it (our
  bisection's tolerance and back-off are 0.1 %).
- The closed loop's norm by ``control.norm(..., "inf")`` (SLICOT AB13DD), independent
  of the package's own verification.
- S. Skogestad and I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley
  2005, Section 3.8 (the S/KS and S/T problems, the weight ``W_P``) and Example 2.11 (the
  plant ``200 / ((10 s + 1)(0.05 s + 1)^2)``).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from sea_impedance import hinf_synthesis
from sea_impedance.synthesis import riccati

S = control.tf("s")
PLANTS = {
    "first-order": 1 / (S + 1),
    "skogestad": 200 / ((10 * S + 1) * (0.05 * S + 1) ** 2),
    "non-minimum-phase": (1 - S) / ((S + 1) * (0.2 * S + 1)),
    "lightly-damped": 4 / (S**2 + 0.4 * S + 4),
}


def mixed_sensitivity(plant: str, pole: float, problem: str) -> control.StateSpace:
    """``[W1 S; W2 K S]`` (S/KS) or ``[W1 S; W2 K S; W3 T]`` (S/T, with a small W2 that keeps
    ``D_zu`` of full rank), ``W1 = (s/2 + 1) / (s + pole)``."""
    W1 = (S / 2 + 1) / (S + pole)
    if problem == "S/KS":
        return control.ss(control.augw(PLANTS[plant], W1, control.tf([0.1], [1])))
    W3 = control.tf([1, 10], [0.01, 100])
    return control.ss(control.augw(PLANTS[plant], W1, control.tf([0.01], [1]), W3))


FAMILY = [(plant, pole, problem) for plant in PLANTS for problem in ("S/KS", "S/T")
          for pole in (1e-2, 1e-3, 1e-4) + ((1e-5,) if problem == "S/KS" else ())]


def _check(P: control.StateSpace, res) -> float:
    _, _, slicot, _ = control.hinfsyn(P, 1, 1)
    loop = P.lft(res.controller, 1, 1)
    assert np.all(np.linalg.eigvals(np.asarray(loop.A)).real < 0)
    independent = float(control.norm(loop, p="inf"))
    assert independent == pytest.approx(res.hinf_norm, rel=1e-3)
    return float(slicot)


@pytest.mark.parametrize("plant, pole, problem", FAMILY)
def test_the_default_route_reaches_slicots_optimum(plant, pole, problem):
    P = mixed_sensitivity(plant, pole, problem)
    res = hinf_synthesis(P, 1, 1)
    slicot = _check(P, res)
    assert res.solver_info.name == "RICCATI"
    assert res.hinf_norm <= slicot * 1.005, (res.hinf_norm, slicot)


def test_a_false_no_of_the_riccati_test_is_caught_and_handed_to_the_lmis(monkeypatch):
    # The test as it was (a zero solution whose rounding has a negative sign taken for an
    # indefinite one): its bisection stops about 20 % above the optimum on this plant. The
    # probes below its bracket pass, so the default route lets the LMIs decide and keeps
    # the better.
    monkeypatch.setattr(riccati, "_zero", lambda X, floor: False)
    P = mixed_sensitivity("non-minimum-phase", 1e-2, "S/KS")
    fast = hinf_synthesis(P, 1, 1, algorithm="riccati")
    slicot = _check(P, fast)
    assert fast.hinf_norm > 1.1 * slicot                    # the miss is real ...
    assert any("may be above the optimum" in n for n in fast.notes)   # ... and said
    res = hinf_synthesis(P, 1, 1)
    _check(P, res)
    assert res.hinf_norm <= slicot * 1.005, (res.hinf_norm, slicot)
