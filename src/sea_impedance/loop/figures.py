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
from typing import Any

import numpy as np

__all__ = ["LoopFigures", "close_loop", "motion_peak", "motion_rms", "passivity_margin_deg",
           "rendered_impedance_of", "sensitivity"]


def sensitivity(loop_gain: Any) -> np.ndarray:
    """``S = 1 / (1 + L)``, the sensitivity at the plant input."""
    return 1.0 / (1.0 + np.asarray(loop_gain))


def passivity_margin_deg(Z: Any) -> np.ndarray:
    """``90 - |phase Z|`` in degrees: positive where ``Z`` is passive (positive real part).

    Evaluated as ``atan2(Re Z, |Im Z|)``, exact to round-off at +-90 degrees.
    """
    Z = np.asarray(Z)
    return np.degrees(np.arctan2(Z.real, np.abs(Z.imag)))


def motion_rms(response: Any, amplitudes: Any) -> np.ndarray:
    """The RMS of a signal's steady state on a sum of sines (Parseval), from its response
    per unit amplitude at the lines (last axis): ``sqrt(sum (a_k |H_k|)^2 / 2)``."""
    return np.sqrt(np.sum((np.abs(response) * amplitudes) ** 2, axis=-1) / 2)


def motion_peak(response: Any, amplitudes: Any) -> np.ndarray:
    """The largest peak of that steady state over all phases of the lines (last axis):
    ``sum a_k |H_k|``."""
    return np.sum(np.abs(response) * amplitudes, axis=-1)


def rendered_impedance_of(tau_L: Any, s: Any) -> np.ndarray:
    """The impedance ``Z = tau_L / (-s phi_L)`` from the torque per unit hand position
    (the hand pushes the spring from the load side, paper eq. 4)."""
    return np.asarray(tau_L) / (-np.asarray(s))


@dataclass(frozen=True)
class LoopFigures:
    """The closed loop's responses per unit hand position at the points it was closed at.

    Attributes
    ----------
    S : numpy.ndarray
        Sensitivity at the plant input, ``1 / (1 + L)``.
    tau_L : numpy.ndarray
        Interaction torque, Nm/rad.
    e : numpy.ndarray
        Impedance error ``tau_d - tau_L``, Nm/rad.
    omega_d : numpy.ndarray
        Velocity command, (rad/s)/rad.
    """

    S: np.ndarray
    tau_L: np.ndarray
    e: np.ndarray
    omega_d: np.ndarray


def close_loop(g1: Any, g2: Any, k_tau: Any, k_e: Any, tau_d: Any, delay: Any = 1.0, *,
               feedback: Any = None) -> LoopFigures:
    """Close the SEA loop from its responses (see the module's equations).

    Parameters
    ----------
    g1, g2 : array_like of complex
        The SEA's ``G1`` ((Nm)/(rad/s)) and ``G2`` (Nm/rad) at the points.
    k_tau, k_e : array_like of complex
        The controller's channels from ``tau_L`` and from ``e``, (rad/s)/Nm.
    tau_d : array_like of complex
        The desired torque per unit hand position (``-P_d W_phi``), Nm/rad.
    delay : array_like of complex, optional
        The dead time's factor between the controller and the motor
        (``exp(-s T)``, ``z^-1``); 1 for none.
    feedback : array_like of complex, optional
        ``K_e - K_tau`` where the caller has it without the cancellation of the
        subtraction (a two-degree-of-freedom controller whose feedforward dwarfs
        its feedback); by default the difference.

    Returns
    -------
    LoopFigures
        Broadcast over all the arguments.
    """
    g1d = np.asarray(g1) * np.asarray(delay)
    k_tau, k_e = np.asarray(k_tau), np.asarray(k_e)
    S = sensitivity(g1d * (k_e - k_tau if feedback is None else np.asarray(feedback)))
    tau_L = (g1d * k_e * tau_d + np.asarray(g2)) * S
    e = tau_d - tau_L
    return LoopFigures(S=S, tau_L=tau_L, e=e, omega_d=k_tau * tau_L + k_e * e)
