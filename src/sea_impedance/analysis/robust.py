"""Robust analysis: a design checked on every model of the actuator's uncertainty.

Each model (the nominal actuator, the vertices of the uncertainty box and
random interior points) is closed with the design's controller, in continuous
time and, when a loop rate is given, in the sampled-data loop at that rate
with the computation delay (the SEA sampled exactly with a zero-order hold,
:mod:`~sea_impedance.loop.sampled`). Reported per model and worst case:
stability (eigenvalues), the band-passivity margin of the rendered impedance,
the tracking error and velocity command on the hand motion, and the peak
sensitivity at the plant input.

Nothing here uses the design engine: the checks are those a user would run on
any controller (an LMI design, a baseline or a file).

References
----------
Yu and Zou (2017), Section 4.1 (hand motion, velocity threshold), Section 4.2
(relaxed passivity below 5 Hz). J. E. Colgate and N. Hogan (1988) (passivity of
a driving-point impedance). K. J. Astrom and R. M. Murray, *Feedback Systems*,
Section 12.2 (sensitivity peak as a robustness margin).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import InvalidParameterError
from ..loop import (
    DesignLike,
    as_controller,
    controller_response,
    passivity_margin_deg,
    physical_loop,
    resolve_design,
    sensitivity,
)
from ..loop.sampled import (
    sampled_response_function,
    sampled_sensitivity_function,
    sampled_spectral_radius,
)
from ..lti import freqresp
from ..lti.discretize import discretize
from ..model.parameters import SEAParameters
from ..model.plant import G1
from ..model.spec import ImpedanceSpec, ParameterUncertainty
from .metrics import design_metrics

__all__ = ["ModelCheck", "RobustReport", "resolve_spec", "robust_analysis", "sensitivity_peak",
           "loop_rate_needed", "LOOP_RATES_HZ", "RATE_ERROR_TOLERANCE",
           "RATE_VELOCITY_TOLERANCE"]

_GRID_POINTS = 400
#: Loop rates, Hz, :func:`loop_rate_needed` tries (those of common motor drives and MCUs).
LOOP_RATES_HZ = (100.0, 200.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0, 5000.0, 8000.0, 10000.0,
                 20000.0)
#: How much more than in continuous time the sampled 2 Hz error may be, as a fraction of the
#: desired torque amplitude, for :func:`loop_rate_needed`.
RATE_ERROR_TOLERANCE = 0.01
#: How much more than in continuous time the sampled peak velocity may be, relative.
RATE_VELOCITY_TOLERANCE = 0.1


@dataclass(frozen=True)
class ModelCheck:
    """One model of the uncertainty set, closed with the design's controller.

    Attributes
    ----------
    params : SEAParameters
        The model.
    kind : str
        ``"nominal"``, ``"vertex"`` or ``"random"``.
    stable : bool
        Continuous loop stable (eigenvalues).
    tracking_error_Nm, peak_velocity_rad_s : float
        Steady-state peaks on the hand motion (continuous loop).
    passivity_margin_deg : float
        Worst ``90 - |phase Z|`` over the passivity band (continuous loop).
    peak_sensitivity : float
        Largest ``|1 / (1 + L)|`` at the plant input (sampled loop when a rate
        is given, else continuous).
    band_error_Nm : float
        Worst error over the spec's tracking band for the hand amplitude
        (continuous loop; NaN where the spec has no band).
    sampled_stable : bool or None
        Sampled-data loop stable; None without a loop rate.
    sampled_passivity_margin_deg, sampled_tracking_error_Nm, sampled_peak_velocity_rad_s : float or None
        The same figures for the sampled-data loop; None without a loop rate.
    motion_error_Nm : float
        Steady-state RMS error on the spec's hand motion (its lines, see
        :meth:`~sea_impedance.ImpedanceSpec.motion_lines`), continuous loop, Nm;
        ``inf`` when the loop is unstable.
    motion_velocity_rad_s : float
        Peak velocity command on that motion (the sum over its lines, a bound
        for any phases), continuous loop, rad/s; ``inf`` when unstable.
    sampled_motion_error_Nm, sampled_motion_velocity_rad_s : float or None
        The same for the sampled-data loop, Nm and rad/s (``inf`` when it is
        unstable); None without a loop rate or when the continuous loop is
        unstable.

    See Also
    --------
    robust_analysis : Makes one per model.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> m = robust_analysis(d, samples=0).nominal    # no uncertainty: the nominal model alone
    >>> m.kind, m.all_stable, round(m.tracking_error_Nm, 5), round(m.sampled_tracking_error_Nm, 5)
    ('nominal', True, 0.00692, 0.00693)
    >>> round(m.worst("tracking_error_Nm"), 5)    # the worse of the two, Nm
    0.00693
    """

    params: SEAParameters
    kind: str
    stable: bool
    tracking_error_Nm: float
    peak_velocity_rad_s: float
    passivity_margin_deg: float
    peak_sensitivity: float
    band_error_Nm: float = math.nan
    sampled_stable: bool | None = None
    sampled_passivity_margin_deg: float | None = None
    sampled_tracking_error_Nm: float | None = None
    sampled_peak_velocity_rad_s: float | None = None
    motion_error_Nm: float = math.nan
    motion_velocity_rad_s: float = math.nan
    sampled_motion_error_Nm: float | None = None
    sampled_motion_velocity_rad_s: float | None = None

    @property
    def all_stable(self) -> bool:
        """The continuous loop, and the sampled loop when checked, are stable."""
        return self.stable and self.sampled_stable is not False

    def worst(self, name: str) -> float:
        """The worse of the continuous and sampled value of a figure.

        Parameters
        ----------
        name : str
            ``"tracking_error_Nm"``, ``"peak_velocity_rad_s"``,
            ``"motion_error_Nm"``, ``"motion_velocity_rad_s"`` (worse is
            larger), ``"passivity_margin_deg"`` (worse is smaller) or
            ``"band_error_Nm"`` (continuous only).

        Returns
        -------
        float
            The worse value, in the figure's unit (the continuous one when no
            sampled value exists).

        Raises
        ------
        KeyError
            If ``name`` is not one of these figures.
        """
        pairs = {"tracking_error_Nm": (self.tracking_error_Nm, self.sampled_tracking_error_Nm),
                 "peak_velocity_rad_s": (self.peak_velocity_rad_s,
                                         self.sampled_peak_velocity_rad_s),
                 "passivity_margin_deg": (self.passivity_margin_deg,
                                          self.sampled_passivity_margin_deg),
                 "motion_error_Nm": (self.motion_error_Nm, self.sampled_motion_error_Nm),
                 "motion_velocity_rad_s": (self.motion_velocity_rad_s,
                                           self.sampled_motion_velocity_rad_s)}
        if name == "band_error_Nm":
            return self.band_error_Nm
        a, b = pairs[name]
        if b is None:
            return a
        return min(a, b) if name == "passivity_margin_deg" else max(a, b)


@dataclass(frozen=True)
class RobustReport:
    """The design on every model: per model and worst case.

    Attributes
    ----------
    models : tuple of ModelCheck
        Nominal first, then the vertices, then the random samples.
    spec : ImpedanceSpec
        The hand motion, bands, loop rate and uncertainty used.
    motion_torque_Nm : float
        The RMS desired torque on the spec's hand motion (nominal actuator),
        Nm; default NaN.

    See Also
    --------
    robust_analysis : Makes it.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> report = robust_analysis(d, si.ParameterUncertainty.uniform(0.1, ("K_s",)), samples=0)
    >>> len(report.models), report.all_stable, report.all_passive
    (3, True, True)
    >>> value, model = report.worst("tracking_error_Nm")
    >>> round(value, 4), model.kind, round(model.params.K_s / p.K_s, 2)    # Nm, at K_s + 10 %
    (0.0078, 'vertex', 1.1)
    """

    models: tuple[ModelCheck, ...]
    spec: ImpedanceSpec
    motion_torque_Nm: float = math.nan
    """The RMS desired torque on the spec's motion (nominal), Nm."""

    @property
    def nominal(self) -> ModelCheck:
        """The check of the nominal actuator (the first model)."""
        return self.models[0]

    @property
    def all_stable(self) -> bool:
        """Every model's loop stable, continuous and (when checked) sampled."""
        return all(m.all_stable for m in self.models)

    @property
    def all_passive(self) -> bool:
        """Every model's worst passivity margin (continuous or sampled) at least -1e-6 degrees."""
        return all(m.worst("passivity_margin_deg") >= -1e-6 for m in self.models)

    def worst(self, name: str) -> tuple[float, ModelCheck]:
        """The worst value of a figure over the models, and the model where it occurs.

        Parameters
        ----------
        name : str
            A figure of :meth:`ModelCheck.worst` (each model's worse of
            continuous and sampled), or ``"peak_sensitivity"``. Worst is the
            largest, except for ``"passivity_margin_deg"`` (the smallest).

        Returns
        -------
        value : float
            The worst value, in the figure's unit.
        model : ModelCheck
            The first model where it occurs.

        Raises
        ------
        KeyError
            If ``name`` is not one of these figures.
        """
        if name == "peak_sensitivity":
            m = max(self.models, key=lambda c: c.peak_sensitivity)
            return m.peak_sensitivity, m
        if name == "passivity_margin_deg":
            m = min(self.models, key=lambda c: c.worst(name))
        else:
            m = max(self.models, key=lambda c: c.worst(name))
        return m.worst(name), m

    def to_dict(self) -> dict[str, Any]:
        """The ``"robust"`` block of a design's metrics (JSON-ready).

        Returns
        -------
        dict
            The number of models, ``all_stable``, ``all_passive``, the worst
            tracking error (Nm), velocity (rad/s), passivity margin (deg),
            peak sensitivity and band error (Nm), the rate, delay, uncertainty
            and passivity band; with a broadband motion also its RMS figures.
        """
        err, _ = self.worst("tracking_error_Nm")
        vel, _ = self.worst("peak_velocity_rad_s")
        margin, _ = self.worst("passivity_margin_deg")
        sens, _ = self.worst("peak_sensitivity")
        band, _ = self.worst("band_error_Nm")
        motion = {}
        if self.spec.broadband:
            merr, _ = self.worst("motion_error_Nm")
            where = ({"motion_band_hz": list(self.spec.motion_band_hz)}
                     if self.spec.motion_band_hz is not None else
                     {"motion_file": self.spec.motion_file})
            motion = {**where,
                      "motion_rms_torque_Nm": self.motion_torque_Nm,
                      "worst_motion_rms_error_Nm": merr,
                      "worst_motion_error_percent": 100.0 * merr / self.motion_torque_Nm
                      if self.motion_torque_Nm > 0 else math.nan,
                      "worst_motion_velocity_rad_s": self.worst("motion_velocity_rad_s")[0]}
        return {**motion, "worst_band_error_Nm": band, "models": len(self.models),
                "all_stable": self.all_stable,
                "all_passive": self.all_passive, "worst_tracking_error_Nm": err,
                "worst_peak_velocity_rad_s": vel, "worst_passivity_margin_deg": margin,
                "worst_peak_sensitivity": sens, "rate_hz": self.spec.rate_hz,
                "computation_delay": self.spec.computation_delay,
                "uncertainty": self.spec.uncertainty.to_dict(),
                "passivity_band_hz": list(self.spec.passivity_band_hz)}

    def summary(self) -> str:
        """A few lines: how many models, whether all are stable and passive, the worst cases.

        Returns
        -------
        str
            The models and where they were checked, whether all are stable and
            passive, then the worst tracking error, velocity command,
            passivity margin and peak ``|S|`` with the model where each occurs.
        """
        s = self.spec
        kinds = {k: sum(m.kind == k for m in self.models) for k in ("vertex", "random")}
        where = (f"at {s.rate_hz:g} Hz{' with one sample of delay' if s.computation_delay else ''}"
                 " and in continuous time" if s.rate_hz else "in continuous time")
        lines = [f"robust check on {len(self.models)} models (nominal, {kinds['vertex']} "
                 f"vertices, {kinds['random']} random; uncertainty {s.uncertainty.to_dict()}), "
                 f"{where}:",
                 f"  all stable {self.all_stable}, all passive over {s.passivity_band_hz[0]:g}-"
                 f"{s.passivity_band_hz[1]:g} Hz {self.all_passive}"]
        for name, label, unit in (("tracking_error_Nm", "tracking error", "Nm"),
                                  ("peak_velocity_rad_s", "velocity command", "rad/s"),
                                  ("passivity_margin_deg", "passivity margin", "deg"),
                                  ("peak_sensitivity", "peak |S|", "")):
            value, m = self.worst(name)
            changed = {k: round(getattr(m.params, k) / getattr(self.nominal.params, k), 4)
                       for k in s.uncertainty.relative}
            lines.append(f"  worst {label:<17}{value:.4g} {unit} ({m.kind} model {changed})")
        return "\n".join(lines)


