"""The sampled-data check: the discrete controller closed around the sampled SEA.

:func:`sampled_data_check` closes the loop around the SEA of ``plant.py``
discretized exactly (zero-order hold on the velocity command, the hand motion
kept continuous) and compares the paper's 2 Hz hand-motion test with the
continuous physical loop of :mod:`~sea_impedance.loop`.

Conventions
-----------
The hand motion ``phi_L`` drives the spring directly (``phi_s = phi_L``) and
the desired torque is computed on the controller side as
``tau_d = -(P_d W_phi) phi_L`` (:func:`~sea_impedance.model.reference.desired_torque_filter`);
the controller input is ``[tau_L, e]`` with ``e = tau_d - tau_L``. For a
stiffness target (``W_phi = 1``) this is exactly the generalized plant of the
design; for a general target it differs from it only by ``W_phi`` acting on
the spring side, i.e. by less than the low-pass's deviation from 1 in the
interaction band.

References
----------
Yu and Zou (2017), Fig. 4 and eq. (9)-(10) (loop), Section 4.1 (hand motion
``phi_L = 2 sin(2 pi 2 t)`` rad). K. J. Astrom and B. Wittenmark,
*Computer-Controlled Systems*, 3rd ed., Section 2.3 (zero-order-hold sampling).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike
from scipy.signal import cont2discrete

from .._validation import finite_float
from ..errors import DimensionError, InvalidParameterError
from ..lti import freqresp, state_matrices
from ..lti.discretize import NYQUIST_MARGIN, DiscreteController, discretize
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import sea_state_space
from ..model.reference import desired_torque_filter
from ..model.weights import Weights
from .figures import sensitivity
from .physical import PHYSICAL_OUTPUTS, DesignLike, LoopParts, physical_loop, resolve_design

__all__ = ["SampledDataCheck", "sampled_data_check", "discrete_loop",
           "sampled_frequency_response", "sampled_response_function", "sampled_sensitivity",
           "sampled_sensitivity_function", "sampled_spectral_radius",
           "sampled_coupled_loop", "held_sea"]


@dataclass(frozen=True)
class _Loop:
    """Linear loop ``s' = F s + G phi_L`` (or ``s[k+1] = ...``) with output rows."""

    F: np.ndarray
    G: np.ndarray
    out_C: np.ndarray   # rows: e, omega_d, omega_A, tau_L
    out_D: np.ndarray


def _compose(plant: tuple[np.ndarray, ...], ref: tuple[np.ndarray, ...],
             ctrl: tuple[np.ndarray, ...], delay: bool) -> _Loop:
    """Close ``plant`` (x, inputs [v, phi_L]) with ``ref`` and ``ctrl`` (same time domain).

    plant = (Ax, Bv, Bphi, Ct, Dt, Cw): tau_L = Ct x + Dt phi_L, omega_A = Cw x.
    ref = (Ar, Br, Cr, Dr): tau_d from phi_L. ctrl = (Ac, Bc, Cc, Dc): u from [tau_L, e].
    With ``delay`` (discrete only) the command applied is the previous sample's.
    """
    Ax, Bv, Bphi, Ct, Dt, Cw = plant
    Ar, Br, Cr, Dr = ref
    Ac, Bc, Cc, Dc = ctrl
    nx, nr, nc = Ax.shape[0], Ar.shape[0], Ac.shape[0]
    nd = 1 if delay else 0
    N = nx + nr + nc + nd
    ix, ir, ic = slice(0, nx), slice(nx, nx + nr), slice(nx + nr, nx + nr + nc)
    # measurement rows over the loop state and phi_L
    tau_C = np.zeros((1, N))
    tau_C[:, ix] = Ct
    tau_D = Dt.reshape(1, 1)
    e_C = np.zeros((1, N))
    e_C[:, ir] = Cr
    e_C -= tau_C
    e_D = Dr.reshape(1, 1) - tau_D
    Y_C = np.vstack([tau_C, e_C])
    Y_D = np.vstack([tau_D, e_D])
    u_C = Dc @ Y_C
    u_C[:, ic] += Cc
    u_D = Dc @ Y_D
    if delay:
        v_C = np.zeros((1, N))
        v_C[0, N - 1] = 1.0
        v_D = np.zeros((1, 1))
    else:
        v_C, v_D = u_C, u_D
    F = np.zeros((N, N))
    G = np.zeros((N, 1))
    F[ix, ix] = Ax
    F[ix] += Bv @ v_C
    G[ix] = Bphi + Bv @ v_D
    F[ir, ir] = Ar
    G[ir] = Br
    F[ic, ic] = Ac
    F[ic] += Bc @ Y_C
    G[ic] = Bc @ Y_D
    if delay:
        F[N - 1] = u_C[0]
        G[N - 1] = u_D[0]
    w_C = np.zeros((1, N))
    w_C[:, ix] = Cw
    out_C = np.vstack([e_C, u_C, w_C, tau_C])
    out_D = np.vstack([e_D, u_D, np.zeros((1, 1)), tau_D])
    return _Loop(F=F, G=G, out_C=out_C, out_D=out_D)


