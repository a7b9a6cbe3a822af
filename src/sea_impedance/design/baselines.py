"""Baseline impedance controllers: what SEA engineers write by hand today.

Three controllers, each a ``control.StateSpace`` with the ports of the
synthesized ones, inputs ``[tau_L, e]`` (measured interaction torque and
tracking error ``e = tau_d - tau_L``, Nm) and output ``omega_d`` (motor
velocity command, rad/s), so that :func:`~sea_impedance.make_design`,
:func:`~sea_impedance.design_metrics`, :func:`~sea_impedance.robust_analysis`
and :func:`~sea_impedance.simulate` take them unchanged. The controller
knows the desired torque as ``tau_d = e + tau_L``.

* :func:`cascade_pi`: a PI torque loop on the torque error with a velocity
  feedforward, around the actuator's own PI velocity loop;
* :func:`cascade_passivity_rule`: the same cascade, no feedforward, with the
  gains of :func:`passivity_rule_gains` (inside :func:`passivity_rule_ki_limit`);
* :func:`dob_torque`: an inner disturbance observer with the nominal model
  ``G1n`` and a Q filter around an outer P/PI torque controller.

Sign conventions are those of :mod:`~sea_impedance.model.plant`:
``tau_L = G1 omega_d + G2 phi_L`` with ``G1`` of eq. (2) and ``G2`` of eq. (3),
``tau_d = -P_d phi_L`` (``-P_d W_phi phi_L`` as implemented), and the rendered
impedance ``Z = tau_L / (-s phi_L)`` (eq. 4).

References
----------
Yu and Zou (2017), eq. (2)-(4), (6)-(7).
H. Vallery, J. Veneman, E. van Asseldonk, R. Ekkelenkamp, M. Buss and
H. van der Kooij, "Compliant actuation of rehabilitation robots", IEEE
Robotics & Automation Magazine 15(3), 60-69, 2008 (velocity-sourced SEA with a
PI torque loop; passivity bounds on its gains).
K. Kong, J. Bae and M. Tomizuka, "Control of rotary series elastic actuator
for ideal force-mode actuation in human-robot interaction applications",
IEEE/ASME Transactions on Mechatronics 14(6), 105-118, 2009 (DOB torque control).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from scipy.linalg import block_diag

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..model.parameters import ImpedanceTarget, SEAParameters

__all__ = ["PassivityRuleGains", "cascade_pi", "cascade_passivity_rule", "dob_torque",
           "passivity_rule_coefficients", "passivity_rule_gains", "passivity_rule_ki_limit"]

INPUTS = ["tau_L", "e"]
OUTPUTS = ["omega_d"]
DEFAULT_FEEDFORWARD_CUTOFF_HZ = 20.0
"""Cut-off of the feedforward's first-order low-pass, Hz (four times the 5 Hz band)."""

_FEEDFORWARD_KINDS = ("kinematic", "deflection", "none")


# --------------------------------------------------------------------------- checks


def _check_plant(params: Any, target: Any) -> tuple[SEAParameters, ImpedanceTarget]:
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(
            f"params must be SEAParameters, got {type(params).__name__}; use "
            "SEAParameters.paper() or SEAParameters(...).")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}; use e.g. "
            "ImpedanceTarget.stiffness(0.6, params).")
    return params, target


def _gain(name: str, what: str, unit: str, value: Any, *, positive: bool = False) -> float:
    label = f"{name} ({what}, {unit})"
    hint = (f"give {name} > 0" if positive else f"give {name} >= 0 (0 switches the term off)")
    return finite_float(label, value, positive=positive, nonnegative=not positive,
                        range_hint=f"{hint}; a negative gain turns the torque feedback positive")


def _frequency_hz(name: str, value: Any) -> float:
    f = finite_float(f"{name} (Hz)", value, positive=True,
                     range_hint=f"give {name} in Hz, greater than zero, e.g. 20")
    if f > 1e4:
        raise InvalidParameterError(
            f"{name} = {f:g} Hz is above 10 kHz, beyond any SEA loop rate; give it in Hz, not "
            "rad/s.")
    return f


