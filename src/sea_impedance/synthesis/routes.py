"""The routes of one synthesis: the Riccati solution, the LMIs, and their order.

:func:`design` is what every public synthesis function runs for one request
(:class:`Ask`): the plant reduced to its minimal part; for a regular plant the
Riccati gamma-iteration first, verified and kept when its bisection was
consistent (else the LMIs decide and the better verified controller is kept);
then the LMI design of the plant as given and, when the request's
:class:`~sea_impedance.synthesis.strategy.Strategy` says so, of its
regularizations (``regularize.py``). Each route run leaves a record in the
request's ledger (the result's trace), and every solve is charged to its
budget. Every controller that leaves here passed the independent check
(``pipeline.verified_result``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from dataclasses import dataclass, field

import control
import numpy as np

from ..errors import InfeasibleSpecificationError, SolverError, VerificationError
from .assumptions import hinf_floor
from .ledger import BudgetSpentError, Ledger, RouteRecord
from .pipeline import lmi_design, static_design, verified_result
from .plant import GeneralizedPlant
from .regularize import minimal_plant, regularized_plant, singular_structure
from .result import StageInfo, SynthesisResult
from .riccati import regular, riccati_hinf
from .strategy import STRATEGIES, Strategy, confirmed

__all__ = ["Ask", "design", "DESIGN_ERRORS", "confirmed", "remembered"]

DESIGN_ERRORS = (SolverError, VerificationError)


@dataclass(frozen=True)
class Ask:
    """One synthesis request: the method, the bounds fixed, the solver options.

    Attributes
    ----------
    method : {"hinf", "h2", "mixed"}
        The public function that asked.
    gamma_inf, gamma_2 : float or None
        Fixed bounds on the H-infinity and H2 norms (units of ``z`` per unit of
        ``w``); None to optimize (or leave free) that channel.
    solver : str
        CVXPY conic solver, upper case (e.g. ``"CLARABEL"``).
    tolerance : float
        Relative back-off of the optimized bound, in (0, 0.5).
    t_start : float
        ``time.perf_counter()`` at the start of the synthesis, s.
    algorithm : {"lmi", "auto", "riccati"}, optional
        Route of an H-infinity design (default ``"lmi"``; see
        :func:`~sea_impedance.synthesis.hinf_synthesis`).
    strategy : Strategy, optional
        When the regularized plants are solved (default ``STRATEGIES["confirm"]``).
    ledger : Ledger, optional
        The account of the whole call (budget, solves, the routes' records),
        shared by the relaxed problems of the same call.

    Examples
    --------
    >>> import control, time
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> ask = Ask("hinf", None, None, "CLARABEL", 0.002, time.perf_counter(), "auto")
    >>> ask.optimizes(gp), ask.with_bounds(1.0, None).gamma_inf
    (True, 1.0)
    """

    method: str
    gamma_inf: float | None
    gamma_2: float | None
    solver: str
    tolerance: float
    t_start: float
    algorithm: str = "lmi"
    strategy: Strategy = STRATEGIES["confirm"]
    ledger: Ledger = field(default_factory=Ledger)

    def optimizes(self, gp: GeneralizedPlant) -> bool:
        """True unless every channel of the plant has a fixed bound (a feasibility problem).

        Parameters
        ----------
        gp : GeneralizedPlant
            The plant (which channels it has).

        Returns
        -------
        bool
            Whether some channel of ``gp`` has no fixed bound.
        """
        return (gp.n_zinf > 0 and self.gamma_inf is None) or (gp.n_z2 > 0 and self.gamma_2 is None)

    def value(self, res: SynthesisResult) -> float:
        """The verified value of what is optimized.

        Parameters
        ----------
        res : SynthesisResult
            A verified result for this request.

        Returns
        -------
        float
            ``res.hinf_norm`` when ``gamma_inf`` is None (and the design is not a
            pure H2 one), else ``res.h2_norm``.
        """
        return res.hinf_norm if self.gamma_inf is None and res.method != "h2" else res.h2_norm

    def with_bounds(self, gamma_inf: float | None, gamma_2: float | None) -> Ask:
        """The same request with other bounds.

        Parameters
        ----------
        gamma_inf, gamma_2 : float or None
            The new fixed bounds (None: free).

        Returns
        -------
        Ask
            A copy with these bounds and every other field kept.
        """
        return dataclasses.replace(self, gamma_inf=gamma_inf, gamma_2=gamma_2)


def design(gp: GeneralizedPlant, ask: Ask) -> SynthesisResult:
    """The best verified controller over the routes the request's strategy runs.

    The plant is first reduced to its minimal part (modes no input excites or
    no output sees make the LMI solution unbounded and change no closed-loop
    transfer). With ``ask.algorithm`` ``"auto"`` or ``"riccati"`` the Riccati
    route is tried first. Then the LMIs of the plant as given; when they fail
    (numerically or in the check), or ``ask.strategy`` asks for it (by default:
    an optimum that is not :func:`confirmed`), the regularized plants of
    ``regularize.py`` are solved with decreasing ``eps`` (for a singular plant
    first in its singular directions only, then on every state) and the best
    controller verified on the user's plant is kept. A regularized optimum grows
    with ``eps`` and with every state regularized, so every state is not
    regularized at the ``eps`` where the singular directions were reported
    infeasible, nor above; and once a controller passed, an infeasible report on
    every state leaves only the smallest ``eps`` to try. A reduced plant without
    states gets the static gain of
    :func:`~sea_impedance.synthesis.pipeline.static_design`. Within a
    :func:`remembered` block, a request made before is answered by its
    controller, verified again.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant as given; every controller is verified on it.
    ask : Ask
        The request; its ledger receives one record per route run.

    Returns
    -------
    SynthesisResult
        The verified controller; for an optimization the best over the routes
        tried. When the budget is spent, the best found so far (its last record
        says so).

    Raises
    ------
    InfeasibleSpecificationError
        If the LMIs of the plant as given (its minimal part) are reported
        infeasible at the bounds (the regularizations are then not tried).
    BudgetSpentError
        If the budget is spent before any controller passed.
    SolverError
        If no route gives a verified controller (including the Riccati route alone
        with ``algorithm="riccati"``).
    VerificationError
        If the static gain fails the check.
    AssumptionError
        If no ``D_k`` cancels the H2 channel's feedthrough.

    Examples
    --------
    >>> import control, time
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> ask = Ask("hinf", None, None, "CLARABEL", 0.002, time.perf_counter(), "auto")
    >>> res = design(gp, ask)
    >>> res.solver_info.name, round(res.hinf_norm, 4), confirmed(res)
    ('RICCATI', 0.7329, True)
    >>> [(r.route, r.outcome) for r in ask.ledger.records]
    [('Riccati gamma-iteration', 'verified')]
    """
    solved = _SOLVED.get()
    key = None if solved is None else _request_key(gp, ask)
    if solved is None or key is None:
        return _design(gp, ask)
    if key in solved:
        return _reused(gp, ask, *solved[key])
    solves = ask.ledger.solves
    res = _design(gp, ask)
    route = next((rec.route for out, rec in ask.ledger.sources if out is res), "")
    route = route.removeprefix(f"{ask.ledger.context}: ") if ask.ledger.context else route
    solved[key] = (res, route, ask.ledger.solves - solves)
    return res


_SOLVED: ContextVar[dict[tuple, tuple[SynthesisResult, str, int]] | None] = ContextVar(
    "sea_impedance_solved", default=None)


@contextlib.contextmanager
def remembered() -> Iterator[None]:
    """Within the block, a synthesis request made again reuses the first one's controller.

    A design that solves the same synthesis problem several times (the error
    channel alone, solved to derive default bounds and again by the relaxed
    problem of each bound tried) solves it once: the routes are deterministic in
    the plant, the bounds, the solver options and the strategy, so the
    controller found first is verified again on the request and recorded in its
    trace as ``"reused: <route>"`` with no solve. Only requests without a budget
    are remembered; what is remembered is forgotten at the end of the outermost
    block (a block within another shares it; outside one, every request is
    solved).

    Yields
    ------
    None

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant, hinf_synthesis
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> with remembered():
    ...     first = hinf_synthesis(gp, algorithm="lmi")
    ...     again = hinf_synthesis(gp, algorithm="lmi")
    >>> [r.route for r in again.trace], again.hinf_norm == first.hinf_norm
    (['reused: LMIs, plant as given'], True)
    """
    if _SOLVED.get() is not None:   # within an outer block: share what it remembers
        yield
        return
    token = _SOLVED.set({})
    try:
        yield
    finally:
        _SOLVED.reset(token)


def _request_key(gp: GeneralizedPlant, ask: Ask) -> tuple | None:
    """What a request's result depends on, or None when it is not to be remembered.

    The plant's matrices and partition, the bounds, the solver options and the
    strategy: the routes are deterministic in these, so a request made again
    (the error channel alone is solved by ``default_bounds`` and again by the
    relaxed problems of each default-bound factor) gets the same controller. The
    method is read only for the channels the plant has (H-infinity and mixed
    synthesis of a plant without H2 channel are the same problem), and
    ``algorithm="auto"`` is ``"lmi"`` on a singular plant (the Riccati route does
    not apply to it). A request with a budget is not remembered (its answer
    depends on when the budget ends).
    """
    budget = ask.ledger.budget
    if budget.solves is not None or budget.seconds is not None:
        return None
    sys = gp.sys
    matrices = tuple((M.shape, M.tobytes()) for M in
                     (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D)))
    method = "hinf" if not gp.n_z2 and ask.method == "mixed" else ask.method
    algorithm = "lmi" if ask.algorithm == "auto" and not regular(gp.blocks()) else ask.algorithm
    return (matrices, gp.n_w, gp.n_u, gp.n_zinf, gp.n_z2, gp.n_y, method, ask.gamma_inf,
            ask.gamma_2, ask.solver, ask.tolerance, algorithm, ask.strategy.name)


def _reused(gp: GeneralizedPlant, ask: Ask, earlier: SynthesisResult, route: str,
            solves: int) -> SynthesisResult:
    """The controller of an identical earlier request, verified again for this one and
    recorded in its ledger (no solve is made)."""
    def again() -> SynthesisResult:
        return dataclasses.replace(verified_result(
            gp, earlier.controller, method=ask.method, gamma_inf=ask.gamma_inf,
            gamma_2=ask.gamma_2, cert_hinf=earlier.certified_hinf,
            cert_h2=earlier.certified_h2, floor=earlier.hinf_floor,
            solver=earlier.solver_info.name, status=earlier.solver_info.status,
            stages=list(earlier.solver_info.stages), t_start=ask.t_start,
            notes=earlier.notes + (f"the same request was solved earlier in this process "
                                   f"({solves} LMI solve(s)); its controller is reused, "
                                   "verified again",)), h2_minimized=earlier.h2_minimized)

    return _route(ask, f"reused: {route or 'the earlier result'}", "an identical request was "
                  "solved earlier in this process", again)[0]


def _design(gp: GeneralizedPlant, ask: Ask) -> SynthesisResult:
    """:func:`design` of a request not solved before."""
    reduced = minimal_plant(gp)
    notes: tuple[str, ...] = ()
    if reduced.nstates < gp.nstates:
        notes = (f"designed on the plant's minimal part ({reduced.nstates} of {gp.nstates} "
                 "states: the others are neither excited nor seen), verified on the whole plant",)
    if reduced.nstates == 0:
        return _route(ask, "static gain (no state is excited or seen)", "the minimal part has "
                      "no states", lambda: static_design(
                          reduced, gp, method=ask.method, gamma_inf=ask.gamma_inf,
                          gamma_2=ask.gamma_2, solver=ask.solver, t_start=ask.t_start,
                          notes=notes))[0]
    if ask.algorithm != "lmi":
        by_riccati, consistent = _riccati_design(gp, reduced, ask, notes)
        if by_riccati is not None and (consistent or ask.algorithm == "riccati"):
            return by_riccati
        if by_riccati is not None:
            # The Riccati test said "no" at a level it later passed below: its level is not
            # known to be optimal. The LMIs decide; the better verified controller is kept.
            try:
                by_lmi = _lmi_route(gp, reduced, ask, notes,
                                    "the Riccati bisection was inconsistent: the LMIs decide")
            except DESIGN_ERRORS:
                return by_riccati
            return by_lmi if by_lmi.hinf_norm < by_riccati.hinf_norm else by_riccati
        return _lmi_route(gp, reduced, ask, notes,
                          "the Riccati route gave no verified controller (or the plant is "
                          "singular)")
    return _lmi_route(gp, reduced, ask, notes, "first LMI route")


_OUTCOMES = ((InfeasibleSpecificationError, "infeasible"), (BudgetSpentError, "budget spent"),
             (VerificationError, "not verified"), (SolverError, "solver error"))


def _route(ask: Ask, route: str, why: str,
           run: Callable[[], SynthesisResult]) -> tuple[SynthesisResult, RouteRecord]:
    """Run one route, record it in the ledger (outcome, solves, time) and return its result."""
    ledger = ask.ledger
    solves, t0 = ledger.solves, time.perf_counter()
    try:
        res = run()
    except Exception as exc:
        outcome = next((name for kind, name in _OUTCOMES if isinstance(exc, kind)), None)
        if outcome is not None:
            ledger.record(route, why, outcome, solves, t0, None)
        raise
    return res, ledger.record(route, why, "verified", solves, t0, ask.value(res), res)


def _lmi_route(gp: GeneralizedPlant, reduced: GeneralizedPlant, ask: Ask,
               notes: tuple[str, ...], why: str) -> SynthesisResult:
    """The LMI design of the plant as given, then of its regularizations (see :func:`design`)."""
    singular = singular_structure(reduced)
    optimizing = ask.optimizes(gp)
    best: SynthesisResult | None = None
    failures: list[str] = []

    def attempt(design: GeneralizedPlant, route: str, reason: str,
                extra: tuple[str, ...]) -> SynthesisResult:
        return _route(ask, route, reason, lambda: lmi_design(
            design, gp, method=ask.method, gamma_inf=ask.gamma_inf, gamma_2=ask.gamma_2,
            solver=ask.solver, tolerance=ask.tolerance, t_start=ask.t_start,
            notes=notes + extra, ledger=ask.ledger))[0]

    try:
        best = attempt(reduced, "LMIs, plant as given", why, ())
    except BudgetSpentError:
        raise
    except DESIGN_ERRORS as exc:
        failures.append(f"as given: {exc}")
    reason = ask.strategy.regularizes(optimizing, best, mixed=bool(gp.n_zinf and gp.n_z2))
    if reason is None:
        assert best is not None
        return best
    given = best
    # The optimum of a regularized plant grows with eps, and with every state regularized
    # beside the singular directions: where the singular directions regularized are reported
    # infeasible, so is every state at that eps and above (those solves are not made).
    infeasible_from: float | None = None     # the smallest eps reported infeasible
    for states in ((False, True) if singular else (True,)):
        previous: SynthesisResult | None = None
        agreed = False
        queue = [eps for eps in ask.strategy.eps
                 if not (states and infeasible_from is not None and eps >= infeasible_from)]
        while queue:
            eps = queue.pop(0)
            label = f"regularized, eps={eps:g}" + (", every state" if states else "")
            note = (f"solved {label} ({'; '.join(singular) or 'unbounded LMI solution'}); the "
                    "certified bounds hold for the plant as given",)
            try:
                res = attempt(regularized_plant(reduced, eps, states=states), f"LMIs, {label}",
                              reason, note)
            except BudgetSpentError as exc:
                if best is not None:
                    return best
                raise BudgetSpentError(
                    f"{exc} No route gave a verified controller before it ("
                    + " | ".join(failures) + ").") from None
            except InfeasibleSpecificationError as exc:
                failures.append(f"{label}: {exc}")
                if not states and previous is None:
                    # (after a verified larger eps the report contradicts the monotonicity
                    # this rests on: a numerical one, not trusted)
                    infeasible_from = eps
                elif best is not None:
                    # Every state regularized, after a verified controller: only the smallest
                    # eps can still improve on it (a failure there leaves it as it is).
                    queue = queue[-1:]
                continue   # the regularization itself may cost more than a tight bound allows
            except DESIGN_ERRORS as exc:
                failures.append(f"{label}: {exc}")
                if previous is not None:
                    break
                continue
            if not optimizing:
                return res
            if best is None or ask.value(res) < ask.value(best) * (1 - ask.tolerance):
                best = res   # a larger eps is kept unless a smaller one is noticeably better
            if previous is not None and ask.value(res) > ask.value(previous) * (1 - ask.tolerance):
                # Converged: a smaller eps no longer helps. Two sizes that agree settle the
                # optimum (see Strategy.settles).
                agreed = ask.strategy.settles(ask.value(previous), ask.value(res))
                break
            previous = res
        if best is None:
            reason = "no regularization in the singular directions gave a verified controller"
            continue
        if agreed:
            return best
        reason = ask.strategy.regularizes(optimizing, best)
        if reason is None:
            return best
        if not states and not ask.strategy.regularizes_every_state(
                None if given is None else ask.value(given),
                None if best is given else ask.value(best), ask.tolerance):
            # (best is the plant as given's unless a singular direction's was noticeably lower)
            kept = dataclasses.replace(best, notes=best.notes + (
                "the regularizations in the singular directions verified nothing below the "
                "plant as given's value, so every state was not regularized (its optimum is "
                "at least theirs)",))
            ask.ledger.adopt(kept, best)
            return kept
    if best is not None:
        return best
    raise SolverError(
        f"the LMI solver {ask.solver} found no controller that passes the independent check, "
        "for the plant as given nor regularized (" + " | ".join(failures) + ").")


def _riccati_design(gp: GeneralizedPlant, reduced: GeneralizedPlant, ask: Ask,
                    notes: tuple[str, ...]) -> tuple[SynthesisResult | None, bool]:
    """The H-infinity optimum by Riccati gamma-iteration, verified on ``gp``, and whether its
    bisection was consistent (:attr:`RiccatiSolution.consistent`); None if unusable.

    Only for a regular plant (see ``riccati.py``). The central controllers at
    the back-offs of ``riccati.BACK_OFFS`` are checked in turn; a singular
    plant, or no controller that passes, is left to the LMIs (and with
    ``algorithm="riccati"`` raises). The route is recorded in the ledger.
    """
    t0 = time.perf_counter()
    solves = ask.ledger.solves
    blk = gp.blocks()
    floor = hinf_floor(blk.Dinf_w, blk.Dinf_u, blk.Dyw)
    failures: list[str] = []
    route, why = "Riccati gamma-iteration", f'algorithm="{ask.algorithm}"'
    try:
        for sol in riccati_hinf(reduced.blocks(), tolerance=ask.tolerance):
            K = control.ss(sol.Ak, sol.Bk, sol.Ck, sol.Dk, inputs=gp.measurement_names(),
                           outputs=gp.control_names(), name="K")
            stage = StageInfo("gamma-iteration, two Riccati equations", "optimal", sol.tests,
                              0.0, time.perf_counter() - t0, kind="riccati")
            try:
                result = verified_result(
                    gp, K, method="hinf", gamma_inf=None, gamma_2=None, cert_hinf=sol.gamma,
                    cert_h2=None, floor=floor, solver="RICCATI", status="optimal",
                    stages=[stage], t_start=ask.t_start, origin="the Riccati solution",
                    notes=notes + (f"central controller of the Riccati solution at gamma="
                                   f"{sol.gamma:.6g}; the lowest level that passed the Riccati "
                                   f"test is {sol.upper:.6g}, the highest that failed "
                                   f"{sol.lower:.6g} ({sol.tests} tests)",)
                    + (() if sol.consistent else (
                        "the Riccati test failed at a level above one it passed, so this "
                        "level may be above the optimum" + (
                            "; the LMIs checked it" if ask.algorithm == "auto" else
                            ' (algorithm="auto" checks it by the LMIs)'),)))
                ask.ledger.record(route, why, "verified", solves, t0, result.hinf_norm, result)
                return result, sol.consistent
            except VerificationError as exc:
                failures.append(f"at gamma={sol.gamma:.6g}: {exc}")
    except (np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
        failures.append(f"the Riccati computation failed ({type(exc).__name__}: {exc})")
    ask.ledger.record(route, why, "not verified" if failures else "singular plant", solves, t0,
                      None)
    if ask.algorithm == "riccati":
        # Each controller yielded is returned or leaves a failure: none means none was formed.
        why = ("; ".join(failures) if failures else
               "the plant is singular (D_zu without full column rank or D_yw without full row "
               "rank), has zeros on the imaginary axis, or no level up to 1e12 passed")
        raise SolverError(f"the Riccati route found no verified controller ({why}); use "
                          'algorithm="lmi" (or "auto"), which also solves singular plants.')
    return None, True