def _refined_extremum(fun: Callable[[float], float], grid: np.ndarray, values: np.ndarray, *,
                      largest: bool) -> float:
    """Polish the extremum of ``fun`` found on ``grid`` by a bounded search between neighbours."""
    i = int(np.argmax(values) if largest else np.argmin(values))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = float(values[i])
    if b > a:
        sign = -1.0 if largest else 1.0
        res = minimize_scalar(lambda x: sign * fun(math.exp(x)), bounds=(math.log(a),
                              math.log(b)), method="bounded", options={"xatol": 1e-6})
        cand = sign * float(res.fun)
        best = max(best, cand) if largest else min(best, cand)
    return best


def sensitivity_peak(design: DesignLike, *, params: SEAParameters | None = None,
                     rate_hz: float | None = None, computation_delay: bool = True) -> float:
    """Peak of the sensitivity at the plant input, ``max |1 / (1 + L)|``.

    Continuous (``rate_hz`` None): ``L = (K_e - K_tau) G1`` with G1 the SEA from
    the velocity command to ``tau_L`` (paper eq. 2), over 1e-3 to 1e4 Hz.
    Sampled: the loop of :func:`~sea_impedance.loop.sampled.sampled_sensitivity`
    at ``rate_hz`` (Tustin controller), up to the Nyquist frequency. The grid
    maximum is refined by a bounded scalar search.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or control.TransferFunction
        The design, or a bare controller ``[tau_L, e] -> omega_d``.
    params : SEAParameters, optional
        The actuator; default the design's own (required with a bare controller).
    rate_hz : float, optional
        Loop rate, Hz; default None, the continuous loop.
    computation_delay : bool
        With ``rate_hz``: apply each command one sample late; default True.

    Returns
    -------
    float
        The peak ``|S|``, dimensionless (``1 / |S|`` is the distance of the
        loop gain to -1).

    Raises
    ------
    InvalidParameterError
        If no actuator is given or carried by the design, the controller is
        not a continuous ``[tau_L, e] -> omega_d`` system, or ``rate_hz`` is
        not a positive number.
    DimensionError
        If the controller does not have two inputs and one output.
    DiscretizationError
        If ``rate_hz`` is too low for the controller's fastest pole.

    References
    ----------
    Yu and Zou (2017), Eq. (2). K. J. Astrom and R. M. Murray, *Feedback
    Systems*, Princeton University Press, 2008, Section 12.2.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_passivity_rule(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> round(sensitivity_peak(K, params=p), 3), round(sensitivity_peak(K, params=p, rate_hz=1000.0), 3)
    (2.248, 2.578)
    """
    K = as_controller(design)
    p = params if params is not None else getattr(design, "params", None)
    if not isinstance(p, SEAParameters):
        raise InvalidParameterError(
            "sensitivity_peak needs the actuator: pass an ImpedanceDesign or params=SEAParameters.")
    if rate_hz is None:
        return _continuous_peak(K, p)
    return _sampled_peak(discretize(K, rate_hz), p, computation_delay)


