"""The closed loop's figures from its frequency responses: written once, used by all.

At a point ``lam`` (``s = j omega``, or ``z`` of the sampled loop), with the SEA's
``G1`` (velocity command to ``tau_L``) and ``G2`` (hand position to ``tau_L``),
the controller's channels ``K_tau`` and ``K_e`` (``omega_d = K_tau tau_L + K_e e``),
the desired torque ``tau_d`` per unit hand position and a delay factor ``D``
(``exp(-s T)``, ``z^-1`` or 1):

    L = G1 D (K_e - K_tau),    S = 1 / (1 + L),
    tau_L = S (G1 D K_e tau_d + G2),    e = tau_d - tau_L,
    omega_d = K_tau tau_L + K_e e,       Z = tau_L / (-s)      (paper eq. 2-4),

and the passivity margin of ``Z`` is ``90 - |phase Z|`` degrees, evaluated as
``atan2(Re Z, |Im Z|)``, which keeps its accuracy where the phase is near
+-90 degrees (a stiffness). Every function broadcasts over its arguments, so one
call evaluates a grid of frequencies over a set of models.

References
----------
Yu and Zou (2017), eq. (2)-(4); N. Hogan (1988) for passivity as a phase
within +-90 degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..model.motion_lines import motion_peak, motion_rms

__all__ = ["LoopFigures", "close_loop", "motion_peak", "motion_rms", "passivity_margin_deg",
           "rendered_impedance_of", "sensitivity"]


def sensitivity(loop_gain: ArrayLike) -> np.ndarray:
    """The sensitivity at the plant input, ``S = 1 / (1 + L)``.

    Parameters
    ----------
    loop_gain : array_like of complex
        The loop gain ``L = G1 D (K_e - K_tau)`` at the points, dimensionless.

    Returns
    -------
    numpy.ndarray
        ``S``, complex, dimensionless, of the shape of ``loop_gain``.

    Examples
    --------
    >>> sensitivity([1.0, 1j])
    array([0.5+0.j , 0.5-0.5j])
    """
    return 1.0 / (1.0 + np.asarray(loop_gain))


def passivity_margin_deg(Z: ArrayLike) -> np.ndarray:
    """The passivity margin of an impedance, ``90 - |phase Z|`` in degrees.

    Positive where ``Z`` is passive (positive real part), negative where it is
    not. Evaluated as ``atan2(Re Z, |Im Z|)``, exact to round-off at +-90
    degrees (a pure stiffness or inertia).

    Parameters
    ----------
    Z : array_like of complex
        The impedance at the points, N·m/(rad/s).

    Returns
    -------
    numpy.ndarray
        The margin, degrees, in [-90, 90], of the shape of ``Z``.

    References
    ----------
    J. E. Colgate and N. Hogan, "Robust control of dynamically interacting
    systems", Int. J. Control 48(1), 65-88, 1988 (a passive port's impedance is
    positive real); Yu and Zou (2017), Section 4.2 (relaxed passivity: the phase
    of ``Z`` within [-90, 90] degrees in the low-frequency band).

    Examples
    --------
    >>> passivity_margin_deg([1 + 1j, 1 - 1j, -1.0])
    array([ 45.,  45., -90.])
    """
    Z = np.asarray(Z)
    return np.degrees(np.arctan2(Z.real, np.abs(Z.imag)))


def rendered_impedance_of(tau_L: ArrayLike, s: ArrayLike) -> np.ndarray:
    """The rendered impedance ``Z = tau_L / (-s phi_L)`` from the torque per unit hand position.

    The hand pushes the spring from the load side, hence the sign (paper eq. 4).

    Parameters
    ----------
    tau_L : array_like of complex
        The interaction torque per unit hand position, N·m/rad.
    s : array_like of complex
        The points ``s = j omega``, rad/s; broadcast against ``tau_L``.

    Returns
    -------
    numpy.ndarray
        ``Z``, complex, N·m/(rad/s).

    References
    ----------
    Yu and Zou (2017), Eq. (4).

    Examples
    --------
    A spring-damper's torque ``-(B s + K) phi_L`` renders ``Z = B + K / s``:

    >>> import numpy as np
    >>> s = 2j * np.pi * np.array([1.0, 2.0])
    >>> np.round(rendered_impedance_of(-(0.01 * s + 0.3), s), 4)
    array([0.01-0.0477j, 0.01-0.0239j])
    """
    return np.asarray(tau_L) / (-np.asarray(s))


@dataclass(frozen=True)
class LoopFigures:
    """The closed loop's responses per unit hand position at the points it was closed at.

    Made by :func:`close_loop`; each array has the broadcast shape of its arguments.

    Attributes
    ----------
    S : numpy.ndarray
        Sensitivity at the plant input, ``1 / (1 + L)``, dimensionless.
    tau_L : numpy.ndarray
        Interaction torque, N·m/rad.
    e : numpy.ndarray
        Impedance error ``tau_d - tau_L``, N·m/rad.
    omega_d : numpy.ndarray
        Velocity command, (rad/s)/rad.

    Examples
    --------
    >>> fig = close_loop(1.0, 0.0, 0.0, 1.0, 1.0)   # L = 1, tau_d = 1
    >>> float(fig.S), float(fig.tau_L), float(fig.e), float(fig.omega_d)
    (0.5, 0.5, 0.5, 0.5)
    """

    S: np.ndarray
    tau_L: np.ndarray
    e: np.ndarray
    omega_d: np.ndarray


def close_loop(g1: ArrayLike, g2: ArrayLike, k_tau: ArrayLike, k_e: ArrayLike,
               tau_d: ArrayLike, delay: ArrayLike = 1.0, *,
               feedback: ArrayLike | None = None) -> LoopFigures:
    """Close the SEA loop from its frequency responses (see the module's equations).

    ``L = G1 D (K_e - K_tau)``, ``S = 1 / (1 + L)``,
    ``tau_L = S (G1 D K_e tau_d + G2)``, ``e = tau_d - tau_L`` and
    ``omega_d = K_tau tau_L + K_e e``, all per unit hand position.

    Parameters
    ----------
    g1 : array_like of complex
        The SEA's ``G1`` (velocity command to ``tau_L``) at the points, N·m/(rad/s).
    g2 : array_like of complex
        The SEA's ``G2`` (hand position to ``tau_L``) at the points, N·m/rad.
    k_tau : array_like of complex
        The controller's channel from ``tau_L`` to ``omega_d``, (rad/s)/(N·m).
    k_e : array_like of complex
        The controller's channel from ``e`` to ``omega_d``, (rad/s)/(N·m).
    tau_d : array_like of complex
        The desired torque per unit hand position (``-P_d W_phi``), N·m/rad.
    delay : array_like of complex, optional
        The dead time's factor between the controller and the motor
        (``exp(-s T)``, ``z^-1``), dimensionless; default 1 (none).
    feedback : array_like of complex, optional
        ``K_e - K_tau``, (rad/s)/(N·m), where the caller has it without the
        cancellation of the subtraction (a two-degree-of-freedom controller
        whose feedforward dwarfs its feedback); by default the difference.

    Returns
    -------
    LoopFigures
        ``S``, ``tau_L``, ``e`` and ``omega_d``, broadcast over all the arguments.

    References
    ----------
    Yu and Zou (2017), Eq. (1)-(4).

    Examples
    --------
    The paper's platform at the 2 Hz hand tone, a proportional gain of 100
    (rad/s)/(N·m) on the error and the stiffness target ``0.6 K_s``:

    >>> import numpy as np
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> s = 2j * np.pi * np.array([2.0])
    >>> fig = close_loop(si.G1(p)(s), si.G2(p)(s), 0.0, 100.0, -0.6 * p.K_s)
    >>> np.round(np.abs(fig.e), 4), np.round(np.abs(fig.S), 4)
    (array([0.0171]), array([0.9521]))
    """
    g1d = np.asarray(g1) * np.asarray(delay)
    k_tau, k_e = np.asarray(k_tau), np.asarray(k_e)
    S = sensitivity(g1d * (k_e - k_tau if feedback is None else np.asarray(feedback)))
    tau_L = (g1d * k_e * tau_d + np.asarray(g2)) * S
    e = tau_d - tau_L
    return LoopFigures(S=S, tau_L=tau_L, e=e, omega_d=k_tau * tau_L + k_e * e)