def _feedforward_kind(value: Any) -> str:
    if value is True:
        return "kinematic"
    if value is False or value is None:
        return "none"
    if isinstance(value, str) and value in _FEEDFORWARD_KINDS:
        return value
    raise InvalidParameterError(
        f"feedforward must be True, False or one of {list(_FEEDFORWARD_KINDS)}, got {value!r}; "
        "True is 'kinematic' (spring-deflection rate plus hand velocity).")


# --------------------------------------------------------------------------- realization


def _ss(num: Any, den: Any) -> control.StateSpace:
    """A SISO state space of ``num/den`` (polynomials, highest power first).

    With slycot installed, the minimal realization python-control's conversion
    makes then (SLICOT TD04AD on the monic denominator), without building the
    transfer function: a tuner builds a controller per evaluation, and the
    conversion was most of it. Without slycot (or for a static gain, an improper
    ratio or a coefficient that is not finite), python-control's own conversion.
    """
    num_ = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    den_ = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    n = den_.size - 1
    try:
        from slycot import td04ad
    except ImportError:
        td04ad = None
    if td04ad is None or n < 1 or num_.size > den_.size or not np.all(np.isfinite(num_)) \
            or not np.all(np.isfinite(den_)):
        return control.ss(control.tf(np.atleast_1d(np.asarray(num, dtype=float)),
                                     np.atleast_1d(np.asarray(den, dtype=float))))
    coeffs = np.zeros((1, 1, n + 1))
    if num_.size:
        coeffs[0, 0, n + 1 - num_.size:] = num_ / den_[0]
    nr, A, B, C, D = td04ad("C", 1, 1, np.array([n]), (den_ / den_[0]).reshape(1, -1), coeffs,
                            tol=0.0)
    return control.ss(A[:nr, :nr], B[:nr, :1], C[:1, :nr], D[:1, :1], 0)


def _controller(blocks: list[tuple[control.StateSpace | None, list[float]]],
                name: str) -> control.StateSpace:
    """``omega_d = sum_i block_i (route_i . [tau_L, e])``: SISO blocks side by side.

    A route ``[0, 1]`` feeds ``e``, ``[1, 1]`` feeds ``tau_d = e + tau_L``.
    """
    mats = [tuple(np.atleast_2d(np.asarray(m, dtype=float)) for m in (b.A, b.B, b.C, b.D))
            + (np.array([route], dtype=float),) for b, route in blocks if b is not None]
    A = block_diag(*[m[0] for m in mats if m[0].size])
    B = np.vstack([m[1] @ m[4] for m in mats if m[0].size] or [np.zeros((0, 2))])
    C = np.hstack([m[2] for m in mats if m[0].size] or [np.zeros((1, 0))])
    D = sum((m[3] @ m[4] for m in mats), np.zeros((1, 2)))
    return control.ss(A.reshape(B.shape[0], B.shape[0]), B, C, D, inputs=INPUTS,
                      outputs=OUTPUTS, states=[f"k[{i}]" for i in range(B.shape[0])], name=name)


def _pi(kp: float, ki: float) -> control.StateSpace:
    return _ss([kp, ki], [1.0, 0.0]) if ki > 0 else _ss([kp], [1.0])