def _sea_matrices(params: SEAParameters) -> tuple[np.ndarray, ...]:
    """The SEA of ``plant.py`` split as ``(A, B_v, B_phi, C_tau, D_tau, C_omega)``."""
    A, B, C, D = state_matrices(sea_state_space(params))
    return A, B[:, :1], B[:, 1:2], C[:1], D[:1, 1:2], C[1:2]


def _sampled_sea(params: SEAParameters, dt: float, omega: float) -> tuple[np.ndarray, ...]:
    """SEA with ZOH on v and the exact effect of ``phi_L = sin(omega t + theta)``.

    Returns ``(Phi, Gamma_v, Gamma_phase)`` where ``Gamma_phase`` (3 x 2) maps the
    exosystem state ``q[k] = [sin, cos](omega k dt + theta)`` to ``x[k+1]``.
    """
    A, Bv, Bphi, *_ = _sea_matrices(params)
    S = np.array([[0.0, omega], [-omega, 0.0]])  # q' = S q with q = [sin, cos]
    E = np.array([[1.0, 0.0]])
    M = np.zeros((6, 6))
    M[:3, :3] = A
    M[:3, 3:5] = Bphi @ E
    M[3:5, 3:5] = S
    M[:3, 5:6] = Bv
    Md = la.expm(M * dt)
    return Md[:3, :3], Md[:3, 5:6], Md[:3, 3:5]


def held_sea(params: SEAParameters, rate_hz: float | None, computation_delay: bool = True
             ) -> control.StateSpace:
    """The SEA from the velocity command to ``tau_L`` as the controller sees it.

    Continuous (``rate_hz`` None), or held by a zero-order hold at ``rate_hz``, the
    exact sampling every sampled loop of this module uses, with one sample of
    computation delay ``z^-1`` when ``computation_delay``.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    rate_hz : float or None
        The loop rate, Hz (positive); None for the continuous SEA.
    computation_delay : bool, optional
        Append one sample of delay ``z^-1`` (ignored without a rate); default True.

    Returns
    -------
    control.StateSpace
        SISO, ``omega_d`` (rad/s) to ``tau_L`` (N·m): ``G1`` of paper Eq. (2)
        (3 states), or its zero-order-hold sampling at ``dt = 1 / rate_hz`` s
        (3 states, 4 with the delay).

    Raises
    ------
    InvalidParameterError
        If ``rate_hz`` is not a positive finite number (or None).

    References
    ----------
    Yu and Zou (2017), Eq. (1)-(2); Astrom and Wittenmark, *Computer-Controlled
    Systems*, Section 2.3.

    Examples
    --------
    >>> import sea_impedance as si
    >>> G = held_sea(si.PAPER_PLATFORM, 1000.0)
    >>> G.dt, G.nstates
    (0.001, 4)
    >>> held_sea(si.PAPER_PLATFORM, None).isctime()
    True
    """
    A, Bv, _, C, *_ = _sea_matrices(params)
    if rate_hz is None:
        return control.ss(A, Bv, C, np.zeros((1, 1)))
    dt = 1.0 / finite_float("rate_hz (Hz)", rate_hz, positive=True,
                            range_hint="give the loop rate, e.g. 1000, or None for the "
                                       "continuous SEA")
    Phi, Gamma = _sampled_sea(params, dt, 1.0)[:2]
    held = control.ss(Phi, Gamma, C, np.zeros((1, 1)), dt)
    return held * control.tf([1.0], [1.0, 0.0], dt) if computation_delay else held


