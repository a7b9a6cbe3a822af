"""Linear model of the velocity-sourced series elastic actuator.

The state is ``x = [phi_A, omega_A, xi]``: motor-side (cable) position in rad,
motor velocity in rad/s, and the integral of the velocity error of the PI loop
in rad. The inputs are the velocity command ``v = omega_d + d`` (rad/s) and
the handle position seen by the spring ``phi_s`` (rad); the output is the
interaction torque ``tau_L = K_s (phi_A - phi_s)`` in Nm.

    J_A dω_A/dt = K_pv (v - ω_A) + K_iv ξ - b_f ω_A - τ_L,   dξ/dt = v - ω_A.

References
----------
Yu and Zou (2017), Fig. 3 and equations (1)-(3).
"""

from __future__ import annotations

import math

import control
import numpy as np

from .parameters import SEAParameters
from .rk4 import integrate, periods

__all__ = ["sea_state_space", "sea_matrices", "SeaMotion", "G1", "G2", "STATE_NAMES"]

STATE_NAMES = ("phi_A", "omega_A", "xi")


def sea_state_space(params: SEAParameters) -> control.StateSpace:
    """Physical state-space model of the SEA with its PI velocity loop.

    Parameters
    ----------
    params : SEAParameters
        The actuator.

    Returns
    -------
    control.StateSpace
        Inputs ``[v, phi_s]`` (velocity command in rad/s, spring-side handle
        position in rad), outputs ``[tau_L, omega_A, phi_A]`` (Nm, rad/s, rad).
        From ``v`` to ``tau_L`` this is G1 (eq. 2), from ``phi_s`` to
        ``tau_L`` it is G2 (eq. 3).
    """
    A, B, C, D = sea_matrices(params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv)
    return control.ss(A, B, C, D, inputs=["v", "phi_s"], outputs=["tau_L", "omega_A", "phi_A"],
                      states=list(STATE_NAMES), name="sea")


def sea_matrices(J_A: float, b_f: float, K_s: float, K_pv: float, K_iv: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A, B, C, D`` of :func:`sea_state_space` from plain numbers (not checked).

    For code that evaluates the model at trial values, e.g. an estimator whose
    iterate may leave the physical range on the way to its optimum.
    """
    J, b, Ks, Kp, Ki = J_A, b_f, K_s, K_pv, K_iv
    A = np.array([
        [0.0, 1.0, 0.0],
        [-Ks / J, -(b + Kp) / J, Ki / J],
        [0.0, -1.0, 0.0],
    ])
    B = np.array([
        [0.0, 0.0],
        [Kp / J, Ks / J],
        [1.0, 0.0],
    ])
    C = np.array([
        [Ks, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
    ])
    D = np.array([
        [0.0, -Ks],
        [0.0, 0.0],
        [0.0, 0.0],
    ])
    return A, B, C, D


class SeaMotion:
    """The SEA's continuous motion over one sample period, by RK4 substeps.

    The motor-side acceleration is that of :func:`sea_state_space` (through
    :func:`sea_matrices`) plus a Coulomb friction
    ``-coulomb_friction tanh(omega_A / coulomb_velocity)`` and with the velocity
    set-point saturated at ``velocity_limit``; ``phi_A' = omega_A`` and
    ``xi' = v - omega_A``. The hardware stand-in integrates the SEA with it, and
    the identification fits it when the friction matters.

    Parameters
    ----------
    J_A, b_f, K_s, K_pv, K_iv : float
        The SEA's dynamic parameters (not checked).
    h : float
        Substep, s; ``substeps`` of them make a period.
    substeps : int
    coulomb_friction, coulomb_velocity : float
        Nm and rad/s; 0 friction is off.
    velocity_limit : float
        rad/s; ``math.inf`` is off.

    Attributes
    ----------
    phiA, omega, xi : float
        The state, from rest.
    """

    def __init__(self, J_A: float, b_f: float, K_s: float, K_pv: float, K_iv: float, *,
                 h: float, substeps: int, coulomb_friction: float = 0.0,
                 coulomb_velocity: float = 0.01, velocity_limit: float = math.inf):
        A, B, _, _ = sea_matrices(J_A, b_f, K_s, K_pv, K_iv)
        a_p, a_w, a_x = (float(c) for c in A[1])
        b_v, b_phi = (float(c) for c in B[1])
        #: ``a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h`` of :func:`.rk4.integrate`.
        self.coefficients = (a_p, a_w, a_x, b_v, b_phi, float(coulomb_friction) * (1.0 / J_A),
                             1.0 / float(coulomb_velocity), float(velocity_limit), float(h))
        self.h, self.m = h, substeps
        self.phiA = self.omega = self.xi = 0.0
        self._start = [0.0, 0.0]

    def advance(self, v_cmd: float, phi_list: list[float], base: int) -> None:
        """Integrate one period with the set-point ``v_cmd`` (saturated here).

        The hand position comes on the half-substep grid ``phi_list[base + i]``,
        ``i = 0 .. 2 substeps``. Uncompiled (:func:`.rk4.integrate`): a closed
        loop decides each command after the last period.
        """
        state = [self.phiA, self.omega, self.xi]
        integrate(*self.coefficients, self.m, (v_cmd,), phi_list, base, state, self._start)
        self.phiA, self.omega, self.xi = state

    def run(self, commands: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Integrate one period per command; ``phi`` on the half-substep grid from the first.

        Returns the ``(len(commands), 2)`` array of ``phi_A`` and ``omega_A`` at
        the start of each period, the same as calling :meth:`advance` in turn,
        compiled by numba when it is installed (:func:`.rk4.periods`).
        """
        state = [self.phiA, self.omega, self.xi]
        out = periods(self.coefficients, self.m, commands, phi, state)
        self.phiA, self.omega, self.xi = state
        return out


def G1(params: SEAParameters) -> control.TransferFunction:
    """tau_L / omega_d of the paper, eq. (2)."""
    J, b, Ks, Kp, Ki = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    return control.tf([Kp * Ks, Ki * Ks], [J, b + Kp, Ki + Ks, 0.0])


def G2(params: SEAParameters) -> control.TransferFunction:
    """tau_L / phi_L of the paper, eq. (3)."""
    J, b, Ks, Kp, Ki = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    return control.tf([-J * Ks, -(b + Kp) * Ks, -Ki * Ks], [J, b + Kp, Ki + Ks])
