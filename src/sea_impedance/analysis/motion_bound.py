"""How far a controller's error on the user's motion is from the best its feedback allows.

The loop of a two-degree-of-freedom controller (``omega_d = K_tau tau_L + K_e
e``, feedback ``C = K_e - K_tau``) has, at every line ``k`` of the motion and on
every model ``i`` of the judge's grid (:class:`~sea_impedance.loop.ModelGrid`,
the sampled-data loop that runs: the held SEA with its delay ``G_ik``, the
discrete desired torque ``T_k``, the hand's torque ``G2_ik``)::

    e_ik = S_ik (a_ik - G_ik F_k),    a_ik = T_k - G2_ik,    S_ik = 1 / (1 + G_ik C_k),

with ``F_k = K_tau,k T_k`` the velocity command of the feedforward path per rad
of hand motion, one number per line common to every model (limits.py derives
it for the tone). Keeping the feedback ``C``, the best any feedforward can do
is the second-order cone program::

    min over F  of  max_i sqrt(sum_k (A_k |e_ik|)^2 / 2)

(``A_k`` the lines' amplitudes): a lower bound on the worst model's RMS error
of every controller with this feedback, causal or not. At the lines inside
the specification's passivity band every model must render a passive
impedance with the specification's margin, ``|arg Z_ik| <= 90 deg - margin``
with ``Z_ik = (e_ik - T_k) / (j w_k)``: two linear inequalities in ``F_k`` per
model (a necessary part of band passivity, as limits.py imposes at the tone),
so the bound holds for every controller with this feedback that meets the
specification's passivity. Its ratio to the controller's own figure says how
much of the error is the feedforward's (a ratio near 1: the feedforward is as
good as any; the rest is the feedback's ``|S|`` over the motion).

For *any* feedback the same bound is zero on a motion of lines: a feedback
with an internal model of every line (resonators at the line frequencies)
makes ``S_ik = 0`` there on every model it stabilizes while ``|S|`` and the
gain bound hold elsewhere (limits.py shows it for the tone, and
``benchmarks/bench_quality.py`` that such a feedback breaks band passivity).
So no bound over all feedbacks is given here: the one that limits a real
design is passivity, which is not convex in the controller.

References
----------
Yu and Zou (2017), eq. (2)-(7). B. A. Francis and W. M. Wonham, "The internal
model principle of control theory", Automatica 12(5), 1976.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import cvxpy as cp
import numpy as np

from ..errors import InvalidParameterError, SolverError

if TYPE_CHECKING:
    import control

    from ..loop.response import ModelGrid

__all__ = ["MotionErrorBound", "motion_error_bound"]


@dataclass(frozen=True, eq=False)
class MotionErrorBound:
    """The best feedforward for a controller's feedback, on the motion of a :class:`ModelGrid`.

    Attributes
    ----------
    bound_Nm : float
        ``min_F max_i`` RMS error on the motion, N·m: no controller with this
        feedback has a smaller worst-model RMS error in the sampled loop on
        these models.
    achieved_Nm : float
        The controller's own worst-model RMS error in the same loop, N·m.
    torque_Nm : float
        The RMS desired torque on the motion, N·m.
    errors_Nm : numpy.ndarray
        Per model, the RMS error at the bound's feedforward, N·m.
    models : int
        Models of the grid.
    time_s : float
        Wall time of the program, s.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.loop import ModelGrid
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> spec = si.ImpedanceSpec(motion_band_hz=(0.1, 5.0), amplitude_rad=0.5,
    ...                         uncertainty=si.ParameterUncertainty.uniform(0.1, ("K_s",)))
    >>> grid = ModelGrid.for_design(p, target, si.Weights.for_actuator(p, target), spec)
    >>> b = motion_error_bound(cascade_pi(p, target, kp=200.0, ki=2000.0), grid)
    >>> b.bound_Nm <= b.achieved_Nm, round(b.ratio, 2)
    (True, 1.55)
    """

    bound_Nm: float
    achieved_Nm: float
    torque_Nm: float
    errors_Nm: np.ndarray
    models: int
    time_s: float

    @property
    def ratio(self) -> float:
        """``achieved_Nm / bound_Nm`` (infinite for a zero bound with an error)."""
        if self.bound_Nm > 0:
            return self.achieved_Nm / self.bound_Nm
        return 1.0 if self.achieved_Nm == 0 else math.inf

    def summary(self) -> str:
        """One line: the bound, the controller's figure and their ratio.

        Returns
        -------
        str
            The figures in N·m and in % of the RMS desired torque.
        """
        pct = 100.0 / self.torque_Nm if self.torque_Nm > 0 else math.nan
        return (f"worst-model RMS error on the motion {self.achieved_Nm:.4g} Nm "
                f"({self.achieved_Nm * pct:.3g} %) against {self.bound_Nm:.4g} Nm "
                f"({self.bound_Nm * pct:.3g} %) for the best feedforward with this feedback "
                f"on the {self.models} models: ratio {self.ratio:.3g}")


def motion_error_bound(controller: control.StateSpace, grid: ModelGrid, *,
                       passive: bool = True) -> MotionErrorBound:
    """The best any feedforward does with a controller's feedback on a grid's motion and models.

    See the module docstring for the program.

    Parameters
    ----------
    controller : control.StateSpace
        A continuous controller ``[tau_L, e] -> omega_d``, discretized at the
        grid's rate as the judge runs it
        (:meth:`~sea_impedance.loop.ModelGrid.controller_responses`).
    grid : ModelGrid
        The models, the motion's lines, the loop rate and delay.
    passive : bool, optional
        Keep every model passive with the specification's margin at the lines
        inside its passivity band (default True); False bounds every
        feedforward, passive or not.

    Returns
    -------
    MotionErrorBound
        The bound and the controller's own figure, in N·m.

    Raises
    ------
    InvalidParameterError
        If ``controller`` is not a two-input, one-output state space.
    SolverError
        If the conic solver fails.

    Examples
    --------
    On one model a feedforward cancels the error line by line, so the bound is
    zero to solver precision:

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.loop import ModelGrid
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> grid = ModelGrid([p], target, si.Weights.for_actuator(p, target),
    ...                  si.ImpedanceSpec(motion_band_hz=(0.1, 5.0), amplitude_rad=0.5))
    >>> b = motion_error_bound(cascade_pi(p, target, kp=200.0, ki=2000.0), grid)
    >>> b.bound_Nm < 1e-6 * b.achieved_Nm
    True
    """
    import control as ct

    t0 = time.perf_counter()
    if not isinstance(controller, ct.StateSpace) or controller.ninputs != 2 \
            or controller.noutputs != 1:
        raise InvalidParameterError(
            "controller must be a control.StateSpace [tau_L, e] -> omega_d (two inputs, one "
            f"output), got {type(controller).__name__}.")
    _, sampled = grid.controller_responses(controller)
    il = grid.i_lines
    k_tau, k_e = sampled[0][il], sampled[1][il]
    g = grid.g1_sampled[:, il]
    a = grid.tau_d_sampled[il] - grid.g2[:, il]
    S = 1.0 / (1.0 + g * (k_e - k_tau))
    amp = grid.lines.amplitudes_rad / math.sqrt(2.0)
    achieved = float(np.max(np.sqrt(np.sum(
        (amp * np.abs(S * (a - g * k_tau * grid.tau_d_sampled[il]))) ** 2, axis=1))))
    # e_ik / e_scale = off_ik + lin_ik F_k / f_scale, F_k = f_scale (x_k + j y_k)
    f_scale = max(float(np.max(np.abs(a / g))), 1e-300)
    e_scale = max(float(np.max(np.abs(S * a) * amp)), 1e-300)
    lin = -(S * g) * amp * f_scale / e_scale
    off = S * a * amp / e_scale
    n_lines = il.size
    x, y, t = cp.Variable(n_lines), cp.Variable(n_lines), cp.Variable()
    cons = []
    lo, hi = grid.spec.checked_passivity_band_hz
    f_lines = grid.f[il]
    inside = np.flatnonzero((f_lines >= lo) & (f_lines <= hi)) if passive else np.zeros(0, int)
    margin = math.radians(grid.spec.passivity_margin_deg)
    T = grid.tau_d_sampled[il]
    for i in range(g.shape[0]):
        re = cp.multiply(lin[i].real, x) - cp.multiply(lin[i].imag, y) + off[i].real
        im = cp.multiply(lin[i].imag, x) + cp.multiply(lin[i].real, y) + off[i].imag
        cons.append(cp.norm(cp.hstack([re, im]), 2) <= t)
        if inside.size:
            # |arg((e - T) / j)| <= 90 - m  <=>  Re(c (e - T)) >= 0 for c = exp(+-j m) / j;
            # e = e_scaled e_scale / A_k
            for r in (np.exp(1j * margin), np.exp(-1j * margin)):
                c = r / 1j
                rhs = (c * T[inside]).real * amp[inside] / e_scale
                cons.append(c.real * re[inside] - c.imag * im[inside] >= rhs)
    problem = cp.Problem(cp.Minimize(t), cons)
    try:
        problem.solve(solver="CLARABEL")
    except cp.SolverError as exc:
        raise SolverError(f"Clarabel failed on the feedforward program: {exc}") from exc
    if problem.status not in ("optimal", "optimal_inaccurate") or x.value is None:
        raise SolverError(f"Clarabel returned {problem.status!r} on the feedforward program.")
    F = f_scale * (np.asarray(x.value) + 1j * np.asarray(y.value))
    errors = np.sqrt(np.sum((amp * np.abs(S * (a - g * F))) ** 2, axis=1))
    errors.flags.writeable = False
    # the program's value, evaluated exactly at its F (never above the controller's own F's)
    bound = min(float(np.max(errors)), achieved)
    torque = float(grid.lines.rms(grid.tau_d[il]))
    return MotionErrorBound(bound_Nm=bound, achieved_Nm=achieved, torque_Nm=torque,
                            errors_Nm=errors, models=g.shape[0],
                            time_s=time.perf_counter() - t0)