@dataclass(frozen=True)
class SampledDataCheck:
    """Outcome of :func:`sampled_data_check`.

    Attributes
    ----------
    rate_hz : float
        Loop rate, Hz.
    method : str
        Discretization method of the controller (and the desired-torque filter).
    computation_delay : bool
        Whether the command was applied one sample late.
    stable : bool
        All eigenvalues of the sampled-data loop strictly inside the unit circle.
    spectral_radius : float
        Largest eigenvalue magnitude of the sampled-data loop.
    continuous_stable : bool
        The continuous loop (same plant, controller and desired-torque filter) is stable.
    hand_amplitude, hand_frequency_hz : float
        The hand motion ``phi_L = a sin(2 pi f t)``: rad and Hz.
    continuous_max_error, discrete_max_error : float
        Steady-state peak of the tracking error ``|tau_d - tau_L|``, Nm
        (continuous: exact peak; discrete: amplitude of the sampled sequence).
    continuous_max_velocity_command, discrete_max_velocity_command : float
        Steady-state peak of the velocity command ``|omega_d|``, rad/s (the
        paper's "max control input").
    continuous_max_motor_velocity, discrete_max_motor_velocity : float
        Steady-state peak of the motor velocity ``|omega_A|``, rad/s.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> check = sampled_data_check(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0,
    ...                            params=p, target=target)
    >>> check.stable, round(check.discrete_max_error, 4), f"{check.error_change:+.2%}"
    (True, 0.0106, '+3.02%')
    """

    rate_hz: float
    method: str
    computation_delay: bool
    stable: bool
    spectral_radius: float
    continuous_stable: bool
    hand_amplitude: float
    hand_frequency_hz: float
    continuous_max_error: float
    discrete_max_error: float
    continuous_max_velocity_command: float
    discrete_max_velocity_command: float
    continuous_max_motor_velocity: float
    discrete_max_motor_velocity: float

    @property
    def error_change(self) -> float:
        """Relative change of the peak tracking error, discrete / continuous - 1."""
        return self.discrete_max_error / self.continuous_max_error - 1.0

    @property
    def velocity_command_change(self) -> float:
        """Relative change of the peak velocity command, discrete / continuous - 1."""
        return self.discrete_max_velocity_command / self.continuous_max_velocity_command - 1.0

    @property
    def motor_velocity_change(self) -> float:
        """Relative change of the peak motor velocity, discrete / continuous - 1."""
        return self.discrete_max_motor_velocity / self.continuous_max_motor_velocity - 1.0

    def summary(self) -> str:
        """A short human-readable account.

        Returns
        -------
        str
            Five lines: the rate, method and stability, the hand motion, and the
            continuous and discrete peaks of ``e`` (N·m), ``omega_d`` and
            ``omega_A`` (rad/s) with their relative changes.
        """
        return "\n".join([
            f"sampled-data check at {self.rate_hz:g} Hz ({self.method}"
            f"{', one-sample delay' if self.computation_delay else ''}): "
            f"{'stable' if self.stable else 'UNSTABLE'}, spectral radius "
            f"{self.spectral_radius:.6f}",
            f"  hand motion {self.hand_amplitude:g} sin(2 pi {self.hand_frequency_hz:g} t) rad",
            f"  max |e|       continuous {self.continuous_max_error:.6g} Nm, discrete "
            f"{self.discrete_max_error:.6g} Nm ({100 * self.error_change:+.3f} %)",
            f"  max |omega_d| continuous {self.continuous_max_velocity_command:.6g} rad/s, "
            f"discrete {self.discrete_max_velocity_command:.6g} rad/s "
            f"({100 * self.velocity_command_change:+.3f} %)",
            f"  max |omega_A| continuous {self.continuous_max_motor_velocity:.6g} rad/s, "
            f"discrete {self.discrete_max_motor_velocity:.6g} rad/s "
            f"({100 * self.motor_velocity_change:+.3f} %)",
        ])


def _controller_mats(dc: DiscreteController) -> tuple[np.ndarray, ...]:
    if dc.ninputs != 2 or dc.noutputs != 1:
        raise DimensionError(
            f"the SEA loop needs a controller [tau_L, e] -> omega_d (2 inputs, 1 output), got "
            f"{dc.ninputs} inputs and {dc.noutputs} outputs."
        )
    return dc.Ad, dc.Bd, dc.Cd, dc.Dd


def discrete_loop(discrete: DiscreteController, *, params: SEAParameters,
                  target: ImpedanceTarget, weights: Weights | None = None,
                  hand_frequency_hz: float,
                  computation_delay: bool = False) -> tuple[np.ndarray, ...]:
    """Matrices of the sampled-data SEA loop driven by ``phi_L = sin(2 pi f t + theta)``.

    ``s[k+1] = F s[k] + Gq q[k]`` and
    ``[e, omega_d, omega_A, tau_L][k] = out_C s[k] + out_D_q q[k]`` with
    ``q[k] = [sin, cos](2 pi f k dt + theta)`` (scale by the amplitude).
    The loop state is ``[x_SEA (3), x_ref, x_controller, (u_prev)]``.

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``; its ``source`` is
        resolved with the overrides below (:func:`~sea_impedance.loop.resolve_design`).
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        Supplies ``W_phi`` (required unless the target is a pure stiffness).
    hand_frequency_hz : float
        The hand motion's frequency ``f``, Hz.
    computation_delay : bool, optional
        Apply each command one sample late (adds the state ``u_prev``); default
        False.

    Returns
    -------
    F, Gq, out_C, out_D_q : numpy.ndarray
        Shapes ``(N, N)``, ``(N, 2)``, ``(4, N)`` and ``(4, 2)``; the outputs in
        N·m (``e``, ``tau_L``) and rad/s (``omega_d``, ``omega_A``) per rad.

    Raises
    ------
    InvalidParameterError
        From :func:`~sea_impedance.loop.resolve_design`: a missing or mistyped part.
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> F, Gq, out_C, out_D = discrete_loop(dc, params=p, target=target,
    ...                                     hand_frequency_hz=2.0)
    >>> F.shape, Gq.shape, out_C.shape, out_D.shape
    ((5, 5), (5, 2), (4, 5), (4, 2))
    """
    parts = resolve_design(discrete.source, params=params, target=target, weights=weights)
    return _discrete_loop(discrete, parts, hand_frequency_hz, computation_delay)


