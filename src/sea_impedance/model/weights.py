"""Weighting functions of the impedance-matching problem.

References
----------
Yu and Zou (2017), Section 3.2, Eq. (17)-(20) for W_e and Table 1 for the
values; the spec-based factory follows the idea of MATLAB's ``makeweight``.
"""

from __future__ import annotations

import math
import reprlib
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from .._validation import finite_float
from ..errors import InvalidParameterError, WeightError
from .paper import TABLE_1_WEIGHTS as _T1
from .parameters import PAPER_PLATFORM, ImpedanceTarget, SEAParameters

__all__ = ["Weights", "performance_weight", "lowpass", "makeweight", "as_weight",
           "bandwidth_ratio", "velocity_loop_frequency", "scaled_bandwidths"]


def velocity_loop_frequency(params: SEAParameters) -> float:
    """The natural frequency of the actuator's velocity loop with its spring, rad/s.

    ``sqrt((K_iv + K_s) / J_A)``: the modulus of the pole pair of G1 (plant.py,
    Eq. 2), 44.9 rad/s on the paper's platform.

    Parameters
    ----------
    params : SEAParameters
        The actuator (``K_iv`` N·m/rad, ``K_s`` N·m/rad, ``J_A`` kg·m²).

    Returns
    -------
    float
        The natural frequency, rad/s.

    References
    ----------
    Yu & Zou (2017), Eq. (2) (the denominator of G1).

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.weights import velocity_loop_frequency
    >>> round(velocity_loop_frequency(SEAParameters.paper()), 2)
    44.95
    """
    return math.sqrt((params.K_iv + params.K_s) / params.J_A)


def scaled_bandwidths(scale: float) -> dict[str, float]:
    """Table 1's W_e bandwidth and W_phi cutoff times ``scale``, by the keywords of :meth:`Weights.paper`.

    The two move together (W_phi stays as far above W_e).

    Parameters
    ----------
    scale : float
        The factor, dimensionless (not checked; e.g. :func:`bandwidth_ratio`).

    Returns
    -------
    dict of str to float
        ``{"omega_0": 60 scale, "W_phi_cutoff": 500 scale}``, rad/s.

    References
    ----------
    Yu & Zou (2017), Table 1 (``omega_0 = 60`` rad/s) and Section 4
    (``W_phi = (500/(s+500))^2``).

    Examples
    --------
    >>> from sea_impedance.model.weights import scaled_bandwidths
    >>> scaled_bandwidths(2.0)
    {'omega_0': 120.0, 'W_phi_cutoff': 1000.0}
    """
    return {"omega_0": _T1["omega_0"] * scale, "W_phi_cutoff": _T1["W_phi_cutoff"] * scale}


def bandwidth_ratio(params: SEAParameters) -> float:
    """How much faster the actuator is than the paper's platform.

    :func:`velocity_loop_frequency` over the paper's 44.9 rad/s (1 on the
    paper's platform).

    Parameters
    ----------
    params : SEAParameters
        The actuator.

    Returns
    -------
    float
        The ratio, dimensionless.

    Examples
    --------
    An actuator whose velocity loop has a natural frequency of 100 rad/s:

    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.weights import bandwidth_ratio
    >>> round(bandwidth_ratio(SEAParameters.paper().replace(
    ...     J_A=0.05, K_s=300.0, K_iv=200.0)), 3)
    2.225
    """
    return velocity_loop_frequency(params) / velocity_loop_frequency(PAPER_PLATFORM)



# What each weight of the paper's Fig. 4 acts on, with its unit (for messages).
_WEIGHT_ROLES = {
    "W_e": "on the impedance error e, 1/Nm",
    "W_u": "on the velocity command omega_d, 1/(rad/s)",
    "W_d": "scale of the disturbance d, rad/s",
    "W_n": "scale of the sensor noise n, rad",
    "W_phi": "shaping of the hand motion phi_L, dimensionless",
}