def _feedforward(params: SEAParameters, target: ImpedanceTarget, kind: str,
                 cutoff_hz: float) -> control.StateSpace | None:
    """The velocity feedforward ``tau_d -> omega_ff`` (see :func:`cascade_pi`)."""
    if kind == "none":
        return None
    tau = 1.0 / (2.0 * math.pi * cutoff_hz)
    Ks = params.K_s
    if kind == "deflection" or (target.K_d == 0.0 and target.B_d == 0.0 and target.M_d == 0.0):
        # s / (K_s (tau s + 1)); a transparent target has tau_d = 0, nothing to reconstruct.
        return _ss([1.0, 0.0], [Ks * tau, Ks])
    if target.K_d == 0.0 and target.B_d == 0.0:
        raise InvalidParameterError(
            f"the kinematic feedforward reconstructs the hand velocity as -s tau_d / P_d, which "
            f"for a pure inertia target (M_d={target.M_d}, B_d=0, K_d=0) integrates tau_d and "
            "drifts; use feedforward='deflection' or feedforward=False, or add K_d or B_d > 0.")
    # s (P_d - K_s) / (K_s (tau s + 1) P_d), P_d = M_d s^2 + B_d s + K_d.
    pd = np.array([target.M_d, target.B_d, target.K_d])
    num = np.polymul([1.0, 0.0], np.polysub(pd, [Ks]))
    den = Ks * np.polymul([tau, 1.0], pd)
    if target.K_d == 0.0:                  # P_d = s (M_d s + B_d): cancel the s exactly
        num, den = num[:-1], den[:-1]
    num, den = np.trim_zeros(num, "f"), np.trim_zeros(den, "f")
    return _ss(num, den)


# --------------------------------------------------------------------------- (a) cascade


def cascade_pi(params: SEAParameters, target: ImpedanceTarget, *, kp: float, ki: float,
               feedforward: bool | str = True,
               feedforward_cutoff_hz: float = DEFAULT_FEEDFORWARD_CUTOFF_HZ
               ) -> control.StateSpace:
    """Cascaded impedance control: PI torque loop plus velocity feedforward.

    Block diagram (the actuator's PI velocity loop ``K_pv, K_iv`` is inside
    ``G1``)::

        phi_L --[-P_d W_phi]--> tau_d --+--> (+) e --[kp + ki/s]--+--> omega_d --> SEA --> tau_L
                                        |     ^ -                 |
                                        |     +----- tau_L        |
                                        +----[F(s)]---------------+ (+)

    ``omega_d = (kp + ki/s) e + F(s) tau_d`` with ``tau_d = e + tau_L``.

    Parameters
    ----------
    params : SEAParameters
        The actuator (its ``K_s`` and the target set the feedforward).
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    kp : float
        Proportional gain of the torque loop, (rad/s)/Nm, >= 0.
    ki : float
        Integral gain of the torque loop, (rad/s^2)/Nm, >= 0.
    feedforward : bool or {"kinematic", "deflection", "none"}
        The velocity feedforward ``F``. To hold ``tau_L = tau_d`` the motor
        angle must be ``phi_A = phi_L + tau_d / K_s``, i.e. move at the hand
        velocity plus the spring-deflection rate. ``"kinematic"`` (or True)
        feeds both: ``F = s (1/K_s - 1/P_d) L(s)``, the hand velocity being
        reconstructed from the desired torque as ``s phi_L = -s tau_d / P_d``
        (exact for ``W_phi = 1``, the hand velocity filtered by ``W_phi``
        otherwise) because the controller's ports carry ``tau_d``, not
        ``phi_L``. ``"deflection"`` feeds the deflection rate only,
        ``F = s L(s) / K_s``; for ``K_d < K_s`` it increases the tracking
        error, as the hand-velocity part it omits has the opposite sign.
        ``"none"`` (or False): no feedforward.
    feedforward_cutoff_hz : float
        Cut-off of the first-order low-pass ``L(s) = 1 / (s / (2 pi f) + 1)``
        that keeps ``F`` proper, Hz; default 20 Hz.

    Returns
    -------
    control.StateSpace
        Inputs ``["tau_L", "e"]`` (Nm), output ``["omega_d"]`` (rad/s).

    Raises
    ------
    InvalidParameterError
        Arguments of the wrong type, negative or non-finite gains or cut-off,
        both gains zero, a kinematic feedforward on a pure inertia target.

    Notes
    -----
    ``tau_L = [G1 (C + F) tau_d + G2 phi_L] / (1 + G1 C)`` with
    ``C = kp + ki/s``: the torque loop ``tau_L / tau_d`` is
    ``G1 (C + F) / (1 + G1 C)`` (eq. 2-3 for G1, G2; Vallery et al. 2008).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0, ki=2000.0)
    >>> K.input_labels, K.output_labels
    (['tau_L', 'e'], ['omega_d'])
    """
    params, target = _check_plant(params, target)
    kp = _gain("kp", "proportional torque gain", "(rad/s)/Nm", kp)
    ki = _gain("ki", "integral torque gain", "(rad/s^2)/Nm", ki)
    if kp == 0.0 and ki == 0.0:
        raise InvalidParameterError(
            "kp and ki are both 0 (no torque feedback): the SEA then runs open loop and its "
            "motor position drifts; give kp > 0, e.g. 100 (rad/s)/Nm.")
    kind = _feedforward_kind(feedforward)
    cutoff = _frequency_hz("feedforward_cutoff_hz", feedforward_cutoff_hz)
    F = _feedforward(params, target, kind, cutoff)
    return _controller([(_pi(kp, ki), [0.0, 1.0]), (F, [1.0, 1.0])], name="cascade_pi")


