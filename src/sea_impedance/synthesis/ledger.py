"""The account of one synthesis: its budget, the routes it ran and the trace they leave.

A :class:`Budget` bounds the LMI solves and the wall time of a synthesis; a
:class:`Ledger` charges each solve against it and keeps one
:class:`RouteRecord` per route run (the Riccati route, the LMIs on the plant as
given, each regularized plant): the trace every result carries
(:attr:`~sea_impedance.synthesis.SynthesisResult.trace`), printed by
:func:`describe_trace`. When the routes run is the strategy's business
(:mod:`~sea_impedance.synthesis.strategy`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

from .._validation import finite_float
from ..errors import InvalidParameterError, SolverError

__all__ = ["Budget", "BudgetSpentError", "RouteRecord", "Ledger", "describe_trace"]


@dataclass(frozen=True)
class Budget:
    """Limits on one synthesis: LMI solves and wall time (None: no limit).

    When a limit is reached the synthesis stops: it returns the best verified
    controller found so far (its trace says the budget was spent), or raises
    :class:`BudgetSpentError` when it has none.

    Attributes
    ----------
    solves : int or None
        Most LMI solves (each interior-point solve of :mod:`~sea_impedance.synthesis.lmi`).
    seconds : float or None
        Most wall time, s, checked before each solve.

    Examples
    --------
    >>> Budget(solves=20).solves, Budget().seconds is None
    (20, True)
    >>> Budget(solves=0)
    Traceback (most recent call last):
        ...
    sea_impedance.errors.InvalidParameterError: budget solves=0 must be a positive whole number ...
    """

    solves: int | None = None
    seconds: float | None = None

    def __post_init__(self) -> None:
        if self.solves is not None and (isinstance(self.solves, bool)
                                        or not isinstance(self.solves, int) or self.solves < 1):
            raise InvalidParameterError(
                f"budget solves={self.solves!r} must be a positive whole number of LMI solves "
                "(or None for no limit).")
        if self.seconds is not None:
            finite_float("budget seconds", self.seconds, positive=True)


class BudgetSpentError(SolverError):
    """The synthesis budget was spent before any controller passed the independent check.

    Bases: :class:`~sea_impedance.errors.SolverError`.

    Examples
    --------
    >>> isinstance(BudgetSpentError("spent"), RuntimeError)
    True
    """


@dataclass(frozen=True)
class RouteRecord:
    """One route of a synthesis: what ran, why, and what came of it.

    Attributes
    ----------
    route : str
        E.g. ``"Riccati gamma-iteration"``, ``"LMIs, plant as given"``,
        ``"LMIs, regularized eps=0.001 (every state)"``; prefixed by the relaxed
        problem it served (``"with the H2 channel free: ..."``) when there is one.
    why : str
        Why it ran (the rule of the strategy that fired).
    outcome : str
        ``"verified"``, ``"infeasible"``, ``"solver error"``, ``"not verified"``,
        ``"budget spent"``.
    solves : int
        LMI solves it made.
    statuses : tuple of str
        Their solver statuses, in order.
    seconds : float
        Its wall time, s.
    value : float or None
        The verified value of what was optimized (or of the H-infinity norm in a
        feasibility problem); None without a verified controller.
    kept : bool
        Whether the result returned came from this route.

    Examples
    --------
    >>> rec = RouteRecord("LMIs, plant as given", "first LMI route", "verified", 4,
    ...                   ("optimal",) * 4, 0.3, 11.4, True)
    >>> rec.outcome, rec.kept
    ('verified', True)
    """

    route: str
    why: str
    outcome: str
    solves: int
    statuses: tuple[str, ...]
    seconds: float
    value: float | None
    kept: bool = False


@dataclass
class Ledger:
    """The running account of one synthesis: solves, elapsed time, the routes' records.

    Shared by every route and relaxed problem of one public call, so that the
    budget holds for the whole call.

    Attributes
    ----------
    budget : Budget
        The limits.
    t_start : float
        ``time.perf_counter()`` at the start, s.
    solves : int
        LMI solves so far.
    statuses : list of str
        Every solve's status so far.
    records : list of RouteRecord
        One per route run, in order.
    context : str
        Prefix of the routes' labels (the relaxed problem being solved), or "".
    sources : list of (SynthesisResult, RouteRecord)
        Which route each verified result came from (held by identity).

    Examples
    --------
    >>> ledger = Ledger(Budget(solves=2))
    >>> ledger.charge(); ledger.charge(); ledger.spent()
    'the budget of 2 LMI solve(s) is spent'
    >>> ledger.charge()
    Traceback (most recent call last):
        ...
    sea_impedance.synthesis.ledger.BudgetSpentError: the budget of 2 LMI solve(s) is spent ...
    """

    budget: Budget = field(default_factory=Budget)
    t_start: float = field(default_factory=time.perf_counter)
    solves: int = 0
    statuses: list[str] = field(default_factory=list)
    records: list[RouteRecord] = field(default_factory=list)
    context: str = ""
    sources: list[tuple[object, RouteRecord]] = field(default_factory=list)

    def spent(self) -> str | None:
        """Which limit is reached.

        Returns
        -------
        str or None
            A sentence naming the limit, or None while the budget lasts.
        """
        b = self.budget
        if b.solves is not None and self.solves >= b.solves:
            return f"the budget of {b.solves} LMI solve(s) is spent"
        if b.seconds is not None and time.perf_counter() - self.t_start >= b.seconds:
            return f"the budget of {b.seconds:g} s is spent"
        return None

    def charge(self) -> None:
        """Count one LMI solve about to be made.

        Raises
        ------
        BudgetSpentError
            If the budget is spent (the solve is then not to be made).
        """
        reason = self.spent()
        if reason is not None:
            raise BudgetSpentError(f"{reason} ({self.solves} solve(s) made).")
        self.solves += 1

    def record(self, route: str, why: str, outcome: str, solves_before: int, t0: float,
               value: float | None, result: object | None = None) -> RouteRecord:
        """Add the record of a route.

        Parameters
        ----------
        route, why, outcome : str
            As in :class:`RouteRecord` (the route is prefixed by :attr:`context`).
        solves_before : int
            :attr:`solves` when the route started (its solves and statuses are the
            ones since).
        t0 : float
            ``time.perf_counter()`` when it started, s.
        value : float or None
            The verified value it reached, None without a controller.
        result : SynthesisResult or None, optional
            The result it gave, remembered for :meth:`trace` (default None).

        Returns
        -------
        RouteRecord
            The record added.
        """
        rec = RouteRecord((f"{self.context}: " if self.context else "") + route, why, outcome,
                          self.solves - solves_before, tuple(self.statuses[solves_before:]),
                          time.perf_counter() - t0, value)
        self.records.append(rec)
        if result is not None:
            self.sources.append((result, rec))
        return rec

    def adopt(self, result: object, source: object) -> None:
        """Record that ``result`` (re-verified, or rolled off) came from ``source``'s route.

        Parameters
        ----------
        result : SynthesisResult
            The derived result.
        source : SynthesisResult
            The result of a recorded route it was made from (nothing is recorded
            when ``source`` came from no route).
        """
        rec = next((rec for res, rec in self.sources if res is source), None)
        if rec is not None:
            self.sources.append((result, rec))

    def trace(self, result: object | None = None) -> tuple[RouteRecord, ...]:
        """The records of the routes run.

        Parameters
        ----------
        result : SynthesisResult or None, optional
            The result returned; the record of its route is marked ``kept``.

        Returns
        -------
        tuple of RouteRecord
            Every record, in order.
        """
        kept = next((rec for res, rec in self.sources if res is result), None)
        return tuple(dataclasses.replace(r, kept=r is kept) for r in self.records)


def describe_trace(trace: tuple[RouteRecord, ...]) -> list[str]:
    """One line per route: what ran, why, its outcome, solves and time.

    Parameters
    ----------
    trace : tuple of RouteRecord
        A result's :attr:`~sea_impedance.synthesis.SynthesisResult.trace`.

    Returns
    -------
    list of str
        One line per record, ``*`` marking the route kept and ``-`` the others.

    Examples
    --------
    >>> describe_trace((RouteRecord("LMIs, plant as given", "first LMI route", "verified", 4,
    ...                             ("optimal",) * 4, 0.3, 11.4, True),))
    ['* LMIs, plant as given: verified 11.4, 4 solve(s), 300 ms (first LMI route)']
    """
    lines = []
    for r in trace:
        value = f" {r.value:.6g}" if r.value is not None and r.outcome == "verified" else ""
        lines.append(f"{'*' if r.kept else '-'} {r.route}: {r.outcome}{value}, {r.solves} "
                     f"solve(s), {r.seconds * 1e3:.0f} ms ({r.why})")
    return lines