def _not_a_weight(label: str, value: Any) -> WeightError:
    """The error for a value that is neither a real gain nor an LTI system."""
    kinds = "a number, control.TransferFunction or control.StateSpace"
    if isinstance(value, str | bytes):
        try:
            float(value)
        except ValueError:
            fix = "give a gain such as 0.1, or an LTI system"
        else:
            fix = "write it without quotes"
        return WeightError(f"{label} must be {kinds}, got the string {value!r}; {fix}.")
    if value is None:
        return WeightError(f"{label} must be {kinds}, got None; give a gain such as 0.1, or an "
                           "LTI system.")
    if isinstance(value, complex | np.complexfloating):
        return WeightError(f"{label} must be {kinds}, got the complex number {value!r}; give a "
                           "real gain.")
    return WeightError(f"{label} must be {kinds}, got {reprlib.repr(value)} of type "
                       f"{type(value).__name__}; give a single gain such as 0.1, or a SISO LTI "
                       "system.")


def as_weight(name: str, value: float | control.TransferFunction | control.StateSpace
              ) -> control.StateSpace:
    """Convert a number, TransferFunction or StateSpace into a validated SISO weight.

    The weight must be proper, stable (all poles in the open left half plane),
    finite and non-zero. A number becomes a static gain, a TransferFunction
    its ``tf2ss`` realization; a StateSpace keeps its realization as given
    (no reduction, which could drop a slow pole), so all its poles must be
    stable.

    Parameters
    ----------
    name : str
        The weight's name for the messages; ``W_e``, ``W_u``, ``W_d``,
        ``W_n`` and ``W_phi`` are also told by their role and unit.
    value : float, control.TransferFunction or control.StateSpace
        The weight: a nonzero real gain (not a boolean or a string), or a
        continuous-time SISO LTI system.

    Returns
    -------
    control.StateSpace
        The validated weight (SISO, continuous-time).

    Raises
    ------
    WeightError
        If ``value`` is a boolean, a string, None, complex or of another type;
        a zero, NaN or infinite gain; not SISO; not continuous-time; improper;
        with non-finite coefficients or matrix entries; with a pole in the
        closed right half plane; or identically zero.

    Examples
    --------
    >>> import control
    >>> from sea_impedance.model.weights import as_weight
    >>> w = as_weight("W_u", 1 / 44)
    >>> w.nstates, round(float(w.D[0, 0]), 5)
    (0, 0.02273)
    >>> as_weight("W_e", control.tf([1.0], [1.0, -1.0]))
    Traceback (most recent call last):
    ...
    sea_impedance.errors.WeightError: weight W_e is not stable: pole at 1 rad/s. ...
    """
    label = f"weight {name} ({_WEIGHT_ROLES[name]})" if name in _WEIGHT_ROLES else f"weight {name}"
    if isinstance(value, bool):
        raise WeightError(f"{label} must be a number or an LTI system, got {value!r}; give a gain "
                          "such as 0.1, not True or False.")
    if isinstance(value, int | float | np.integer | np.floating):
        try:
            gain = finite_float(label, value)
        except InvalidParameterError as exc:
            raise WeightError(str(exc)) from None
        if gain == 0.0:
            raise WeightError(f"{label} is zero; a zero weight removes its signal from the "
                              "problem. Give a positive gain.")
        return control.ss([], [], [], [[gain]])
    if isinstance(value, control.TransferFunction):
        if value.ninputs != 1 or value.noutputs != 1:
            raise WeightError(f"weight {name} must be SISO, got {value.noutputs}x{value.ninputs}.")
        num = np.trim_zeros(np.atleast_1d(np.asarray(value.num[0][0], dtype=float)), "f")
        den = np.trim_zeros(np.atleast_1d(np.asarray(value.den[0][0], dtype=float)), "f")
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
            raise WeightError(f"weight {name} has non-finite coefficients (numerator "
                              f"{num.tolist()}, denominator {den.tolist()}); give finite ones.")
        if num.size > den.size:
            raise WeightError(
                f"weight {name} is improper (numerator degree {num.size - 1} > denominator "
                f"degree {den.size - 1}); add poles, e.g. multiply by lowpass(cutoff, order)."
            )
        value = control.tf2ss(value)
    if not isinstance(value, control.StateSpace):
        raise _not_a_weight(label, value)
    if value.ninputs != 1 or value.noutputs != 1:
        raise WeightError(f"weight {name} must be SISO, got {value.noutputs}x{value.ninputs}.")
    if not value.isctime():
        raise WeightError(f"weight {name} must be continuous-time (dt=0), got dt={value.dt}.")
    mats = [np.asarray(m, dtype=float) for m in (value.A, value.B, value.C, value.D)]
    if not all(np.all(np.isfinite(m)) for m in mats):
        raise WeightError(f"weight {name} has non-finite entries in its A, B, C or D matrix; give "
                          "finite ones.")
    # The realization is kept as given (a rank-revealing reduction on unscaled
    # matrices can silently drop a slow pole); every one of its poles must be stable.
    sys = control.ss(*mats)
    if sys.nstates:
        poles = np.linalg.eigvals(sys.A) if sys.nstates else np.array([])
        if poles.size and np.max(poles.real) >= 0.0:
            worst = poles[np.argmax(poles.real)]
            raise WeightError(
                f"weight {name} is not stable: pole at {worst:.4g} rad/s. Weights must have all "
                "poles in the open left half plane; move integrators to a small negative value, "
                "e.g. s + 1e-3 instead of s."
            )
    if np.allclose(sys.D, 0.0) and (sys.nstates == 0 or np.allclose(sys.C, 0.0)):
        raise WeightError(f"weight {name} is identically zero.")
    return sys