def _discrete_loop(discrete: DiscreteController, parts: LoopParts, hand_frequency_hz: float,
                   computation_delay: bool) -> tuple[np.ndarray, ...]:
    ctrl = _controller_mats(discrete)
    omega = 2.0 * math.pi * hand_frequency_hz
    Phi, Gv, Gq_x = _sampled_sea(parts.params, discrete.dt, omega)
    _, _, _, Ct, Dt, Cw = _sea_matrices(parts.params)
    ref = _discretize_filter(desired_torque_filter(parts.target, parts.W_phi), discrete)
    # phi_L enters the sampled plant through the exosystem only (Gq_x), and the
    # measurements through phi_L[k] = q[k][0].
    loop = _compose((Phi, Gv, np.zeros((3, 1)), Ct, Dt, Cw), ref, ctrl, computation_delay)
    E = np.array([[1.0, 0.0]])
    Gq = loop.G @ E
    Gq[:3] += Gq_x
    return loop.F, Gq, loop.out_C, loop.out_D @ E


def _discretize_filter(sys: control.StateSpace, like: DiscreteController
                       ) -> tuple[np.ndarray, ...]:
    A, B, C, D = state_matrices(sys)
    if A.shape[0] == 0:
        return A, B, C, D
    if like.method == "zoh":
        Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), like.dt, method="zoh")
    else:
        Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), like.dt, method="bilinear")
    return Ad, Bd, Cd, Dd


