"""Public synthesis functions: H-infinity, H2 and mixed H2/H-infinity by LMI.

The plant convention is that of MATLAB's ``h2hinfsyn``: inputs ``[w; u]``,
outputs ``[z_inf; z_2; y]``. Every controller returned has been checked
independently of the optimizer: closed-loop stability from the eigenvalues,
the H-infinity norm by a Hamiltonian iteration and the H2 norm from the
Gramian. A controller that fails this check is never returned.

Numerical conditioning is handled inside: the control and measurement
channels and the states are scaled, the performance channels are normalized
by the bounds, and after a first solve the LMI is solved again in coordinates
where its two Lyapunov blocks are balanced. A final "centering" solve backs
the optimized bound off by ``tolerance`` and moves the solution away from the
singular boundary so that the controller can be recovered accurately.

References
----------
C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via
LMI optimization", IEEE TAC 42(7), 1997; C. Scherer, "Mixed H2/H-infinity
control", Trends in Control, 1995; Yu and Zou (2017), eq. (15)-(16).
"""

from __future__ import annotations

import dataclasses
import functools
import time
from typing import Any

import control
import cvxpy as cp
import numpy as np

from .._validation import finite_float
from ..errors import (
    DimensionError,
    InfeasibleSpecificationError,
    InvalidParameterError,
    SolverError,
    VerificationError,
)
from .assumptions import check_stabilizable_detectable
from .ledger import Budget, BudgetSpentError, Ledger
from .pipeline import LMIProblem, verified_result
from .plant import GeneralizedPlant
from .result import SynthesisResult
from .routes import DESIGN_ERRORS, Ask, design
from .strategy import strategy_named

__all__ = ["hinf_synthesis", "h2_synthesis", "mixed_synthesis"]

_SOLVERS = ("CLARABEL", "SCS", "CVXOPT", "MOSEK")
_ALGORITHMS = ("auto", "riccati", "lmi")


def _as_plant(P: Any, n_meas: int | None, n_ctrl: int | None, n_z2: int | None,
              kind: str) -> GeneralizedPlant:
    if isinstance(P, GeneralizedPlant):
        gp = P
        for name, given, have in (("n_meas", n_meas, gp.n_y), ("n_ctrl", n_ctrl, gp.n_u)):
            if given is not None and given != have:
                raise DimensionError(f"{name}={given} contradicts the plant's partition ({have}).")
        if kind == "hinf":
            return GeneralizedPlant(gp.sys, gp.n_w, gp.n_u, gp.n_zinf + gp.n_z2, 0, gp.n_y,
                                    gp.metadata)
        if kind == "h2":
            return GeneralizedPlant(gp.sys, gp.n_w, gp.n_u, 0, gp.n_zinf + gp.n_z2, gp.n_y,
                                    gp.metadata)
        if n_z2 is not None and n_z2 != gp.n_z2:
            raise DimensionError(f"n_z2={n_z2} contradicts the plant's partition ({gp.n_z2}).")
        return gp
    if not isinstance(P, control.StateSpace):
        raise DimensionError(
            f"the plant must be a control.StateSpace or GeneralizedPlant, got {type(P).__name__}."
        )
    if n_meas is None or n_ctrl is None:
        raise DimensionError("give n_meas and n_ctrl for a plain StateSpace plant.")
    if kind == "mixed":
        if n_z2 is None:
            raise DimensionError("give n_z2 (the number of H2-channel outputs) for mixed synthesis.")
        gp = GeneralizedPlant.from_statespace(P, n_meas=n_meas, n_ctrl=n_ctrl, n_z2=n_z2)
        if gp.n_zinf == 0 or gp.n_z2 == 0:
            raise DimensionError(
                f"mixed synthesis needs both channels, got n_zinf={gp.n_zinf}, n_z2={gp.n_z2}."
            )
        return gp
    gp = GeneralizedPlant.from_statespace(P, n_meas=n_meas, n_ctrl=n_ctrl, n_z2=0)
    if kind == "h2":
        return GeneralizedPlant(gp.sys, gp.n_w, gp.n_u, 0, gp.n_zinf, gp.n_y)
    return gp