def _continuous_peak(K: Any, p: SEAParameters) -> float:
    g1 = G1(p)
    grid = np.logspace(-3, 4, _GRID_POINTS * 2)

    def s_of(f: float | np.ndarray) -> np.ndarray:
        w = 2j * np.pi * np.atleast_1d(f)
        k = controller_response(K, w)
        return np.abs(sensitivity((k[:, 1] - k[:, 0]) * g1(w)))
    return _refined_extremum(lambda f: float(s_of(f)[0]), grid, s_of(grid), largest=True)


def _sampled_peak(dc: Any, p: SEAParameters, delay: bool) -> float:
    grid = np.logspace(-3, math.log10(0.999 * dc.rate_hz / 2), _GRID_POINTS * 2)
    S = sampled_sensitivity_function(dc, params=p, computation_delay=delay)   # built once

    def s_of(f: float | np.ndarray) -> np.ndarray:
        return np.abs(S(f))
    return _refined_extremum(lambda f: float(s_of(f)[0]), grid, s_of(grid), largest=True)


def _check(design: DesignLike, params: SEAParameters, kind: str, spec: ImpedanceSpec,
           dc: Any) -> ModelCheck:
    """One model's check: the tone's figures, and the motion's (its lines) beside them."""
    c, respond = _tone_check(design, params, kind, spec, dc)
    lines = spec.motion_spectrum()
    f = lines.frequencies_hz
    if not c.stable:
        return dataclasses.replace(c, motion_error_Nm=math.inf, motion_velocity_rad_s=math.inf)
    loop = physical_loop(design, params=params).statespace()
    G = freqresp(loop, 2j * np.pi * f)[:, :, 0]       # [tau_L, tau_d, e, omega_d, omega_A]
    out: dict[str, Any] = {"motion_error_Nm": float(lines.rms(G[:, 2])),
                           "motion_velocity_rad_s": float(lines.peak(G[:, 3]))}
    if respond is not None:       # the sampled loop is stable, assembled once for both
        S = respond(f)
        out |= {"sampled_motion_error_Nm": float(lines.rms(S[:, 0])),
                "sampled_motion_velocity_rad_s": float(lines.peak(S[:, 1]))}
    elif c.sampled_stable is False:
        out |= {"sampled_motion_error_Nm": math.inf, "sampled_motion_velocity_rad_s": math.inf}
    return dataclasses.replace(c, **out)