# --------------------------------------------------------------------------- (b) passivity rule


def passivity_rule_coefficients(params: SEAParameters, target: ImpedanceTarget, kp: float,
                                ki: float) -> tuple[float, float]:
    """The two coefficients of ``Re Z(jw)`` of the PI cascade, ``(c0, c2)``.

    For the cascade of :func:`cascade_pi` without feedforward and a stiffness
    target ``tau_d = -K_d phi_L``, the rendered impedance (eq. 4) is
    ``Z = K_s (s^2 M + K_d P) / (s Q)`` with ``M = J_A s^2 + (b_f + K_pv) s + K_iv``,
    ``P = (K_pv s + K_iv)(kp s + ki)`` and
    ``Q = s^2 (M + K_s) + K_s P``; its real part is::

        Re Z(jw) = K_s w^2 (c0 + c2 w^2) / |Q(jw)|^2,

        c0 = (K_s - K_d) K_iv (K_iv kp - b_f ki) - K_d K_s (K_iv kp + K_pv ki),
        c2 = K_s (b_f + K_pv) + (K_s - K_d) [(b_f + K_pv) K_pv kp - J_A (K_iv kp + K_pv ki)].

    Z is passive (positive real) if and only if ``Q`` is Hurwitz and
    ``c0 >= 0`` and ``c2 >= 0``, since ``c0 + c2 w^2`` is then non-negative
    for every ``w`` and negative somewhere otherwise. Units: 1/s^2 times
    Nm/rad (c0) and kg m^2/s times Nm/rad (c2); only their signs matter.

    Parameters
    ----------
    params : SEAParameters
        The actuator (``J_A``, ``b_f``, ``K_s``, ``K_pv``, ``K_iv``).
    target : ImpedanceTarget
        The target; only its stiffness ``K_d`` (N·m/rad) enters.
    kp : float
        Proportional torque gain, (rad/s)/(N·m), >= 0.
    ki : float
        Integral torque gain, (rad/s^2)/(N·m), >= 0.

    Returns
    -------
    c0, c2 : float
        The coefficients; ``Z`` is passive when both are >= 0 and ``Q`` is Hurwitz.

    Raises
    ------
    InvalidParameterError
        Arguments of the wrong type, a negative or non-finite gain.

    References
    ----------
    Derived for Yu and Zou (2017), Eq. (1)-(4); compare Vallery et al. (2008).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> c0, c2 = passivity_rule_coefficients(p, target, kp=684.2, ki=17557.0)
    >>> c0 > 0, c2 > 0          # the rule's gains: passive
    (True, True)
    >>> c0, c2 = passivity_rule_coefficients(p, target, kp=684.2, ki=70227.0)
    >>> c0 > 0, c2 > 0          # twice the ki limit: not passive at high frequency
    (True, False)
    """
    params, target = _check_plant(params, target)
    kp = _gain("kp", "proportional torque gain", "(rad/s)/Nm", kp)
    ki = _gain("ki", "integral torque gain", "(rad/s^2)/Nm", ki)
    J, b, Ks, Kpv, Kiv = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    Kd = target.K_d
    alpha = Kiv * kp + Kpv * ki
    c0 = (Ks - Kd) * Kiv * (Kiv * kp - b * ki) - Kd * Ks * alpha
    c2 = Ks * (b + Kpv) + (Ks - Kd) * ((b + Kpv) * Kpv * kp - J * alpha)
    return float(c0), float(c2)