def sampled_data_check(design: DesignLike, rate_hz: float, *, params: SEAParameters | None = None,
                       target: ImpedanceTarget | None = None, weights: Weights | None = None,
                       method: str = "tustin", prewarp_hz: float | None = None,
                       computation_delay: bool = False, hand_amplitude: float = 2.0,
                       hand_frequency_hz: float = 2.0,
                       nyquist_margin: float = NYQUIST_MARGIN) -> SampledDataCheck:
    """Close the loop around the sampled SEA and compare with the continuous design.

    The SEA is discretized exactly: zero-order hold on the velocity command
    (what a D/A or a velocity set-point does) and the exact effect of the
    continuous hand motion over each period (augmenting the plant with the
    sinusoid's generator before taking the matrix exponential). The
    controller and the desired-torque filter ``-(P_d W_phi)`` run discretized
    at ``rate_hz``. Stability is judged from the loop's eigenvalues (strictly
    inside the unit circle); the metrics are the steady-state peaks for the
    hand motion ``phi_L = hand_amplitude sin(2 pi hand_frequency_hz t)``,
    obtained from the frequency response (``z = exp(j omega dt)``
    discrete, ``s = j omega`` continuous), so no transient of the slow
    controller pole biases them.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or DiscreteController
        The continuous design (discretized here with ``method`` and
        ``prewarp_hz``), or an already discretized controller (then
        ``rate_hz`` must equal its rate and ``method`` is taken from it).
    rate_hz : float
        Loop rate, Hz, positive.
    params : SEAParameters, optional
        The actuator, overriding the design's; required with a bare controller
        (see :func:`~sea_impedance.loop.resolve_design`).
    target : ImpedanceTarget, optional
        The desired impedance, overriding the design's; required with a bare
        controller.
    weights : Weights, optional
        Overrides the design's; only ``W_phi`` is used (desired-torque filter).
    method : {"tustin", "zoh"}, optional
        Discretization of a continuous design, as in
        :func:`~sea_impedance.lti.discretize.discretize`; default ``"tustin"``.
    prewarp_hz : float, optional
        Tustin pre-warp, Hz, as in :func:`~sea_impedance.lti.discretize.discretize`; default the
        fastest controller pole's frequency.
    computation_delay : bool, optional
        Apply each command one sample late (a controller that writes its output
        at the next tick); default False.
    hand_amplitude : float, optional
        The hand motion's amplitude, rad, positive; default 2 (the paper's).
    hand_frequency_hz : float, optional
        The hand motion's frequency, Hz, positive and below the Nyquist
        frequency ``rate_hz / 2``; default 2 (the paper's).
    nyquist_margin : float, optional
        The rate rule's margin, as in :func:`~sea_impedance.lti.discretize.discretize`; default
        :data:`~sea_impedance.lti.discretize.NYQUIST_MARGIN`.

    Returns
    -------
    SampledDataCheck
        Stability of both loops and the steady-state peaks, continuous and
        discrete.

    Raises
    ------
    InvalidParameterError
        If ``rate_hz``, ``hand_amplitude`` or ``hand_frequency_hz`` is not a
        positive finite number, the hand frequency is not below the Nyquist
        frequency, a discrete controller's rate differs from ``rate_hz``, or a
        part of the loop is missing or mistyped
        (:func:`~sea_impedance.loop.resolve_design`).
    DimensionError
        If the controller does not map ``[tau_L, e]`` to ``omega_d``.
    DiscretizationError
        From :func:`~sea_impedance.lti.discretize.discretize`: the rate is too low for the
        controller's fastest pole, or the pre-warp is not below the Nyquist
        frequency.

    References
    ----------
    Yu and Zou (2017), Section 4.1 (test motion and the published maxima).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> check = sampled_data_check(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0,
    ...                            params=p, target=target)
    >>> print(check.summary())
    sampled-data check at 1000 Hz (tustin): stable, spectral radius 0.995097
      hand motion 2 sin(2 pi 2 t) rad
      max |e|       continuous 0.0102819 Nm, discrete 0.010592 Nm (+3.017 %)
      max |omega_d| continuous 11.7695 rad/s, discrete 11.8447 rad/s (+0.639 %)
      max |omega_A| continuous 12.7173 rad/s, discrete 12.7952 rad/s (+0.613 %)
    """
    rate = finite_float("rate_hz (loop rate, Hz)", rate_hz, positive=True)
    amplitude = finite_float("hand_amplitude (rad)", hand_amplitude, positive=True)
    freq = finite_float("hand_frequency_hz (Hz)", hand_frequency_hz, positive=True)
    if freq >= rate / 2.0:
        raise InvalidParameterError(
            f"hand_frequency_hz={freq:g} Hz is not below the Nyquist frequency {rate / 2:g} Hz."
        )
    if isinstance(design, DiscreteController):
        dc = design
        if not math.isclose(dc.rate_hz, rate, rel_tol=1e-12):
            raise InvalidParameterError(
                f"the discrete controller runs at {dc.rate_hz:g} Hz but rate_hz={rate:g}; "
                "pass the continuous design to discretize at another rate."
            )
    else:
        dc = discretize(design, rate, method=method, prewarp_hz=prewarp_hz,
                        nyquist_margin=nyquist_margin)
    delay = bool(computation_delay)
    omega = 2.0 * math.pi * freq

    # Discrete loop: eigenvalues and the steady-state phasor for q = [sin, cos] -> [-j, 1].
    parts = resolve_design(dc.source if isinstance(design, DiscreteController) else design,
                           params=params, target=target, weights=weights)
    F, Gq, Cout, Dq = _discrete_loop(dc, parts, freq, delay)
    eig = np.linalg.eigvals(F)
    radius = float(np.max(np.abs(eig))) if eig.size else 0.0
    q_phasor = amplitude * np.array([-1j, 1.0])
    z = np.exp(1j * omega * dc.dt)
    if radius < 1.0:
        X = np.linalg.solve(z * np.eye(F.shape[0]) - F, Gq @ q_phasor)
        d_out = np.abs(Cout @ X + Dq @ q_phasor)
    else:
        d_out = np.full(4, np.inf)

    # The continuous physical loop (loop.py) with the continuous controller.
    cloop = physical_loop(dc.source, params=parts.params, target=parts.target,
                          weights=parts.weights)
    ceig = np.linalg.eigvals(cloop.A)
    c_stable = bool(np.all(ceig.real < 0.0))
    Xc = np.linalg.solve(1j * omega * np.eye(cloop.A.shape[0]) - cloop.A,
                         cloop.B[:, 0] * amplitude)
    rows = [PHYSICAL_OUTPUTS.index(name) for name in ("e", "omega_d", "omega_A")]
    c_out = np.abs(cloop.C[rows] @ Xc + cloop.D[rows, 0] * amplitude)
    return SampledDataCheck(
        rate_hz=dc.rate_hz, method=dc.method, computation_delay=delay,
        stable=bool(radius < 1.0), spectral_radius=radius, continuous_stable=c_stable,
        hand_amplitude=amplitude, hand_frequency_hz=freq,
        continuous_max_error=float(c_out[0]), discrete_max_error=float(d_out[0]),
        continuous_max_velocity_command=float(c_out[1]),
        discrete_max_velocity_command=float(d_out[1]),
        continuous_max_motor_velocity=float(c_out[2]),
        discrete_max_motor_velocity=float(d_out[2]),
    )


