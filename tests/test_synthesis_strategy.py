"""The synthesis strategy as data: its trace, its budget, its named strategies (issue 25).

References
----------
- The HE1 plant of COMPleib (F. Leibfritz, 2004) with a slow mode driven by ``u`` and
  seen by ``y`` added, in transformed coordinates (``test_singular_plants.py``): its
  optimum is HE1's, 0.073624 (SB10AD regularized, ``tests/data/compleib-cases.json``).
  On it the plant as given, and the first regularization that verifies, stop 2-4 % above
  the optimum (or no controller of the plant as given passes the check, as the solves
  fall): the default strategy goes on (the result is not confirmed) and ends within 1 %.
- The paper's 0.6 K_s case (Yu & Zou 2017, Table 1): the H2 norm minimized under its
  gamma_e.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_compleib import check_hinf_result
from test_singular_plants import MODE_RATES, augmented, regular_plants, transformed

import sea_impedance as si
from sea_impedance.errors import InvalidParameterError, SolverError
from sea_impedance.synthesis import hinf_synthesis, mixed_synthesis
from sea_impedance.synthesis.ledger import Budget, BudgetSpentError
from sea_impedance.synthesis.strategy import STRATEGIES, confirmed


@pytest.fixture(scope="module")
def he1_augmented():
    base, reference = regular_plants()["HE1"]
    rate = MODE_RATES["slow"]
    b = transformed(augmented(base, "u_driven_y_seen", rate, 0.5 * reference * rate))
    return b, reference


@pytest.fixture(scope="module")
def by_strategy(he1_augmented):
    b, _ = he1_augmented
    return {name: hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl,
                                 algorithm="lmi", strategy=name) for name in STRATEGIES}


@pytest.fixture(scope="module")
def paper_plant():
    params = si.PAPER_PLATFORM
    case = si.PAPER_CASES[1]
    return si.build_impedance_plant(params, case.target(params)), case.gamma_e


def test_the_trace_accounts_for_every_solve_and_marks_the_route_kept(by_strategy, he1_augmented):
    b, reference = he1_augmented
    res = by_strategy["confirm"]
    assert res.strategy == "confirm"
    assert [r.kept for r in res.trace].count(True) == 1
    kept = next(r for r in res.trace if r.kept)
    assert kept.outcome == "verified" and kept.value == pytest.approx(res.hinf_norm, rel=1e-12)
    # every solve of the routes is in the trace, with its status
    assert all(len(r.statuses) == r.solves for r in res.trace)
    assert kept.solves == len(res.solver_info.stages)
    assert [s.status for s in res.solver_info.stages] == list(kept.statuses)
    # the plant as given's optimum was not confirmed (or no controller of it passed), so the
    # plant was regularized; the singular directions' regularizations were not confirmed
    # either, so the default went on (every state)
    as_given = res.trace[0]
    assert as_given.route == "LMIs, plant as given" and not as_given.kept
    assert all(r.route.startswith("LMIs, regularized") for r in res.trace[1:])
    assert ("not confirmed" in res.trace[1].why
            or "gave no verified controller" in res.trace[1].why)
    assert "not confirmed" in res.trace[-1].why
    assert kept.route.startswith("LMIs, regularized")
    check_hinf_result(b, res)
    assert res.hinf_norm <= reference * 1.01
    # the summary shows the trace, one line per route
    text = res.summary()
    assert "strategy 'confirm'" in text and text.count(" solve(s), ") == len(res.trace)


def test_the_strategies_are_ordered_by_their_value(by_strategy, he1_augmented):
    """The same routes in the same order (deterministic solves), each strategy running a prefix
    of the next one's: the exhaustive ladder's value is at most the default's, which is at most
    the first's; and here the first stops 2 % above the optimum (the reason for the default)."""
    _, reference = he1_augmented
    first, confirm, exhaustive = (by_strategy[k] for k in ("first", "confirm", "exhaustive"))
    routes = [[r.route for r in res.trace] for res in (first, confirm, exhaustive)]
    assert routes[1][:len(routes[0])] == routes[0] and routes[2][:len(routes[1])] == routes[1]
    assert len(routes[0]) < len(routes[1])
    assert not confirmed(first)
    assert exhaustive.hinf_norm <= confirm.hinf_norm <= first.hinf_norm
    assert first.hinf_norm > reference * 1.01 > confirm.hinf_norm


