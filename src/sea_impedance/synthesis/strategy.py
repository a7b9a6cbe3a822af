"""The strategy of a synthesis as data: its routes and when each runs.

One synthesis request tries *routes* in a declared order: the Riccati
gamma-iteration (regular plants, ``algorithm="auto"`` or ``"riccati"``), the
LMIs on the plant as given (its minimal part), then the LMIs on regularized
plants of decreasing relative size ``eps`` (``regularize.py``). A
:class:`Strategy` says when the regularized plants are solved; its budget and
the trace of the routes run are kept by :mod:`~sea_impedance.synthesis.ledger`
(:class:`~sea_impedance.synthesis.ledger.Budget`,
:class:`~sea_impedance.synthesis.ledger.Ledger`,
:class:`~sea_impedance.synthesis.ledger.RouteRecord`).

When is an optimum *confirmed* (so that the regularized plants add nothing)?
In poor coordinates an interior-point solve can report success far above the
optimum; the sign is that another solve of the same minimization (from the
other starting coordinates, or re-solved in coordinates balanced for the
solution) breaks down. On the singular-plant family of the tests (an added
mode that is driven but not excited, in transformed coordinates) a start that
broke down while the other start and the re-solve succeeded still left the
result 2-4 % above the optimum, so every minimization solve counts. So do two
contradictions among solves that ended well: a re-solve that starts from a
feasible point and comes back worse, and a centering solve just above a
certified bound that is reported infeasible (on mixed-sensitivity plants with
a weight pole at 1e-3 rad/s both marked LMI results 22 % and 10 times above
SLICOT's optimum, every solve "optimal"). A tighten probe does not count: it
asks for feasibility just below the incumbent's bound, where the problem is
weakly infeasible at the optimum, so a breakdown there is what an optimal
incumbent gives (measured: Clarabel stops with a numerical error after 40-odd
iterations on every such probe of the paper's three cases, whatever the
scaling). Nor does a centering solve that breaks down (the controller is then
recovered from the solutions found). :func:`confirmed` reads the solves by
their :attr:`StageInfo.kind` and certified values, never by their labels. A
mixed request (one Lyapunov matrix for both channels, whose optimum is itself
an upper bound) is regularized only when its solves are :func:`contradicted`,
not for a breakdown alone (:meth:`Strategy.regularizes`).

References
----------
C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via
LMI optimization", IEEE TAC 42(7), 1997; K. Zhou, J. Doyle, K. Glover, *Robust
and Optimal Control*, 1996, Section 17.5 (regularized singular problems).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from ..errors import InvalidParameterError

__all__ = ["Strategy", "STRATEGIES", "strategy_named", "confirmed", "contradicted"]

_OK = ("optimal", "optimal_inaccurate")
_INFEASIBLE = ("infeasible", "infeasible_inaccurate")
#: A re-solve in coordinates balanced for the best solution starts from a feasible point, so
#: one that ends more than this (relative) above that solution's bound has failed.
_WORSE = 0.01


class _Solve(Protocol):
    """What the strategy reads of one solve (a :class:`~sea_impedance.synthesis.StageInfo`)."""

    @property
    def status(self) -> str: ...

    @property
    def kind(self) -> str: ...

    @property
    def value(self) -> float | None: ...


class _Info(Protocol):
    """What it reads of a result's solver record (a :class:`~sea_impedance.synthesis.SolverInfo`)."""

    @property
    def status(self) -> str: ...

    @property
    def stages(self) -> Sequence[_Solve]: ...


class _Result(Protocol):
    """What the strategy reads of a :class:`~sea_impedance.synthesis.SynthesisResult`: its
    solver record (the result module imports this one, so the type is described here rather
    than imported)."""

    @property
    def solver_info(self) -> _Info: ...