_MAX_BOUND = 1e12


def _bound(name: str, value: Any) -> float | None:
    if value is None:
        return None
    bound = finite_float(name, value, positive=True)
    if bound > _MAX_BOUND:
        raise InvalidParameterError(
            f"{name}={bound:.3g} is too large to be a bound (above {_MAX_BOUND:.0e}); leave it "
            "out (None) to impose no bound on that channel.")
    return bound


def _channel(gp: GeneralizedPlant, keep: str) -> GeneralizedPlant:
    """The plant with only the H-infinity (keep="hinf") or H2 (keep="h2") channel."""
    z1, z2 = gp.n_zinf, gp.n_zinf + gp.n_z2
    rows = list(range(z1)) if keep == "hinf" else list(range(z1, z2))
    rows += list(range(z2, z2 + gp.n_y))
    sys = gp.sys[rows, :]
    if keep == "hinf":
        return GeneralizedPlant(sys, gp.n_w, gp.n_u, gp.n_zinf, 0, gp.n_y, gp.metadata)
    return GeneralizedPlant(sys, gp.n_w, gp.n_u, 0, gp.n_z2, gp.n_y, gp.metadata)


def _try(gp: GeneralizedPlant, ask: Ask, context: str) -> SynthesisResult | Exception:
    """``design`` of a relaxed problem (its routes recorded under ``context``), or its error;
    a spent budget is raised."""
    ask.ledger.context = context
    try:
        return design(gp, ask)
    except BudgetSpentError:
        raise
    except (InfeasibleSpecificationError, *DESIGN_ERRORS) as exc:
        return exc
    finally:
        ask.ledger.context = ""


def _reverify(gp: GeneralizedPlant, res: SynthesisResult, ask: Ask,
              note: str) -> SynthesisResult:
    """A controller designed on a relaxed problem, checked on ``gp`` against the bounds asked."""
    out = verified_result(gp, res.controller, method=ask.method, gamma_inf=ask.gamma_inf,
                          gamma_2=ask.gamma_2, cert_hinf=res.certified_hinf,
                          cert_h2=res.certified_h2,
                          floor=res.hinf_floor, solver=ask.solver,
                          status=res.solver_info.status, stages=list(res.solver_info.stages),
                          t_start=ask.t_start, notes=res.notes + (note,))
    ask.ledger.adopt(out, res)
    return out


