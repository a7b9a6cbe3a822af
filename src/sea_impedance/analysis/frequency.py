"""Closed-loop analysis: rendered impedance, passivity, poles and sensitivity.

All quantities come from the *physical* closed loop of
:func:`~sea_impedance.loop.closed_loop_physical` (the hand position
drives the spring directly). The rendered impedance is

    Z(jw) = tau_L(jw) / (-jw phi_L(jw))             (paper, eq. 4),

to be compared with the desired ``Z_d(jw) = M_d jw + B_d + K_d / (jw)``
(eq. 7). Frequencies are in Hz at the interface (the paper's interaction band
is "below 5 Hz") and ``omega`` is rad/s.

References
----------
Yu and Zou (2017), eq. (4)-(7), Section 3.2 and Fig. 5 (W_e and the
sensitivity), Section 4.2 and Fig. 7 (passivity, Bode plots of Z_d and Z_a, the
influence of W_phi). J. E. Colgate and N. Hogan, "Robust control of dynamically
interacting systems", Int. J. Control 48(1), 1988 (passivity of a driving-point
impedance).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import control
import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq, minimize_scalar

from .._validation import finite_float
from ..errors import DimensionError, InvalidParameterError
from ..loop import (
    PHYSICAL_OUTPUTS,
    DesignLike,
    passivity_margin_deg,
    physical_loop,
    rendered_impedance_of,
    resolve_design,
)
from ..lti import db, phase_deg, siso_response
from ..model.paper import RELAXED_PASSIVITY_BAND_HZ
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights, as_weight

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "frequency_response",
    "rendered_impedance",
    "desired_impedance",
    "ImpedanceResponse",
    "impedance_response",
    "PassivityReport",
    "passivity",
    "DEFAULT_PASSIVITY_TOLERANCE_DEG",
    "closed_loop_poles",
    "SensitivityResponse",
    "sensitivity_response",
]

DEFAULT_PASSIVITY_TOLERANCE_DEG = 1e-6
"""Default phase excess beyond +-90 degrees still counted as passive, degrees.

A pure stiffness ``Z = K/s`` has a phase of exactly -90 degrees, and a
rendered stiffness approaches -90 degrees towards zero and infinite
frequency, so its margin tends to zero. Round-off in the frequency response
is of the order of 1e-10 degrees; 1e-6 degrees (a negative damping of at most
1.7e-8 ``|Z|``) accepts round-off and nothing measurable. Pass a larger value
deliberately, e.g. for an identified model with known phase uncertainty.
"""

_DEFAULT_RANGE_HZ = (1e-4, 1e4)


# --------------------------------------------------------------------------- responses


def frequency_response(sys: control.StateSpace, omega: ArrayLike, *, output: str,
                       input: str) -> np.ndarray:
    """Complex frequency response of one channel of ``sys`` at ``omega`` (rad/s).

    Evaluated as ``C (jwI - A)^-1 B + D`` with one batched linear solve.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system with named signals.
    omega : array_like
        Angular frequencies, rad/s (a scalar is taken as one frequency).
    output, input : str
        Signal names, e.g. ``output="tau_L", input="phi_L"``.

    Returns
    -------
    numpy.ndarray
        Complex response ``output / input`` at each frequency, shape
        ``(omega.size,)``, in the channel's units (Nm/rad for
        ``phi_L -> tau_L``).

    Raises
    ------
    InvalidParameterError
        If ``sys`` is not a ``control.StateSpace``.
    DimensionError
        If ``sys`` has no input named ``input`` or no output named ``output``.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> cl = si.closed_loop_physical(cascade_passivity_rule(p, target), params=p, target=target)
    >>> H = frequency_response(cl, 2 * np.pi * np.array([0.1, 2.0]), output="tau_L",
    ...                        input="phi_L")
    >>> np.round(np.abs(H), 4)    # Nm/rad; K_d = 0.029 Nm/rad
    array([0.029 , 0.0259])
    """
    if not isinstance(sys, control.StateSpace):
        raise InvalidParameterError(f"expected a control.StateSpace, got {type(sys).__name__}.")
    outs, ins = list(sys.output_labels), list(sys.input_labels)
    if output not in outs or input not in ins:
        raise DimensionError(
            f"the system has no channel {input!r} -> {output!r}; its inputs are {ins} and "
            f"its outputs {outs}. Use closed_loop_physical(...) for the SEA loop."
        )
    i, j = outs.index(output), ins.index(input)
    return siso_response(sys, 1j * np.atleast_1d(np.asarray(omega, dtype=float)), output=i,
                         input=j)


def rendered_impedance(closed_loop: control.StateSpace, omega: ArrayLike) -> np.ndarray:
    """Rendered impedance ``Z(jw) = tau_L / (-jw phi_L)``, Nm s/rad (paper eq. 4).

    Parameters
    ----------
    closed_loop : control.StateSpace
        A loop with input ``phi_L`` and output ``tau_L``, e.g. from
        :func:`~sea_impedance.loop.closed_loop_physical`.
    omega : array_like
        Angular frequencies, rad/s, > 0.

    Returns
    -------
    numpy.ndarray
        Complex ``Z(j omega)``, Nm s/rad, shape ``(omega.size,)``.

    Raises
    ------
    InvalidParameterError
        If a frequency is not positive, or ``closed_loop`` is not a
        ``control.StateSpace``.
    DimensionError
        If ``closed_loop`` has no channel ``phi_L -> tau_L``.

    References
    ----------
    Yu and Zou (2017), Eq. (4).

    Examples
    --------
    A stiffness target renders ``Z = K_d / (jw)``, so ``jw Z`` is close to ``K_d``
    at low frequency:

    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> cl = si.closed_loop_physical(cascade_passivity_rule(p, target), params=p, target=target)
    >>> w = 2 * np.pi * np.array([0.1, 2.0])
    >>> np.round((1j * w * rendered_impedance(cl, w)).real, 4), round(target.K_d, 4)
    (array([0.029 , 0.0259]), 0.029)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(w <= 0):
        raise InvalidParameterError("the impedance is evaluated at omega > 0 rad/s only.")
    return rendered_impedance_of(frequency_response(closed_loop, w, output="tau_L", input="phi_L"),
                                 1j * w)