@dataclass(frozen=True)
class Strategy:
    """When the regularized plants are solved, and with which sizes.

    Attributes
    ----------
    name : str
        ``"confirm"``, ``"exhaustive"`` or ``"first"`` (see :data:`STRATEGIES`).
    regularize : {"unconfirmed", "always", "failed"}
        Solve the regularized plants of an optimization when the plant as given
        gave no :func:`confirmed` optimum (``"unconfirmed"``), always
        (``"always"``: the whole ladder, the best verified value kept), or only
        when the plant as given gave no verified controller (``"failed"``). A
        singular plant whose as-given solve fails is regularized under every
        strategy.
    eps : tuple of float
        Relative sizes of the regularization, largest first.
    description : str
        One line for the trace and the docs.

    Examples
    --------
    >>> STRATEGIES["confirm"].regularize, STRATEGIES["confirm"].eps[0]
    ('unconfirmed', 0.01)
    """

    name: str
    regularize: str
    eps: tuple[float, ...]
    description: str

    def regularizes(self, optimizing: bool, result: _Result | None,
                    mixed: bool = False) -> str | None:
        """Why the regularized plants are to be solved after the plant as given, or None.

        A mixed request (an H-infinity and an H2 channel, one bound fixed and the
        other optimized) that verified on the plant as given stops there under
        ``"confirm"`` unless its solves are :func:`contradicted`; a breakdown alone
        does not send it on. Its LMIs share one Lyapunov matrix between the
        channels, so their optimum is already an upper bound on the mixed optimum,
        and the regularized plants' values scatter around it. Measured against
        exhaustive ladders on the fuzz benchmark's first 50 designs (36 mixed
        requests verified on the plant as given, 32 of them unconfirmed by a
        breakdown alone): stopping there leaves at most 0.47 % above the lowest
        value of the ladder (whose sizes scatter by 2 % on that request) and
        saves 97 s of ladder; on the paper's general case with its W_e rolled
        off at 2, 3, 5 and 8 Hz, nothing (51 s saved). The contradicted requests
        (4 of 36) still run the ladder: on one, the plant as given stood 23 %
        above it.

        Parameters
        ----------
        optimizing : bool
            Whether some channel is optimized (a feasibility problem stops at its
            first verified controller).
        result : SynthesisResult or None
            The plant as given's verified result, None if it gave none.
        mixed : bool, optional
            Whether the request is mixed and ``result`` is the plant as given's
            (default False).

        Returns
        -------
        str or None
            The reason, for the trace; None to stop at ``result``.

        Examples
        --------
        >>> STRATEGIES["confirm"].regularizes(True, None)
        'the plant as given gave no verified controller'
        """
        if result is None:
            return "the plant as given gave no verified controller"
        if not optimizing:
            return None
        if self.regularize == "always":
            return "the exhaustive strategy solves every regularization"
        if mixed and self.regularize == "unconfirmed":
            if contradicted(result):
                return ("the plant as given's mixed optimum is contradicted (a centering solve "
                        "infeasible just above its bound, or a re-solve came back worse)")
            return None
        if self.regularize == "unconfirmed" and not confirmed(result):
            return ("the plant as given's optimum is not confirmed (an optimization solve "
                    "broke down, or the controller's own solve did not end optimal)")
        return None

    def settles(self, larger: float, smaller: float) -> bool:
        """Whether two regularized plants' verified values settle the optimum.

        The ladder stops descending in ``eps`` when the smaller size is not
        noticeably better. When, in addition, the two values agree within
        :data:`AGREE` (relative), the regularized optimum has converged in
        ``eps`` on two independent solves, and (``"confirm"``) the plant is not
        regularized on every state as well: that plant's optimum is at least
        this one's at every ``eps``, so it could only help solves stuck above
        their optimum. Measured on the singular-plant family of the tests (80
        plants) and on the 37 default syntheses of the fuzz benchmark's first 12 designs: the
        value kept is the exhaustive ladder's in every case; the largest gap
        seen, on HE1 with an unexcited mode seen by ``y``, was a regularization
        on every state 0.2 % below the agreeing pair, still above the plant as
        given's value. ``"exhaustive"`` runs it anyway.

        Parameters
        ----------
        larger, smaller : float
            The verified values at the larger and the smaller ``eps``.

        Returns
        -------
        bool
            True when they agree and the strategy is not ``"exhaustive"``.

        Examples
        --------
        >>> STRATEGIES["confirm"].settles(1.000, 1.004)
        True
        >>> STRATEGIES["confirm"].settles(1.0, 1.5)
        False
        >>> STRATEGIES["exhaustive"].settles(1.000, 1.004)
        False
        """
        return (self.regularize != "always"
                and abs(smaller - larger) <= AGREE * max(abs(larger), abs(smaller)))


    def regularizes_every_state(self, as_given: float | None, singular: float | None,
                                tolerance: float) -> bool:
        """Whether every state is regularized after the singular directions were.

        Every state regularized adds penalties to the singular directions'
        regularization, so its optimum is at least theirs at every ``eps``: it can
        only help solves stuck above their optimum. When the plant as given
        verified a value and the singular directions' pass verified nothing
        noticeably below it (by ``tolerance``), ``"confirm"`` stops there.
        Measured by applying the rule to exhaustive ladders: on the singular-plant
        family of the tests and seven singular COMPleib plants (87 syntheses; it
        applies in 42, 397 of 678 s) the value it leaves is at most 0.08 % above
        the exhaustive ladder's; on the fuzz benchmark's first 20 designs (39
        syntheses with a ladder; 36, 136 of 281 s) at most 0.48 %, in a synthesis
        where the default strategy stops at the plant as given anyway. Applied to
        the default strategy's own traces of those designs it leaves every value
        as it was (8 of 40 ladders, 40 of 166 s); after it, the family's 80 values
        and COMPleib's 18 were unchanged.

        Parameters
        ----------
        as_given : float or None
            The plant as given's verified value, None without one.
        singular : float or None
            The best verified value of the singular directions' pass, None without one.
        tolerance : float
            Relative improvement that counts (the synthesis's back-off).

        Returns
        -------
        bool
            False when ``"confirm"`` stops before regularizing every state.

        Examples
        --------
        >>> STRATEGIES["confirm"].regularizes_every_state(1.0, 1.05, 0.002)
        False
        >>> STRATEGIES["confirm"].regularizes_every_state(1.0, 0.9, 0.002)
        True
        >>> STRATEGIES["exhaustive"].regularizes_every_state(1.0, 1.05, 0.002)
        True
        """
        if self.regularize != "unconfirmed" or as_given is None:
            return True
        return singular is not None and singular < as_given * (1.0 - tolerance)