def _hurwitz(params: SEAParameters, kp: float, ki: float) -> bool:
    J, b, Ks, Kpv, Kiv = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    Q = [J, b + Kpv, Kiv + Ks + Ks * Kpv * kp, Ks * (Kiv * kp + Kpv * ki), Ks * Kiv * ki]
    if ki == 0.0:
        Q = Q[:-1]          # a root at s = 0 cancels with the PI's own; the rest decides
    roots = np.roots(Q)
    return bool(np.all(roots.real < -1e-12 * max(1.0, float(np.abs(roots).max()))))


def passivity_rule_ki_limit(params: SEAParameters, target: ImpedanceTarget, kp: float) -> float:
    """The largest integral gain ``ki`` for which the PI cascade renders a passive impedance.

    The rule, derived here for this plant (see
    :func:`passivity_rule_coefficients`; the published rule of Vallery et al.
    (2008) could not be consulted, so this is the exact condition for the
    model of :mod:`~sea_impedance.model.plant`, not a transcription). With ``kp``
    fixed, ``c0 >= 0`` and ``c2 >= 0`` are linear in ``ki``:

        low frequencies (c0 >= 0):
            ki / kp <= [(K_s - K_d) K_iv^2 - K_d K_s K_iv] / [(K_s - K_d) K_iv b_f + K_d K_s K_pv]
        high frequencies (c2 >= 0):
            ki <= [K_s (b_f + K_pv) + (K_s - K_d) kp ((b_f + K_pv) K_pv - J_A K_iv)]
                  / ((K_s - K_d) J_A K_pv)

    and the limit is the smaller of the two. For ``K_d = 0`` (the torque
    loop alone, zero desired impedance) they read ``ki / kp <= K_iv / b_f``
    and ``J_A (K_iv kp + K_pv ki) <= (b_f + K_pv)(1 + K_pv kp)``: the integral
    gain of the torque loop is bounded relative to its proportional gain by
    the velocity loop's gains, the motor damping and inertia, the form of the
    bounds Vallery et al. (2008) give for a velocity-sourced SEA. The
    low-frequency condition has a solution ``ki > 0`` only for
    ``K_d < K_s K_iv / (K_iv + K_s)``, slightly below ``K_s``: a stiffness
    above the spring's cannot be rendered passively this way. On the paper's
    platform the high-frequency bound binds for ``K_d = 0.3, 0.6 K_s`` (the
    failure is near 20 Hz), the low-frequency one for ``0.9 K_s``.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        A stiffness target (``B_d = M_d = 0``), ``K_d`` in N·m/rad.
    kp : float
        Proportional torque gain, (rad/s)/Nm, > 0.

    Returns
    -------
    float
        The limit, (rad/s^2)/Nm (the loop must also be stable:
        :func:`passivity_rule_gains` checks it).

    Raises
    ------
    InvalidParameterError
        A damping or inertia target, a ``K_d`` no PI gains render passively, a bad ``kp``.

    References
    ----------
    Derived for Yu and Zou (2017), eq. (1)-(4); compare Vallery et al. (2008).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> round(passivity_rule_ki_limit(p, si.ImpedanceTarget.stiffness(0.6, p), kp=684.2), 1)
    35113.0
    """
    params, target = _check_plant(params, target)
    kp = _gain("kp", "proportional torque gain", "(rad/s)/Nm", kp, positive=True)
    if not target.is_stiffness:
        raise InvalidParameterError(
            f"the passivity rule covers stiffness targets; this one has B_d={target.B_d} "
            f"Nm/(rad/s) and M_d={target.M_d} kg m^2. Check a damping or inertia target with "
            "design_metrics(...).passivity_margin_deg instead.")
    J, b, Ks, Kpv, Kiv = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    Kd = target.K_d
    low_num = kp * ((Ks - Kd) * Kiv ** 2 - Kd * Ks * Kiv)
    if low_num < 0.0 or Kd >= Ks:
        raise InvalidParameterError(
            f"no PI torque gains render K_d = {Kd:.4g} Nm/rad passively on this actuator "
            f"(K_s = {Ks:.4g} Nm/rad, K_iv = {Kiv:.4g} Nm/rad): the low-frequency condition needs "
            f"K_d < K_s K_iv / (K_iv + K_s) = {Ks * Kiv / (Kiv + Ks):.4g} Nm/rad; lower K_d.")
    low_den = (Ks - Kd) * Kiv * b + Kd * Ks * Kpv
    limits = [low_num / low_den if low_den > 0.0 else math.inf]
    high_num = Ks * (b + Kpv) + (Ks - Kd) * kp * ((b + Kpv) * Kpv - J * Kiv)
    high_den = (Ks - Kd) * J * Kpv
    limits.append(high_num / high_den if high_num > 0.0 else -math.inf)
    return float(min(limits))


