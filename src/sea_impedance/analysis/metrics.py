"""Quality of a design in physical units: tracking error, velocity demand, passivity.

Every figure comes from frequency responses of the *physical* closed loop of
:func:`~sea_impedance.loop.closed_loop_physical` (inputs ``phi_L``,
``d``, ``n``; outputs ``tau_L``, ``tau_d``, ``e``, ``omega_d``, ``omega_A``).
For a stable linear loop driven by ``phi_L = A sin(w t)`` the steady state of
each output is a sinusoid of amplitude ``A |G(jw)|``, so the peaks reported
here are exact steady-state values, obtained without simulating (a call takes
a few milliseconds). They agree with the steady state of
:func:`~sea_impedance.analysis.simulation.simulate` (``SimulationResult.metrics()``)
to the accuracy of its time grid.

References
----------
Yu and Zou (2017), eq. (4) (rendered impedance), Section 4.1 and Fig. 6 (hand
motion ``phi_L = 2 sin(2 pi 2 t)`` rad, worst tracking error and maximum
control input), Section 4.2 (relaxed passivity below 5 Hz).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from scipy.optimize import minimize_scalar

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..loop import DesignLike, physical_loop
from ..model.paper import HAND_MOTION_AMPLITUDE, HAND_MOTION_FREQUENCY, RELAXED_PASSIVITY_BAND_HZ
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.spec import default_amplitude_rad
from ..model.weights import Weights
from .frequency import DEFAULT_PASSIVITY_TOLERANCE_DEG, frequency_response, passivity

__all__ = ["DesignMetrics", "design_metrics", "MAX_FREQUENCY_HZ", "STABILITY_TOLERANCE",
           "TRACK_WARNING_PERCENT"]

MAX_FREQUENCY_HZ = 100.0
"""Highest hand-motion or band frequency accepted, Hz.

Human arm motion stays below about 10 Hz (the paper's interaction band is
0-5 Hz); 100 Hz leaves room for robustness sweeps and catches a frequency
given in rad/s by mistake only when it is far off.
"""

STABILITY_TOLERANCE = 1e-9
"""Relative margin of the stability test: the loop counts as stable when every pole
has a real part below ``-STABILITY_TOLERANCE * max(1, max |pole|)`` rad/s.

