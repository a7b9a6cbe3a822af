"""Linear model of the velocity-sourced series elastic actuator.

The state is ``x = [phi_A, omega_A, xi]``: motor-side (cable) position in rad,
motor velocity in rad/s, and the integral of the velocity error of the PI loop
in rad. The inputs are the velocity command ``v = omega_d + d`` (rad/s) and
the handle position seen by the spring ``phi_s`` (rad); the output is the
interaction torque ``tau_L = K_s (phi_A - phi_s)`` in Nm.

    J_A dω_A/dt = K_pv (v - ω_A) + K_iv ξ - b_f ω_A - τ_L,   dξ/dt = v - ω_A.

References
----------
Yu and Zou (2017), Fig. 3 and Eq. (1)-(3).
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
        From ``v`` to ``tau_L`` this is G1 (Eq. 2), from ``phi_s`` to
        ``tau_L`` it is G2 (Eq. 3). The states are :data:`STATE_NAMES`:
        ``phi_A`` (rad), ``omega_A`` (rad/s), ``xi`` (rad).

    See Also
    --------
    G1, G2 : The same model's two transfer functions.
    sea_matrices : Its matrices from plain numbers.

    References
    ----------
    Yu & Zou (2017), Fig. 3 and Eq. (1)-(3).

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import G1, SEAParameters, sea_state_space
    >>> p = SEAParameters.paper()
    >>> sys = sea_state_space(p)
    >>> sys.input_labels, sys.output_labels
    (['v', 'phi_s'], ['tau_L', 'omega_A', 'phi_A'])
    >>> bool(np.isclose(sys[0, 0](10j), G1(p)(10j)))
    True
    """
    A, B, C, D = sea_matrices(params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv)
    return control.ss(A, B, C, D, inputs=["v", "phi_s"], outputs=["tau_L", "omega_A", "phi_A"],
                      states=list(STATE_NAMES), name="sea")