def _relaxed(gp: GeneralizedPlant, ask: Ask, first: Exception) -> SynthesisResult:
    """When the bounds asked were not met: solve the relaxed problems and decide honestly.

    Each relaxed problem (one bound dropped, or with one bound alone the other
    channel dropped) is solved by the whole pipeline and its controller
    verified. A verified controller that meets every bound asked is returned
    (the common-Lyapunov LMI of the mixed problem is conservative, so this
    happens); otherwise the error names the lowest values that verified
    controllers reached, beside the LMI certificates.
    """
    g_inf, g_2 = ask.gamma_inf, ask.gamma_2
    found: dict[str, tuple[float, str]] = {}   # quantity -> (verified value, sentence)

    def relax(quantity: str, plant: GeneralizedPlant, relaxed_ask: Ask,
              what: str) -> SynthesisResult | None:
        out = _try(plant, relaxed_ask, what)
        if isinstance(out, Exception):
            return None
        if plant is gp:
            # The same mixed problem with one bound dropped: its controller answers the
            # request if it meets both bounds. (A design with a channel dropped does not:
            # it only tells what is achievable.)
            try:
                res = _reverify(gp, out, ask, f"the LMIs could not certify the bounds asked; "
                                              f"the controller designed {what} meets them "
                                              "(verified)")
            except VerificationError:
                pass
            else:
                raise _Met(res)
        full = _reverify(gp, out, ask.with_bounds(None, None), "")
        value, other = ((full.hinf_norm, full.h2_norm) if quantity == "gamma_inf"
                        else (full.h2_norm, full.hinf_norm))
        cert = out.certified_hinf if quantity == "gamma_inf" else out.certified_h2
        other_name = "H2" if quantity == "gamma_inf" else "H-infinity"
        other_text = f"{other:.6g}" if np.isfinite(other) else "infinite (a feedthrough)"
        cert_text = "" if cert is None else f"; the LMI certifies {cert:.6g}"
        name = "H-infinity" if quantity == "gamma_inf" else "H2"
        found.setdefault(quantity, (value, f"{what} the lowest {name} norm found is {value:.6g}, "
                                           f"reached by a verified controller ({other_name} norm "
                                           f"{other_text}{cert_text})"))
        return full

    try:
        if g_inf is not None and g_2 is not None:
            at_inf = relax("gamma_2", gp, ask.with_bounds(g_inf, None), f"with gamma_inf={g_inf:.6g}")
            at_2 = relax("gamma_inf", gp, ask.with_bounds(None, g_2), f"with gamma_2={g_2:.6g}")
            if at_inf is None:
                relax("gamma_inf", _channel(gp, "hinf"), ask.with_bounds(None, None),
                      "with the H2 channel free")
            if at_2 is None:
                relax("gamma_2", _channel(gp, "h2"), ask.with_bounds(None, None),
                      "with the H-infinity channel free")
            # gamma_inf is binding if it cannot be met even with gamma_2 free.
            quantity = "gamma_2" if at_inf is not None else "gamma_inf"
        elif g_inf is not None:
            free = relax("gamma_inf", _channel(gp, "hinf") if gp.n_z2 else gp,
                         ask.with_bounds(None, None), "with the H2 channel free")
            if free is not None and gp.n_z2 and free.hinf_norm <= g_inf:
                rolled = _rolled_off(gp, free, ask)
                if rolled is not None:
                    return rolled
            quantity = "gamma_inf"
        else:
            relax("gamma_2", _channel(gp, "h2") if gp.n_zinf else gp, ask.with_bounds(None, None),
                  "with the H-infinity channel free")
            quantity = "gamma_2"
    except _Met as met:
        return met.result
    asked_text = " and ".join(f"{name}={value:.6g}" for name, value in
                              (("gamma_inf", g_inf), ("gamma_2", g_2)) if value is not None)
    evidence = ("the LMIs are infeasible at these bounds"
                if isinstance(first, InfeasibleSpecificationError)
                else f"the LMI solves failed numerically ({type(first).__name__})")
    sentences = [found[q][1] for q in (quantity, "gamma_inf", "gamma_2") if q in found]
    sentences = list(dict.fromkeys(sentences))
    detail = "; ".join(sentences) if sentences else "no relaxed problem was solved either"
    both = g_inf is not None and g_2 is not None
    message = (f"no controller was found that meets {asked_text} ({evidence}). "
               f"{detail[0].upper() + detail[1:]}. Raise {quantity}"
               + (" or the other bound." if both else "."))
    best = found[quantity][0] if quantity in found else None
    if isinstance(first, InfeasibleSpecificationError) or best is not None:
        raise InfeasibleSpecificationError(message, quantity=quantity, best_achievable=best)
    raise SolverError(message)