A pole on the imaginary axis (such as the neutral mode of the motor's PI loop
when the controller outputs nothing) is computed as ``+-1e-16`` or so; the
tolerance classifies it as not stable regardless of the sign of round-off.
"""

_POINTS_PER_DECADE = 200       # grid density of the band-error and passivity sweeps
#: The tracking error, % of the desired torque, from which a design is said not to track.
TRACK_WARNING_PERCENT = 10.0

_MIN_BAND_POINTS = 400         # at least this many points in a passivity band
_POLISHED_MAXIMA = 5           # local maxima of the band error refined by Brent's method


@dataclass(frozen=True)
class DesignMetrics:
    """Steady-state quality of an impedance controller, in physical units.

    The hand motion is ``phi_L = amplitude_rad sin(2 pi frequency_hz t)``; the
    tracking error is ``e = tau_d - tau_L`` with the implementable desired
    torque ``tau_d = -P_d W_phi phi_L`` (as in
    :meth:`~sea_impedance.analysis.simulation.SimulationResult.metrics`). For a loop
    that is not stable the errors and the velocity are ``inf``, the
    passivity margin ``-inf`` and their frequencies ``nan``.

    Attributes
    ----------
    tracking_error_Nm : float
        Steady-state peak ``|tau_d - tau_L|`` for the scenario sinusoid, Nm.
    tracking_error_percent : float
        That error as a percentage of ``desired_torque_Nm``, %; ``nan`` when
        the desired torque is zero (a transparent target, K_d = B_d = M_d = 0).
    desired_torque_Nm : float
        Steady-state peak ``|tau_d|`` for the scenario, Nm.
    worst_band_error_Nm : float
        Largest steady-state peak error over ``0 .. band_hz`` with the same
        hand-motion amplitude at every frequency (``f = 0``: a constant offset
        of ``amplitude_rad``), Nm.
    worst_band_error_frequency_hz : float
        Where that largest error occurs, Hz.
    band_hz : float
        Upper end of the band of ``worst_band_error_Nm``, Hz.
    peak_velocity_rad_s : float
        Steady-state peak ``|omega_d|``, the velocity command, for the scenario, rad/s.
    velocity_limit_rad_s : float
        Motor velocity limit ``params.velocity_limit``, rad/s.
    passivity_margin_deg : float
        Worst ``90 - |phase Z(jw)|`` over ``passivity_band_hz`` of the rendered
        impedance ``Z = tau_L / (-s phi_L)`` (paper eq. 4), degrees; negative
        where Z is not passive.
    passivity_worst_frequency_hz : float
        Where that margin is smallest, Hz.
    passivity_band_hz : (float, float)
        The band ``(lo, hi)`` of the passivity check, Hz; by default the
        paper's relaxed band (0, 5) Hz.
    passivity_tolerance_deg : float
        Margin still counted as passive, degrees (round-off; see
        :data:`~sea_impedance.analysis.DEFAULT_PASSIVITY_TOLERANCE_DEG`).
    stable : bool
        The physical closed loop is asymptotically stable (see :data:`STABILITY_TOLERANCE`).
    spectral_abscissa_rad_s : float
        Largest real part of the closed-loop poles, rad/s (negative when stable).
    amplitude_rad : float
        Hand-motion amplitude of the scenario, rad.
    frequency_hz : float
        Hand-motion frequency of the scenario, Hz.
    scenario : str
        The scenario in words, e.g. ``"2 rad at 2 Hz"``.
    robust : dict or None
        The ``"robust"`` block of a check over the actuator's uncertainty
        (:meth:`~sea_impedance.analysis.robust.RobustReport.to_dict`: worst
        figures over the models, units in the keys), as
        :func:`~sea_impedance.design_for_spec` sets it (and
        :func:`~sea_impedance.load_design` restores it); default None (no
        robust check made).
    track_warning_percent : float
        The tracking error, as a % of the desired torque, from which the design is said
        not to track (:attr:`tracks`, a warning); default :data:`TRACK_WARNING_PERCENT`.
        For the scenario's sinusoid the ratio of peaks is the ratio of RMS values.

    See Also
    --------
    design_metrics : Computes them.

    References
    ----------
    Yu and Zou (2017), Eq. (4), Section 4.1 and Fig. 6, Section 4.2.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> m = design_metrics(cascade_passivity_rule(p, target), params=p, target=target)
    >>> m.scenario, m.stable, m.passive_ok
    ('2 rad at 2 Hz', True, True)
    >>> print(m.warnings()[0])
    the design does not track: the tracking error 0.00692 Nm is 11.9 % of the 0.05808 Nm ...
    """

    tracking_error_Nm: float
    tracking_error_percent: float
    desired_torque_Nm: float
    worst_band_error_Nm: float
    worst_band_error_frequency_hz: float
    band_hz: float
    peak_velocity_rad_s: float
    velocity_limit_rad_s: float
    passivity_margin_deg: float
    passivity_worst_frequency_hz: float
    passivity_band_hz: tuple[float, float]
    passivity_tolerance_deg: float
    stable: bool
    spectral_abscissa_rad_s: float
    amplitude_rad: float
    frequency_hz: float
    scenario: str
    robust: dict[str, Any] | None = None
    track_warning_percent: float = TRACK_WARNING_PERCENT

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.type == "float":
                object.__setattr__(self, f.name, float(getattr(self, f.name)))
        lo, hi = self.passivity_band_hz
        object.__setattr__(self, "passivity_band_hz", (float(lo), float(hi)))
        object.__setattr__(self, "stable", bool(self.stable))
        object.__setattr__(self, "scenario", str(self.scenario))

    @property
    def velocity_ok(self) -> bool:
        """The loop is stable and the velocity command stays within the motor limit."""
        return self.stable and self.peak_velocity_rad_s <= self.velocity_limit_rad_s

    @property
    def passive_ok(self) -> bool:
        """The loop is stable and the rendered impedance is passive in ``passivity_band_hz``."""
        return self.stable and self.passivity_margin_deg >= -self.passivity_tolerance_deg

    @property
    def tracks(self) -> bool:
        """The loop is stable and the tracking error is below ``track_warning_percent`` of
        the desired torque.

        True for a transparent target (zero desired torque), where the
        percentage is undefined; judge it by ``tracking_error_Nm``.
        """
        if not self.stable:
            return False
        return (math.isnan(self.tracking_error_percent)
                or self.tracking_error_percent < self.track_warning_percent)

    def warnings(self) -> tuple[str, ...]:
        """Human-readable warnings, one line each; empty when the design is sound.

        An unstable loop gives that single warning, as its other figures are
        undefined. Otherwise, in this order: the velocity command above the
        motor limit, a rendered impedance that is not passive in the band, a
        loop not stable or not passive on every model of the robust check
        (when :attr:`robust` holds one), and a tracking error of
        ``track_warning_percent`` (default 10 %) of the desired torque or more.

        Returns
        -------
        tuple of str
            The warnings, each one sentence with the figures and units.
        """
        if not self.stable:
            return (
                f"the physical closed loop is not stable (spectral abscissa "
                f"{self.spectral_abscissa_rad_s:.3g} rad/s >= 0): tracking error, velocity and "
                "passivity are undefined (reported as inf); redesign the controller.",
            )
        out = []
        if not self.velocity_ok:
            out.append(
                f"the velocity command peaks at {self.peak_velocity_rad_s:.4g} rad/s, above the "
                f"motor velocity limit of {self.velocity_limit_rad_s:.4g} rad/s, for the hand "
                f"motion {self.scenario}: the motor saturates there; lower gamma_u or slow the "
                "motion."
            )
        if not self.passive_ok:
            lo, hi = self.passivity_band_hz
            out.append(
                f"not passive in {lo:g}-{hi:g} Hz: the passivity margin of the rendered impedance "
                f"is {self.passivity_margin_deg:.3g} deg at "
                f"{self.passivity_worst_frequency_hz:.3g} Hz (its phase leaves +-90 deg, the "
                "actuator injects energy into the hand there)."
            )
        robust = self.robust or {}
        if robust and not robust.get("all_stable", True):
            out.append(f"not stable on every one of the {robust['models']} models of the "
                       "actuator's uncertainty (robust check).")
        if robust and not robust.get("all_passive", True):
            out.append(
                f"not passive on every model of the uncertainty: the worst passivity margin is "
                f"{robust['worst_passivity_margin_deg']:.3g} deg over {robust['models']} models "
                "(robust check).")
        if not self.tracks:
            out.append(
                f"the design does not track: the tracking error {self.tracking_error_Nm:.4g} Nm "
                f"is {self.tracking_error_percent:.3g} % of the {self.desired_torque_Nm:.4g} Nm "
                f"peak desired torque for the hand motion {self.scenario} (the warning's "
                f"threshold is {self.track_warning_percent:g} %)."
            )
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of every field (snake_case names, units in the names).

        Values are floats, bools, lists and the scenario text; a value that is
        not finite (the ``inf`` of an unstable loop, an undefined ``nan``) is
        written as None, so ``json.dumps(..., allow_nan=False)`` succeeds.

        Returns
        -------
        dict
            Every field by name, and ``velocity_ok``, ``passive_ok`` and
            ``warnings`` (a list of str).
        """
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "robust":     # None unless a robust check was made (design_for_spec)
                out[f.name] = None if value is None else {
                    k: (_finite_or_none(v) if isinstance(v, float) else v)
                    for k, v in value.items()}
                continue
            if isinstance(value, tuple):
                value = [_finite_or_none(v) for v in value]
            elif isinstance(value, float):
                value = _finite_or_none(value)
            out[f.name] = value
        out["velocity_ok"] = self.velocity_ok
        out["passive_ok"] = self.passive_ok
        out["warnings"] = list(self.warnings())
        return out

    def summary(self) -> str:
        """A few lines with units, followed by the warnings.

        Returns
        -------
        str
            The scenario and stability, the tracking error, the worst band
            error, the velocity command, the passivity margin, the robust
            figures when present, then one ``warning:`` line per warning.
        """
        lo, hi = self.passivity_band_hz
        percent = ("-" if math.isnan(self.tracking_error_percent)
                   else f"{self.tracking_error_percent:.3g} %")
        lines = [
            f"hand motion {self.scenario}; closed loop "
            f"{'stable' if self.stable else 'NOT stable'} "
            f"(spectral abscissa {self.spectral_abscissa_rad_s:.3g} rad/s)",
            f"  tracking error        {self.tracking_error_Nm:.4g} Nm peak ({percent} of the "
            f"{self.desired_torque_Nm:.4g} Nm desired torque)",
            f"  worst over 0-{self.band_hz:g} Hz    {self.worst_band_error_Nm:.4g} Nm at "
            f"{self.worst_band_error_frequency_hz:.4g} Hz",
            f"  velocity command      {self.peak_velocity_rad_s:.4g} rad/s peak (limit "
            f"{self.velocity_limit_rad_s:.4g} rad/s)",
            f"  passivity margin      {self.passivity_margin_deg:.3g} deg over {lo:g}-{hi:g} Hz "
            f"(worst at {self.passivity_worst_frequency_hz:.4g} Hz)",
        ]
        if self.robust:
            r = self.robust
            lines.append(
                f"  robust ({r['models']} models): all stable {r['all_stable']}, all passive "
                f"{r['all_passive']}; worst error {r['worst_tracking_error_Nm']:.4g} Nm, worst "
                f"velocity {r['worst_peak_velocity_rad_s']:.4g} rad/s, worst margin "
                f"{r['worst_passivity_margin_deg']:.3g} deg, worst |S| "
                f"{r['worst_peak_sensitivity']:.3g}")
            if "worst_motion_rms_error_Nm" in r:
                lo_m, hi_m = r["motion_band_hz"]
                lines.append(
                    f"  broadband motion {lo_m:g}-{hi_m:g} Hz (1/f): worst RMS error "
                    f"{r['worst_motion_rms_error_Nm']:.4g} Nm ({r['worst_motion_error_percent']:.3g} "
                    f"% of the {r['motion_rms_torque_Nm']:.4g} Nm RMS desired torque), peak "
                    f"velocity at most {r['worst_motion_velocity_rad_s']:.4g} rad/s")
        lines += [f"  warning: {w}" for w in self.warnings()]
        return "\n".join(lines)


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