def sea_matrices(J_A: float, b_f: float, K_s: float, K_pv: float, K_iv: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A, B, C, D`` of :func:`sea_state_space` from plain numbers (not checked).

    For code that evaluates the model at trial values, e.g. an estimator whose
    iterate may leave the physical range on the way to its optimum.

    Parameters
    ----------
    J_A : float
        Motor-side inertia, kg·m² (nonzero: it divides).
    b_f : float
        Motor-side viscous damping, N·m/(rad/s).
    K_s : float
        Spring stiffness, N·m/rad.
    K_pv : float
        Proportional gain of the velocity loop, N·m/(rad/s).
    K_iv : float
        Integral gain of the velocity loop, N·m/rad.

    Returns
    -------
    A : numpy.ndarray
        ``(3, 3)``, on the states ``[phi_A, omega_A, xi]``.
    B : numpy.ndarray
        ``(3, 2)``, from the inputs ``[v, phi_s]`` (rad/s, rad).
    C : numpy.ndarray
        ``(3, 3)``, to the outputs ``[tau_L, omega_A, phi_A]`` (N·m, rad/s,
        rad).
    D : numpy.ndarray
        ``(3, 2)``; its one nonzero entry is ``-K_s``, from ``phi_s`` to
        ``tau_L``.

    References
    ----------
    Yu & Zou (2017), Fig. 3 and Eq. (1)-(3).

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.plant import sea_matrices
    >>> p = SEAParameters.paper()
    >>> A, B, C, D = sea_matrices(p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv)
    >>> A.shape, B.shape, C.shape, D.shape
    ((3, 3), (3, 2), (3, 3), (3, 2))
    >>> np.round(A[1], 2).tolist()
    [-70.14, -74.78, 1950.0]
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
    :func:`sea_matrices`) plus a Coulomb friction torque
    ``-coulomb_friction tanh(omega_A / coulomb_velocity)`` (divided by ``J_A``)
    and with the velocity set-point saturated at ``+-velocity_limit``;
    ``phi_A' = omega_A`` and ``xi' = v - omega_A``. The hardware stand-in
    integrates the SEA with it, and the identification fits it when the
    friction matters.

    Parameters
    ----------
    J_A, b_f, K_s, K_pv, K_iv : float
        The SEA's dynamic parameters (not checked), in the units of
        :class:`~sea_impedance.SEAParameters`: kg·m², N·m/(rad/s), N·m/rad,
        N·m/(rad/s), N·m/rad.
    h : float
        Substep, s; ``substeps`` of them make a period.
    substeps : int
        RK4 substeps per sample period (>= 1).
    coulomb_friction : float
        Coulomb friction torque, N·m (default 0: no friction).
    coulomb_velocity : float
        Velocity scale of its ``tanh``, rad/s (default 0.01; nonzero).
    velocity_limit : float
        Saturation of the velocity set-point, rad/s (default ``math.inf``:
        none).

    Attributes
    ----------
    phiA, omega, xi : float
        The state ``phi_A`` (rad), ``omega_A`` (rad/s), ``xi`` (rad), from rest.
    h : float
        The substep, s.
    m : int
        The substeps per period.
    coefficients : tuple of float
        ``a_p, a_w, a_x, b_v, b_phi, fr, inv_wc, vlim, h`` of
        :func:`.rk4.integrate`.

    See Also
    --------
    sea_state_space : The linear model without friction or saturation.

    References
    ----------
    Yu & Zou (2017), Fig. 3 (the velocity-sourced SEA).

    Examples
    --------
    A 1 rad/s command for 0.1 s in 1 ms periods, the handle held still:

    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.plant import SeaMotion
    >>> p = SEAParameters.paper()
    >>> sea = SeaMotion(p.J_A, p.b_f, p.K_s, p.K_pv, p.K_iv, h=1e-4, substeps=10)
    >>> hand = [0.0] * 21  # phi_L on the half-substep grid of one period, rad
    >>> for _ in range(100):
    ...     sea.advance(1.0, hand, 0)
    >>> round(sea.omega, 3), round(sea.phiA, 4)
    (1.001, 0.093)
    """

    def __init__(self, J_A: float, b_f: float, K_s: float, K_pv: float, K_iv: float, *,
                 h: float, substeps: int, coulomb_friction: float = 0.0,
                 coulomb_velocity: float = 0.01, velocity_limit: float = math.inf) -> None:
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

        Parameters
        ----------
        v_cmd : float
            Velocity set-point of the period, rad/s.
        phi_list : list of float
            Hand position ``phi_L``, rad, on the half-substep grid (step
            ``h / 2``).
        base : int
            Index of the period's first point in ``phi_list``; the period
            reads ``phi_list[base] .. phi_list[base + 2 substeps]``.
        """
        state = [self.phiA, self.omega, self.xi]
        integrate(*self.coefficients, self.m, (v_cmd,), phi_list, base, state, self._start)
        self.phiA, self.omega, self.xi = state

    def run(self, commands: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Integrate one period per command; ``phi`` on the half-substep grid from the first.

        The same as calling :meth:`advance` in turn, compiled by numba when it
        is installed (:func:`.rk4.periods`). The state is advanced past the
        last period.

        Parameters
        ----------
        commands : numpy.ndarray
            ``(n,)`` velocity set-points, rad/s, one per period.
        phi : numpy.ndarray
            Hand position ``phi_L``, rad, on the half-substep grid (step
            ``h / 2``) from the start of the first period: at least
            ``2 n substeps + 1`` points.

        Returns
        -------
        numpy.ndarray
            ``(n, 2)``: ``phi_A`` (rad) and ``omega_A`` (rad/s) at the start of
            each period.
        """
        state = [self.phiA, self.omega, self.xi]
        out = periods(self.coefficients, self.m, commands, phi, state)
        self.phiA, self.omega, self.xi = state
        return out


def G1(params: SEAParameters) -> control.TransferFunction:
    """tau_L / omega_d of the paper, Eq. (2).

    :math:`G_1(s) = (K_{pv} s + K_{iv}) K_s / (J_A s^3 + (b_f + K_{pv}) s^2
    + (K_{iv} + K_s) s)`: the velocity command (with the disturbance ``d``) to
    the interaction torque, the handle held still.

    Parameters
    ----------
    params : SEAParameters
        The actuator.

    Returns
    -------
    control.TransferFunction
        SISO, (N·m)/(rad/s): an integrator and the pole pair of natural
        frequency ``sqrt((K_iv + K_s) / J_A)`` rad/s.

    See Also
    --------
    G2, sea_state_space

    References
    ----------
    Yu & Zou (2017), Eq. (1)-(2).

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import G1, SEAParameters
    >>> np.round(np.sort(np.abs(G1(SEAParameters.paper()).poles())), 2).tolist()
    [0.0, 44.95, 44.95]
    """
    J, b, Ks, Kp, Ki = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    return control.tf([Kp * Ks, Ki * Ks], [J, b + Kp, Ki + Ks, 0.0])


def G2(params: SEAParameters) -> control.TransferFunction:
    """tau_L / phi_L of the paper, Eq. (3).

    :math:`G_2(s) = -(J_A s^2 + (b_f + K_{pv}) s + K_{iv}) K_s / (J_A s^2 +
    (b_f + K_{pv}) s + K_{iv} + K_s)`: the hand position (less the noise
    ``n``) to the interaction torque, the velocity command at zero.

    Parameters
    ----------
    params : SEAParameters
        The actuator.

    Returns
    -------
    control.TransferFunction
        SISO, N·m/rad: ``-K_s K_iv / (K_iv + K_s)`` at DC (the spring in series
        with the stiffness ``K_iv`` of the PI loop), ``-K_s`` at high frequency.

    See Also
    --------
    G1, sea_state_space

    References
    ----------
    Yu & Zou (2017), Eq. (1) and (3).

    Examples
    --------
    >>> from sea_impedance import G2, SEAParameters
    >>> round(float(G2(SEAParameters.paper()).dcgain()), 4)
    -0.0467
    """
    J, b, Ks, Kp, Ki = params.J_A, params.b_f, params.K_s, params.K_pv, params.K_iv
    return control.tf([-J * Ks, -(b + Kp) * Ks, -Ki * Ks], [J, b + Kp, Ki + Ks])