def _rolled_off(gp: GeneralizedPlant, res: SynthesisResult, ask: Ask) -> SynthesisResult | None:
    """The H-infinity controller made strictly proper, if it then meets the bounds asked.

    An H-infinity controller with a feedthrough gives the H2 channel an
    infinite norm. Followed by a first-order roll-off on each control (the
    slowest of 1, 10, ..., 1e4 times the plant's fastest pole that still meets
    the bounds), its H2 norm becomes finite while its H-infinity norm changes
    little. The H2 norm is then finite but not minimized, and the note says so.
    """
    import control

    K = res.controller
    if not np.any(np.asarray(K.D)):
        return None
    # The slowest roll-off that keeps gamma_inf gives the lowest H2 norm: try from the
    # plant's fastest pole upward.
    plant_poles = np.abs(np.linalg.eigvals(np.asarray(gp.sys.A)))
    fastest = float(plant_poles.max()) if plant_poles.size else 1.0
    for factor in (1.0, 10.0, 100.0, 1e3, 1e4):
        wf = factor * max(fastest, 1.0)
        roll = control.ss(-wf * np.eye(gp.n_u), wf * np.eye(gp.n_u), np.eye(gp.n_u),
                          np.zeros((gp.n_u, gp.n_u)))
        Kf = control.series(K, roll)
        Kf = control.ss(Kf.A, Kf.B, Kf.C, Kf.D, inputs=gp.measurement_names(),
                        outputs=gp.control_names(), name="K")
        try:
            out = verified_result(gp, Kf, method=ask.method, gamma_inf=ask.gamma_inf,
                                  gamma_2=ask.gamma_2, cert_hinf=None, cert_h2=None,
                                  floor=res.hinf_floor, solver=ask.solver,
                                  status=res.solver_info.status,
                                  stages=list(res.solver_info.stages), t_start=ask.t_start,
                                  notes=res.notes + (
                                      "the mixed LMIs (common Lyapunov matrix) could not meet "
                                      f"gamma_inf={ask.gamma_inf:.6g}; this is the H-infinity "
                                      f"controller followed by a roll-off at {wf:.4g} rad/s: "
                                      "verified, its H2 norm finite but not minimized",))
        except VerificationError:
            continue
        if np.isfinite(out.h2_norm):
            rolled = dataclasses.replace(out, h2_minimized=False)
            ask.ledger.adopt(rolled, res)
            return rolled
    return None


class _Met(Exception):
    """Internal: a relaxed problem's controller met every bound asked."""

    def __init__(self, result: SynthesisResult):
        super().__init__("met")
        self.result = result


def _synthesize(gp: GeneralizedPlant, *, method: str, gamma_inf: float | None,
                gamma_2: float | None, solver: str, tolerance: float,
                algorithm: str = "lmi", strategy: str = "confirm",
                budget: Budget | None = None) -> SynthesisResult:
    """One public call: the request checked, designed (its relaxed problems if the bounds are
    not met), and its trace attached to the result."""
    plan = strategy_named(strategy)
    if budget is not None and not isinstance(budget, Budget):
        raise InvalidParameterError(
            f"budget must be a Budget (e.g. Budget(solves=40, seconds=5.0)) or None, got "
            f"{type(budget).__name__}.")
    t_start = time.perf_counter()
    ledger = Ledger(budget or Budget(), t_start)
    ask = Ask(method, gamma_inf, gamma_2, solver, tolerance, t_start, algorithm, plan, ledger)
    res = _solve(gp, ask)
    info = dataclasses.replace(res.solver_info, time=time.perf_counter() - t_start)
    return dataclasses.replace(res, solver_info=info, strategy=plan.name, trace=ledger.trace(res))


def _solve(gp: GeneralizedPlant, ask: Ask) -> SynthesisResult:
    gamma_inf, gamma_2 = ask.gamma_inf, ask.gamma_2
    if gp.nstates:
        check_stabilizable_detectable(gp.blocks())
    floor = LMIProblem(gp, ask.solver).floor if gp.n_zinf else 0.0
    if gp.n_zinf and gamma_inf is not None and gamma_inf <= floor * (1.0 + 1e-9):
        raise InfeasibleSpecificationError(
            f"gamma_inf={gamma_inf:.6g} cannot be met: the direct feedthrough of the z_inf channel "
            f"alone gives an H-infinity norm of {floor:.6g} for every admissible controller. "
            f"Ask for gamma_inf > {floor:.6g}, or reduce the high-frequency gain of the error "
            "weight (e.g. a W_e that rolls off above the interaction band).",
            quantity="gamma_inf", best_achievable=floor)
    try:
        return design(gp, ask)
    except InfeasibleSpecificationError as exc:
        if gamma_inf is None and gamma_2 is None:
            # With no bound there is nothing to be infeasible: the solver failed numerically.
            raise SolverError(
                f"the LMI solver {ask.solver} reported the problem infeasible with no bound "
                f"given, a numerical failure ({exc}). Check that the weights are stable, "
                "proper and of reasonable gain, or try algorithm=\"auto\" for a regular "
                "H-infinity plant.") from exc
        first: Exception = exc
    except BudgetSpentError:
        raise
    except DESIGN_ERRORS as exc:
        if not (gamma_inf is not None or gamma_2 is not None):
            raise SolverError(
                f"{exc} Check that the weights are stable, proper and of reasonable gain.") from exc
        first = exc
    return _relaxed(gp, ask, first)