def test_two_regularizations_that_agree_settle_the_optimum():
    """HE1 with an unexcited mode seen by ``y`` (slow, transformed): the plant as given's
    optimum is unconfirmed, the singular directions regularized at eps = 1e-4 and 1e-5 agree
    within 1 %, so the default does not regularize every state; the exhaustive ladder, which
    does, keeps the same controller."""
    base, reference = regular_plants()["HE1"]
    rate = MODE_RATES["slow"]
    b = transformed(augmented(base, "unexcited_seen", rate, 0.5 * reference * rate))
    confirm, exhaustive = (hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl,
                                          algorithm="lmi", strategy=name)
                           for name in ("confirm", "exhaustive"))
    regularized = [r for r in confirm.trace if r.route.startswith("LMIs, regularized")]
    assert regularized and not any("every state" in r.route for r in confirm.trace)
    last, before = regularized[-1].value, regularized[-2].value
    assert STRATEGIES["confirm"].settles(before, last)
    assert any("every state" in r.route for r in exhaustive.trace)
    assert confirm.hinf_norm == pytest.approx(exhaustive.hinf_norm, rel=1e-9)
    check_hinf_result(b, confirm)
    assert confirm.hinf_norm <= reference * 1.01


def test_a_budget_of_solves_returns_the_best_so_far_and_says_so(he1_augmented, by_strategy):
    """The default strategy given as many solves as the first strategy made: it makes the same
    routes, then stops at the next solve and returns the first strategy's controller."""
    b, _ = he1_augmented
    first = by_strategy["first"]
    budget = sum(r.solves for r in first.trace)
    assert budget < sum(r.solves for r in by_strategy["confirm"].trace)
    res = hinf_synthesis(b.statespace(), n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="lmi",
                         budget=Budget(solves=budget))
    assert sum(r.solves for r in res.trace) == budget
    assert res.trace[-1].outcome == "budget spent" and res.trace[-1].solves == 0
    assert [r.route for r in res.trace[:-1]] == [r.route for r in first.trace]
    check_hinf_result(b, res)     # what is returned is verified, as always
    assert res.hinf_norm == pytest.approx(first.hinf_norm, rel=1e-9)


def test_a_budget_spent_before_any_controller_raises(paper_plant):
    plant, gamma_e = paper_plant
    with pytest.raises(BudgetSpentError, match=r"budget of 1 LMI solve\(s\) is spent") as err:
        mixed_synthesis(plant, gamma_inf=gamma_e, budget=Budget(solves=1))
    assert isinstance(err.value, SolverError)
    with pytest.raises(BudgetSpentError, match=r"budget of 1e-09 s is spent"):
        mixed_synthesis(plant, gamma_inf=gamma_e, budget=Budget(seconds=1e-9))