# --------------------------------------------------------------------------- validation


def _frequency(name: str, value: Any, what: str) -> float:
    label = f"{name} ({what}, Hz)"
    f = finite_float(label, value)
    if f <= 0.0:
        raise InvalidParameterError(
            f"{label} must be positive, got {f!r}; give a frequency in Hz, e.g. "
            f"{HAND_MOTION_FREQUENCY:g} Hz as in the paper."
        )
    if f > MAX_FREQUENCY_HZ:
        raise InvalidParameterError(
            f"{name} ({what}, Hz) = {f:g} Hz is above {MAX_FREQUENCY_HZ:g} Hz, far beyond hand "
            f"motion (the paper's band is 0-{RELAXED_PASSIVITY_BAND_HZ:g} Hz); give the frequency "
            "in Hz, not rad/s, and at most "
            f"{MAX_FREQUENCY_HZ:g} Hz."
        )
    return f


def _band(value: Any) -> tuple[float, float]:
    if value is None:
        return (0.0, RELAXED_PASSIVITY_BAND_HZ)
    try:
        lo_raw, hi_raw = value
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"passivity_band_hz must be a pair (lo, hi) in Hz, got {value!r}; e.g. "
            f"(0, {RELAXED_PASSIVITY_BAND_HZ:g}) for the paper's relaxed band."
        ) from None
    label = "passivity_band_hz[0] (lower band edge, Hz)"
    lo = finite_float(label, lo_raw)
    if lo < 0.0:
        raise InvalidParameterError(
            f"{label} must be zero or positive, got {lo!r}; a band starts at 0 Hz or above."
        )
    hi = _frequency("passivity_band_hz[1]", hi_raw, "upper band edge")
    if hi <= lo:
        raise InvalidParameterError(
            f"passivity_band_hz must have lo < hi, got ({lo:g}, {hi:g}) Hz; e.g. "
            f"(0, {RELAXED_PASSIVITY_BAND_HZ:g})."
        )
    return lo, hi