@dataclass(frozen=True)
class PassivityRuleGains:
    """PI torque gains chosen by the passivity rule of :func:`passivity_rule_ki_limit`.

    Attributes
    ----------
    kp : float
        Proportional gain, (rad/s)/Nm.
    ki : float
        Integral gain, (rad/s^2)/Nm: ``safety_factor * ki_limit``.
    ki_limit : float
        The largest passive integral gain at this ``kp``, (rad/s^2)/Nm.
    safety_factor : float
        Fraction of the limit used (in (0, 1]).
    torque_bandwidth_hz : float
        The torque-loop crossover ``kp K_s / (2 pi)`` the ``kp`` was set for, Hz.

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> g = passivity_rule_gains(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> round(g.kp, 1), round(g.ki / g.ki_limit, 3), round(g.torque_bandwidth_hz, 2)
    (684.2, 0.5, 5.27)
    """

    kp: float
    ki: float
    ki_limit: float
    safety_factor: float
    torque_bandwidth_hz: float


def passivity_rule_gains(params: SEAParameters, target: ImpedanceTarget, *,
                         torque_bandwidth_hz: float | None = None,
                         safety_factor: float = 0.5) -> PassivityRuleGains:
    """The PI torque gains a practitioner would pick from the passivity rule.

    ``kp`` sets the torque-loop crossover: with the velocity loop tracking,
    ``G1 ~ K_s / s`` at low frequency, so ``kp = 2 pi f_t / K_s`` puts the
    crossover of ``kp G1`` at ``f_t``; by default ``f_t`` is half the
    velocity loop's bandwidth ``K_pv / (2 pi J_A)`` (the inner loop faster
    than the outer). ``ki`` is ``safety_factor`` times the largest passive
    value :func:`passivity_rule_ki_limit` allows at that ``kp``.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        A stiffness target with ``K_d`` below the rule's limit.
    torque_bandwidth_hz : float, optional
        The torque-loop crossover ``f_t``, Hz, positive, at most 10 kHz; default
        half the velocity loop's bandwidth ``K_pv / (2 pi J_A)``.
    safety_factor : float
        Fraction of the integral-gain limit, in (0, 1]; default 0.5.

    Returns
    -------
    PassivityRuleGains
        ``kp``, ``ki``, the limit and the choices they were made with.

    Raises
    ------
    InvalidParameterError
        Bad inputs, a target the rule does not cover, gains that are not stable.

    References
    ----------
    Vallery et al. (2008); Yu and Zou (2017), Eq. (2).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> g = passivity_rule_gains(p, si.ImpedanceTarget.stiffness(0.6, p), safety_factor=0.25)
    >>> round(g.ki, 1), round(g.ki_limit, 1)
    (8778.4, 35113.6)
    """
    params, target = _check_plant(params, target)
    safety = finite_float("safety_factor (fraction of the ki limit, 1)", safety_factor,
                          positive=True, range_hint="give a fraction in (0, 1], e.g. 0.5")
    if safety > 1.0:
        raise InvalidParameterError(
            f"safety_factor (fraction of the ki limit) = {safety:g} is above 1, outside the "
            "passivity rule; give a fraction in (0, 1], e.g. 0.5.")
    f_t = (params.K_pv / (2.0 * math.pi * params.J_A) / 2.0 if torque_bandwidth_hz is None
           else _frequency_hz("torque_bandwidth_hz", torque_bandwidth_hz))
    kp = 2.0 * math.pi * f_t / params.K_s
    limit = passivity_rule_ki_limit(params, target, kp)
    if not limit > 0.0:
        raise InvalidParameterError(
            f"at torque_bandwidth_hz = {f_t:.4g} Hz (kp = {kp:.4g} (rad/s)/Nm) the passivity "
            "rule allows no integral action; lower torque_bandwidth_hz.")
    ki = safety * limit
    if not _hurwitz(params, kp, ki):
        raise InvalidParameterError(
            f"the PI cascade with kp = {kp:.4g} (rad/s)/Nm and ki = {ki:.4g} (rad/s^2)/Nm is not "
            f"stable on this actuator; lower torque_bandwidth_hz (now {f_t:.4g} Hz).")
    return PassivityRuleGains(kp=kp, ki=ki, ki_limit=limit, safety_factor=safety,
                              torque_bandwidth_hz=f_t)


