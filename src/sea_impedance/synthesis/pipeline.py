"""One LMI design of one generalized plant, in stages: start, refine, center, recover.

``lmi_design`` solves the LMIs of Scherer, Gahinet and Chilali (1997) for one
plant, recovers a controller from every candidate solution and returns the
first that passes the independent check on the *verification* plant (the
user's plant, which may differ from the plant designed on by a reduction to
its minimal part or by a regularization; see ``regularize.py``). It raises

- ``InfeasibleSpecificationError`` (without a best value) when a solve
  reports the bounds infeasible,
- ``SolverError`` when every starting coordinate system fails numerically,
- ``VerificationError`` when no recovered controller passes the check.

The caller (``api.py``) decides what to try next and what to tell the user.

References
----------
C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via
LMI optimization", IEEE TAC 42(7), 1997, Section IV.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import control
import cvxpy as cp
import numpy as np

from ..errors import InfeasibleSpecificationError, SolverError, VerificationError
from .assumptions import h2_feedthrough_parametrization, hinf_floor
from .closedloop import closed_loop
from .ledger import BudgetSpentError, Ledger
from .lmi import LMIData, LMISolution, recover_controller, solve_lmi
from .norms import h2_norm, is_stable, peak_frequency
from .plant import GeneralizedPlant, PlantBlocks
from .result import SolverInfo, StageInfo, SynthesisResult
from .scaling import Scaling, initial_scaling, lqg_scaling, rebalanced, scaled_data, unscale_controller

__all__ = ["LMIProblem", "lmi_design", "static_design", "verified_result", "feedthrough_floor",
           "admissible_feedthroughs"]

_INFEASIBLE = ("infeasible", "infeasible_inaccurate")


def _min_feedthrough(b: PlantBlocks, dk_offset: np.ndarray, dk_basis: np.ndarray,
                     solver: str) -> tuple[float, np.ndarray] | None:
    """min ||Dinf_w + Dinf_u D_k D_yw|| over ``vec D_k = d0 + N theta``: the value and the
    minimizing D_k (an SDP; None when the solve fails)."""
    n_u, n_y = b.Bu.shape[1], b.Cy.shape[0]
    Dk0 = dk_offset.reshape((n_u, n_y), order="F")
    if b.Dinf_w.size == 0:
        return 0.0, Dk0
    if dk_basis.shape[1] == 0 or not np.any(b.Dinf_u) or not np.any(b.Dyw):
        return float(np.linalg.norm(b.Dinf_w + b.Dinf_u @ Dk0 @ b.Dyw, 2)), Dk0
    theta = cp.Variable(dk_basis.shape[1])
    Dk = Dk0 + sum(theta[i] * dk_basis[:, i].reshape((n_u, n_y), order="F")
                   for i in range(dk_basis.shape[1]))
    prob = cp.Problem(cp.Minimize(cp.sigma_max(b.Dinf_w + b.Dinf_u @ Dk @ b.Dyw)))
    prob.solve(solver=solver)
    if prob.status not in ("optimal", "optimal_inaccurate") or prob.value is None \
            or theta.value is None:
        return None
    return float(prob.value), Dk0 + (dk_basis @ theta.value).reshape((n_u, n_y), order="F")


def admissible_feedthroughs(gp: GeneralizedPlant, b: PlantBlocks) -> tuple[np.ndarray, np.ndarray]:
    """The controller feedthroughs ``vec D_k = d0 + N theta`` that keep the H2 norm finite
    (every D_k when there is no H2 channel).

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant (its sizes and whether it has an H2 channel).
    b : PlantBlocks
        Its blocks, ``gp.blocks()``.

    Returns
    -------
    d0 : numpy.ndarray
        Particular solution, ``(n_u * n_y,)`` (column-major ``vec``).
    N : numpy.ndarray
        Orthonormal basis of the free part, ``(n_u * n_y, k)``.

    Raises
    ------
    AssumptionError
        If no ``D_k`` cancels the H2 channel's feedthrough
        (:func:`~sea_impedance.synthesis.assumptions.h2_feedthrough_parametrization`).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> admissible_feedthroughs(gp, gp.blocks())     # no H2 channel: every D_k
    (array([0.]), array([[1.]]))
    """
    if gp.n_z2:
        return h2_feedthrough_parametrization(b.Dh2_w, b.Dh2_u, b.Dyw, gp.n_u, gp.n_y)
    return np.zeros(gp.n_u * gp.n_y), np.eye(gp.n_u * gp.n_y)


def feedthrough_floor(b: PlantBlocks, dk_offset: np.ndarray, dk_basis: np.ndarray,
                      solver: str = "CLARABEL") -> float:
    """Lowest ||Dinf_w + Dinf_u D_k D_yw|| over the admissible controller feedthroughs D_k.

    In closed form (:func:`~sea_impedance.synthesis.hinf_floor`) when every ``D_k``
    is admissible, else by a small SDP over ``theta``.

    Parameters
    ----------
    b : PlantBlocks
        Blocks of the plant.
    dk_offset, dk_basis : numpy.ndarray
        The admissible feedthroughs ``vec(D_k) = d0 + N theta``
        (:func:`admissible_feedthroughs`).
    solver : str, optional
        CVXPY solver of the SDP (default ``"CLARABEL"``).

    Returns
    -------
    float
        The H-infinity floor, units of ``z_inf`` per unit of ``w``; when the SDP
        fails, the upper bound given by ``D_k = d0``.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> S = control.ss([], [], [], [[1.0, 0.5, 1.0], [1.0, 0.0, 0.0]])  # z = w1 + w2/2 + u, y = w1
    >>> b = GeneralizedPlant.from_statespace(S, n_meas=1, n_ctrl=1).blocks()
    >>> feedthrough_floor(b, np.zeros(1), np.eye(1))           # any D_k: Parrott's bound
    0.5
    >>> round(feedthrough_floor(b, np.zeros(1), np.zeros((1, 0))), 4)   # D_k = 0 only
    1.118
    """
    n_u, n_y = b.Bu.shape[1], b.Cy.shape[0]
    if b.Dinf_w.size and dk_basis.shape[1] == n_u * n_y and not np.any(dk_offset):
        return hinf_floor(b.Dinf_w, b.Dinf_u, b.Dyw)
    found = _min_feedthrough(b, dk_offset, dk_basis, solver)
    if found is None:
        # The closed form with D_k = 0 (or its offset) is an upper bound; report that.
        Dk0 = dk_offset.reshape((n_u, n_y), order="F")
        return float(np.linalg.norm(b.Dinf_w + b.Dinf_u @ Dk0 @ b.Dyw, 2))
    return found[0]


def static_design(design: GeneralizedPlant, verify: GeneralizedPlant, *, method: str,
                  gamma_inf: float | None, gamma_2: float | None, solver: str,
                  t_start: float, notes: tuple[str, ...] = ()) -> SynthesisResult:
    """The controller of a plant whose minimal part ``design`` has no states: a static gain.

    When neither z nor y sees a state (or no state is excited), the closed loop
    from w to z is ``D_zw + D_zu K(s) D_yw``: the same matrix problem at every
    frequency, so no dynamic controller does better than the constant ``D_k``
    that minimizes ``||D_zinf,w + D_zinf,u D_k D_yw||`` among those that cancel the
    H2 channel's feedthrough (the H2 norm is then 0). Its norm is the floor,
    which is the optimum here; the controller is verified on ``verify`` as every
    other one is.

    Parameters
    ----------
    design : GeneralizedPlant
        The plant's minimal part, without states.
    verify : GeneralizedPlant
        The plant as given (same ``y -> u`` ports), on which the gain is checked.
    method : {"hinf", "h2", "mixed"}
        Recorded in the result.
    gamma_inf, gamma_2 : float or None
        Bounds asked for (units of ``z`` per unit of ``w``), checked by
        :func:`verified_result`; None where not imposed.
    solver : str
        CVXPY solver of the feedthrough SDP.
    t_start : float
        ``time.perf_counter()`` at the start of the synthesis, s (for the
        reported wall time).
    notes : tuple of str, optional
        Notes carried into the result (default none).

    Returns
    -------
    SynthesisResult
        The static controller ``D_k`` (with ``verify``'s signal names) and its
        evidence; its certified H-infinity bound is the floor (plus rounding).

    Raises
    ------
    SolverError
        If the feedthrough SDP fails, or the minimizing gain makes the loop
        through ``D_yu`` singular.
    VerificationError
        If the gain fails the check on ``verify`` (e.g. a bound asked below the
        floor).
    AssumptionError
        If no ``D_k`` cancels the H2 channel's feedthrough.

    Examples
    --------
    >>> import control, time
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> S = control.ss([], [], [], [[1.0, 0.5, 1.0], [1.0, 0.0, 0.0]])  # z = w1 + w2/2 + u, y = w1
    >>> gs = GeneralizedPlant.from_statespace(S, n_meas=1, n_ctrl=1)
    >>> res = static_design(gs, gs, method="hinf", gamma_inf=None, gamma_2=None,
    ...                     solver="CLARABEL", t_start=time.perf_counter())
    >>> res.controller.D, round(res.hinf_norm, 6)          # u = -y cancels w1
    (array([[-1.]]), 0.5)
    """
    b = design.blocks()
    n_u, n_y = design.n_u, design.n_y
    found = _min_feedthrough(b, *admissible_feedthroughs(design, b), solver)
    if found is None:
        raise SolverError(f"the static feedthrough problem could not be solved (solver "
                          f"{solver}).")
    Dk0 = found[1]
    # the norm of the gain found, not the solver's value: it is the certificate
    value = float(np.linalg.norm(b.Dinf_w + b.Dinf_u @ Dk0 @ b.Dyw, 2)) if b.Dinf_w.size else 0.0
    # With y = ... + D_yu u the loop reaches D_k0 = (I - D_k D_yu)^-1 D_k: D_k = D_k0 (I + D_yu D_k0)^-1.
    shift = np.eye(n_y) + b.Dyu @ Dk0
    if np.linalg.cond(shift) > 1e12:
        raise SolverError("the static gain that minimizes the feedthrough makes the loop "
                          "through D_yu singular (I + D_yu D_k not invertible).")
    Dk = Dk0 @ np.linalg.inv(shift)
    K = control.ss(np.zeros((0, 0)), np.zeros((0, n_y)), np.zeros((n_u, 0)), Dk,
                   inputs=verify.measurement_names(), outputs=verify.control_names(), name="K")
    # Exact up to round-off, which is what the margin allows (a floor of 0 is computed ~1e-17).
    roundoff = 1e-12 * (1.0 + (float(np.linalg.norm(b.Dinf_w, 2)) if b.Dinf_w.size else 0.0))
    cert = value * (1.0 + 1e-9) + roundoff if design.n_zinf else None
    # The H2 feedthrough is cancelled and no state is seen: the H2 norm is 0 up to round-off.
    scale_2 = float(np.linalg.norm(b.Dh2_w, 2)) if b.Dh2_w.size else 0.0
    cert_2 = 1e-9 * (1.0 + scale_2) if design.n_z2 else None
    return verified_result(verify, K, method=method, gamma_inf=gamma_inf, gamma_2=gamma_2,
                           cert_hinf=cert, cert_h2=cert_2, floor=value, solver=solver,
                           status="optimal", stages=[], t_start=t_start,
                           notes=notes + ("the plant's minimal part has no states: the "
                                          "controller is the static gain that minimizes the "
                                          "feedthrough, which is optimal",),
                           origin="the static feedthrough solution")


class LMIProblem:
    """One plant's LMI problem: its blocks, admissible feedthroughs and the solves made.

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant the LMIs are solved for.
    solver : str
        CVXPY conic solver, e.g. ``"CLARABEL"``.

    Attributes
    ----------
    gp : GeneralizedPlant
        The plant.
    solver : str
        The solver.
    hinf, h2 : bool
        Whether the plant has an H-infinity and an H2 channel.
    blk : PlantBlocks
        ``gp.blocks()``.
    stages : list of StageInfo
        Every solve made by :meth:`solve`, in order.
    dk_offset, dk_basis : numpy.ndarray
        The admissible controller feedthroughs ``vec(D_k) = d0 + N theta``.
    floor : float
        The H-infinity floor over those feedthroughs (:func:`feedthrough_floor`),
        units of ``z_inf`` per unit of ``w``.
    ledger : Ledger or None
        The synthesis's account (:class:`~sea_impedance.synthesis.ledger.Ledger`),
        charged one solve before each; None counts nothing.

    Raises
    ------
    AssumptionError
        If no ``D_k`` cancels the H2 channel's feedthrough.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> from sea_impedance.synthesis.scaling import initial_scaling
    >>> lp = LMIProblem(gp, "CLARABEL")
    >>> lp.hinf, lp.h2, lp.floor
    (True, False, 0.0)
    >>> sc = initial_scaling(gp, 1.0, 1.0)
    >>> data, sol = lp.solve(sc, "optimize", gamma=None, nu=None, objective="gamma")
    >>> gamma, _ = lp.certified(sol, sc)
    >>> round(gamma, 4), [stage.purpose for stage in lp.stages]
    (0.7321, ['optimize'])
    """

    def __init__(self, gp: GeneralizedPlant, solver: str, ledger: Ledger | None = None) -> None:
        self.gp, self.solver, self.ledger = gp, solver, ledger
        self.hinf, self.h2 = gp.n_zinf > 0, gp.n_z2 > 0
        self.blk = gp.blocks()
        self.stages: list[StageInfo] = []
        self.dk_offset, self.dk_basis = admissible_feedthroughs(gp, self.blk)
        self.floor = feedthrough_floor(self.blk, self.dk_offset, self.dk_basis, solver)

    def solve(self, sc: Scaling, purpose: str, *, gamma: float | None, nu: float | None,
              objective: str, bound: float | None = 1e6,
              kind: str = "optimize") -> tuple[LMIData, LMISolution]:
        """Solve the LMIs in the coordinates ``sc`` and record the stage.

        Parameters
        ----------
        sc : Scaling
            Coordinates of the solve.
        purpose : str
            Label of the stage in :attr:`stages`.
        gamma : float or None
            Fixed H-infinity bound in the plant's units (scaled by ``sc.c1``);
            None makes it a variable.
        nu : float or None
            Fixed H2 bound squared in the plant's units (scaled by ``sc.c2**2``);
            None makes it a variable.
        objective : {"gamma", "nu", "center"}
            As in :func:`~sea_impedance.synthesis.lmi.solve_lmi`.
        bound : float or None, optional
            Bound on the mean eigenvalue of ``X`` and ``Y`` (default 1e6).
        kind : str, optional
            What the solve is to the strategy (:attr:`StageInfo.kind`, default
            ``"optimize"``).

        Returns
        -------
        data : LMIData
            The scaled plant.
        sol : LMISolution
            The solution, bounds in scaled units (see :meth:`certified`).
        """
        if self.ledger is not None:
            self.ledger.charge()
        data = scaled_data(self.gp, self.dk_offset, self.dk_basis, sc)
        # Bounds in scaled units: gamma_s = c1 gamma, nu_s = c2^2 nu.
        g_s = None if gamma is None else sc.c1 * gamma
        n_s = None if nu is None else sc.c2**2 * nu
        sol = solve_lmi(data, hinf=self.hinf, h2=self.h2, gamma=g_s, nu=n_s,
                        objective=objective, bound=bound, solver=self.solver)
        value = None
        if objective != "center" and sol.status in ("optimal", "optimal_inaccurate"):
            gamma_c, h2_c = self.certified(sol, sc)
            value = gamma_c if objective == "gamma" else h2_c
        self.stages.append(StageInfo(purpose, sol.status, sol.iterations, sol.setup_time,
                                     sol.solve_time, kind, value))
        if self.ledger is not None:
            self.ledger.statuses.append(sol.status)
        return data, sol

    def certified(self, sol: LMISolution, sc: Scaling) -> tuple[float | None, float | None]:
        """The bounds a solution certifies, in the plant's units (H2 as a norm, not squared).

        Parameters
        ----------
        sol : LMISolution
            A solution of :meth:`solve`.
        sc : Scaling
            The coordinates it was solved in.

        Returns
        -------
        gamma : float or None
            ``sol.gamma / sc.c1``; None without an H-infinity channel or bound.
        h2 : float or None
            ``sqrt(sol.nu) / sc.c2``; None without an H2 channel or bound.
        """
        g = sol.gamma / sc.c1 if (self.hinf and sol.gamma is not None) else None
        v = float(np.sqrt(sol.nu)) / sc.c2 if (self.h2 and sol.nu is not None) else None
        return g, v


def _ok(sol: LMISolution) -> bool:
    return sol.status in ("optimal", "optimal_inaccurate")


@dataclass
class _Candidate:
    """An LMI solution from which a controller may be recovered."""

    data: LMIData
    sol: LMISolution
    sc: Scaling
    cert_hinf: float | None
    cert_h2: float | None
    purpose: str


@dataclass(frozen=True)
class _Goal:
    """What is asked: the fixed bounds (H2 squared as nu) and what is optimized."""

    gamma_inf: float | None
    nu: float | None
    objective: str     # "gamma", "nu" or "center" (feasibility, both bounds fixed)

    def value(self, c: _Candidate) -> float:
        """The optimized bound of a candidate (0 for feasibility problems)."""
        if self.objective == "gamma":
            return c.cert_hinf if c.cert_hinf is not None else np.inf
        if self.objective == "nu":
            return c.cert_h2 if c.cert_h2 is not None else np.inf
        return 0.0

    def ranked(self, c: _Candidate) -> tuple[float, bool]:
        """The lowest bound first, accurate solutions first among equal bounds.

        An inaccurate solution is not put behind an accurate one of a higher bound:
        in poor coordinates a solve can end "optimal" far above the optimum (its
        Lyapunov blocks held back by the bound on their size), and every
        candidate's controller is verified anyway, its certificate included.
        """
        return (self.value(c), c.sol.status != "optimal")


def _starts(lp: LMIProblem, gamma_inf: float | None, gamma_2: float | None
            ) -> list[tuple[str, Scaling]]:
    """Starting coordinate systems, each channel normalized by its bound or an LQG estimate."""
    c1 = 1.0 / gamma_inf if gamma_inf else 1.0
    c2 = 1.0 / gamma_2 if gamma_2 else 1.0
    base = initial_scaling(lp.gp, c1, c2)
    # The LQG norms normalize only a channel whose bound is not given.
    estimate = (lp.hinf and gamma_inf is None) or (lp.h2 and gamma_2 is None)
    lqg_sc, lqg = lqg_scaling(lp.gp, lp.dk_offset, lp.dk_basis, base, estimate=estimate)
    if lqg is not None:
        if lp.hinf and gamma_inf is None and np.isfinite(lqg.hinf) and lqg.hinf > 0:
            c1 = c1 / max(lqg.hinf, lp.floor * c1)
        if lp.h2 and gamma_2 is None and np.isfinite(lqg.h2) and lqg.h2 > 0:
            c2 = c2 / lqg.h2
    elif lp.hinf and gamma_inf is None and lp.floor > 0:
        c1 = 1.0 / lp.floor
    starts = []
    if lqg_sc is not None:
        starts.append(("LQG-balanced", Scaling(T=lqg_sc.T, Su=lqg_sc.Su, Sy=lqg_sc.Sy,
                                               c1=c1, c2=c2)))
    starts.append(("diagonally balanced", Scaling(T=base.T, Su=base.Su, Sy=base.Sy, c1=c1, c2=c2)))
    return starts


def _stage_start(lp: LMIProblem, goal: _Goal, gamma_2: float | None) -> list[_Candidate]:
    """Stage 1: solve from every starting coordinate system.

    An optimization is started from every coordinate system (in poor
    coordinates the solver can stop far from the optimum while reporting
    success); a feasibility problem stops at the first clear answer.
    """
    found: list[_Candidate] = []
    statuses = []
    starts = _starts(lp, goal.gamma_inf, gamma_2)
    for label, sc in starts:
        purpose = f"optimize ({label})" if goal.objective != "center" else f"feasibility ({label})"
        data, sol = lp.solve(sc, purpose, gamma=goal.gamma_inf, nu=goal.nu,
                             objective=goal.objective,
                             kind="optimize" if goal.objective != "center" else "feasibility")
        statuses.append(sol.status)
        if _ok(sol):
            found.append(_Candidate(data, sol, sc, *lp.certified(sol, sc),
                                    "optimize" if goal.objective != "center" else "feasibility"))
            if goal.objective == "center":
                break
        elif sol.status in _INFEASIBLE:
            break
    if not found:
        # An infeasibility or failure must survive a retry in coordinates balanced for the
        # problem with the fixed bound(s) relaxed: near the edge of feasibility a badly
        # scaled solve reports "infeasible" where a well-scaled one does not.
        retry = _retry_relaxed(lp, goal, starts)
        if retry is not None:
            found.append(retry)
        elif statuses[-1] in _INFEASIBLE:
            raise InfeasibleSpecificationError(
                f"the LMIs are infeasible at these bounds (solver {lp.solver}, statuses "
                f"{statuses}).", quantity="", best_achievable=None)
        else:
            raise SolverError(
                f"the LMI solver {lp.solver} failed in every coordinate system tried (statuses "
                f"{statuses}).")
    return found


def _retry_relaxed(lp: LMIProblem, goal: _Goal, starts: list[tuple[str, Scaling]]
                   ) -> _Candidate | None:
    """Solve with the fixed bounds freed, then the problem asked in that solution's coordinates."""
    relaxed_objective = "gamma" if lp.hinf else "nu"
    for label, sc in starts:
        _d, sol = lp.solve(sc, f"relaxed ({label})", gamma=None, nu=None,
                           objective=relaxed_objective, kind="relaxed")
        if not _ok(sol):
            continue
        sc_bal = rebalanced(sc, sol, sc.c1, sc.c2)
        data, sol2 = lp.solve(sc_bal, "retry (balanced for the relaxed solution)",
                              gamma=goal.gamma_inf, nu=goal.nu, objective=goal.objective,
                              kind="optimize" if goal.objective != "center" else "feasibility")
        if _ok(sol2):
            return _Candidate(data, sol2, sc_bal, *lp.certified(sol2, sc_bal), "optimize (retry)")
        return None
    return None


def _stage_refine(lp: LMIProblem, goal: _Goal, gamma_2: float | None,
                  found: list[_Candidate], tolerance: float) -> list[_Candidate]:
    """Stage 2: re-solve in coordinates where the best solution's Lyapunov blocks are balanced.

    The channels are normalized by the bounds found; repeated while the
    optimum improves noticeably (at most six rounds).
    """
    if goal.objective == "center":
        return found
    for round_ in range(6):
        best = min(found, key=goal.ranked)
        g_ref = goal.gamma_inf or best.cert_hinf
        v_ref = gamma_2 or best.cert_h2
        c1 = 1.0 / g_ref if lp.hinf and g_ref else best.sc.c1
        c2 = 1.0 / v_ref if lp.h2 and v_ref else best.sc.c2
        sc = rebalanced(best.sc, best.sol, c1, c2)
        data, sol = lp.solve(sc, f"optimize (Lyapunov-balanced {round_ + 1})",
                             gamma=goal.gamma_inf, nu=goal.nu, objective=goal.objective,
                             kind="refine")
        if not _ok(sol):
            break
        cand = _Candidate(data, sol, sc, *lp.certified(sol, sc), "optimize (balanced)")
        found.append(cand)
        if goal.value(cand) > goal.value(best) * (1.0 - 0.5 * tolerance):
            break
    return found


def _stage_tighten(lp: LMIProblem, goal: _Goal, gamma_2: float | None,
                   found: list[_Candidate], tolerance: float,
                   upper: float | None = None) -> list[_Candidate]:
    """Stage 2b: bisect the optimized bound with feasibility solves, when the optimum is unsure.

    On badly conditioned problems an interior-point minimization can stop well
    above the optimum while reporting success, and the refining solves break
    down. Feasibility problems at a fixed bound, solved in coordinates balanced
    for the best solution so far, often still succeed there. Each feasible
    solution lowers the bound; a reported infeasibility only raises the lower
    end of the search (it is never taken as proof). The first probe is
    ``tolerance`` below the incumbent; after a success the next is four times
    as far below; then the bracket is bisected until it is within half the
    ``tolerance``. At an optimal incumbent (the routine case) that is two
    probes, both failing. ``upper``, when given, is a bound known to be
    feasible below the best certified one (a verified controller's norm).
    """
    if goal.objective not in ("gamma", "nu"):
        return found
    best = min(found, key=goal.ranked)
    upper = goal.value(best) if upper is None else min(upper, goal.value(best))
    if not np.isfinite(upper) or upper <= 0:
        return found
    lower = lp.floor if goal.objective == "gamma" else 0.0
    lower = max(lower, 0.5 * upper)
    start, failed = upper, False
    for step in range(13):
        if upper - lower <= 0.5 * tolerance * upper * (1 + 1e-9):
            break
        if step < 2 and not failed:   # just below the incumbent, then four times as far
            trial = max(lower, start * (1 - (tolerance if step == 0 else 4 * tolerance)))
        else:
            trial = 0.5 * (lower + upper)
        g_fix, nu_fix = goal.gamma_inf, goal.nu
        if goal.objective == "gamma":
            g_fix = trial
        else:
            nu_fix = trial**2
        g_ref = g_fix if lp.hinf else None
        v_ref = float(np.sqrt(nu_fix)) if (lp.h2 and nu_fix is not None) else None
        c1 = 1.0 / g_ref if g_ref else best.sc.c1
        c2 = 1.0 / v_ref if v_ref else best.sc.c2
        sc = rebalanced(best.sc, best.sol, c1, c2)
        data, sol = lp.solve(sc, f"tighten ({trial:.6g})", gamma=g_fix, nu=nu_fix,
                             objective="center", kind="probe")
        if _ok(sol):
            cand = _Candidate(data, sol, sc, g_ref, v_ref, "tighten")
            found.append(cand)
            best, upper = cand, trial
        else:
            lower, failed = trial, True
    return found


def _stage_center(lp: LMIProblem, goal: _Goal, best: _Candidate, tolerance: float
                  ) -> list[_Candidate]:
    """Stage 3: back off the optimized bound and maximize the distance from singularity.

    Solved in the coordinates balanced for the best solution, else in that
    solution's own coordinates, so that the controller is recovered accurately.
    """
    g_fix, nu_fix = goal.gamma_inf, goal.nu
    if goal.objective == "gamma":
        assert best.cert_hinf is not None
        g_fix = best.cert_hinf * (1.0 + tolerance)
    elif goal.objective == "nu":
        assert best.cert_h2 is not None
        nu_fix = (best.cert_h2 * (1.0 + tolerance)) ** 2
    g_ref = g_fix if lp.hinf else None
    v_ref = float(np.sqrt(nu_fix)) if (lp.h2 and nu_fix is not None) else None
    c1 = 1.0 / g_ref if g_ref else best.sc.c1
    c2 = 1.0 / v_ref if v_ref else best.sc.c2
    X, Y = best.sol.X, best.sol.Y
    sigma = np.sqrt(np.clip(np.linalg.eigvals(X @ Y).real, 0.0, None))
    tries = (("center", rebalanced(best.sc, best.sol, c1, c2),
              2.0 * max(float(np.mean(sigma)), 1.0)),
             ("center (unbalanced)", best.sc,
              2.0 * max(float(np.trace(X) + np.trace(Y)) / (2 * X.shape[0]), 1.0)))
    for label, sc, bound in tries:
        data, sol = lp.solve(sc, label, gamma=g_fix, nu=nu_fix, objective="center", bound=bound,
                             kind="center")
        if _ok(sol):
            return [_Candidate(data, sol, sc, g_ref, v_ref, label)]
    return []


def _candidates(lp: LMIProblem, goal: _Goal, found: list[_Candidate], tolerance: float,
                refused: list[BudgetSpentError]) -> Iterator[_Candidate]:
    """The solutions to recover a controller from, in the order they are tried.

    An optimum is backed off and centered first (stage 3), then the solutions
    found, best first. A feasibility problem's own solution is already centered
    (its objective is the distance from singularity), so it is tried first and
    re-centered in balanced coordinates only if its controller fails the check:
    one solve instead of two for every design at fixed bounds. A centering solve
    the budget refuses is appended to ``refused``.
    """
    def centered(best: _Candidate) -> list[_Candidate]:
        try:
            return _stage_center(lp, goal, best, tolerance)
        except BudgetSpentError as exc:
            refused.append(exc)
            return []   # no solve left: the solutions found are tried as they are

    if goal.objective == "center":
        yield from found
        yield from centered(found[0])
        return
    yield from centered(min(found, key=goal.ranked))
    yield from sorted(found, key=goal.ranked)


#: A verified norm this far (relative) below its certificate shows that the minimization
#: stopped above the LMI optimum (:func:`_below_its_certificate`).
BELOW_CERTIFICATE = 0.02


def _below_its_certificate(lp: LMIProblem, design: GeneralizedPlant, goal: _Goal,
                           gamma_2: float | None, found: list[_Candidate], tolerance: float,
                           res: SynthesisResult,
                           recovered: Callable[[list[_Candidate]], SynthesisResult | None]
                           ) -> SynthesisResult:
    """When the verified norm is well below the certified bound, bisect down from it.

    For one channel alone (an H-infinity or an H2 problem), the controller
    recovered is of the design plant's order, so the LMIs are feasible at every
    bound above its norm on that plant (bounded-real lemma and its H2 analogue,
    Scherer et al. 1997): a norm more than :data:`BELOW_CERTIFICATE` below the
    certificate shows that the minimization stopped above the LMI optimum
    although it reported success. The optimized bound is then bisected with
    feasibility solves (stage 2b) from that norm down, and the better verified
    controller is returned. (Not for the mixed problem: its common Lyapunov
    matrix makes the certificate conservative, so a norm below it shows nothing.)
    """
    if lp.hinf and lp.h2:
        return res
    value, cert = ((res.hinf_norm, res.certified_hinf) if goal.objective == "gamma"
                   else (res.h2_norm, res.certified_h2))
    if cert is None or not np.isfinite(value) or value >= cert * (1.0 - BELOW_CERTIFICATE):
        return res
    # On a regularized design plant the norm may be above the user's plant's (extra channels)
    cl = closed_loop(design, res.controller)
    if not is_stable(cl):
        return res
    on_design = peak_frequency(cl)[0] if goal.objective == "gamma" else h2_norm(cl)
    if not np.isfinite(on_design) or on_design >= cert * (1.0 - BELOW_CERTIFICATE):
        return res
    before = len(found)
    try:
        found = _stage_tighten(lp, goal, gamma_2, found, tolerance, upper=on_design)
    except BudgetSpentError:
        return res
    if len(found) == before:
        return res
    try:
        lower = recovered(found[before:])
    except BudgetSpentError:
        return res
    if lower is None:
        return res
    lower_value = lower.hinf_norm if goal.objective == "gamma" else lower.h2_norm
    return lower if lower_value < value else res


def lmi_design(design: GeneralizedPlant, verify: GeneralizedPlant, *, method: str,
               gamma_inf: float | None, gamma_2: float | None, solver: str, tolerance: float,
               t_start: float, notes: tuple[str, ...] = (),
               tighten: bool | None = None, ledger: Ledger | None = None) -> SynthesisResult:
    """Solve the LMIs of ``design`` and return a controller verified on ``verify``.

    ``design`` and ``verify`` share the ports ``y -> u``; the bounds certified
    on ``design`` must bound the norms of ``verify`` (a reduction keeps them
    equal; a regularization only adds inputs and outputs, so it bounds them).
    ``tighten`` bisects the optimized bound with feasibility solves (stage 2b);
    None does so when a solve so far broke down, or when the controller's
    verified norm shows the minimization stopped above the optimum.

    What is optimized follows from the bounds: the H-infinity level when
    ``design`` has an H-infinity channel and ``gamma_inf`` is None, else the H2
    level when it has an H2 channel and ``gamma_2`` is None, else nothing (a
    feasibility problem, solved centered).

    Parameters
    ----------
    design : GeneralizedPlant
        The plant the LMIs are solved for (minimal part or regularization).
    verify : GeneralizedPlant
        The plant the controller is checked on (the user's).
    method : {"hinf", "h2", "mixed"}
        Recorded in the result.
    gamma_inf, gamma_2 : float or None
        Fixed bounds on the H-infinity and H2 norms (units of ``z`` per unit of
        ``w``); None to optimize that channel.
    solver : str
        CVXPY conic solver.
    tolerance : float
        Relative back-off of the optimized bound before the centering solve, and
        the relative accuracy of the refinements (e.g. 0.002).
    t_start : float
        ``time.perf_counter()`` at the start of the synthesis, s.
    notes : tuple of str, optional
        Notes carried into the result (default none).
    tighten : bool or None, optional
        Run stage 2b always (True), never (False) or when unsure (None, default):
        a solve broke down, the best solution is inaccurate, or the controller
        recovered verifies more than :data:`BELOW_CERTIFICATE` below its
        certified bound (the bisection then starts from its norm, and the better
        controller is returned).
    ledger : Ledger or None, optional
        The synthesis's account, charged one solve before each (default None:
        no budget).

    Returns
    -------
    SynthesisResult
        The first recovered controller that passes :func:`verified_result`.

    Raises
    ------
    InfeasibleSpecificationError
        If a solve reports the bounds infeasible (``best_achievable`` None).
    SolverError
        If the solver fails in every starting coordinate system.
    BudgetSpentError
        If ``ledger``'s budget is spent before a controller passed (solutions
        found before are still tried).
    VerificationError
        If no recovered controller passes the independent check.
    AssumptionError
        If no ``D_k`` cancels the H2 channel's feedthrough.

    References
    ----------
    Scherer, Gahinet & Chilali (1997), "Multiobjective output-feedback control via
    LMI optimization", IEEE TAC 42(7):896-911, Section IV.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> import time
    >>> res = lmi_design(gp, gp, method="hinf", gamma_inf=None, gamma_2=None, solver="CLARABEL",
    ...                  tolerance=0.002, t_start=time.perf_counter())
    >>> round(res.certified_hinf, 4), res.hinf_norm <= res.certified_hinf   # 0.2 % above 0.7321
    (0.7335, True)
    >>> res.notes
    ("controller recovered from the 'center' LMI solution",)
    """
    lp = LMIProblem(design, solver, ledger)
    if lp.hinf and gamma_inf is None:
        objective = "gamma"
    elif lp.h2 and gamma_2 is None:
        objective = "nu"
    else:
        objective = "center"
    goal = _Goal(gamma_inf=gamma_inf, nu=None if gamma_2 is None else gamma_2**2,
                 objective=objective)
    found = _stage_start(lp, goal, gamma_2)
    refused: list[BudgetSpentError] = []
    try:
        found = _stage_refine(lp, goal, gamma_2, found, tolerance)
        # A solve that broke down, or a best solution that is inaccurate, leaves the optimum
        # unsure.
        unsure = (any(st.status not in ("optimal", "optimal_inaccurate") for st in lp.stages)
                  or min(found, key=goal.ranked).sol.status != "optimal")
        tightened = bool(tighten or (tighten is None and unsure))
        if tightened:
            found = _stage_tighten(lp, goal, gamma_2, found, tolerance)
    except BudgetSpentError as exc:
        refused.append(exc)   # the solutions found so far are still tried
        tightened = True
    failures: list[str] = []

    def recovered(found: list[_Candidate]) -> SynthesisResult | None:
        for cand in _candidates(lp, goal, found, tolerance, refused):
            try:
                Ak, Bk, Ck, Dk = recover_controller(cand.data, cand.sol)
                K = unscale_controller(Ak, Bk, Ck, Dk, cand.sc, lp.blk.Dyu)
                K = control.ss(K.A, K.B, K.C, K.D, inputs=verify.measurement_names(),
                               outputs=verify.control_names(), name="K")
                return verified_result(verify, K, method=method, gamma_inf=gamma_inf,
                                       gamma_2=gamma_2, cert_hinf=cand.cert_hinf,
                                       cert_h2=cand.cert_h2, floor=lp.floor, solver=solver,
                                       status=cand.sol.status, stages=lp.stages,
                                       t_start=t_start,
                                       notes=notes + (f"controller recovered from the "
                                                      f"{cand.purpose!r} LMI solution",))
            except (VerificationError, SolverError, np.linalg.LinAlgError) as exc:
                failures.append(f"{cand.purpose}: {exc}")
        return None

    res = recovered(found)
    if (res is not None and not tightened and tighten is None
            and goal.objective in ("gamma", "nu")):
        res = _below_its_certificate(lp, design, goal, gamma_2, found, tolerance, res,
                                     recovered)
    if res is not None:
        return res
    if refused:
        raise BudgetSpentError(
            f"{refused[0]}: no controller recovered from the LMI solutions found before passed "
            "the independent check (" + " | ".join(failures) + ").")
    raise VerificationError(
        "no controller recovered from the LMI solutions passed the independent check ("
        + " | ".join(failures) + ").")


def verified_result(gp: GeneralizedPlant, K: control.StateSpace, *, method: str,
                    gamma_inf: float | None, gamma_2: float | None, cert_hinf: float | None,
                    cert_h2: float | None, floor: float, solver: str, status: str,
                    stages: list[StageInfo], t_start: float,
                    notes: tuple[str, ...] = (),
                    origin: str = "the LMI solution") -> SynthesisResult:
    """Check ``K`` on ``gp`` independently of the optimizer; raise VerificationError if it fails.

    Stability from the closed-loop eigenvalues, the H-infinity norm by grid,
    golden-section polish and Hamiltonian iteration, the H2 norm by Gramian;
    each compared with the certified bounds and with the bounds asked for
    (to a relative 1e-6).

    Parameters
    ----------
    gp : GeneralizedPlant
        The plant as given.
    K : control.StateSpace
        The controller from ``y`` to ``u``.
    method : {"hinf", "h2", "mixed"}
        Recorded in the result.
    gamma_inf, gamma_2 : float or None
        Bounds asked for (units of ``z`` per unit of ``w``); None where not imposed.
    cert_hinf, cert_h2 : float or None
        Bounds certified by the solver; None where nothing is certified.
    floor : float
        The H-infinity floor from the feedthrough, recorded in the result.
    solver : str
        Solver name recorded in :class:`~sea_impedance.synthesis.SolverInfo`.
    status : str
        Status of the solve that produced ``K``.
    stages : list of StageInfo
        The solves made.
    t_start : float
        ``time.perf_counter()`` at the start of the synthesis, s.
    notes : tuple of str, optional
        Notes carried into the result (default none).
    origin : str, optional
        Where ``K`` came from, for the error message (default
        ``"the LMI solution"``).

    Returns
    -------
    SynthesisResult
        ``K`` with its closed loop, verified norms (H-infinity of ``z_inf`` and H2
        of ``z_2``, or of all of ``z`` when the plant has one channel), stability and
        peak frequency (rad/s).

    Raises
    ------
    VerificationError
        If the closed loop is unstable, or a verified norm exceeds a certified
        bound or a bound asked for.
    DimensionError
        If ``K`` does not fit the plant (:func:`~sea_impedance.synthesis.closed_loop`).
    AssumptionError
        If the loop is ill posed.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import GeneralizedPlant
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])   # [d, n, u] -> [x, u, y]
    >>> gp = GeneralizedPlant.from_statespace(P, n_meas=1, n_ctrl=1)
    >>> K = control.ss([], [], [], [[-0.5]])
    >>> res = verified_result(gp, K, method="hinf", gamma_inf=None, gamma_2=None, cert_hinf=None,
    ...                       cert_h2=None, floor=0.0, solver="none", status="optimal",
    ...                       stages=[], t_start=0.0)
    >>> res.stable, round(res.hinf_norm, 4), res.h2_norm     # feedthrough: infinite H2 norm
    (True, 0.7676, inf)
    >>> verified_result(gp, K, method="hinf", gamma_inf=0.5, gamma_2=None, cert_hinf=None,
    ...                 cert_h2=None, floor=0.0, solver="none", status="optimal",
    ...                 stages=[], t_start=0.0)
    Traceback (most recent call last):
        ...
    sea_impedance.errors.VerificationError: the controller recovered from the LMI solution failed ...
    """
    cl = closed_loop(gp, K)
    stable = is_stable(cl)
    n1 = gp.n_zinf
    z_inf = cl[:n1, :] if n1 else cl
    z_2 = cl[n1:, :] if gp.n_z2 else cl
    hinf_val, w_peak = peak_frequency(z_inf) if stable else (np.inf, float("nan"))
    h2_val = h2_norm(z_2) if stable else np.inf
    problems = []
    if not stable:
        worst = np.max(np.linalg.eigvals(np.asarray(cl.A)).real)
        problems.append(f"the closed loop is unstable (spectral abscissa {worst:.3g})")
    rel = 1e-6
    if gp.n_zinf and cert_hinf is not None and hinf_val > cert_hinf * (1 + rel):
        problems.append(f"H-infinity norm {hinf_val:.6g} exceeds the bound {cert_hinf:.6g}")
    if gp.n_z2 and cert_h2 is not None and h2_val > cert_h2 * (1 + rel):
        problems.append(f"H2 norm {h2_val:.6g} exceeds the bound {cert_h2:.6g}")
    if gamma_inf is not None and hinf_val > gamma_inf * (1 + rel):
        problems.append(f"H-infinity norm {hinf_val:.6g} exceeds gamma_inf={gamma_inf:.6g}")
    if gamma_2 is not None and h2_val > gamma_2 * (1 + rel):
        problems.append(f"H2 norm {h2_val:.6g} exceeds gamma_2={gamma_2:.6g}")
    if problems:
        raise VerificationError(
            f"the controller recovered from {origin} failed the independent check: "
            + "; ".join(problems) + f" (solver {solver}).")
    info = SolverInfo(name=solver, status=status,
                      iterations=sum(max(s.iterations, 0) for s in stages),
                      time=time.perf_counter() - t_start, stages=tuple(stages))
    return SynthesisResult(controller=K, closed_loop=cl, method=method, gamma_inf=gamma_inf,
                           gamma_2=gamma_2, certified_hinf=cert_hinf, certified_h2=cert_h2,
                           hinf_norm=float(hinf_val), h2_norm=float(h2_val), stable=stable,
                           hinf_floor=float(floor), solver_info=info, peak_frequency=w_peak,
                           notes=notes)