# --------------------------------------------------------------------------- computation


def _amplitude(loop: control.StateSpace, output: str, frequency_hz: Any,
               amplitude_rad: float) -> np.ndarray:
    """Steady-state peak of ``output`` for ``phi_L = amplitude_rad sin(2 pi f t)``."""
    omega = 2.0 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    return amplitude_rad * np.abs(frequency_response(loop, omega, output=output, input="phi_L"))


def _worst_band_error(loop: control.StateSpace, poles: np.ndarray, band_hz: float,
                      amplitude_rad: float, extra_hz: float) -> tuple[float, float]:
    """Largest steady-state error over [0, band_hz]: dense grid, then Brent polish."""
    pole_hz = np.abs(poles) / (2.0 * np.pi)
    lowest = min(1e-4 * band_hz, 0.01 * float(pole_hz[pole_hz > 0].min(initial=band_hz)))
    points = max(2, int(_POINTS_PER_DECADE * math.log10(band_hz / lowest)) + 1)
    grid = np.unique(np.clip(np.concatenate([
        [0.0, band_hz],
        np.logspace(math.log10(lowest), math.log10(band_hz), points),
        pole_hz[(pole_hz > 0) & (pole_hz < band_hz)],     # resonances sit near pole moduli
        [extra_hz] if extra_hz <= band_hz else [],
    ]), 0.0, band_hz))                                   # logspace may end at 5.000000000000001
    err = _amplitude(loop, "e", grid, amplitude_rad)
    k_best = int(np.argmax(err))
    best_f, best_e = float(grid[k_best]), float(err[k_best])
    padded = np.concatenate([[-np.inf], err, [-np.inf]])
    local = np.flatnonzero((padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:]))
    for k in local[np.argsort(err[local])[::-1][:_POLISHED_MAXIMA]]:
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        if b <= a:
            continue
        res = minimize_scalar(lambda f: -float(_amplitude(loop, "e", f, amplitude_rad)[0]),
                              bounds=(float(a), float(b)), method="bounded",
                              options={"xatol": 1e-7 * max(float(b), 1e-6)})
        if -float(res.fun) > best_e:
            best_f, best_e = float(res.x), -float(res.fun)
    return best_e, best_f