def sampled_frequency_response(discrete: DiscreteController, frequency_hz: ArrayLike, *,
                               params: SEAParameters, target: ImpedanceTarget,
                               weights: Weights | None = None,
                               computation_delay: bool = False) -> np.ndarray:
    """Steady-state response of the sampled-data loop to the hand motion, per frequency.

    For ``phi_L(t) = cos(2 pi f t)`` (continuous, driving the spring) returns
    the complex amplitudes of ``[e, omega_d, omega_A, tau_L]`` at the sample
    instants, shape ``(len(frequency_hz), 4)``, in Nm and rad/s per rad.
    Meaningful only for a stable loop (see :func:`sampled_spectral_radius`).
    The rendered impedance is ``tau_L / (-j omega)`` (paper eq. 4).

    Over one period the continuous motion ``exp(j w t)`` moves the SEA state
    by ``(j w I - A)^-1 (exp(j w T) I - exp(A T)) B_phi`` per unit phasor, the
    same as the exosystem of :func:`discrete_loop`, without a matrix
    exponential per frequency.

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    frequency_hz : array_like of float
        The hand motion's frequencies, Hz, positive and below the Nyquist
        frequency; one-dimensional (a scalar is one frequency).
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        Supplies ``W_phi`` (required unless the target is a pure stiffness).
    computation_delay : bool, optional
        Apply each command one sample late; default False.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(frequency_hz), 4)``: ``e``, ``omega_d``,
        ``omega_A``, ``tau_L`` per rad of hand motion, in N·m/rad and
        (rad/s)/rad.

    Raises
    ------
    InvalidParameterError
        If a frequency is not positive, finite and below the Nyquist frequency,
        or a part of the loop is missing or mistyped
        (:func:`~sea_impedance.loop.resolve_design`).
    DimensionError
        If the controller does not map two inputs to one output.

    References
    ----------
    Yu and Zou (2017), Eq. (4).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> H = sampled_frequency_response(dc, [2.0], params=p, target=target)
    >>> H.shape, round(float(abs(H[0, 0])), 4)       # |e| per rad at 2 Hz, N·m/rad
    ((1, 4), 0.0053)
    """
    return sampled_response_function(discrete, params=params, target=target, weights=weights,
                                     computation_delay=computation_delay)(frequency_hz)


def sampled_response_function(discrete: DiscreteController, *, params: SEAParameters,
                              target: ImpedanceTarget, weights: Weights | None = None,
                              computation_delay: bool = False
                              ) -> Callable[[ArrayLike], np.ndarray]:
    """:func:`sampled_frequency_response` with the loop assembled once, for many calls.

    The sampled SEA, the desired-torque filter and the loop are built here; the
    function returned only solves the loop at the frequencies it is given (a
    search over frequency calls it point by point).

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        Supplies ``W_phi`` (required unless the target is a pure stiffness).
    computation_delay : bool, optional
        Apply each command one sample late; default False.

    Returns
    -------
    callable
        ``respond(frequency_hz)``, the array :func:`sampled_frequency_response`
        returns (it raises the same error for a frequency that is not positive,
        finite and below the Nyquist frequency).

    Raises
    ------
    InvalidParameterError
        If a part of the loop is missing or mistyped
        (:func:`~sea_impedance.loop.resolve_design`).
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> respond = sampled_response_function(dc, params=p, target=target)
    >>> round(float(abs(respond(2.0)[0, 0])), 4)     # as sampled_frequency_response gives
    0.0053
    """
    parts = resolve_design(discrete.source, params=params, target=target, weights=weights)
    A, Bv, Bphi, Ct, Dt, Cw = _sea_matrices(parts.params)
    Phi, Gv, _ = _sampled_sea(parts.params, discrete.dt, 1.0)
    ref = _discretize_filter(desired_torque_filter(parts.target, parts.W_phi), discrete)
    loop = _compose((Phi, Gv, np.zeros((3, 1)), Ct, Dt, Cw), ref, _controller_mats(discrete),
                    bool(computation_delay))
    N = loop.F.shape[0]
    nyquist = discrete.rate_hz / 2.0
    eye3, eyeN = np.eye(3), np.eye(N)

    def respond(frequency_hz: ArrayLike) -> np.ndarray:
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        if f.ndim != 1 or np.any(~np.isfinite(f)) or np.any(f <= 0) or np.any(f >= nyquist):
            raise InvalidParameterError(
                f"frequency_hz must be positive frequencies below the Nyquist frequency "
                f"{nyquist:g} Hz, got {frequency_hz!r}.")
        w = 2.0 * math.pi * f
        z = np.exp(1j * w * discrete.dt)
        step = np.einsum("k,ij->kij", z, eye3) - Phi                   # (e^{jwT} I - Phi)
        gx = np.linalg.solve(np.einsum("k,ij->kij", 1j * w, eye3) - A, step @ Bphi)[..., 0]
        rhs = np.broadcast_to(loop.G[:, 0], (f.size, N)).astype(complex)
        rhs[:, :3] += gx
        X = np.linalg.solve(np.einsum("k,ij->kij", z, eyeN) - loop.F, rhs[..., None])[..., 0]
        return X @ loop.out_C.T + loop.out_D[:, 0]
    return respond