def test_the_riccati_route_spends_no_solve():
    """A regular plant answered by the Riccati route needs no LMI solve: a one-solve budget
    does not stop it."""
    import control
    P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
                   [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    res = hinf_synthesis(P, n_meas=1, n_ctrl=1, budget=Budget(solves=1))
    assert res.solver_info.name == "RICCATI"
    assert [(r.route, r.solves, r.kept) for r in res.trace] == [
        ("Riccati gamma-iteration", 0, True)]
    # the optimum of this plant is sqrt(3) - 1 (the LMI and the Riccati route agree on it)
    assert res.hinf_norm == pytest.approx(math.sqrt(3) - 1, rel=2e-3)


def test_the_paper_case_is_confirmed_on_the_plant_as_given(paper_plant):
    """The tighten probes that break down just below the incumbent do not count against it:
    the routine design stops after the plant as given."""
    plant, gamma_e = paper_plant
    res = mixed_synthesis(plant, gamma_inf=gamma_e)
    assert [r.route for r in res.trace] == ["LMIs, plant as given"]
    assert confirmed(res)
    probes = [s for s in res.solver_info.stages if s.kind == "probe"]
    assert all(s.status != "optimal" for s in probes)   # the probes this test is about
    # the first probe is the tolerance below the incumbent; after its breakdown one bisection
    # step leaves the bracket within half the tolerance
    assert len(probes) <= 2, [s.purpose for s in probes]
    assert res.hinf_norm <= gamma_e * (1 + 1e-6) and np.isfinite(res.h2_norm)


@pytest.mark.parametrize("kwargs, message", [
    ({"strategy": "fast"}, r"unknown strategy 'fast'; choose one of \['confirm', 'exhaustive', "
                           r"'first'\]"),
    ({"budget": 40}, r"budget must be a Budget \(e\.g\. Budget\(solves=40, seconds=5\.0\)\) or "
                     r"None, got int"),
])
def test_bad_strategy_options_are_refused(paper_plant, kwargs, message):
    plant, gamma_e = paper_plant
    with pytest.raises(InvalidParameterError, match=message):
        mixed_synthesis(plant, gamma_inf=gamma_e, **kwargs)


@pytest.mark.parametrize("kwargs, message", [
    ({"solves": 0}, r"budget solves=0 must be a positive whole number of LMI solves"),
    ({"solves": 2.5}, r"budget solves=2.5 must be a positive whole number"),
    ({"solves": True}, r"budget solves=True must be a positive whole number"),
    ({"seconds": float("nan")}, r"budget seconds"),
    ({"seconds": -1.0}, r"budget seconds"),
])
def test_bad_budgets_are_refused(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        Budget(**kwargs)


def test_contradicting_solves_leave_the_optimum_unconfirmed():
    """Skogestad's S/KS design with a weight pole at 1e-3 rad/s (``test_mixed_sensitivity.py``)
    on the LMI route: every minimization solve ends well, yet a re-solve from a feasible point
    comes back worse and a centering solve just above a certified bound is reported
    infeasible; the plant as given stops above SLICOT's optimum (10 times above, until a
    verified norm far below its certificate started the bisection down from it; 21 % above
    since). Those contradictions leave it unconfirmed, and the regularized plants reach the
    optimum."""
    import control
    from test_mixed_sensitivity import mixed_sensitivity

    P = mixed_sensitivity("skogestad", 1e-3, "S/KS")
    _, _, slicot, _ = control.hinfsyn(P, 1, 1)
    first = hinf_synthesis(P, 1, 1, algorithm="lmi", strategy="first")
    assert first.hinf_norm > 1.1 * slicot                     # the miss is real ...
    assert not confirmed(first)                               # ... and seen
    # the minimization's certificates were ten times SLICOT's optimum; the verified norm far
    # below them started the bisection that brought the plant as given this close
    certified = min(s.value for s in first.solver_info.stages
                    if s.kind in ("optimize", "refine") and s.value is not None)
    assert certified > 5 * slicot
    assert any(s.kind == "probe" for s in first.solver_info.stages)
    assert first.hinf_norm < 1.3 * slicot
    res = hinf_synthesis(P, 1, 1, algorithm="lmi")
    assert any(r.route.startswith("LMIs, regularized") for r in res.trace)
    assert res.hinf_norm <= slicot * 1.005, (res.hinf_norm, slicot)


def test_an_infeasible_report_without_bounds_is_a_solver_failure():
    """Skogestad's S/KS plant with a 1e-4 rad/s weight pole on the LMI route: the solver calls
    the unbounded minimization infeasible. There is no bound to raise, so it is a numerical
    failure, said as one (it named an empty list of bounds)."""
    from test_mixed_sensitivity import mixed_sensitivity

    P = mixed_sensitivity("skogestad", 1e-4, "S/KS")
    with pytest.raises(SolverError, match=r"reported the problem infeasible with no bound "
                                          r"given, a numerical failure") as err:
        hinf_synthesis(P, 1, 1, algorithm="lmi")
    assert "meets  (" not in str(err.value)
    assert hinf_synthesis(P, 1, 1).solver_info.name == "RICCATI"   # the default route solves it


def test_a_request_made_again_within_a_remembered_block_reuses_its_controller(he1_augmented):
    """The singular HE1 plant (several routes, a few dozen solves): asked again within the block
    it costs no solve and returns the same verified controller; with a budget, or outside the
    block, it is solved."""
    from sea_impedance.synthesis import remembered
    b, _ = he1_augmented
    P = b.statespace()

    def solve(**kw):
        return hinf_synthesis(P, n_meas=b.n_meas, n_ctrl=b.n_ctrl, algorithm="auto",
                              strategy="first", **kw)

    with remembered():
        first = solve()
        with remembered():          # an inner block shares the outer one's memory
            again = solve()
        budgeted = solve(budget=Budget(solves=500))
    outside = solve()
    kept = next(r.route for r in first.trace if r.kept)
    # algorithm="auto" on this singular plant is the LMI route's request: reused
    assert [(r.route, r.solves, r.kept) for r in again.trace] == [(f"reused: {kept}", 0, True)]
    assert any("solved earlier in this process" in note for note in again.notes)
    check_hinf_result(b, again)
    assert again.hinf_norm == first.hinf_norm and again.controller is first.controller
    assert again.solver_info.stages == first.solver_info.stages
    for res in (budgeted, outside):
        assert sum(r.solves for r in res.trace) == sum(r.solves for r in first.trace) > 0
        assert res.hinf_norm == pytest.approx(first.hinf_norm, rel=1e-9)


def _industrial_damping_error_channel():
    """The error channel alone of a damping target (0.5 K_s, b_f) on a 300 Nm/rad actuator:
    singular (no D_zu), its plant as given unconfirmed (a re-solve came back worse)."""
    from sea_impedance.synthesis import GeneralizedPlant
    p = si.SEAParameters(K_s=300.0, J_A=0.05, b_f=0.5, K_pv=10.0, K_iv=200.0, r=0.01,
                         K_g=50.0, velocity_limit=6.0)
    gp = si.build_impedance_plant(p, si.ImpedanceTarget(K_d=0.5 * p.K_s, B_d=p.b_f))
    rows = list(range(gp.n_zinf)) + list(range(gp.n_zinf + gp.n_z2, gp.sys.noutputs))
    return GeneralizedPlant(gp.sys[rows, :], gp.n_w, gp.n_u, gp.n_zinf, 0, gp.n_y)


@pytest.fixture(scope="module")
def industrial_error_channel():
    plant = _industrial_damping_error_channel()
    return plant, hinf_synthesis(plant)


def test_every_state_is_not_regularized_when_the_singular_directions_do_not_help(
        industrial_error_channel):
    """The singular directions regularized verify nothing below the plant as given's value
    (its re-solve came back worse, so it is unconfirmed): every state is not regularized,
    whose optimum is at least theirs, and the note says why."""
    _, res = industrial_error_channel
    routes = [r.route for r in res.trace]
    assert any(r.startswith("LMIs, regularized") for r in routes)
    assert not any("every state" in r for r in routes), routes
    kept = next(r for r in res.trace if r.kept)
    assert kept.route == "LMIs, plant as given"
    assert any("every state was not regularized" in note for note in res.notes)


@pytest.mark.slow
def test_the_default_strategy_matches_the_exhaustive_ladder_there(industrial_error_channel):
    """The exhaustive ladder, which regularizes every state too, keeps the same value."""
    plant, res = industrial_error_channel
    full = hinf_synthesis(plant, strategy="exhaustive")
    assert any("every state" in r.route for r in full.trace)
    assert res.hinf_norm <= full.hinf_norm * (1 + 2e-3), (res.hinf_norm, full.hinf_norm)


def _heavy_stiffness_request():
    """A heavy actuator's 0.6 K_s target with the default weights, its H2 norm minimized at
    gamma_e 1.5 times the error channel's lowest H-infinity norm: the first mixed request of
    its default design. One start of the plant as given reports an inaccurate optimum (a
    breakdown), no two solves contradict each other."""
    from sea_impedance.design.mixed import default_bounds
    p = si.SEAParameters(K_s=50.0, J_A=0.5, b_f=1.0, K_pv=20.0, K_iv=200.0, r=0.02, K_g=80.0,
                         velocity_limit=3.0)
    target = si.ImpedanceTarget.stiffness(0.6, p)
    weights = si.Weights.for_actuator(p, target)
    plant = si.build_impedance_plant(p, target, weights)
    return plant, 1.5 * default_bounds(p, target, weights).lowest_hinf


@pytest.fixture(scope="module")
def heavy_stiffness():
    plant, gamma_e = _heavy_stiffness_request()
    return plant, gamma_e, mixed_synthesis(plant, gamma_inf=gamma_e)


def test_a_mixed_request_stops_at_its_verified_plant_as_given_unless_contradicted(
        heavy_stiffness):
    """Unconfirmed (a breakdown) but not contradicted: the mixed request is not regularized.
    Its LMIs' shared Lyapunov matrix already makes their optimum an upper bound on the mixed
    optimum, and regularizing moved it by less than a percent on recorded ladders
    (:meth:`Strategy.regularizes`)."""
    from sea_impedance.synthesis.strategy import contradicted
    plant, gamma_e, res = heavy_stiffness
    assert not confirmed(res) and not contradicted(res)
    assert [r.route for r in res.trace] == ["LMIs, plant as given"]
    assert res.hinf_norm <= gamma_e * (1 + 1e-6) and np.isfinite(res.h2_norm)
    assert STRATEGIES["confirm"].regularizes(True, res) is not None      # the H-infinity rule
    assert STRATEGIES["confirm"].regularizes(True, res, mixed=True) is None
    assert STRATEGIES["exhaustive"].regularizes(True, res, mixed=True) is not None


def test_a_contradicted_mixed_optimum_is_regularized():
    """A centering solve reported infeasible just above a certified bound contradicts the
    plant as given's mixed optimum (on a fuzz design it stood 23 % above the regularized
    one): the ladder runs."""
    from types import SimpleNamespace

    from sea_impedance.synthesis import StageInfo

    stages = (StageInfo("optimize", "optimal_inaccurate", 50, 0.0, 0.0, value=208.0),
              StageInfo("center", "optimal", 29, 0.0, 0.0, kind="center"))
    res = SimpleNamespace(solver_info=SimpleNamespace(status="optimal", stages=stages))
    assert STRATEGIES["confirm"].regularizes(True, res, mixed=True) is None
    stages = stages[:1] + (StageInfo("center", "infeasible_inaccurate", 29, 0.0, 0.0,
                                     kind="center"),)
    res = SimpleNamespace(solver_info=SimpleNamespace(status="optimal", stages=stages))
    assert "contradicted" in STRATEGIES["confirm"].regularizes(True, res, mixed=True)


@pytest.mark.slow
def test_the_mixed_rule_leaves_the_exhaustive_ladder_value(heavy_stiffness):
    """The exhaustive ladder on the heavy actuator's request finds nothing noticeably lower."""
    plant, gamma_e, res = heavy_stiffness
    full = mixed_synthesis(plant, gamma_inf=gamma_e, strategy="exhaustive")
    assert len(full.trace) > 1
    assert res.h2_norm <= full.h2_norm * (1 + 2e-3), (res.h2_norm, full.h2_norm)