def _tone_check(design: DesignLike, params: SEAParameters, kind: str, spec: ImpedanceSpec,
                dc: Any) -> tuple[ModelCheck, Callable[[Any], np.ndarray] | None]:
    """The tone's figures, and the sampled loop assembled for more frequencies (None when
    there is no rate or the sampled loop is unstable)."""
    m = design_metrics(design, params=params, amplitude_rad=spec.amplitude_rad,
                       frequency_hz=spec.frequency_hz, band_hz=spec.tracking_band_hz,
                       passivity_band_hz=spec.passivity_band_hz)
    if dc is None:
        return ModelCheck(params=params, kind=kind, stable=m.stable,
                          band_error_Nm=m.worst_band_error_Nm,
                          tracking_error_Nm=m.tracking_error_Nm,
                          peak_velocity_rad_s=m.peak_velocity_rad_s,
                          passivity_margin_deg=m.passivity_margin_deg,
                          peak_sensitivity=_continuous_peak(resolve_design(design).controller,
                                                            params) if m.stable else math.inf), None
    parts = resolve_design(design, params=params)
    target, weights, delay = parts.target, parts.weights, spec.computation_delay
    radius = sampled_spectral_radius(dc, params=params, target=target, weights=weights,
                                     computation_delay=delay)
    sampled_stable = radius < 1.0
    if not sampled_stable:
        return ModelCheck(params=params, kind=kind, stable=m.stable,
                          band_error_Nm=m.worst_band_error_Nm,
                          tracking_error_Nm=m.tracking_error_Nm,
                          peak_velocity_rad_s=m.peak_velocity_rad_s,
                          passivity_margin_deg=m.passivity_margin_deg,
                          peak_sensitivity=math.inf, sampled_stable=False,
                          sampled_passivity_margin_deg=-math.inf,
                          sampled_tracking_error_Nm=math.inf,
                          sampled_peak_velocity_rad_s=math.inf), None
    lo, hi = spec.checked_passivity_band_hz
    grid = np.logspace(math.log10(lo), math.log10(hi), _GRID_POINTS)
    # the loop assembled once: the refinement below evaluates it point by point
    respond = sampled_response_function(dc, params=params, target=target, weights=weights,
                                        computation_delay=delay)

    def margin_of(f: float | np.ndarray) -> np.ndarray:
        f = np.atleast_1d(f)
        tau = respond(f)[:, 3]
        return passivity_margin_deg(tau / (-2j * np.pi * f))
    margins = margin_of(grid)
    margin = _refined_extremum(lambda f: float(margin_of(f)[0]), grid, margins, largest=False)
    at = respond([spec.frequency_hz])[0]
    at = at * spec.amplitude_rad
    peak_s = _sampled_peak(dc, params, delay)
    return ModelCheck(params=params, kind=kind, stable=m.stable,
                      band_error_Nm=m.worst_band_error_Nm,
                      tracking_error_Nm=m.tracking_error_Nm,
                      peak_velocity_rad_s=m.peak_velocity_rad_s,
                      passivity_margin_deg=m.passivity_margin_deg, peak_sensitivity=peak_s,
                      sampled_stable=True, sampled_passivity_margin_deg=margin,
                      sampled_tracking_error_Nm=float(abs(at[0])),
                      sampled_peak_velocity_rad_s=float(abs(at[1]))), respond