def sampled_spectral_radius(discrete: DiscreteController, *, params: SEAParameters,
                            target: ImpedanceTarget, weights: Weights | None = None,
                            computation_delay: bool = False) -> float:
    """Largest eigenvalue magnitude of the sampled-data loop (stable when below 1).

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        Supplies ``W_phi`` (required unless the target is a pure stiffness).
    computation_delay : bool, optional
        Apply each command one sample late; default False.

    Returns
    -------
    float
        The spectral radius of the loop's transition matrix, dimensionless (0
        for a loop without states).

    Raises
    ------
    InvalidParameterError
        From :func:`~sea_impedance.loop.resolve_design`: a missing or mistyped part.
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> round(sampled_spectral_radius(dc, params=p, target=target), 4)
    0.9951
    """
    parts = resolve_design(discrete.source, params=params, target=target, weights=weights)
    F = _discrete_loop(discrete, parts, 1.0, bool(computation_delay))[0]
    eig = np.linalg.eigvals(F)
    return float(np.max(np.abs(eig))) if eig.size else 0.0


def sampled_coupled_loop(discrete: DiscreteController, admittance: control.StateSpace, *,
                         params: SEAParameters, target: ImpedanceTarget,
                         weights: Weights | None = None,
                         computation_delay: bool = False) -> np.ndarray:
    """Transition matrix of the sampled-data loop with the hand coupled to an environment.

    Instead of a given motion, ``phi_L`` is the output of a continuous,
    strictly proper admittance driven by the interaction torque,
    ``phi_L = Y(s) tau_L`` (for a limb ``M_h s^2 + B_h s + K_h``,
    ``Y = 1 / (M_h s^2 + B_h s + K_h)``: the torque ``tau_L`` acts on the
    hand, paper Fig. 3). The SEA and the environment are sampled together
    exactly with a zero-order hold on the velocity command; the controller and
    the desired-torque filter read ``phi_L`` at the sample instants. The loop
    is stable when every eigenvalue of the returned matrix lies strictly
    inside the unit circle. The state is ``[x_SEA (3), x_env, x_ref,
    x_controller, (u_prev)]``.

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    admittance : control.StateSpace
        Continuous SISO system ``tau_L`` (N·m) -> ``phi_L`` (rad), with states
        and ``D = 0``.
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    weights : Weights, optional
        Supplies ``W_phi`` (required unless the target is a pure stiffness).
    computation_delay : bool, optional
        Apply each command one sample late; default False.

    Returns
    -------
    numpy.ndarray
        The transition matrix, shape ``(N, N)`` with
        ``N = 3 + n_env + n_ref + n_controller (+ 1)``.

    Raises
    ------
    InvalidParameterError
        If ``admittance`` is not a continuous ``control.StateSpace``, or a part of
        the loop is missing or mistyped (:func:`~sea_impedance.loop.resolve_design`).
    DimensionError
        If ``admittance`` is not SISO, has no states or has a feedthrough, or the
        controller does not map two inputs to one output.

    References
    ----------
    Yu and Zou (2017), Fig. 3; Colgate and Hogan (1988), coupled stability.

    Examples
    --------
    The hand as a mass-spring-damper ``Y = 1 / (0.001 s^2 + 0.05 s + 1)`` rad/(N·m):

    >>> import control, numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> Y = control.ss(control.tf([1.0], [0.001, 0.05, 1.0]))
    >>> M = sampled_coupled_loop(dc, Y, params=p, target=target)
    >>> M.shape, round(float(np.max(np.abs(np.linalg.eigvals(M)))), 4)   # stable
    ((7, 7), 0.9951)
    """
    parts = resolve_design(discrete.source, params=params, target=target, weights=weights)
    if not isinstance(admittance, control.StateSpace) or not admittance.isctime():
        raise InvalidParameterError(
            "admittance must be a continuous control.StateSpace from tau_L (Nm) to phi_L (rad), "
            f"got {type(admittance).__name__}.")
    Ae, Be, Ce, De = state_matrices(admittance)
    if Be.shape[1] != 1 or Ce.shape[0] != 1 or Ae.shape[0] == 0 or np.any(De != 0.0):
        raise DimensionError(
            f"admittance must be SISO, with states and no feedthrough (tau_L -> phi_L); got "
            f"{admittance.ninputs} input(s), {admittance.noutputs} output(s), "
            f"{admittance.nstates} state(s), D = {De.tolist()}.")
    A, Bv, Bphi, Ct, Dt, Cw = _sea_matrices(parts.params)
    ne = Ae.shape[0]
    nx = 3 + ne
    Aa = np.block([[A, Bphi @ Ce], [Be @ Ct, Ae + Be @ Dt @ Ce]])
    M = np.zeros((nx + 1, nx + 1))
    M[:nx, :nx] = Aa
    M[:nx, nx] = np.concatenate([Bv[:, 0], np.zeros(ne)])
    Md = la.expm(M * discrete.dt)
    plant = (Md[:nx, :nx], Md[:nx, nx:], np.zeros((nx, 1)), np.hstack([Ct, Dt @ Ce]),
             np.zeros((1, 1)), np.hstack([Cw, np.zeros((1, ne))]))
    ref = _discretize_filter(desired_torque_filter(parts.target, parts.W_phi), discrete)
    loop = _compose(plant, ref, _controller_mats(discrete), bool(computation_delay))
    # the controller and the reference sample phi_L[k] = C_e x_env[k]
    phi = np.zeros((1, loop.F.shape[0]))
    phi[0, 3:nx] = Ce[0]
    return loop.F + loop.G @ phi