def desired_impedance(target: ImpedanceTarget, omega: ArrayLike, *,
                      W_phi: float | control.TransferFunction | control.StateSpace | None = None
                      ) -> np.ndarray:
    """``Z_d(jw) = M_d jw + B_d + K_d / (jw)``, or ``W_phi(jw) Z_d(jw)``, Nm s/rad (eq. 7).

    Parameters
    ----------
    target : ImpedanceTarget
        The desired inertia ``M_d`` (kg m^2), damping ``B_d`` (Nm s/rad) and
        stiffness ``K_d`` (Nm/rad).
    omega : array_like
        Angular frequencies, rad/s, > 0.
    W_phi : float, control.TransferFunction or control.StateSpace, optional
        Multiply by this dimensionless SISO filter (the paper's ``Z_2`` of
        Fig. 7b); default None, ``Z_d`` alone.

    Returns
    -------
    numpy.ndarray
        Complex ``Z_d(j omega)`` (times ``W_phi(j omega)``), Nm s/rad, shape
        ``(omega.size,)``.

    Raises
    ------
    InvalidParameterError
        If a frequency is not positive.
    WeightError
        If ``W_phi`` is not a non-zero gain or a proper, stable,
        continuous-time SISO system.

    References
    ----------
    Yu and Zou (2017), Eq. (7) and Fig. 7b.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> t = si.ImpedanceTarget(K_d=0.03, B_d=0.002)
    >>> desired_impedance(t, np.array([1.0]))
    array([0.002-0.03j])
    >>> Z2 = desired_impedance(t, [500.0], W_phi=si.lowpass(500.0))   # (500/(s+500))^2
    >>> np.round(Z2 / desired_impedance(t, [500.0]), 6)
    array([0.-0.5j])
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(w <= 0):
        raise InvalidParameterError("the impedance is evaluated at omega > 0 rad/s only.")
    s = 1j * w
    Z = target.M_d * s + target.B_d + target.K_d / s
    if W_phi is not None:
        Z = Z * siso_response(as_weight("W_phi", W_phi), s)
    return Z


def frequency_grid_hz(frequency_hz: Any, default: tuple[float, float] = (1e-2, 1e3),
                      points: int = 1000) -> np.ndarray:
    """The frequencies given (validated, Hz), or ``points`` log-spaced over ``default``."""
    if frequency_hz is None:
        lo, hi = default
        return np.logspace(math.log10(lo), math.log10(hi), points)
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise InvalidParameterError("frequency_hz must be a 1-D array of positive frequencies (Hz).")
    return f


@dataclass(frozen=True, eq=False)
class ImpedanceResponse:
    """Rendered and desired impedance on a frequency grid.

    Made by :func:`impedance_response`.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Frequencies, Hz.
    Z : numpy.ndarray
        Rendered impedance Z_a(jw), complex, Nm s/rad (paper eq. 4).
    Z_d : numpy.ndarray
        Desired impedance Z_d(jw), complex, Nm s/rad (paper eq. 7).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> r = impedance_response(cascade_passivity_rule(p, target), target, params=p,
    ...                        frequency_hz=[0.1, 1.0, 10.0])
    >>> np.round(r.phase_deg, 1)
    array([-90. , -89.6, -78.4])
    """

    frequency_hz: np.ndarray
    Z: np.ndarray
    Z_d: np.ndarray

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies, rad/s."""
        return 2 * np.pi * self.frequency_hz

    @property
    def magnitude_db(self) -> np.ndarray:
        """``|Z|`` in dB re 1 Nm s/rad."""
        return db(self.Z)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of Z, degrees in (-180, 180]."""
        return phase_deg(self.Z)

    @property
    def relative_error(self) -> np.ndarray:
        """``|Z - Z_d|`` / ``|Z_d|`` (dimensionless)."""
        return np.abs(self.Z - self.Z_d) / np.abs(self.Z_d)

    def plot(self, *, band_hz: tuple[float, float] = (0.0, RELAXED_PASSIVITY_BAND_HZ)) -> Figure:
        """Bode plot of Z_a against Z_d; see :func:`~sea_impedance.report.plots.plot_impedance`.

        Parameters
        ----------
        band_hz : (float, float)
            Frequency band to shade, Hz; default the paper's relaxed-passivity
            band (0, 5) Hz.

        Returns
        -------
        matplotlib.figure.Figure
            Magnitude (dB re 1 Nm s/rad) and phase (degrees) over frequency (Hz).
        """
        from ..report.plots import plot_impedance

        return plot_impedance(self, band_hz=band_hz)


def impedance_response(design: DesignLike, target: ImpedanceTarget | None = None, *,
                       frequency_hz: ArrayLike | None = None, params: SEAParameters | None = None,
                       weights: Weights | None = None) -> ImpedanceResponse:
    """Rendered impedance of a design (or of a physical closed loop) against the target's Z_d.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or control.TransferFunction
        A design (its physical loop is closed here, on its own actuator unless
        ``params`` overrides it), a bare controller ``[tau_L, e] -> omega_d``
        given with ``params`` and ``target``, or a closed loop from
        :func:`~sea_impedance.loop.closed_loop_physical` (it has an output
        ``tau_L``; then ``target`` is required and ``params``, ``weights`` are
        not used).
    target : ImpedanceTarget, optional
        Default the design's own.
    frequency_hz : array_like, optional
        Frequencies, Hz, positive; default 1000 log-spaced points from 0.01 Hz
        to 1 kHz.
    params : SEAParameters, optional
        Override of the design's actuator (see
        :func:`~sea_impedance.loop.resolve_design`).
    weights : Weights, optional
        Override of the design's weights; only ``W_phi`` (the shaping of the
        desired torque) is used.

    Returns
    -------
    ImpedanceResponse
        ``Z`` and ``Z_d`` (Nm s/rad) on ``frequency_hz``.

    Raises
    ------
    InvalidParameterError
        If a closed loop is given without an ``ImpedanceTarget``, if the
        frequencies are not a 1-D array of positive values, or if
        :func:`~sea_impedance.loop.resolve_design` refuses the design
        (a bare controller without ``params`` and ``target``, arguments of
        the wrong type, a damping or inertia target without weights).

    References
    ----------
    Yu and Zou (2017), Eq. (4), (7) and Fig. 7a.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> r = impedance_response(cascade_passivity_rule(p, target), target, params=p,
    ...                        frequency_hz=[0.1, 1.0, 10.0])
    >>> np.round(r.relative_error, 3)    # |Z - Z_d| / |Z_d|
    array([0.   , 0.029, 1.235])
    """
    if isinstance(design, control.StateSpace) and "tau_L" in list(design.output_labels):
        loop = design
        if not isinstance(target, ImpedanceTarget):
            raise InvalidParameterError(
                "impedance_response of a closed loop needs its target (an ImpedanceTarget); "
                f"got {type(target).__name__}.")
    else:
        built = physical_loop(design, params=params, target=target, weights=weights)
        loop, target = built.statespace(), built.parts.target
    f = frequency_grid_hz(frequency_hz, (1e-2, 1e3), 1000)
    w = 2 * np.pi * f
    return ImpedanceResponse(frequency_hz=f, Z=rendered_impedance(loop, w),
                             Z_d=desired_impedance(target, w))


# --------------------------------------------------------------------------- passivity


@dataclass(frozen=True)
class PassivityReport:
    """Passivity of a driving-point impedance over the whole grid and over a band.

    The phase margin is ``90 - |phase Z(jw)|`` in degrees, i.e.
    ``atan2(Re Z, |Im Z|)``: positive inside +-90 degrees, zero on the
    boundary (a pure spring or damper-free mass), negative where
    ``Re Z < 0``. A frequency fails when its margin is below ``-tolerance_deg``.

    Attributes
    ----------
    passive : bool
        Stable and no failing frequency on the whole grid (Colgate's
        condition, within the grid).
    relaxed_passive : bool
        Stable and no failing frequency in ``[frequency_range_hz[0], f_max_hz]``
        (the paper's relaxed passivity, Section 4.2).
    stable : bool
        The closed loop is stable (for an impedance given as an LTI model: no
        pole in the open right half plane).
    worst_margin_deg, worst_frequency_hz : float
        Smallest margin on the whole grid (refined) and where, degrees and Hz.
    band_worst_margin_deg, band_worst_frequency_hz : float
        The same inside the relaxed band.
    failing_bands_hz : tuple of (float, float)
        Frequency intervals, Hz, where the margin is below ``-tolerance_deg``;
        edges are refined by root finding, an interval that reaches an end of
        the grid stops there.
    f_max_hz : float
        Upper end of the relaxed band, Hz.
    tolerance_deg : float
        Tolerance used, degrees.
    frequency_range_hz : (float, float)
        The grid, Hz.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> cl = si.closed_loop_physical(cascade_passivity_rule(p, target), params=p, target=target)
    >>> report = passivity(cl)
    >>> report.stable, report.passive, report.failing_bands_hz
    (True, True, ())
    """

    passive: bool
    relaxed_passive: bool
    stable: bool
    worst_margin_deg: float
    worst_frequency_hz: float
    band_worst_margin_deg: float
    band_worst_frequency_hz: float
    failing_bands_hz: tuple[tuple[float, float], ...]
    f_max_hz: float
    tolerance_deg: float
    frequency_range_hz: tuple[float, float]

    def summary(self) -> str:
        """A short account with the margins and failing bands.

        Returns
        -------
        str
            Four lines: stability, full and relaxed passivity with the worst
            margins (degrees) and where (Hz), and the failing bands (Hz).
        """
        bands = ", ".join(f"[{a:.4g}, {b:.4g}] Hz" for a, b in self.failing_bands_hz) or "none"
        lo, hi = self.frequency_range_hz
        return "\n".join([
            f"stable: {self.stable}",
            f"passive on [{lo:.3g}, {hi:.3g}] Hz: {self.passive} (worst margin "
            f"{self.worst_margin_deg:.4g} deg at {self.worst_frequency_hz:.4g} Hz)",
            f"relaxed passive on [{lo:.3g}, {self.f_max_hz:.3g}] Hz: {self.relaxed_passive} "
            f"(worst margin {self.band_worst_margin_deg:.4g} deg at "
            f"{self.band_worst_frequency_hz:.4g} Hz)",
            f"failing bands (margin < -{self.tolerance_deg:g} deg): {bands}",
        ])


def _impedance_function(impedance: Any, stable: bool | None
                        ) -> tuple[Callable[[np.ndarray], np.ndarray], bool, np.ndarray]:
    """(Z(f_hz), stable, poles) for the three accepted kinds of impedance."""
    if isinstance(impedance, control.StateSpace) and "phi_L" in impedance.input_labels \
            and "tau_L" in impedance.output_labels:
        if stable is not None:
            raise InvalidParameterError(
                "stable is computed from the closed loop's poles; do not pass it with a loop."
            )
        poles = np.linalg.eigvals(np.asarray(impedance.A, dtype=float))
        return (lambda f: rendered_impedance(impedance, 2 * np.pi * f),
                bool(np.all(poles.real < 0)), poles)
    if isinstance(impedance, control.TransferFunction | control.StateSpace):
        if impedance.ninputs != 1 or impedance.noutputs != 1:
            raise DimensionError(
                f"an impedance model must be SISO, got {impedance.noutputs}x{impedance.ninputs}; "
                "for a closed loop name its signals phi_L and tau_L."
            )
        if not impedance.isctime():
            raise InvalidParameterError("the impedance model must be continuous-time (dt=0).")
        poles = np.atleast_1d(np.asarray(impedance.poles(), dtype=complex))
        rhp = bool(np.any(poles.real > 1e-9 * np.maximum(1.0, np.abs(poles))))
        if stable is None:
            stable = not rhp
        model = impedance
        return (lambda f: np.atleast_1d(np.asarray(model(2j * np.pi * f), dtype=complex))
                .reshape(np.shape(f)), bool(stable), poles)
    if callable(impedance):
        if stable is None:
            raise InvalidParameterError(
                "for an impedance given as a function of s, pass stable=True or False: "
                "passivity needs closed-loop stability, which a function cannot show."
            )
        fn = impedance
        return (lambda f: np.asarray(fn(2j * np.pi * np.asarray(f, dtype=float)),
                                     dtype=complex) * np.ones(np.shape(f)),
                bool(stable), np.array([]))
    raise InvalidParameterError(
        f"impedance must be a closed loop (StateSpace with phi_L -> tau_L), a SISO LTI model of "
        f"Z(s), or a function of s; got {type(impedance).__name__}."
    )


def passivity(impedance: control.StateSpace | control.TransferFunction
              | Callable[[np.ndarray], ArrayLike], *,
              f_max_hz: float = RELAXED_PASSIVITY_BAND_HZ,
              tolerance_deg: float = DEFAULT_PASSIVITY_TOLERANCE_DEG, stable: bool | None = None,
              frequency_range_hz: tuple[float, float] | None = None,
              points_per_decade: int = 200) -> PassivityReport:
    """Full and relaxed passivity of a driving-point impedance (paper, Section 4.2).

    Passive: the closed loop is stable and ``Re Z(jw) >= 0``, i.e. the phase
    of Z lies within +-90 degrees, over the whole frequency grid. Relaxed
    passive: the same over ``[frequency_range_hz[0], f_max_hz]`` only.

    Parameters
    ----------
    impedance : control.StateSpace, TransferFunction or callable
        One of: a closed loop with input ``phi_L`` and output ``tau_L`` (from
        :func:`~sea_impedance.loop.closed_loop_physical`; Z is
        ``tau_L/(-s phi_L)`` and stability comes from its poles); a SISO LTI
        model of Z(s) itself (stable unless it has a pole in the open right
        half plane; poles on the imaginary axis, like the spring's at s = 0,
        are allowed); or a function mapping an array of complex ``s`` to Z(s),
        which needs ``stable``.
    f_max_hz : float
        Upper end of the relaxed band, Hz; default 5 Hz as in the paper.
    tolerance_deg : float
        Phase excess beyond +-90 degrees still counted as passive, degrees;
        see :data:`DEFAULT_PASSIVITY_TOLERANCE_DEG` (1e-6).
    stable : bool, optional
        Stability of the loop behind a callable (or an override for an LTI Z).
    frequency_range_hz : (float, float), optional
        The grid ends, Hz. Default 1e-4 to 1e4 Hz, widened for a closed loop
        to two decades beyond its fastest and below its slowest pole.
    points_per_decade : int
        Density of the logarithmic grid (>= 10), default 200. The worst point
        is refined by a bounded scalar minimization between its grid
        neighbours.

    Returns
    -------
    PassivityReport
        Stability, full and relaxed passivity, the worst margins (degrees)
        and the failing bands (Hz).

    Raises
    ------
    InvalidParameterError
        If ``f_max_hz`` is not positive and finite, ``tolerance_deg`` is
        negative, ``points_per_decade`` is not an integer >= 10,
        ``frequency_range_hz`` is not a pair ``0 < f_lo < f_hi`` or does not
        hold ``f_max_hz``, the impedance is not finite on the grid, the model
        is discrete-time, ``stable`` is given with a closed loop or missing
        with a callable, or ``impedance`` is of none of the accepted kinds.
    DimensionError
        If an LTI model of Z(s) is not SISO.

    References
    ----------
    Yu and Zou (2017), Section 4.2 (relaxed passivity below 5 Hz).
    J. E. Colgate and N. Hogan, "Robust control of dynamically interacting
    systems", Int. J. Control 48(1), 65-88, 1988.

    Examples
    --------
    A pure spring ``Z = K/s`` lies on the boundary (phase -90 degrees) and
    counts as passive; a spring with negative damping does not:

    >>> import control
    >>> passivity(control.tf([0.03], [1.0, 0.0])).passive
    True
    >>> r = passivity(control.tf([-0.001, 0.03], [1.0, 0.0]))
    >>> r.passive, round(r.band_worst_margin_deg, 1)
    (False, -46.3)

    The closed loop of a controller:

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> cl = si.closed_loop_physical(cascade_passivity_rule(p, target), params=p, target=target)
    >>> passivity(cl).relaxed_passive
    True
    """
    f_max = finite_float("f_max_hz (Hz)", f_max_hz, positive=True)
    tol = finite_float("tolerance_deg (degrees)", tolerance_deg, nonnegative=True)
    if isinstance(points_per_decade, bool) or not isinstance(points_per_decade, int) \
            or points_per_decade < 10:
        raise InvalidParameterError(
            f"points_per_decade must be an integer >= 10, got {points_per_decade!r}."
        )
    Z_of_f, is_stable, poles = _impedance_function(impedance, stable)
    if frequency_range_hz is None:
        lo, hi = _DEFAULT_RANGE_HZ
        nonzero = np.abs(poles[np.abs(poles) > 1e-12]) / (2 * np.pi)
        if nonzero.size:
            lo, hi = min(lo, 0.01 * float(nonzero.min())), max(hi, 100.0 * float(nonzero.max()))
    else:
        try:
            lo, hi = (float(x) for x in frequency_range_hz)
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"frequency_range_hz must be a pair (f_lo, f_hi) in Hz, got {frequency_range_hz!r}."
            ) from None
        if not (0 < lo < hi and math.isfinite(hi)):
            raise InvalidParameterError(
                f"frequency_range_hz must satisfy 0 < f_lo < f_hi, got ({lo}, {hi}) Hz."
            )
    if not lo < f_max <= hi:
        raise InvalidParameterError(
            f"f_max_hz = {f_max:g} Hz must lie inside the grid ({lo:.3g}, {hi:.3g}] Hz; widen "
            "frequency_range_hz or lower f_max_hz."
        )

    def margin(f: np.ndarray) -> np.ndarray:
        return passivity_margin_deg(Z_of_f(np.asarray(f, dtype=float)))

    decades = math.log10(hi) - math.log10(lo)
    grid = np.unique(np.concatenate([
        np.logspace(math.log10(lo), math.log10(hi), max(2, int(decades * points_per_decade) + 1)),
        [f_max],
    ]))
    m = margin(grid)
    if not np.all(np.isfinite(m)):
        bad = grid[~np.isfinite(m)][0]
        raise InvalidParameterError(f"the impedance is not finite at {bad:.4g} Hz.")

    def refine_min(mask: np.ndarray) -> tuple[float, float]:
        idx = np.flatnonzero(mask)
        k = idx[int(np.argmin(m[idx]))]
        a, b = grid[max(idx[0], k - 1)], grid[min(idx[-1], k + 1)]
        best_f, best_m = float(grid[k]), float(m[k])
        if b > a:
            res = minimize_scalar(lambda x: float(margin(np.array([10.0 ** x]))[0]),
                                  bounds=(math.log10(a), math.log10(b)), method="bounded",
                                  options={"xatol": 1e-10})
            if res.success and float(res.fun) < best_m:
                best_f, best_m = float(10.0 ** res.x), float(res.fun)
        return best_m, best_f

    worst_m, worst_f = refine_min(np.ones(grid.size, dtype=bool))
    band = grid <= f_max
    band_m, band_f = refine_min(band)

    fails = m < -tol
    bands: list[tuple[float, float]] = []
    g = lambda x: float(margin(np.array([10.0 ** x]))[0]) + tol  # noqa: E731
    k = 0
    while k < grid.size:
        if not fails[k]:
            k += 1
            continue
        start = k
        while k + 1 < grid.size and fails[k + 1]:
            k += 1
        lo_f = grid[start] if start == 0 else 10.0 ** brentq(
            g, math.log10(grid[start - 1]), math.log10(grid[start]), xtol=1e-12)
        hi_f = grid[k] if k == grid.size - 1 else 10.0 ** brentq(
            g, math.log10(grid[k]), math.log10(grid[k + 1]), xtol=1e-12)
        bands.append((float(lo_f), float(hi_f)))
        k += 1
    return PassivityReport(
        passive=bool(is_stable and worst_m >= -tol),
        relaxed_passive=bool(is_stable and band_m >= -tol),
        stable=is_stable,
        worst_margin_deg=worst_m, worst_frequency_hz=worst_f,
        band_worst_margin_deg=band_m, band_worst_frequency_hz=band_f,
        failing_bands_hz=tuple(bands), f_max_hz=f_max, tolerance_deg=tol,
        frequency_range_hz=(float(lo), float(hi)),
    )


# --------------------------------------------------------------------------- poles, S


def closed_loop_poles(closed_loop: control.StateSpace) -> np.ndarray:
    """Closed-loop poles, rad/s, slowest (largest real part) first.

    Parameters
    ----------
    closed_loop : control.StateSpace
        Any continuous-time system, e.g. from
        :func:`~sea_impedance.loop.closed_loop_physical`.

    Returns
    -------
    numpy.ndarray
        The eigenvalues of ``closed_loop.A``, complex, rad/s, sorted by
        decreasing real part (then increasing imaginary part); empty without
        states.

    Raises
    ------
    InvalidParameterError
        If ``closed_loop`` is not a ``control.StateSpace``.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> cl = si.closed_loop_physical(cascade_passivity_rule(p, target), params=p, target=target)
    >>> np.round(closed_loop_poles(cl)[:2], 2)
    array([-14.07-43.83j, -14.07+43.83j])
    """
    if not isinstance(closed_loop, control.StateSpace):
        raise InvalidParameterError(
            f"expected a control.StateSpace, got {type(closed_loop).__name__}."
        )
    A = np.asarray(closed_loop.A, dtype=float)
    poles = np.linalg.eigvals(A) if A.size else np.array([], dtype=complex)
    return poles[np.lexsort((poles.imag, -poles.real))]


@dataclass(frozen=True, eq=False)
class SensitivityResponse:
    """The matching-error sensitivity against the performance weight (paper Fig. 5).

    ``S(jw) = e(jw) / e_open(jw)`` on the ``phi_L`` channel of the physical
    loop, where ``e_open = -(P_d W_phi + G2) phi_L`` is the matching error
    with the controller switched off (``omega_d = 0``). ``|S|`` < 1 where the
    controller reduces the error; the paper asks for ``|W_e S| <= 1``
    (eq. 18), the classical reading of the H-infinity bound of eq. (15).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Frequencies, Hz.
    S : numpy.ndarray
        Complex sensitivity (dimensionless).
    e_closed, e_open : numpy.ndarray
        Error per unit hand motion with and without control, Nm/rad.
    W_e : numpy.ndarray
        Performance weight W_e(jw), 1/Nm.

    References
    ----------
    Yu and Zou (2017), Eq. (15), (17)-(20) and Fig. 5.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> r = sensitivity_response(cascade_passivity_rule(p, target), params=p, target=target,
    ...                          weights=si.Weights.paper(p, target),
    ...                          frequency_hz=[0.1, 2.0, 100.0])
    >>> np.round(np.abs(r.S), 3), np.round(r.inverse_weight, 3)
    (array([0.   , 0.193, 1.006]), array([0.012, 0.205, 0.995]))
    """

    frequency_hz: np.ndarray
    S: np.ndarray
    e_closed: np.ndarray
    e_open: np.ndarray
    W_e: np.ndarray

    @property
    def inverse_weight(self) -> np.ndarray:
        """1/``|W_e(jw)|``, the shape ``|S|`` should stay under."""
        return 1.0 / np.abs(self.W_e)

    def design_bound(self, gamma_e: float) -> np.ndarray:
        """``gamma_e / |W_e e_open|``: the bound on ``|S|`` the H-infinity constraint implies.

        Valid where the physical loop equals the design model (a stiffness
        target with W_phi = 1), since ``|W_e e / phi_L| <= gamma_e`` there.

        Parameters
        ----------
        gamma_e : float
            The H-infinity bound of eq. (15), > 0.

        Returns
        -------
        numpy.ndarray
            The bound on ``|S|`` at each frequency of the grid, dimensionless.

        Raises
        ------
        InvalidParameterError
            If ``gamma_e`` is not positive and finite.
        """
        g = finite_float("gamma_e", gamma_e, positive=True)
        return g / np.abs(self.W_e * self.e_open)

    def plot(self, *, gamma_e: float | None = None) -> Figure:
        """``|S|`` against 1/``|W_e|``; see :func:`~sea_impedance.report.plots.plot_sensitivity`.

        Parameters
        ----------
        gamma_e : float, optional
            Also draw :meth:`design_bound` for this H-infinity bound (> 0).

        Returns
        -------
        matplotlib.figure.Figure
            Magnitudes in dB over frequency (Hz).
        """
        from ..report.plots import plot_sensitivity

        return plot_sensitivity(self, gamma_e=gamma_e)


def sensitivity_response(design: DesignLike, *, params: SEAParameters | None = None,
                         target: ImpedanceTarget | None = None, weights: Weights | None = None,
                         frequency_hz: ArrayLike | None = None) -> SensitivityResponse:
    """Sensitivity ``S = e / e_open`` of the matching error to the controller.

    See :class:`SensitivityResponse` for the definition.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or control.TransferFunction
        The design, or a bare controller ``[tau_L, e] -> omega_d`` given with
        ``params``, ``target`` and ``weights``.
    params : SEAParameters, optional
        Override of the design's actuator.
    target : ImpedanceTarget, optional
        Override of the design's target.
    weights : Weights, optional
        Override of the design's weights; ``W_e`` and ``W_phi`` are used.
        Required (here or in the design).
    frequency_hz : array_like, optional
        Frequencies, Hz, positive; default 1000 log-spaced points from
        0.01 Hz to 1 kHz.

    Returns
    -------
    SensitivityResponse
        ``S``, the errors with and without control (Nm/rad) and ``W_e``
        (1/Nm) on ``frequency_hz``.

    Raises
    ------
    InvalidParameterError
        If no weights are given or carried by the design, the frequencies are
        not a 1-D array of positive values, or
        :func:`~sea_impedance.loop.resolve_design` refuses the design.

    References
    ----------
    Yu and Zou (2017), Eq. (15), (17)-(20) and Fig. 5.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> r = sensitivity_response(cascade_passivity_rule(p, target), params=p, target=target,
    ...                          weights=si.Weights.paper(p, target),
    ...                          frequency_hz=[0.1, 2.0, 100.0])
    >>> np.round(r.design_bound(0.033), 3)    # the bound on |S| of gamma_e = 0.033
    array([0.022, 0.378, 1.696])
    """
    parts = resolve_design(design, params=params, target=target, weights=weights)
    W = parts.require_weights("the sensitivity plot (W_e)")
    f = frequency_grid_hz(frequency_hz, (1e-2, 1e3), 1000)
    w = 2 * np.pi * f
    off = control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.zeros((1, 2)))
    responses = []
    e_row = PHYSICAL_OUTPUTS.index("e")
    for k in (parts.controller, off):
        loop = physical_loop(k, params=parts.params, target=parts.target, weights=W)
        responses.append(siso_response((loop.A, loop.B, loop.C, loop.D), 1j * w, output=e_row,
                                       input=0))
    e_closed, e_open = responses
    W_e = siso_response(W.W_e, 1j * w)
    return SensitivityResponse(frequency_hz=f, S=e_closed / e_open, e_closed=e_closed,
                               e_open=e_open, W_e=W_e)