def loop_rate_needed(design: DesignLike, spec: ImpedanceSpec | None = None, *,
                     rates_hz: tuple[float, ...] = LOOP_RATES_HZ,
                     error_tolerance: float = RATE_ERROR_TOLERANCE,
                     velocity_tolerance: float = RATE_VELOCITY_TOLERANCE) -> float:
    """The lowest loop rate, Hz, at which the design keeps what it does in continuous time.

    On the nominal actuator, for each rate of ``rates_hz`` in increasing order
    that :func:`~sea_impedance.lti.discretize` accepts (Tustin, with the
    spec's computation delay), the sampled-data loop must be stable, passive
    over the spec's passivity band wherever the continuous loop is, its 2 Hz
    tracking error at most ``error_tolerance`` of the desired torque amplitude
    above the continuous one (20 % above it for a transparent target), and its
    peak velocity command at most ``1 + velocity_tolerance`` times the
    continuous one. The error tolerance is absolute so that every controller,
    accurate or not, is allowed the same loss in Nm.

    Parameters
    ----------
    design : ImpedanceDesign
        Any design (synthesized, baseline or loaded).
    spec : ImpedanceSpec, optional
        Hand motion, passivity band and computation delay (its ``rate_hz`` is
        ignored); default the design's spec, else :class:`ImpedanceSpec`.
    rates_hz : tuple of float
        Candidate rates, Hz, positive; default :data:`LOOP_RATES_HZ`.
    error_tolerance : float
        Allowed increase of the tracking error, as a fraction of the desired
        torque amplitude, >= 0; default :data:`RATE_ERROR_TOLERANCE` (1 %).
    velocity_tolerance : float
        Allowed relative increase of the peak velocity command, >= 0; default
        :data:`RATE_VELOCITY_TOLERANCE` (10 %).

    Returns
    -------
    float
        The rate, Hz, or ``inf`` when none of ``rates_hz`` suffices.

    Raises
    ------
    InvalidParameterError
        If ``rates_hz`` is not a non-empty tuple or list of positive numbers,
        a tolerance is negative or not finite, ``spec`` is not an
        ``ImpedanceSpec``, or the design does not carry its actuator and
        target (a bare controller).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> loop_rate_needed(d)    # Hz
    200.0
    """
    from .._validation import finite_float
    from ..lti.discretize import minimum_rate_hz

    rates = tuple(rates_hz) if isinstance(rates_hz, tuple | list) else ()
    if not rates:
        raise InvalidParameterError(
            f"rates_hz must be a non-empty tuple of loop rates in Hz, e.g. (500.0, 1000.0); "
            f"got {rates_hz!r}.")
    rates = tuple(finite_float("rates_hz", r, positive=True) for r in rates)
    error_tolerance = finite_float("error_tolerance", error_tolerance, nonnegative=True)
    velocity_tolerance = finite_float("velocity_tolerance", velocity_tolerance, nonnegative=True)
    spec = resolve_spec(spec, None, design)
    parts = resolve_design(design)
    physical_loop(design)
    desired = design_metrics(design, amplitude_rad=spec.amplitude_rad,
                             frequency_hz=spec.frequency_hz).desired_torque_Nm
    fastest = minimum_rate_hz(parts.controller)
    for rate in sorted(rates):
        if rate < fastest:
            continue
        c = _check(design, parts.params, "nominal", spec, discretize(parts.controller, rate))
        if not (c.stable and c.sampled_stable):
            continue
        assert c.sampled_passivity_margin_deg is not None
        assert c.sampled_tracking_error_Nm is not None
        assert c.sampled_peak_velocity_rad_s is not None
        if c.passivity_margin_deg >= 0.0 and c.sampled_passivity_margin_deg < 0.0:
            continue
        allowed = (c.tracking_error_Nm + error_tolerance * desired if desired > 0
                   else 1.2 * c.tracking_error_Nm)
        if (c.sampled_tracking_error_Nm <= allowed and c.sampled_peak_velocity_rad_s
                <= (1 + velocity_tolerance) * c.peak_velocity_rad_s):
            return rate
    return math.inf


