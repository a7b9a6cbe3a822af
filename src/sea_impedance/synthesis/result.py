"""Synthesis results: the controller with its own evidence."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from ..lti import poles

__all__ = ["SynthesisResult", "SolverInfo", "StageInfo"]


@dataclass(frozen=True)
class StageInfo:
    """One LMI solve: its purpose, status, iterations and time (s)."""

    purpose: str
    status: str
    iterations: int
    setup_time: float
    solve_time: float


@dataclass(frozen=True)
class SolverInfo:
    """What the LMI solver did.

    Attributes
    ----------
    name : str
        Solver used (e.g. ``"CLARABEL"``).
    status : str
        Status of the solve that produced the controller.
    iterations : int
        Interior-point iterations, summed over all stages.
    time : float
        Wall time of the whole synthesis, s (formulation, solves, verification).
    stages : tuple of StageInfo
        Each LMI solve in order.
    """

    name: str
    status: str
    iterations: int
    time: float
    stages: tuple[StageInfo, ...] = ()


@dataclass(frozen=True)
class SynthesisResult:
    """A verified controller and the evidence for it.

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
    metrics: Any = None
    """The design's quality in physical units (:class:`sea_impedance.analysis.metrics.DesignMetrics`),
    set by :func:`sea_impedance.design_impedance_controller`; None for a generic synthesis."""
    h2_minimized: bool = True
    """False when the H2 norm is finite but was not minimized (the mixed LMIs failed at the
    H-infinity bound and the controller is the H-infinity one with a roll-off)."""

    @property
    def controller_poles(self) -> np.ndarray:
        """The controller's poles, rad/s."""
        return poles(self.controller)

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """The poles of the closed loop on the generalized plant."""
        return poles(self.closed_loop)

    def summary(self) -> str:
        """A short human-readable account of the result."""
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
        if self.metrics is not None:
            lines.append(self.metrics.summary())
        return "\n".join(lines)
