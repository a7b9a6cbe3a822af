"""Synthesis results: the controller with its own evidence."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import control
import numpy as np

from ..lti import poles
from .ledger import RouteRecord, describe_trace

__all__ = ["SynthesisResult", "SolverInfo", "StageInfo"]


class _Summarized(Protocol):
    """What the result needs of the metrics a later layer attaches: a summary."""

    def summary(self) -> str: ...


@dataclass(frozen=True)
class StageInfo:
    """One LMI solve (or Riccati gamma-iteration): its purpose, status, iterations and time.

    Attributes
    ----------
    purpose : str
        What the solve was for, e.g. ``"optimize (LQG-balanced)"``, ``"center"``.
    status : str
        Solver status (CVXPY's, e.g. ``"optimal"``, ``"optimal_inaccurate"``,
        ``"infeasible"``; ``"solver_error"`` for a numerical breakdown).
    iterations : int
        Interior-point iterations (Riccati tests for the Riccati route); -1 when
        the solver reported none.
    setup_time : float
        Time to load the data into the (cached) problem, s.
    solve_time : float
        Time of the solve itself, s.
    kind : {"optimize", "refine", "feasibility", "relaxed", "probe", "center", "riccati"}, optional
        What the solve is to the strategy (default ``"optimize"``): a minimization
        of the optimized bound from a starting coordinate system, the same
        re-solved in coordinates balanced for the best solution so far, a
        feasibility problem at the bounds asked, a solve with the bounds freed (to
        balance a retry), a feasibility probe just below the incumbent (tighten), a
        centering solve, or the Riccati gamma-iteration.
        :func:`~sea_impedance.synthesis.strategy.confirmed` reads it.
    value : float or None, optional
        The bound a minimization solve certified for the optimized channel, in the
        plant's units (the H2 bound as a norm); None for other solves and failed
        ones (default).

    Examples
    --------
    >>> stage = StageInfo("center", "optimal", 12, 0.002, 0.03, kind="center")
    >>> stage.status, stage.iterations, stage.kind
    ('optimal', 12, 'center')
    """

    purpose: str
    status: str
    iterations: int
    setup_time: float
    solve_time: float
    kind: str = "optimize"
    value: float | None = None


@dataclass(frozen=True)
class SolverInfo:
    """What the LMI solver did.

    Attributes
    ----------
    name : str
        Solver used (e.g. ``"CLARABEL"``; ``"RICCATI"`` for the Riccati route).
    status : str
        Status of the solve that produced the controller.
    iterations : int
        Interior-point iterations, summed over all stages (unknown counts left out).
    time : float
        Wall time of the whole synthesis, s (formulation, solves, verification).
    stages : tuple of StageInfo
        Each LMI solve in order.

    Examples
    --------
    >>> info = SolverInfo("CLARABEL", "optimal", 40, 0.25,
    ...                   (StageInfo("optimize", "optimal", 15, 0.01, 0.05),
    ...                    StageInfo("center", "optimal", 25, 0.01, 0.08)))
    >>> info.name, len(info.stages)
    ('CLARABEL', 2)
    """

    name: str
    status: str
    iterations: int
    time: float
    stages: tuple[StageInfo, ...] = ()


@dataclass(frozen=True)
class SynthesisResult:
    """A verified controller and the evidence for it.

    Returned by :func:`~sea_impedance.synthesis.hinf_synthesis`,
    :func:`~sea_impedance.synthesis.h2_synthesis` and
    :func:`~sea_impedance.synthesis.mixed_synthesis` only after the independent check. The norms are in
    the units of ``z`` per unit of ``w`` (the H2 norm times s^-1/2).

    Attributes
    ----------
    controller : control.StateSpace
        Maps the measurements ``y`` to the controls ``u`` (for the SEA:
        ``[tau_L, e] -> omega_d``).
    closed_loop : control.StateSpace
        From ``w`` to ``[z_inf; z_2]``.
    method : str
        ``"hinf"``, ``"h2"`` or ``"mixed"``.
    gamma_inf, gamma_2 : float or None
        Bounds asked for (None where minimized or not imposed).
    certified_hinf, certified_h2 : float or None
        Bounds certified by the LMI solution (common Lyapunov matrix).
    hinf_norm : float
        H-infinity norm of the z_inf channel, recomputed by a Hamiltonian
        iteration (for a pure H2 design: of the whole z channel).
    h2_norm : float
        H2 norm of the z_2 channel from the Gramian (for a pure H-infinity
        design: of the whole z channel; inf with feedthrough).
    stable : bool
        All closed-loop poles in the open left half plane.
    hinf_floor : float
        Lowest H-infinity norm any admissible controller can reach because of
        the feedthrough (0 when the feedthrough imposes none).
    solver_info : SolverInfo
        What the solver (or the Riccati route, ``name="RICCATI"``) did.
    peak_frequency : float
        Frequency of the verified H-infinity norm, rad/s (``inf`` when the
        feedthrough gives it, ``nan`` if unknown).
    notes : tuple of str
        How the controller was obtained (route, regularization, recovery),
        one sentence each.
    metrics : object or None
        The design's quality in physical units
        (:class:`sea_impedance.analysis.metrics.DesignMetrics`), set by
        :func:`sea_impedance.design_impedance_controller`; None for a generic
        synthesis. Only its ``summary()`` is used here.
    h2_minimized : bool
        False when the H2 norm is finite but was not minimized (the mixed LMIs
        failed at the H-infinity bound and the controller is the H-infinity one
        with a roll-off); True otherwise.
    strategy : str
        The strategy the synthesis ran (:data:`~sea_impedance.synthesis.strategy.STRATEGIES`),
        "" when not recorded.
    trace : tuple of RouteRecord
        Every route the synthesis ran, in order, with why it ran, its outcome,
        solves, solver statuses and time; the one the controller came from is
        ``kept`` (:class:`~sea_impedance.synthesis.ledger.RouteRecord`). Empty
        when not recorded (a result built by hand or read from a file).

    Examples
    --------
    >>> import control
    >>> from sea_impedance.synthesis import hinf_synthesis
    >>> P = control.ss([[-1.0]], [[1.0, 0.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[0, 0, 0], [0, 0, 1.0], [0, 1.0, 0]])
    >>> res = hinf_synthesis(P, n_meas=1, n_ctrl=1)
    >>> res.method, res.stable, res.solver_info.name
    ('hinf', True, 'RICCATI')
    >>> round(res.hinf_norm, 4), res.hinf_norm <= res.certified_hinf
    (0.7329, True)
    """

    controller: control.StateSpace
    closed_loop: control.StateSpace
    method: str
    gamma_inf: float | None
    gamma_2: float | None
    certified_hinf: float | None
    certified_h2: float | None
    hinf_norm: float
    h2_norm: float
    stable: bool
    hinf_floor: float
    solver_info: SolverInfo
    peak_frequency: float = float("nan")
    notes: tuple[str, ...] = field(default=())
    metrics: _Summarized | None = None
    """The design's quality in physical units (:class:`sea_impedance.analysis.metrics.DesignMetrics`),
    set by :func:`sea_impedance.design_impedance_controller`; None for a generic synthesis."""
    h2_minimized: bool = True
    """False when the H2 norm is finite but was not minimized (the mixed LMIs failed at the
    H-infinity bound and the controller is the H-infinity one with a roll-off)."""
    strategy: str = ""
    """The strategy the synthesis ran; "" when not recorded."""
    trace: tuple[RouteRecord, ...] = ()
    """The routes the synthesis ran (see the class's attributes)."""

    @property
    def controller_poles(self) -> np.ndarray:
        """The controller's poles, rad/s."""
        return poles(self.controller)

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """The poles of the closed loop on the generalized plant, rad/s."""
        return poles(self.closed_loop)

    def summary(self) -> str:
        """A short human-readable account of the result.

        Returns
        -------
        str
            Lines giving the method, solver, status and wall time (ms), the bounds
            asked, certified and verified, the feedthrough floor, the controller's
            order and fastest pole (rad/s), the notes, and the metrics' summary
            when set.
        """
        def fmt(x: float | None) -> str:
            return "-" if x is None else f"{x:.6g}"
        lines = [
            f"{self.method} synthesis, solver {self.solver_info.name} ({self.solver_info.status}), "
            f"{self.solver_info.time * 1e3:.1f} ms",
            f"  asked:     gamma_inf={fmt(self.gamma_inf)}  gamma_2={fmt(self.gamma_2)}",
            f"  certified: hinf<={fmt(self.certified_hinf)}  h2<={fmt(self.certified_h2)}",
            f"  verified:  hinf={self.hinf_norm:.6g}  h2={self.h2_norm:.6g}  stable={self.stable}",
            f"  H-infinity floor from feedthrough: {self.hinf_floor:.6g}",
            f"  controller order {self.controller.nstates}, fastest pole "
            f"{np.max(np.abs(self.controller_poles)) if self.controller_poles.size else 0:.4g} rad/s",
        ]
        if self.solver_info.status != "optimal":
            lines[1:1] = [
                f"  note: status {self.solver_info.status} means the solver stopped short of its "
                "accuracy target,",
                "  so the certified bounds are approximate. The controller was nevertheless "
                "verified independently",
                "  of the solver: the verified norms below are the ones to trust.",
            ]
        lines += [f"  note: {note}" for note in self.notes
                  if not note.startswith("controller recovered from")]
        if self.trace:
            solves = sum(r.solves for r in self.trace)
            lines.append(f"  strategy {self.strategy!r}: {len(self.trace)} route(s), {solves} LMI "
                         "solve(s) (* the route kept)")
            lines += [f"    {line}" for line in describe_trace(self.trace)]
        if self.metrics is not None:
            lines.append(self.metrics.summary())
        return "\n".join(lines)