def performance_weight(epsilon: float, M: float, omega_0: float) -> control.StateSpace:
    """W_e(s) = (s/M + omega_0) / (s + omega_0 epsilon), the paper's Eq. (20).

    ``|W_e|`` is ``1/epsilon`` at low frequency and ``1/M`` at high
    frequency, so that ``|W_e S| <= 1`` asks ``|S| <= epsilon`` below
    ``omega_0`` and ``|S| <= M`` above (Eq. 17-19).

    Parameters
    ----------
    epsilon : float
        Desired steady-state error ratio (``|W_e(0)|`` = 1/epsilon), dimensionless,
        > 0 (Table 1: 0.005).
    M : float
        Desired peak sensitivity (``|W_e(inf)|`` = 1/M), dimensionless, > 0
        (Table 1: 1).
    omega_0 : float
        Desired bandwidth, rad/s, > 0 (Table 1: 60).

    Returns
    -------
    control.StateSpace
        First-order SISO weight, one state.

    Raises
    ------
    InvalidParameterError
        If ``epsilon``, ``M`` or ``omega_0`` is not a finite positive number.

    References
    ----------
    Yu & Zou (2017), Eq. (17)-(20) and Table 1; K. Zhou and J. C. Doyle,
    *Essentials of Robust Control*, Prentice Hall, 1998 (the sensitivity
    specification the paper follows).

    Examples
    --------
    >>> from sea_impedance import performance_weight
    >>> W_e = performance_weight(0.005, 1.0, 60.0)
    >>> [round(float(abs(W_e(s))), 3) for s in (0j, 1e9j)]  # 1/epsilon, 1/M
    [200.0, 1.0]
    """
    eps = finite_float("epsilon (W_e low-frequency error ratio, dimensionless)", epsilon,
                       positive=True, range_hint="give a small positive ratio, e.g. 0.005 as "
                                                 "in the paper (|W_e(0)| = 1/epsilon)")
    peak = finite_float("M (W_e peak sensitivity, dimensionless)", M, positive=True,
                        range_hint="give the allowed peak, e.g. 1.0 as in the paper "
                                   "(|W_e(inf)| = 1/M)")
    w0 = finite_float("omega_0 (W_e bandwidth, rad/s)", omega_0, positive=True,
                      range_hint="give the bandwidth in rad/s, e.g. 60 as in the paper")
    return control.ss(control.tf([1.0 / peak, w0], [1.0, w0 * eps]))


def lowpass(cutoff: float, order: int = 2) -> control.StateSpace:
    """(cutoff / (s + cutoff))^order, e.g. the paper's W_phi = (500/(s+500))^2.

    Parameters
    ----------
    cutoff : float
        Corner frequency, rad/s, > 0.
    order : int
        Number of first-order factors, 0 to 8 (default 2; 0 gives the gain 1).
        The relative degree of the filter.

    Returns
    -------
    control.StateSpace
        SISO, unit DC gain, ``order`` states.

    Raises
    ------
    InvalidParameterError
        If ``cutoff`` is not a finite positive number.
    WeightError
        If ``order`` is not an integer from 0 to 8.

    References
    ----------
    Yu & Zou (2017), Section 4 (``W_phi = (500/(s+500))^2`` for the general
    target).

    Examples
    --------
    >>> from sea_impedance import lowpass
    >>> W_phi = lowpass(500.0, 2)
    >>> W_phi.nstates, round(float(abs(W_phi(500j))), 3)
    (2, 0.5)
    """
    wc = finite_float("low-pass cutoff (rad/s)", cutoff, positive=True,
                      range_hint="give the cutoff in rad/s, e.g. 500 as for the paper's W_phi")
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 0 <= order <= 8:
        raise WeightError(f"low-pass order must be an integer from 0 to 8, got {order!r}.")
    if order == 0:
        return control.ss([], [], [], [[1.0]])
    first = control.tf([wc], [1.0, wc])
    tf = first
    for _ in range(int(order) - 1):
        tf = tf * first
    return control.ss(tf)