def resolve_spec(spec: ImpedanceSpec | None, uncertainty: ParameterUncertainty | None = None,
                 design: DesignLike | None = None) -> ImpedanceSpec:
    """The spec an analysis over the models uses, with the uncertainty given.

    Parameters
    ----------
    spec : ImpedanceSpec or None
        The specification; None: the spec the design was made for
        (``design.spec``), else ``ImpedanceSpec.for_actuator(design.params)``,
        else ``ImpedanceSpec()``.
    uncertainty : ParameterUncertainty, optional
        Replaces the spec's uncertainty when given.
    design : ImpedanceDesign, optional
        Where a missing ``spec`` is taken from.

    Returns
    -------
    ImpedanceSpec
        ``spec`` (or its default), its uncertainty replaced by ``uncertainty``
        when given.

    Raises
    ------
    InvalidParameterError
        If ``spec`` is not an ``ImpedanceSpec`` or ``uncertainty`` not a
        ``ParameterUncertainty``.

    Examples
    --------
    >>> import sea_impedance as si
    >>> spec = resolve_spec(None, si.ParameterUncertainty.uniform(0.1, ("K_s",)))
    >>> spec.uncertainty.relative, spec.rate_hz
    ({'K_s': 0.1}, 1000.0)
    """
    if spec is None:
        spec = getattr(design, "spec", None)
        if spec is None:
            own = getattr(design, "params", None)
            spec = ImpedanceSpec.for_actuator(own) if isinstance(own, SEAParameters) \
                else ImpedanceSpec()
    if not isinstance(spec, ImpedanceSpec):
        raise InvalidParameterError(f"spec must be an ImpedanceSpec, got {type(spec).__name__}.")
    if uncertainty is not None:
        if not isinstance(uncertainty, ParameterUncertainty):
            raise InvalidParameterError(
                "uncertainty must be a ParameterUncertainty, e.g. "
                f"ParameterUncertainty.uniform(0.1); got {type(uncertainty).__name__}.")
        spec = ImpedanceSpec(**{**{n: getattr(spec, n) for n in spec.__dataclass_fields__},
                                "uncertainty": uncertainty})
    return spec