@functools.lru_cache(maxsize=1)
def _installed() -> frozenset[str]:
    """The conic solvers CVXPY finds (asked once per process: it imports each, ~4 ms)."""
    return frozenset(cp.installed_solvers())


def _options(solver: str, tolerance: float) -> tuple[str, float]:
    if not isinstance(solver, str) or solver.upper() not in _SOLVERS:
        raise InvalidParameterError(
            f"unknown solver {solver!r}; choose one of {list(_SOLVERS)} (CLARABEL is the default)."
        )
    if solver.upper() not in _installed():
        raise InvalidParameterError(
            f"solver {solver.upper()} is not installed here (installed: "
            f"{sorted(set(_SOLVERS) & _installed())}); install it or use CLARABEL."
        )
    tol = finite_float("tolerance", tolerance, positive=True)
    if tol >= 0.5:
        raise InvalidParameterError(f"tolerance must be below 0.5 (a relative back-off), got {tol}.")
    return solver.upper(), tol


def hinf_synthesis(P: control.StateSpace | GeneralizedPlant, n_meas: int | None = None,
                   n_ctrl: int | None = None, *,
                   solver: str = "CLARABEL", tolerance: float = 0.002,
                   algorithm: str = "auto", strategy: str = "confirm",
                   budget: Budget | None = None) -> SynthesisResult:
    """Near-optimal H-infinity output-feedback controller, by Riccati equations or LMI.

    Parameters
    ----------
    P : control.StateSpace or GeneralizedPlant
        Continuous-time plant, inputs ``[w; u]``, outputs ``[z; y]``; all of ``z``
        is the H-infinity channel (a GeneralizedPlant's ``z_inf`` and ``z_2``
        together).
    n_meas, n_ctrl : int, optional
        Number of measurements ``y`` and controls ``u`` (the last outputs and
        inputs); needed for a StateSpace, checked against a GeneralizedPlant.
    solver : {"CLARABEL", "SCS", "CVXOPT", "MOSEK"}, optional
        CVXPY conic solver (case-insensitive, must be installed); ``"CLARABEL"``
        by default.
    tolerance : float, optional
        Relative back-off of the optimized bound before the final, centering
        solve, in (0, 0.5) (the default 0.002 returns a controller within 0.2 %
        of the optimum found).
    algorithm : {"auto", "riccati", "lmi"}, optional
        ``"riccati"``: gamma-iteration on the two Riccati equations of Glover and
        Doyle (1988), for regular plants (``D_zu`` of full column rank, ``D_yw``
        of full row rank, no imaginary-axis zeros); ``solver`` is then unused.
        ``"lmi"``: the LMIs, which also handle singular plants (regularized).
        ``"auto"`` (default) tries the Riccati route and falls back to the LMIs
        when the plant is singular or its controller fails the check.
    strategy : {"confirm", "exhaustive", "first"}, optional
        When the regularized plants are solved after the plant as given
        (:data:`~sea_impedance.synthesis.strategy.STRATEGIES`): ``"confirm"``
        (default) when the optimum is not confirmed or no controller passed,
        ``"exhaustive"`` always (the best verified value kept), ``"first"`` only
        when no controller passed.
    budget : Budget, optional
        Most LMI solves and wall time of the call
        (:class:`~sea_impedance.synthesis.ledger.Budget`); when spent, the best
        verified controller so far is returned (its ``trace`` says so) or
        ``BudgetSpentError`` is raised. None (default): no limit.

    Returns
    -------
    SynthesisResult
        ``certified_hinf`` is the gamma reached; ``hinf_norm`` is the verified norm.
        ``solver_info.name`` is ``"RICCATI"`` when the Riccati route answered.
        Norms in the units of ``z`` per unit of ``w``.

    Raises
    ------
    InvalidParameterError
        If ``solver`` is unknown or not installed, ``tolerance`` is not a finite
        number in (0, 0.5), ``algorithm`` or ``strategy`` is unknown, or ``budget``
        is not a Budget.
    DimensionError
        If ``P`` is neither a ``control.StateSpace`` nor a ``GeneralizedPlant``,
        ``n_meas`` or ``n_ctrl`` is missing for a StateSpace or contradicts a
        GeneralizedPlant's partition, or the sizes do not fit the plant.
    AssumptionError
        If the plant is not stabilizable from ``u`` or not detectable from ``y``.
    BudgetSpentError
        If ``budget`` is spent before any controller passed the check (a
        :class:`~sea_impedance.errors.SolverError`).
    SolverError
        If no route gives a controller that passes the independent check (with
        ``algorithm="riccati"``: if the Riccati route gives none).

    See Also
    --------
    mixed_synthesis : with an H2 channel and bounds.

    References
    ----------
    K. Glover, J. C. Doyle (1988), Systems & Control Letters 11:167-172, and
    Doyle, Glover, Khargonekar & Francis (1989), "State-space solutions to
    standard H2 and H-infinity control problems", IEEE TAC 34(8):831-847 (the
    Riccati route); P. Gahinet, P. Apkarian (1994), "A linear matrix inequality
    approach to H-infinity control", Int. J. Robust Nonlinear Control 4:421-448,
    and Scherer, Gahinet & Chilali (1997), IEEE TAC 42(7):896-911 (the LMI route,
    in the change of variables of the latter).

    Examples
    --------
    A disturbance ``d`` on the state, measured with noise ``n``, and ``z = [x; u]``:

    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    >>> res.stable and res.hinf_norm <= res.certified_hinf
    True
    >>> res.solver_info.name, round(res.hinf_norm, 4)      # optimum 0.7321, plus 0.1 %
    ('RICCATI', 0.7329)
    """
    solver, tol = _options(solver, tolerance)
    if algorithm not in _ALGORITHMS:
        raise InvalidParameterError(
            f"unknown algorithm {algorithm!r}; choose one of {list(_ALGORITHMS)} (\"auto\" "
            "tries the Riccati equations and falls back to the LMIs).")
    gp = _as_plant(P, n_meas, n_ctrl, None, "hinf")
    return _synthesize(gp, method="hinf", gamma_inf=None, gamma_2=None, solver=solver,
                       tolerance=tol, algorithm=algorithm, strategy=strategy, budget=budget)


