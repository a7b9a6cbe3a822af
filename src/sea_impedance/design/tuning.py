"""Tuning the baselines for a specification: the same objective and constraints as ours.

:func:`tune_baseline` chooses the free gains of a baseline of
:mod:`~sea_impedance.design.baselines` to minimize the worst tracking error at
the hand tone over the design models of an
:class:`~sea_impedance.model.spec.ImpedanceSpec` (the nominal actuator, the
vertices of its uncertainty box and a few random interior models) subject to
what :func:`~sea_impedance.design_for_spec` must meet on the same models:

* the loop stable, continuous and sampled at the specification's rate, and
  the controller within :func:`~sea_impedance.lti.discretize.discretize`'s rate rule;
* peak sensitivity ``|1 / (1 + L)|`` of the sampled-data loop at the
  specification's rate (the continuous loop without one) at most
  ``max_sensitivity``;
* band passivity with ``passivity_margin_deg``, in the continuous loop and
  the sampled-data one;
* the nominal velocity cap and every model's velocity limit;
* the controller gain above ``gain_band_hz``; the nominal band error when
  bounded.

The figures are the specification design's: one
:class:`~sea_impedance.loop.ModelGrid` (the same frequencies, models, desired
torque and exact sampled-data loop) serves both. The search is Nelder-Mead in
the logarithms of the gains with an exact penalty (``100 x`` the worst
relative violation) from
the practitioner's gains, a few scaled copies of them and the best two of a
Sobol screen of the whole search box; when no start reaches the feasible
region, differential evolution searches the whole box too, and a feasible
result is preferred to a more accurate infeasible one.
``benchmarks/bench_tuning_fairness.py`` checks the local search against the
global one on every comparison case. The result is then
judged like every controller, by :func:`~sea_impedance.robust_analysis` on
models the search did not use; the tuning says whether its own constraints
held.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import differential_evolution, minimize
from scipy.stats import qmc

from ..errors import InvalidParameterError
from ..loop import ModelGrid
from ..lti.discretize import minimum_rate_hz
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from . import baselines as bl

__all__ = ["TunedBaseline", "tune_baseline", "BASELINE_KINDS"]

#: The baselines that can be tuned, with the names of their free numbers.
BASELINE_KINDS = {"cascade": ("kp", "ki", "feedforward_cutoff_hz"),
                  "passivity-rule": ("torque_bandwidth_hz", "safety_factor"),
                  "dob": ("q_bandwidth_hz", "kp", "ki")}


@dataclass(frozen=True)
class TunedBaseline:
    """A baseline controller with the gains chosen for a specification.

    Attributes
    ----------
    kind : str
        One of :data:`BASELINE_KINDS`.
    gains : dict of str to float
        The free numbers chosen, by the names of :data:`BASELINE_KINDS`: gains in
        (rad/s)/(N·m) and (rad/s^2)/(N·m), frequencies in Hz, the safety factor
        dimensionless.
    controller : control.StateSpace
        ``[tau_L, e] -> omega_d``.
    worst_error_Nm : float
        Worst error at the hand tone (the motion's RMS error when the
        specification is broadband) over the design models, N·m (grid figures).
    feasible : bool
        Every constraint of the search held at the chosen gains.
    violation : float
        The worst relative constraint violation, dimensionless (0 when feasible).
    evaluations : int
        Gains tried.

    Examples
    --------
    :func:`tune_baseline` makes one:

    >>> import dataclasses
    >>> [f.name for f in dataclasses.fields(TunedBaseline)]
    ['kind', 'gains', 'controller', 'worst_error_Nm', 'feasible', 'violation', 'evaluations']
    """

    kind: str
    gains: dict[str, float]
    controller: control.StateSpace
    worst_error_Nm: float
    feasible: bool
    violation: float
    evaluations: int


class _Judge:
    """The figures of a controller on the specification design's grid and models
    (:meth:`~sea_impedance.loop.ModelGrid.for_design`): one problem for both."""

    def __init__(self, params: SEAParameters, target: ImpedanceTarget, spec: ImpedanceSpec,
                 weights: Weights):
        self.params, self.target, self.spec, self.weights = params, target, spec, weights
        self.grid = ModelGrid.for_design(params, target, weights, spec)
        self.velocity_cap = spec.velocity_cap(params)

    def figures(self, K: control.StateSpace) -> tuple[float, float]:
        """(worst error over the models, worst relative constraint violation)."""
        spec, grid = self.spec, self.grid
        real, radius = grid.controller_poles(K)
        if np.max(real) >= 0.0 or np.max(radius) >= 1.0:
            return math.inf, math.inf
        fig = grid.controller_figures(K, spec.passivity_margin_deg)
        V = fig.objective_velocity_rad_s
        viol = max(float(np.max(fig.peak_sensitivity)) / spec.max_sensitivity - 1.0,
                   -float(np.min(fig.margin_deg)),
                   float(V[0]) / self.velocity_cap - 1.0,
                   float(np.max(V / grid.velocity_limits)) - 1.0,
                   fig.gain / spec.max_controller_gain - 1.0)
        if spec.max_band_error_Nm is not None:
            viol = max(viol, fig.band_error_Nm / spec.max_band_error_Nm - 1.0)
        if spec.rate_hz:
            # the rate rule of discretize: the controller must run at the loop rate
            viol = max(viol, minimum_rate_hz(K) / spec.rate_hz - 1.0)
        return float(np.max(fig.objective_error_Nm)), max(viol, 0.0)


def _builder(kind: str, params: SEAParameters, target: ImpedanceTarget
             ) -> tuple[Callable[[np.ndarray], control.StateSpace], np.ndarray,
                        list[tuple[float, float]]]:
    """Gains -> controller for a kind, the practitioner's gains (log) to start from, and
    the search box (two decades either side of the start; frequencies 0.1-200 Hz)."""
    f_t = 0.5 * params.K_pv / (2 * math.pi * params.J_A)          # half the velocity loop's
    kp0 = 2 * math.pi * f_t / params.K_s
    hz = (math.log(0.1), math.log(200.0))

    def around(v: float, decades: float = 2.0) -> tuple[float, float]:
        return math.log(v) - decades * math.log(10), math.log(v) + decades * math.log(10)
    if kind == "cascade":
        return (lambda x: bl.cascade_pi(params, target, kp=math.exp(x[0]), ki=math.exp(x[1]),
                                        feedforward=True,
                                        feedforward_cutoff_hz=math.exp(x[2])),
                np.log([kp0, 10 * kp0, bl.DEFAULT_FEEDFORWARD_CUTOFF_HZ]),
                [around(kp0), around(10 * kp0, 3.0), hz])
    if kind == "passivity-rule":
        return (lambda x: bl.cascade_passivity_rule(
            params, target, torque_bandwidth_hz=math.exp(x[0]),
            safety_factor=1.0 / (1.0 + math.exp(-x[1]))), np.array([math.log(f_t), 0.0]),
            [hz, (-6.0, 6.0)])
    if kind == "dob":
        return (lambda x: bl.dob_torque(params, target, q_bandwidth_hz=math.exp(x[0]),
                                        kp=math.exp(x[1]), ki=math.exp(x[2])),
                np.log([10.0, kp0, kp0]), [hz, around(kp0), around(kp0, 3.0)])
    raise InvalidParameterError(f"unknown baseline kind {kind!r}; choose one of "
                                f"{sorted(BASELINE_KINDS)}.")


def _gains(kind: str, x: np.ndarray) -> dict[str, float]:
    names = BASELINE_KINDS[kind]
    if kind == "passivity-rule":
        return {names[0]: math.exp(x[0]), names[1]: 1.0 / (1.0 + math.exp(-x[1]))}
    return dict(zip(names, np.exp(x).tolist(), strict=True))


def tune_baseline(kind: str, params: SEAParameters, target: ImpedanceTarget,
                  spec: ImpedanceSpec | None = None, *, weights: Weights | None = None,
                  scales: Sequence[float] = (1.0, 0.3, 3.0), screen: int = 32,
                  max_evaluations: int = 150, method: str = "nelder-mead",
                  seed: int = 0) -> TunedBaseline:
    """The gains of a baseline that minimize the worst 2 Hz error under the specification.

    Parameters
    ----------
    kind : {"cascade", "passivity-rule", "dob"}
        The PI cascade with kinematic feedforward (kp, ki, feedforward
        cut-off), the PI cascade with the passivity rule's gains (torque
        bandwidth, fraction of the ki limit) or the DOB (Q bandwidth, kp, ki).
    params : SEAParameters
        The nominal actuator.
    target : ImpedanceTarget
        The desired impedance.
    spec : ImpedanceSpec, optional
        Default ``ImpedanceSpec.for_actuator(params)``.
    weights : Weights, optional
        Its ``W_phi`` shapes the desired torque; default :meth:`Weights.for_actuator`.
    scales : sequence of float
        Starts: the practitioner's gains times each scale.
    screen : int
        Also start from the best two of this many gains spread over the whole
        search box (a scrambled Sobol sequence): the practitioner's gains can
        sit in the wrong basin (the passivity rule's best ``ki`` is near zero,
        far from its half-of-the-limit start).
    max_evaluations : int
        Nelder-Mead evaluations per start (``"nelder-mead"``); generations
        (``"global"``).
    method : {"nelder-mead", "global"}
        Local search from the starts (default, about ten seconds; the global
        search is added when no start ends feasible), or only differential
        evolution over the whole search box followed by a Nelder-Mead polish:
        the check that the local search missed no better gains.
    seed : int
        Seed of the global search and of the Sobol screen.

    Returns
    -------
    TunedBaseline
        The best gains found; ``feasible`` says whether every constraint held.

    Raises
    ------
    InvalidParameterError
        An unknown ``kind`` or ``method``, a ``spec`` that is not an
        :class:`~sea_impedance.ImpedanceSpec`, or ``params`` or ``target`` of the
        wrong type (a :class:`~sea_impedance.errors.WeightError` from the default
        weights).

    References
    ----------
    Vallery et al. (2008) and Kong, Bae and Tomizuka (2009) for the structures
    (see :mod:`~sea_impedance.design.baselines`); J. A. Nelder and R. Mead, "A
    simplex method for function minimization", Computer Journal 7(4), 1965;
    R. Storn and K. Price, "Differential evolution", J. Global Optimization 11,
    1997.

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> t = tune_baseline("passivity-rule", p, si.ImpedanceTarget.stiffness(0.6, p),
    ...                   scales=(1.0,), max_evaluations=20)
    >>> t.kind, sorted(t.gains), t.feasible
    ('passivity-rule', ['safety_factor', 'torque_bandwidth_hz'], True)
    """
    if kind not in BASELINE_KINDS:
        raise InvalidParameterError(f"unknown baseline kind {kind!r}; choose one of "
                                    f"{sorted(BASELINE_KINDS)}.")
    if method not in ("nelder-mead", "global"):
        raise InvalidParameterError(
            f"unknown tuning method {method!r}; choose 'nelder-mead' or 'global'.")
    spec = spec if spec is not None else ImpedanceSpec.for_actuator(params)
    if not isinstance(spec, ImpedanceSpec):
        raise InvalidParameterError(f"spec must be an ImpedanceSpec, got {type(spec).__name__}.")
    weights = weights if weights is not None else Weights.for_actuator(params, target)
    build, x0, box = _builder(kind, params, target)
    judge = _Judge(params, target, spec, weights)
    count = 0

    def evaluate(x: np.ndarray) -> tuple[float, float]:
        nonlocal count
        count += 1
        try:
            return judge.figures(build(x))
        except (InvalidParameterError, np.linalg.LinAlgError):
            return math.inf, math.inf

    def merit(x: np.ndarray) -> float:
        worst, viol = evaluate(x)
        if not math.isfinite(worst):
            return 1e6
        return math.log(worst) + 100.0 * viol

    def global_search() -> np.ndarray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            de = differential_evolution(merit, box, maxiter=max_evaluations, popsize=10,
                                        seed=seed, tol=1e-4, polish=False, init="sobol")
            res = minimize(merit, de.x, method="Nelder-Mead", bounds=box,
                           options={"maxfev": 150, "xatol": 1e-3, "fatol": 1e-4})
        return np.asarray(res.x)

    lo, hi = np.array([b[0] for b in box]), np.array([b[1] for b in box])
    candidates: list[np.ndarray] = []
    if method == "global":
        candidates.append(global_search())
    else:
        starts = [np.clip(x0 + (math.log(scale) if kind != "passivity-rule" else
                                np.array([math.log(scale), 0.0])), lo, hi) for scale in scales]
        if screen > 0:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a count that is not a power of 2 is fine here
                spread = qmc.scale(qmc.Sobol(len(box), seed=seed).random(screen), lo, hi)
            starts += sorted(spread, key=merit)[:2]
        for start in starts:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = minimize(merit, start, method="Nelder-Mead", bounds=box,
                               options={"maxfev": max_evaluations, "xatol": 1e-3,
                                        "fatol": 1e-4})
            candidates.append(np.asarray(res.x))
        if min(evaluate(x)[1] for x in candidates) > 1e-9:
            # no start reached the feasible region: search the whole box before giving up
            candidates.append(global_search())
    scored = [(evaluate(x), x) for x in candidates]
    (worst, viol), x = min(scored, key=lambda c: (c[0][1] > 1e-9, c[0][1] if c[0][1] > 1e-9
                                                   else c[0][0]))
    return TunedBaseline(kind=kind, gains=_gains(kind, x), controller=build(x),
                         worst_error_Nm=worst, feasible=viol <= 1e-9, violation=viol,
                         evaluations=count)