def cascade_passivity_rule(params: SEAParameters, target: ImpedanceTarget, *,
                           torque_bandwidth_hz: float | None = None,
                           safety_factor: float = 0.5) -> control.StateSpace:
    """The PI cascade with the gains of :func:`passivity_rule_gains`, without feedforward.

    The rule covers the feedback loop alone, so no feedforward is added (a
    feedforward changes the rendered impedance). See :func:`cascade_pi` for
    the block diagram and the ports.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        A stiffness target with ``K_d`` below the rule's limit.
    torque_bandwidth_hz : float, optional
        The torque-loop crossover, Hz; default half the velocity loop's bandwidth
        (see :func:`passivity_rule_gains`).
    safety_factor : float
        Fraction of the integral-gain limit, in (0, 1]; default 0.5.

    Returns
    -------
    control.StateSpace
        Inputs ``["tau_L", "e"]`` (N·m), output ``["omega_d"]`` (rad/s), named
        ``"cascade_passivity_rule"``.

    Raises
    ------
    InvalidParameterError
        From :func:`passivity_rule_gains`: bad inputs, a target the rule does not
        cover, gains that are not stable.

    References
    ----------
    Vallery et al. (2008); Yu and Zou (2017), Eq. (2)-(4).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> K = cascade_passivity_rule(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> K.name, K.nstates
    ('cascade_passivity_rule', 1)
    """
    gains = passivity_rule_gains(params, target, torque_bandwidth_hz=torque_bandwidth_hz,
                                 safety_factor=safety_factor)
    K = cascade_pi(params, target, kp=gains.kp, ki=gains.ki, feedforward=False)
    return control.ss(K.A, K.B, K.C, K.D, inputs=INPUTS, outputs=OUTPUTS,
                      name="cascade_passivity_rule")


# --------------------------------------------------------------------------- (c) DOB