def _passivity_margin(loop: control.StateSpace, poles: np.ndarray,
                      band: tuple[float, float]) -> tuple[float, float]:
    """Worst margin ``90 - |phase Z|`` over the band, degrees, and where, Hz."""
    lo, hi = band
    if lo == 0.0:
        # f -> 0 as the package's passivity sweep does: two decades below the slowest pole.
        pole_hz = np.abs(poles) / (2.0 * np.pi)
        lo = min(1e-4, 1e-4 * hi, 0.01 * float(pole_hz[pole_hz > 0].min(initial=hi)))
    decades = math.log10(hi / lo)
    per_decade = max(_POINTS_PER_DECADE, math.ceil(_MIN_BAND_POINTS / decades))
    report = passivity(loop, f_max_hz=hi, frequency_range_hz=(lo, hi),
                       points_per_decade=per_decade)
    return report.band_worst_margin_deg, report.band_worst_frequency_hz


def design_metrics(design: DesignLike, *, params: SEAParameters | None = None,
                   target: ImpedanceTarget | None = None, weights: Weights | None = None,
                   amplitude_rad: float | None = None,
                   frequency_hz: float = HAND_MOTION_FREQUENCY, band_hz: float = 5.0,
                   passivity_band_hz: tuple[float, float] | None = None) -> DesignMetrics:
    """Steady-state tracking error, velocity demand and passivity of a design.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or control.TransferFunction
        The design, or a bare controller ``[tau_L, e] -> omega_d`` given with
        ``params`` and ``target`` (and ``weights`` unless the target is a pure
        stiffness).
    params : SEAParameters, optional
        Override of the design's actuator (see
        :func:`~sea_impedance.loop.resolve_design`); it supplies the velocity
        limit.
    target : ImpedanceTarget, optional
        Override of the design's target.
    weights : Weights, optional
        Override of the design's weights; only ``W_phi`` is used (it shapes
        ``tau_d``).
    amplitude_rad : float, optional
        Hand-motion amplitude, rad (> 0); default from the actuator
        (:func:`~sea_impedance.model.spec.default_amplitude_rad`: the paper's 2 rad
        scaled by the velocity limit; 2 rad on the paper's platform).
    frequency_hz : float
        Hand-motion frequency, Hz (0 < f <= :data:`MAX_FREQUENCY_HZ`); default 2 Hz.
    band_hz : float
        Upper end of the band of the worst tracking error, Hz; default 5 Hz.
    passivity_band_hz : (float, float), optional
        Band of the passivity check, Hz; default the paper's relaxed band
        ``(0, RELAXED_PASSIVITY_BAND_HZ)`` = (0, 5) Hz.

    Returns
    -------
    DesignMetrics
        For a loop that is not stable: ``stable=False``, infinite errors and
        velocity, and a warning saying so (no exception).

    Raises
    ------
    InvalidParameterError
        For an amplitude, frequency or band that is not positive and finite,
        or a frequency above :data:`MAX_FREQUENCY_HZ`; a passivity band that
        is not a pair ``0 <= lo < hi``; for a controller,
        parameters, target or weights that
        :func:`~sea_impedance.loop.closed_loop_physical` refuses.

    Notes
    -----
    The worst band error is the maximum of ``amplitude_rad |G_e(j 2 pi f)|``
    over ``f`` in ``[0, band_hz]``, taken over a logarithmic grid of 200
    points per decade from well below the slowest pole, ``f = 0``, the pole
    moduli inside the band (where resonances sit) and the scenario frequency,
    with the five largest local maxima refined by bounded Brent search. The
    passivity margin is the band result of :func:`~sea_impedance.analysis.passivity`.

    References
    ----------
    Yu and Zou (2017), eq. (4), Section 4.1 (Fig. 6) and Section 4.2.

    Examples
    --------
    A baseline PI cascade on the paper's platform, for the paper's hand motion
    (2 rad at 2 Hz):

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> m = design_metrics(cascade_passivity_rule(p, target), params=p, target=target)
    >>> round(m.tracking_error_Nm, 4), round(m.peak_velocity_rad_s, 2), m.velocity_ok
    (0.0069, 10.76, True)
    >>> round(m.tracking_error_percent, 1), m.tracks    # above the 10 % warning threshold
    (11.9, False)
    """
    label = "amplitude_rad (hand-motion amplitude, rad)"
    built = physical_loop(design, params=params, target=target, weights=weights)
    params = built.parts.params
    frequency_hz = _frequency("frequency_hz", frequency_hz, "hand-motion frequency")
    if amplitude_rad is None:
        amplitude_rad = default_amplitude_rad(params)
    amplitude_rad = finite_float(label, amplitude_rad)
    if amplitude_rad <= 0.0:
        raise InvalidParameterError(
            f"{label} must be positive, got {amplitude_rad!r}; give the amplitude in rad, e.g. "
            f"{HAND_MOTION_AMPLITUDE:g} rad as in the paper."
        )
    band_hz = _frequency("band_hz", band_hz, "upper end of the tracking band")
    band = _band(passivity_band_hz)
    loop = built.statespace()
    A = np.asarray(loop.A, dtype=float)
    poles = np.linalg.eigvals(A) if A.size else np.array([], dtype=complex)
    abscissa = float(poles.real.max()) if poles.size else -math.inf
    scale = max(1.0, float(np.abs(poles).max())) if poles.size else 1.0
    stable = abscissa < -STABILITY_TOLERANCE * scale
    scenario = f"{amplitude_rad:g} rad at {frequency_hz:g} Hz"
    common: dict[str, Any] = dict(
        band_hz=band_hz, velocity_limit_rad_s=params.velocity_limit, passivity_band_hz=band,
        passivity_tolerance_deg=DEFAULT_PASSIVITY_TOLERANCE_DEG, stable=stable,
        spectral_abscissa_rad_s=abscissa, amplitude_rad=amplitude_rad, frequency_hz=frequency_hz,
        scenario=scenario)
    if not stable:
        # tau_d depends on W_phi alone, not on the loop; its steady state still exists.
        try:
            desired = float(_amplitude(loop, "tau_d", frequency_hz, amplitude_rad)[0])
        except np.linalg.LinAlgError:        # a pole exactly at j 2 pi frequency_hz
            desired = math.nan
        return DesignMetrics(
            tracking_error_Nm=math.inf, tracking_error_percent=math.inf,
            desired_torque_Nm=desired, worst_band_error_Nm=math.inf,
            worst_band_error_frequency_hz=math.nan, peak_velocity_rad_s=math.inf,
            passivity_margin_deg=-math.inf, passivity_worst_frequency_hz=math.nan, **common)
    error, desired, velocity = (float(_amplitude(loop, name, frequency_hz, amplitude_rad)[0])
                                for name in ("e", "tau_d", "omega_d"))
    percent = 100.0 * error / desired if desired > 0.0 else math.nan
    worst_error, worst_f = _worst_band_error(loop, poles, band_hz, amplitude_rad, frequency_hz)
    margin, margin_f = _passivity_margin(loop, poles, band)
    return DesignMetrics(
        tracking_error_Nm=error, tracking_error_percent=percent, desired_torque_Nm=desired,
        worst_band_error_Nm=worst_error, worst_band_error_frequency_hz=worst_f,
        peak_velocity_rad_s=velocity, passivity_margin_deg=margin,
        passivity_worst_frequency_hz=margin_f, **common)