def sampled_sensitivity(discrete: DiscreteController, frequency_hz: ArrayLike, *,
                        params: SEAParameters, computation_delay: bool = False) -> np.ndarray:
    """Sensitivity at the plant input of the sampled-data loop, ``1 / (1 + L(z))``.

    ``L(z) = (K_e(z) - K_tau(z)) z^-d G1(z)`` with ``G1(z)`` the zero-order-hold
    sampling of the SEA from the velocity command to ``tau_L`` (plant.py),
    ``K(z)`` the discrete controller and ``d = 1`` with a computation delay.

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    frequency_hz : array_like of float
        Frequencies, Hz (flattened).
    params : SEAParameters
        The actuator.
    computation_delay : bool, optional
        One sample of delay ``z^-1`` in the loop; default False.

    Returns
    -------
    numpy.ndarray
        ``S`` at ``z = exp(2 pi j f dt)``, complex, dimensionless, one per frequency.

    Raises
    ------
    InvalidParameterError
        If ``params`` is not an ``SEAParameters``.
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> dc = discretize(cascade_pi(p, target, kp=200.0, ki=2000.0), 1000.0)
    >>> np.round(np.abs(sampled_sensitivity(dc, [2.0, 100.0], params=p)), 3)
    array([1.243, 1.002])
    """
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    return sampled_sensitivity_function(discrete, params=params,
                                        computation_delay=computation_delay)(frequency_hz)


def sampled_sensitivity_function(discrete: DiscreteController, *, params: SEAParameters,
                                 computation_delay: bool = False
                                 ) -> Callable[[ArrayLike], np.ndarray]:
    """:func:`sampled_sensitivity` with the sampled SEA built once, for many calls.

    Parameters
    ----------
    discrete : DiscreteController
        The discrete controller ``[tau_L, e] -> omega_d``.
    params : SEAParameters
        The actuator.
    computation_delay : bool, optional
        One sample of delay ``z^-1`` in the loop; default False.

    Returns
    -------
    callable
        ``S(frequency_hz)``, the array :func:`sampled_sensitivity` returns.

    Raises
    ------
    InvalidParameterError
        If ``params`` is not an ``SEAParameters``.
    DimensionError
        If the controller does not map two inputs to one output.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> from sea_impedance.lti.discretize import discretize
    >>> p = si.PAPER_PLATFORM
    >>> dc = discretize(cascade_pi(p, si.ImpedanceTarget.stiffness(0.6, p), kp=200.0,
    ...                            ki=2000.0), 1000.0)
    >>> S = sampled_sensitivity_function(dc, params=p)
    >>> np.round(np.abs(S(2.0)), 3)            # as sampled_sensitivity gives at 2 Hz
    array([1.243])
    """
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    Phi, Gv, _ = _sampled_sea(params, discrete.dt, 1.0)
    _, _, _, Ct, _, _ = _sea_matrices(params)
    held = (Phi, Gv, Ct, np.zeros((1, 1)))
    controller = _controller_mats(discrete)

    def S(frequency_hz: ArrayLike) -> np.ndarray:
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        z = np.exp(2j * math.pi * f * discrete.dt)
        g1 = freqresp(held, z)[:, 0, 0]
        K = freqresp(controller, z)
        loop = (K[:, 0, 1] - K[:, 0, 0]) * g1 / (z if computation_delay else 1.0)
        return sensitivity(loop)
    return S