def makeweight(dc_gain: float, crossover: tuple[float, float], hf_gain: float,
               order: int = 1) -> control.StateSpace:
    """A weight from engineering specifications (as MATLAB's ``makeweight``).

    The weight is the ``order``-th power of ``(k_inf s + k_0 a) / (s + a)``,
    ``k_0`` and ``k_inf`` the ``order``-th roots of ``dc_gain`` and
    ``hf_gain``, and ``a`` placed so that ``|W(j frequency)| = gain``.

    Parameters
    ----------
    dc_gain : float
        ``|W(0)|``, absolute (not dB), > 0.
    crossover : (frequency, gain)
        Frequency in rad/s where ``|W|`` equals ``gain``; ``gain`` must lie strictly
        between ``dc_gain`` and ``hf_gain``.
    hf_gain : float
        ``|W(inf)|``, absolute (not dB), > 0.
    order : int
        Order of the weight (1 to 4, default 1); higher orders give a steeper
        transition.

    Returns
    -------
    control.StateSpace
        SISO, ``order`` states.

    Raises
    ------
    InvalidParameterError
        If a gain or the crossover frequency is not a finite positive number.
    WeightError
        If ``crossover`` is not a pair, its gain does not lie strictly between
        ``dc_gain`` and ``hf_gain``, or ``order`` is not an integer from 1 to 4.

    Examples
    --------
    >>> from sea_impedance import makeweight
    >>> W = makeweight(100.0, (10.0, 1.0), 0.1)
    >>> [round(float(abs(W(s))), 3) for s in (0j, 10j, 1e9j)]  # |W| at 0, 10 rad/s, inf
    [100.0, 1.0, 0.1]
    """
    absolute = "give an absolute gain greater than zero (not in dB)"
    g0 = finite_float("makeweight dc_gain (|W(0)|)", dc_gain, positive=True, range_hint=absolute)
    ginf = finite_float("makeweight hf_gain (|W(inf)|)", hf_gain, positive=True,
                        range_hint=absolute)
    try:
        freq, gain = crossover
    except (TypeError, ValueError):
        raise WeightError(f"crossover must be a pair (frequency_rad_s, gain), got {crossover!r}.") from None
    wc = finite_float("makeweight crossover frequency (rad/s)", freq, positive=True)
    gc = finite_float("makeweight crossover gain", gain, positive=True, range_hint=absolute)
    if not (min(g0, ginf) < gc < max(g0, ginf)):
        raise WeightError(
            f"makeweight crossover gain {gc} must lie strictly between dc_gain {g0} and "
            f"hf_gain {ginf}."
        )
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 1 <= order <= 4:
        raise WeightError(f"makeweight order must be an integer from 1 to 4, got {order!r}.")
    n = int(order)
    k0, kinf, kc = g0 ** (1.0 / n), ginf ** (1.0 / n), gc ** (1.0 / n)
    a = wc * np.sqrt((kc**2 - kinf**2) / (k0**2 - kc**2))
    first = control.tf([kinf, k0 * a], [1.0, a])
    tf = first
    for _ in range(n - 1):
        tf = tf * first
    return control.ss(tf)