def dob_torque(params: SEAParameters, target: ImpedanceTarget, *, q_bandwidth_hz: float,
               kp: float, ki: float = 0.0, nominal: SEAParameters | None = None
               ) -> control.StateSpace:
    """Disturbance-observer torque control (Kong, Bae and Tomizuka 2009).

    Block diagram::

                      e                    u_c           omega_d
        tau_d --(+)------[C = kp + ki/s]------(+)-----+-----------> SEA ----+--> tau_L
                 ^ -                           ^ -    |   (G1, G2 phi_L)    |
                 |                             |      +--[Q]---(-)          |
                 |                             +-- d_hat <-----(+)          |
                 |                                              ^           |
                 |                                              +-[Q G1n^-1]+
                 +----------------------------------------------------------+

    ``omega_d = u_c - d_hat`` with ``d_hat = Q G1n^-1 tau_L - Q omega_d``:
    the observer estimates, as a velocity disturbance, all by which the
    measured torque departs from the nominal model ``G1n`` (eq. 2 with the
    ``nominal`` parameters): the hand motion ``G2 phi_L``, friction, model
    error. Solved, ``omega_d = [C e - Q G1n^-1 tau_L] / (1 - Q)``, and on the
    nominal plant exactly ``tau_L = G1n u_c + (1 - Q) G2 phi_L``: the response
    to the outer command is the nominal model's and the hand motion is
    rejected by ``|1 - Q|``; on another plant this holds inside the Q band.

    ``Q = w_q^2 / (s + w_q)^2`` (critically damped) has relative degree 2,
    that of ``G1n``, so ``Q G1n^-1`` is proper. ``1 / (1 - Q) =
    (s + w_q)^2 / (s (s + 2 w_q))`` integrates (``Q(0) = 1``), and its ``s``
    cancels the pole of ``G1n`` at the origin exactly, which the realization
    uses: ``Q G1n^-1 / (1 - Q) = w_q^2 (J s^2 + (b + K_pv) s + K_iv + K_s)
    / (K_s (K_pv s + K_iv)(s + 2 w_q))``.

    Parameters
    ----------
    params : SEAParameters
        The actuator; also the nominal model unless ``nominal`` is given.
    target : ImpedanceTarget
        The desired impedance (checked; the controller sees it through ``e``).
    q_bandwidth_hz : float
        Corner frequency of Q, ``w_q / (2 pi)``, Hz.
    kp : float
        Proportional gain of the outer torque controller, (rad/s)/Nm, >= 0.
    ki : float
        Integral gain of the outer torque controller, (rad/s^2)/Nm, >= 0;
        default 0 (a P controller; ``1/(1-Q)`` already integrates).
    nominal : SEAParameters, optional
        The nominal model ``G1n`` of the observer; default ``params``.

    Returns
    -------
    control.StateSpace
        Inputs ``["tau_L", "e"]`` (Nm), output ``["omega_d"]`` (rad/s).

    Raises
    ------
    InvalidParameterError
        Arguments of the wrong type, a negative or non-finite gain or Q bandwidth.

    References
    ----------
    Kong, Bae and Tomizuka (2009); Yu and Zou (2017), eq. (2)-(3).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> K = dob_torque(p, si.ImpedanceTarget.stiffness(0.6, p), q_bandwidth_hz=10.0, kp=300.0)
    >>> K.nstates
    4
    """
    params, target = _check_plant(params, target)
    nominal = params if nominal is None else nominal
    if not isinstance(nominal, SEAParameters):
        raise InvalidParameterError(
            f"nominal must be SEAParameters or None, got {type(nominal).__name__}.")
    wq = 2.0 * math.pi * _frequency_hz("q_bandwidth_hz", q_bandwidth_hz)
    kp = _gain("kp", "proportional torque gain", "(rad/s)/Nm", kp)
    ki = _gain("ki", "integral torque gain", "(rad/s^2)/Nm", ki)
    J, b, Ks, Kpv, Kiv = nominal.J_A, nominal.b_f, nominal.K_s, nominal.K_pv, nominal.K_iv
    on_tau_L = _ss(-wq ** 2 * np.array([J, b + Kpv, Kiv + Ks]),
                   Ks * np.polymul([Kpv, Kiv], [1.0, 2.0 * wq]))
    # C / (1 - Q) = (kp s + ki)(s + w_q)^2 / (s^2 (s + 2 w_q)), or kp (s + w_q)^2 / (s (s + 2 w_q)).
    square = np.polymul([1.0, wq], [1.0, wq])
    if ki > 0.0:
        on_e = _ss(np.polymul([kp, ki], square), np.polymul([1.0, 0.0, 0.0], [1.0, 2.0 * wq]))
    elif kp > 0.0:
        on_e = _ss(kp * square, np.polymul([1.0, 0.0], [1.0, 2.0 * wq]))
    else:
        on_e = _ss([0.0], [1.0])
    return _controller([(on_tau_L, [1.0, 0.0]), (on_e, [0.0, 1.0])], name="dob_torque")