def robust_analysis(design: DesignLike, uncertainty: ParameterUncertainty | None = None, *,
                    spec: ImpedanceSpec | None = None, samples: int | None = None,
                    seed: int | None = None,
                    progress: Callable[[str], None] | None = None) -> RobustReport:
    """Check a design on the nominal actuator, the uncertainty box's vertices and random points.

    Parameters
    ----------
    design : ImpedanceDesign
        The design (its actuator is the nominal model; its target and weights
        define the desired torque).
    uncertainty : ParameterUncertainty, optional
        Default ``spec.uncertainty``.
    spec : ImpedanceSpec, optional
        Hand motion, tracking and passivity bands, loop rate and computation
        delay; default the spec the design was made for (``design.spec``),
        else ``ImpedanceSpec.for_actuator(design.params)`` (on the paper's
        platform: the paper's 2 rad at 2 Hz, passive 0.1-5 Hz, 1 kHz with one
        sample of delay, no uncertainty).
    samples : int, optional
        Random interior models; default the spec's ``verification_samples``.
    seed : int, optional
        Seed of the random models; default the spec's ``seed``.
    progress : callable, optional
        Called with a line of text every 10 models and after the last.

    Returns
    -------
    RobustReport
        One :class:`ModelCheck` per model, nominal first.

    Raises
    ------
    InvalidParameterError
        If ``spec`` or ``uncertainty`` is of the wrong type, or the design
        does not carry its actuator and target (a bare controller).
    DiscretizationError
        If ``spec.rate_hz`` is too low for the controller.

    References
    ----------
    Yu and Zou (2017), Section 4.1 and 4.2. J. E. Colgate and N. Hogan,
    "Robust control of dynamically interacting systems", Int. J. Control
    48(1), 65-88, 1988.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> report = robust_analysis(d, si.ParameterUncertainty.uniform(0.1, ("K_s",)), samples=0)
    >>> [m.kind for m in report.models], report.all_passive
    (['nominal', 'vertex', 'vertex'], True)
    """
    spec = resolve_spec(spec, uncertainty, design)
    parts = resolve_design(design)
    physical_loop(design)   # refuses a design that cannot be closed before any model is built
    models = spec.models(parts.params, samples, seed)
    dc = discretize(parts.controller, spec.rate_hz) if spec.rate_hz is not None else None
    checks = []
    for i, (p, kind) in enumerate(models, start=1):
        checks.append(_check(design, p, kind, spec, dc))
        if progress is not None and (i % 10 == 0 or i == len(models)):
            progress(f"robust check: {i}/{len(models)} models")
    return RobustReport(models=tuple(checks), spec=spec,
                        motion_torque_Nm=_motion_torque(design, spec))


def _motion_torque(design: DesignLike, spec: ImpedanceSpec) -> float:
    """The RMS desired torque on the spec's motion, Nm (it does not depend on the model)."""
    lines = spec.motion_spectrum()
    G = freqresp(physical_loop(design).statespace(), 2j * np.pi * lines.frequencies_hz)[:, :, 0]
    return float(lines.rms(G[:, 1]))