def h2_synthesis(P: control.StateSpace | GeneralizedPlant, n_meas: int | None = None,
                 n_ctrl: int | None = None, *,
                 solver: str = "CLARABEL", tolerance: float = 0.002, strategy: str = "confirm",
                 budget: Budget | None = None) -> SynthesisResult:
    r"""Near-optimal H2 output-feedback controller by LMI.

    All of ``z`` is the H2 channel. The controller's feedthrough is restricted
    to values that keep the H2 norm finite. ``certified_h2`` is the H2 bound
    reached; ``h2_norm`` is the verified norm.

    Parameters
    ----------
    P : control.StateSpace or GeneralizedPlant
        Continuous-time plant, inputs ``[w; u]``, outputs ``[z; y]``; all of ``z``
        is the H2 channel (a GeneralizedPlant's ``z_inf`` and ``z_2`` together).
    n_meas, n_ctrl : int, optional
        Number of measurements ``y`` and controls ``u`` (the last outputs and
        inputs); needed for a StateSpace, checked against a GeneralizedPlant.
    solver : {"CLARABEL", "SCS", "CVXOPT", "MOSEK"}, optional
        CVXPY conic solver (case-insensitive, must be installed); ``"CLARABEL"``
        by default.
    tolerance : float, optional
        Relative back-off of the optimized bound before the final, centering
        solve, in (0, 0.5) (the default 0.002 returns a controller within 0.2 %
        of the optimum found).
    strategy : {"confirm", "exhaustive", "first"}, optional
        When the regularized plants are solved after the plant as given
        (:data:`~sea_impedance.synthesis.strategy.STRATEGIES`): ``"confirm"``
        (default) when the optimum is not confirmed or no controller passed,
        ``"exhaustive"`` always (the best verified value kept), ``"first"`` only
        when no controller passed.
    budget : Budget, optional
        Most LMI solves and wall time of the call
        (:class:`~sea_impedance.synthesis.ledger.Budget`); when spent, the best
        verified controller so far is returned (its ``trace`` says so) or
        ``BudgetSpentError`` is raised. None (default): no limit.

    Returns
    -------
    SynthesisResult
        ``certified_h2`` is the H2 bound reached and ``h2_norm`` the verified norm
        (units of ``z`` per unit of ``w``, times s^-1/2); ``hinf_norm`` is the
        H-infinity norm of the same channel.

    Raises
    ------
    InvalidParameterError
        If ``solver`` is unknown or not installed, ``tolerance`` is not a
        finite number in (0, 0.5), ``strategy`` is unknown, or ``budget`` is not a
        Budget.
    DimensionError
        If ``P`` is neither a ``control.StateSpace`` nor a ``GeneralizedPlant``,
        ``n_meas`` or ``n_ctrl`` is missing for a StateSpace or contradicts a
        GeneralizedPlant's partition, or the sizes do not fit the plant.
    AssumptionError
        If the plant is not stabilizable from ``u`` or not detectable from ``y``,
        or no controller feedthrough cancels ``z``'s feedthrough from ``w`` (the
        H2 norm would be infinite for every controller).
    BudgetSpentError
        If ``budget`` is spent before any controller passed the check (a
        :class:`~sea_impedance.errors.SolverError`).
    SolverError
        If no controller passes the independent check.

    See Also
    --------
    mixed_synthesis : with an H-infinity channel and bounds.

    References
    ----------
    Scherer, Gahinet & Chilali (1997), "Multiobjective output-feedback control via
    LMI optimization", IEEE TAC 42(7):896-911, Section IV.

    Examples
    --------
    A disturbance ``d`` on the state, measured with noise ``n``, and ``z = [x; u]``;
    the LQG optimum is :math:`\sqrt{6\sqrt{2} - 8} = 0.6966`:

    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> res = h2_synthesis(P, n_meas=1, n_ctrl=1)
    >>> res.stable, round(res.h2_norm, 4)                  # the optimum plus 0.2 %
    (True, 0.698)
    """
    solver, tol = _options(solver, tolerance)
    gp = _as_plant(P, n_meas, n_ctrl, None, "h2")
    return _synthesize(gp, method="h2", gamma_inf=None, gamma_2=None, solver=solver,
                       tolerance=tol, strategy=strategy, budget=budget)