#: Two regularized plants' values within this (relative) settle the optimum
#: (:meth:`Strategy.settles`).
AGREE = 0.01

REGULARIZATION = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)

STRATEGIES = {
    "confirm": Strategy("confirm", "unconfirmed", REGULARIZATION,
                        "the plant as given; its regularizations when the optimum is not "
                        "confirmed or no controller passed"),
    "exhaustive": Strategy("exhaustive", "always", REGULARIZATION,
                           "the plant as given and every regularization; the best verified "
                           "value is kept"),
    "first": Strategy("first", "failed", REGULARIZATION,
                      "the plant as given; its regularizations only when no controller "
                      "passed"),
}
"""The strategies a synthesis function takes by name (``strategy=``); ``"confirm"`` is the
default."""


def strategy_named(name: str) -> Strategy:
    """The strategy called ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`STRATEGIES`.

    Returns
    -------
    Strategy
        The strategy.

    Raises
    ------
    InvalidParameterError
        If ``name`` is not one, naming the choices.

    Examples
    --------
    >>> strategy_named("first").regularize
    'failed'
    >>> strategy_named("fast")
    Traceback (most recent call last):
        ...
    sea_impedance.errors.InvalidParameterError: unknown strategy 'fast'; choose one of ...
    """
    if not isinstance(name, str) or name not in STRATEGIES:
        raise InvalidParameterError(
            f"unknown strategy {name!r}; choose one of {list(STRATEGIES)} (\"confirm\" is the "
            "default: the regularized plants are solved when the plant as given's optimum is "
            "not confirmed).")
    return STRATEGIES[name]