@dataclass(frozen=True)
class Weights:
    """The five weights of the paper's Fig. 4, each a validated SISO StateSpace.

    Each may be given as a number, a ``control.TransferFunction`` or a
    ``control.StateSpace``; it is stored as the StateSpace :func:`as_weight`
    makes of it (the fields are annotated with that stored type).

    Attributes
    ----------
    W_e : control.StateSpace
        Weight on the impedance-matching error e (1/(N·m)).
    W_u : control.StateSpace
        Weight on the velocity command omega_d (1/(rad/s)).
    W_d : control.StateSpace
        Scale of the input disturbance d (rad/s per unit).
    W_n : control.StateSpace
        Scale of the sensor noise n (rad per unit).
    W_phi : control.StateSpace
        Shaping of the hand motion phi_L (1 or a low-pass, dimensionless;
        default 1); must have relative degree 2 when M_d > 0 and 1 when
        B_d > 0 so that P_d W_phi is proper.

    Raises
    ------
    WeightError
        If a weight is refused by :func:`as_weight` (not a number or SISO LTI
        system, zero, improper, unstable, not finite).

    See Also
    --------
    Weights.paper : Table 1's weights.
    Weights.for_actuator : The weights a design uses when it is given none.

    References
    ----------
    Yu & Zou (2017), Fig. 4, Section 3.2 and Table 1.

    Examples
    --------
    >>> from sea_impedance import Weights, performance_weight
    >>> w = Weights(W_e=performance_weight(0.005, 1.0, 60.0), W_u=1 / 44, W_d=0.1, W_n=0.1)
    >>> type(w.W_u).__name__, w.W_phi.nstates
    ('StateSpace', 0)
    """

    # Annotated with the stored type; a number or a TransferFunction is accepted too and
    # converted in __post_init__.
    W_e: control.StateSpace
    W_u: control.StateSpace
    W_d: control.StateSpace
    W_n: control.StateSpace
    W_phi: control.StateSpace = 1.0

    def __post_init__(self) -> None:
        for name in ("W_e", "W_u", "W_d", "W_n", "W_phi"):
            object.__setattr__(self, name, as_weight(name, getattr(self, name)))

    @classmethod
    def paper(cls, params: SEAParameters | None = None, target: ImpedanceTarget | None = None,
              *, epsilon: float = _T1["epsilon"], M: float = _T1["M"],
              omega_0: float = _T1["omega_0"], W_d: float = _T1["W_d"],
              W_n: float = _T1["W_n"], W_phi_cutoff: float = _T1["W_phi_cutoff"]) -> Weights:
        """The paper's Table 1 weights, any of them changed by keyword.

        The defaults are :data:`~sea_impedance.model.paper.TABLE_1_WEIGHTS`.
        W_u is the reciprocal of ``params.velocity_limit`` (44 rad/s in the
        paper); W_phi is 1 for a pure stiffness target and
        ``(c/(s+c))^2``, ``c = W_phi_cutoff`` (500 rad/s), otherwise.

        Parameters
        ----------
        params : SEAParameters or None
            The actuator, for W_u (default None: the paper's platform).
        target : ImpedanceTarget or None
            The desired impedance, for W_phi (default None: W_phi = 1).
        epsilon : float
            W_e's low-frequency error ratio, dimensionless, > 0 (default 0.005).
        M : float
            W_e's peak sensitivity, dimensionless, > 0 (default 1).
        omega_0 : float
            W_e's bandwidth, rad/s, > 0 (default 60).
        W_d : float
            Scale of the disturbance d, rad/s (default 0.1).
        W_n : float
            Scale of the sensor noise n, rad (default 0.1).
        W_phi_cutoff : float
            Cutoff of W_phi's second-order low-pass, rad/s, > 0 (default 500;
            unused for a pure stiffness target).

        Returns
        -------
        Weights
            W_e of :func:`performance_weight`, ``W_u = 1 / velocity_limit``,
            W_d, W_n, and W_phi.

        Raises
        ------
        WeightError
            If ``params`` or ``target`` is of the wrong type, or W_d or W_n is
            not a nonzero finite gain.
        InvalidParameterError
            If ``epsilon``, ``M``, ``omega_0`` or (for a target with damping or
            inertia) ``W_phi_cutoff`` is not a finite positive number.

        References
        ----------
        Yu & Zou (2017), Eq. (20), Table 1 and Section 4.

        Examples
        --------
        >>> from sea_impedance import ImpedanceTarget, Weights
        >>> general = ImpedanceTarget(K_d=0.04, B_d=0.003, M_d=6.9e-5)
        >>> Weights.paper().W_phi.nstates, Weights.paper(target=general).W_phi.nstates
        (0, 2)
        """
        params = params if params is not None else SEAParameters.paper()
        if not isinstance(params, SEAParameters):
            raise WeightError(f"params must be SEAParameters or None, got {type(params).__name__}.")
        if target is not None and not isinstance(target, ImpedanceTarget):
            raise WeightError(f"target must be an ImpedanceTarget or None, got "
                              f"{type(target).__name__}.")
        w_phi: Any = (1.0 if (target is None or target.is_stiffness)
                      else lowpass(W_phi_cutoff, 2))
        return cls(W_e=performance_weight(epsilon, M, omega_0), W_u=1.0 / params.velocity_limit,
                   W_d=W_d, W_n=W_n, W_phi=w_phi)

    @classmethod
    def for_actuator(cls, params: SEAParameters, target: ImpedanceTarget | None = None,
                     **table: float) -> Weights:
        """The weights a design uses when it is given none: the one rule of every default.

        On the paper's platform, :meth:`paper`'s (Table 1). On another actuator, Table 1's
        shapes scaled to its own bandwidth: W_e's bandwidth ``omega_0`` and W_phi's cutoff
        are Table 1's 60 and 500 rad/s times :func:`bandwidth_ratio` (the actuator's
        velocity-loop natural frequency over the paper's 44.9 rad/s), so that the error is
        weighed over the same share of what the actuator can follow (the tracking error
        of the mixed design goes as ``1 / omega_0``: on a 300 Nm/rad SEA at K_d = 0.5 K_s,
        28 % of the desired torque with 60 rad/s, 14 % scaled). W_u is
        ``1 / params.velocity_limit``; W_e's ``epsilon`` and ``M``, W_d and W_n are Table
        1's (they are set against a unit hand motion, not against the actuator's
        torques). ``table`` sets any of
        :data:`~sea_impedance.model.paper.TABLE_1_WEIGHTS` by its keyword instead.

        Parameters
        ----------
        params : SEAParameters
            The actuator.
        target : ImpedanceTarget or None
            The desired impedance, for W_phi (default None: W_phi = 1).
        **table : float
            Keywords of :meth:`paper` (``epsilon``, ``M``, ``omega_0`` in
            rad/s, ``W_d`` in rad/s, ``W_n`` in rad, ``W_phi_cutoff`` in rad/s)
            that replace the defaults, scaled ones included.

        Returns
        -------
        Weights
            The weights.

        Raises
        ------
        WeightError
            If ``params`` is not an :class:`SEAParameters`, a keyword of
            ``table`` is not one of Table 1's, or :meth:`paper` refuses a value.
        InvalidParameterError
            If :meth:`paper` refuses ``epsilon``, ``M``, ``omega_0`` or
            ``W_phi_cutoff``.

        See Also
        --------
        bandwidth_ratio, scaled_bandwidths

        Examples
        --------
        >>> from sea_impedance import SEAParameters, Weights
        >>> w = Weights.for_actuator(SEAParameters.paper().replace(velocity_limit=6.0))
        >>> round(float(w.W_u.D[0, 0]), 4)
        0.1667
        """
        if not isinstance(params, SEAParameters):
            raise WeightError(f"params must be SEAParameters, got {type(params).__name__}.")
        unknown = sorted(set(table) - set(_T1))
        if unknown:
            raise WeightError(f"unknown Table 1 weight(s) {unknown}; use "
                              f"{', '.join(_T1)}.")
        if params != PAPER_PLATFORM:
            table = {**scaled_bandwidths(bandwidth_ratio(params)), **table}
        return cls.paper(params, target, **table)

    def replace(self, **changes: float | control.TransferFunction | control.StateSpace
                ) -> Weights:
        """A copy with some weights changed (validated again).

        Parameters
        ----------
        **changes : float, control.TransferFunction or control.StateSpace
            New weights by name (``W_e``, ``W_u``, ``W_d``, ``W_n``, ``W_phi``).

        Returns
        -------
        Weights
            The changed copy; ``self`` is unchanged.

        Raises
        ------
        WeightError
            If a keyword is not a weight's name, or :func:`as_weight` refuses a
            new value.
        """
        fields = {n: getattr(self, n) for n in ("W_e", "W_u", "W_d", "W_n", "W_phi")}
        unknown = set(changes) - set(fields)
        if unknown:
            raise WeightError(f"unknown weight(s) {sorted(unknown)}; use W_e, W_u, W_d, W_n, W_phi.")
        fields.update(changes)
        return Weights(**fields)