def mixed_synthesis(P: control.StateSpace | GeneralizedPlant, n_meas: int | None = None,
                    n_ctrl: int | None = None,
                    n_z2: int | None = None, *, gamma_inf: float | None = None,
                    gamma_2: float | None = None, solver: str = "CLARABEL",
                    tolerance: float = 0.002, strategy: str = "confirm",
                    budget: Budget | None = None) -> SynthesisResult:
    """Mixed H2/H-infinity output-feedback synthesis (common Lyapunov matrix).

    Parameters
    ----------
    P : control.StateSpace or GeneralizedPlant
        Continuous-time plant, inputs ``[w; u]``, outputs ``[z_inf; z_2; y]``; both
        channels must be non-empty.
    n_meas, n_ctrl, n_z2 : int, optional
        Sizes of ``y``, ``u`` and ``z_2`` (the last outputs and inputs); needed for
        a StateSpace, checked against a GeneralizedPlant.
    gamma_inf : float, optional
        Bound on ||T_{w z_inf}||_inf, units of ``z_inf`` per unit of ``w``, in
        (0, 1e12]. Alone: minimize the H2 norm under it.
    gamma_2 : float, optional
        Bound on ||T_{w z_2}||_2, units of ``z_2`` per unit of ``w`` times s^-1/2,
        in (0, 1e12]. Alone: minimize the H-infinity norm under it.
        With both: find a controller meeting both. With neither: minimize the
        H-infinity norm (the H2 norm only finite).
    solver : {"CLARABEL", "SCS", "CVXOPT", "MOSEK"}, optional
        CVXPY conic solver (case-insensitive, must be installed); ``"CLARABEL"``
        by default.
    tolerance : float, optional
        Relative back-off of the optimized bound before the final, centering
        solve, in (0, 0.5) (default 0.002).
    strategy : {"confirm", "exhaustive", "first"}, optional
        When the regularized plants are solved after the plant as given
        (:data:`~sea_impedance.synthesis.strategy.STRATEGIES`): ``"confirm"``
        (default) when the optimum is not confirmed or no controller passed,
        ``"exhaustive"`` always (the best verified value kept), ``"first"`` only
        when no controller passed.
    budget : Budget, optional
        Most LMI solves and wall time of the call
        (:class:`~sea_impedance.synthesis.ledger.Budget`); when spent, the best
        verified controller so far is returned (its ``trace`` says so) or
        ``BudgetSpentError`` is raised. None (default): no limit.

    Returns
    -------
    SynthesisResult
        The verified controller; ``certified_hinf`` and ``certified_h2`` are the
        LMI bounds (the bound asked, or the optimum reached), ``hinf_norm`` and
        ``h2_norm`` the verified norms of ``z_inf`` and ``z_2``. When the mixed LMIs
        cannot meet ``gamma_inf`` alone, the result may be the H-infinity
        controller with a roll-off (``h2_minimized`` False, said in ``notes``).

    Raises
    ------
    InvalidParameterError
        If a bound is not a positive finite number up to 1e12, ``solver`` is
        unknown or not installed, ``tolerance`` is not a finite number in
        (0, 0.5), ``strategy`` is unknown, or ``budget`` is not a Budget.
    DimensionError
        If ``P`` is neither a ``control.StateSpace`` nor a ``GeneralizedPlant``,
        a size is missing for a StateSpace or contradicts a GeneralizedPlant's
        partition, or either channel is empty.
    AssumptionError
        If the plant is not stabilizable from ``u`` or not detectable from ``y``,
        or no controller feedthrough cancels ``z_2``'s feedthrough from ``w``.
    InfeasibleSpecificationError
        When the bounds cannot be met (``gamma_inf`` at or below the feedthrough
        floor, or the LMIs infeasible and no relaxed design meets them);
        ``quantity`` names the bound that failed and ``best_achievable`` holds
        the best value found for it.
    BudgetSpentError
        If ``budget`` is spent before any controller passed the check (a
        :class:`~sea_impedance.errors.SolverError`).
    SolverError
        If the LMI solves fail numerically and no relaxed problem gives a value.

    See Also
    --------
    hinf_synthesis, h2_synthesis : one channel.

    References
    ----------
    Scherer, Gahinet and Chilali (1997), "Multiobjective output-feedback control
    via LMI optimization", IEEE TAC 42(7):896-911, Section IV; C. Scherer (1995),
    "Mixed H2/H-infinity control", in *Trends in Control*, Springer; Yu & Zou
    (2017), Eq. (15)-(16) (the two bounds).

    Examples
    --------
    The same ``z = [x; u]`` in both channels; the H2 norm minimized with the
    H-infinity norm at most 1:

    >>> import control
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    >>> res = mixed_synthesis(P, n_meas=1, n_ctrl=1, n_z2=2, gamma_inf=1.0)
    >>> res.stable, res.hinf_norm <= 1.0
    (True, True)
    >>> round(res.certified_h2, 2), round(res.h2_norm, 2)   # the LMI bound, the verified norm
    (0.82, 0.7)
    """
    solver, tol = _options(solver, tolerance)
    g_inf = _bound("gamma_inf", gamma_inf)
    g_2 = _bound("gamma_2", gamma_2)
    gp = _as_plant(P, n_meas, n_ctrl, n_z2, "mixed")
    if gp.n_zinf == 0 or gp.n_z2 == 0:
        raise DimensionError(
            f"mixed synthesis needs both an H-infinity and an H2 channel, got n_zinf={gp.n_zinf}, "
            f"n_z2={gp.n_z2}."
        )
    return _synthesize(gp, method="mixed", gamma_inf=g_inf, gamma_2=g_2, solver=solver,
                       tolerance=tol, strategy=strategy, budget=budget)