def confirmed(res: _Result) -> bool:
    """Whether the optimum behind a result is confirmed (see the module's docstring).

    Parameters
    ----------
    res : SynthesisResult
        A verified result.

    Returns
    -------
    bool
        True when the solve the controller came from ended ``"optimal"`` or
        ``"optimal_inaccurate"``, every minimization solve of its LMI design
        (:attr:`StageInfo.kind` ``"optimize"`` or ``"refine"``) did too, no
        re-solve came back more than 1 % above the best bound an accurate
        (``"optimal"``) minimization certified before it, and no
        centering solve (just above a certified bound) was reported infeasible;
        feasibility probes (``"probe"``) and centering breakdowns are not read.
        The Riccati route and a static gain are confirmed.

    Examples
    --------
    >>> from sea_impedance.synthesis import StageInfo
    >>> from sea_impedance.synthesis.pipeline import verified_result
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> def result(*stages):
    ...     return verified_result(gp, control.ss([], [], [], [[-0.5]]), method="hinf",
    ...                            gamma_inf=None, gamma_2=None, cert_hinf=None, cert_h2=None,
    ...                            floor=0.0, solver="CLARABEL", status="optimal",
    ...                            stages=list(stages), t_start=0.0)
    >>> start = StageInfo("optimize", "optimal", 20, 0.0, 0.0)
    >>> confirmed(result(start, StageInfo("refine", "solver_error", -1, 0.0, 0.0, kind="refine")))
    False
    >>> confirmed(result(start, StageInfo("refine", "optimal", 20, 0.0, 0.0, kind="refine"),
    ...                  StageInfo("tighten (0.9)", "solver_error", -1, 0.0, 0.0, kind="probe")))
    True
    """
    stages = res.solver_info.stages
    if res.solver_info.status not in _OK or any(
            stage.status not in _OK for stage in stages if stage.kind in ("optimize", "refine")):
        return False
    return not contradicted(res)


def contradicted(res: _Result) -> bool:
    """Whether solves that ended well contradict each other (part of :func:`confirmed`).

    Parameters
    ----------
    res : SynthesisResult
        A verified result.

    Returns
    -------
    bool
        True when a centering solve (just above a certified bound) was reported
        infeasible, or a re-solve came back more than 1 % above the best bound an
        accurate (``"optimal"``) minimization certified before it. Breakdowns are
        not read: a solve that fails says nothing against the others.

    Examples
    --------
    >>> from sea_impedance.synthesis import StageInfo
    >>> from types import SimpleNamespace
    >>> def result(*stages):
    ...     return SimpleNamespace(solver_info=SimpleNamespace(status="optimal", stages=stages))
    >>> start = StageInfo("optimize", "optimal", 20, 0.0, 0.0, value=1.0)
    >>> contradicted(result(start, StageInfo("refine", "solver_error", -1, 0.0, 0.0,
    ...                                      kind="refine")))
    False
    >>> contradicted(result(start, StageInfo("refine", "optimal", 20, 0.0, 0.0, kind="refine",
    ...                                      value=1.2)))
    True
    """
    stages = res.solver_info.stages
    if any(stage.kind == "center" and stage.status in _INFEASIBLE for stage in stages):
        return True   # infeasible just above a certified bound: the certificate is wrong
    best = None     # the lowest bound an accurate minimization certified so far
    for stage in stages:
        if stage.kind in ("optimize", "refine") and stage.value is not None:
            if stage.kind == "refine" and best is not None and stage.value > best * (1 + _WORSE):
                return True   # re-solved from a feasible point, it came back worse
            if stage.status == "optimal":
                best = stage.value if best is None else min(best, stage.value)
    return False
