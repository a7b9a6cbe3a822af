"""Time simulation of the physical closed loop: runs, their histories and metrics.

The loop is that of :func:`~sea_impedance.loop.closed_loop_physical` (the
hand drives the spring; the controller tracks ``tau_d = -P_d W_phi phi_L``),
driven by a hand motion of :mod:`~sea_impedance.model.motion`.

The linear simulation is exact for the linear model: the closed loop is
discretized by the matrix exponential with a first-order hold (inputs linear
between samples; ``method="zoh"`` holds them constant) and propagated in
blocks, so a 10 s run at 1 kHz takes a few milliseconds. With
``nonlinear=True`` the velocity command is saturated at the motor velocity
limit; see :func:`simulate` for how.

References
----------
Yu and Zou (2017), Fig. 3 and eq. (1) (SEA model), Fig. 4 (impedance-matching
structure), Section 4.1 and Fig. 6 (hand motion ``phi_L = 2 sin(2 pi 2 t)``
and the reported maximum tracking error and control input).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as la
from numpy.typing import ArrayLike

from .._validation import finite_float
from ..errors import DimensionError, InvalidParameterError
from ..loop import DesignLike, PhysicalLoop, physical_loop
from ..model.motion import Scenario, ideal_desired_torque
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights

__all__ = ["simulate", "SimulationResult", "SimulationMetrics"]

if TYPE_CHECKING:
    from matplotlib.figure import Figure

Signal = float | np.ndarray | Callable[[np.ndarray], ArrayLike] | None


# --------------------------------------------------------------------------- propagation


def _discretize(A: np.ndarray, B: np.ndarray, dt: float,
                method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact hold discretization: ``x+ = Phi x + G0 u_k + G1 u_{k+1}`` (G1 = 0 for ZOH).

    The blocks come from the exponential of an augmented matrix (as in
    :func:`scipy.signal.cont2discrete`, methods ``zoh`` and ``foh``).
    """
    n, p = B.shape
    if method == "zoh":
        M = np.zeros((n + p, n + p))
        M[:n, :n], M[:n, n:] = A * dt, B * dt
        E = la.expm(M)
        return E[:n, :n], E[:n, n:], np.zeros((n, p))
    M = np.zeros((n + 2 * p, n + 2 * p))
    M[:n, :n], M[:n, n:n + p] = A * dt, B * dt
    M[n:n + p, n + p:] = np.eye(p)
    E = la.expm(M)
    phi, g1, g2 = E[:n, :n], E[:n, n:n + p], E[:n, n + p:]
    return phi, g1 - g2, g2


def _propagate(Ad: np.ndarray, Bd: np.ndarray, Cd: np.ndarray, Dd: np.ndarray,
               u: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """Outputs of ``x+ = Ad x + Bd u, y = Cd x + Dd u`` for ``u`` of shape (N, p).

    Lifted in blocks of m samples: the recursion runs over N/m block states,
    everything inside a block is one matrix product. Exact (no approximation
    beyond floating point).
    """
    N, p = u.shape
    n, q = Ad.shape[0], Cd.shape[0]
    m = int(max(4, min(32, math.ceil(math.sqrt(N)))))   # measured best 24-32 at N = 1e4
    nb = -(-N // m)
    up = np.zeros((nb * m, p))
    up[:N] = u
    powers = np.empty((m + 1, n, n))
    powers[0] = np.eye(n)
    for j in range(1, m + 1):
        powers[j] = powers[j - 1] @ Ad
    CP = Cd @ powers[:m]                            # (m, q, n): C Ad^j
    PB = powers[:m] @ Bd                            # (m, n, p): Ad^j B
    H = Cd @ PB                                     # (m, q, p): C Ad^j B
    j_idx = np.arange(m)[:, None]
    lag = j_idx - 1 - np.arange(m)[None, :]         # Markov index j - 1 - i
    T = np.where((lag >= 0)[:, :, None, None], H[np.clip(lag, 0, None)], 0.0)  # (m, m, q, p)
    T[np.arange(m), np.arange(m)] = Dd
    T = T.transpose(0, 2, 1, 3).reshape(m * q, m * p)
    U = up.reshape(nb, m * p).T                     # (m p, nb)
    R = PB[::-1].transpose(1, 0, 2).reshape(n, m * p)
    r = _product(R, U)                              # (n, nb)
    X = np.empty((n, nb))
    x = np.asarray(x0, dtype=float)
    Am = powers[m]
    for b in range(nb):
        X[:, b] = x
        x = Am @ x + r[:, b]
    Y = _product(CP.reshape(m * q, n), X) + _product(T, U)  # (m q, nb)
    return Y.T.reshape(nb * m, q)[:N]


def _product(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` in column chunks small enough for single-threaded BLAS.

    OpenBLAS threads a product once m n k exceeds 2**18; for these small
    matrices the threads cost more than they save, badly so on a busy
    machine (measured 1.4 ms single-threaded against 6-9 ms threaded for a
    10 s run).
    """
    per_column = A.shape[0] * A.shape[1]
    chunk = max(1, (1 << 18) // max(1, per_column))
    if chunk >= B.shape[1]:
        return A @ B
    return np.hstack([A @ B[:, i:i + chunk] for i in range(0, B.shape[1], chunk)])


def _linear_response(loop: PhysicalLoop, w: np.ndarray, dt: float, method: str) -> np.ndarray:
    phi, g0, g1 = _discretize(loop.A, loop.B, dt, method)
    # Standard form with xi = x - G1 u: xi+ = Phi xi + (Phi G1 + G0) u, y = C xi + (D + C G1) u.
    Bd = phi @ g1 + g0
    Dd = loop.D + loop.C @ g1
    xi0 = -g1 @ w[0]
    return _propagate(phi, Bd, loop.C, Dd, w, xi0)


def _saturated_response(loop: PhysicalLoop, w: np.ndarray, dt: float, method: str, limit: float,
                        y_lin: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    """Step the loop with the velocity command saturated, from sample ``start`` on.

    Two affine modes share the state: linear (command = controller output) and
    saturated (command = +-limit, the controller runs on, no anti-windup). The
    mode is chosen at each sample from the controller output and held for the
    step; inside a mode the step is exact.
    """
    N = w.shape[0]
    c_w, d_w = loop.C[3], loop.D[3]
    A_sat = loop.A - np.outer(loop.b_v, c_w)
    B_sat = np.hstack([loop.B - np.outer(loop.b_v, d_w), loop.b_v[:, None]])
    phi_l, g0_l, g1_l = _discretize(loop.A, loop.B, dt, method)
    phi_s, g0_s, g1_s = _discretize(A_sat, B_sat, dt, method)
    w_next = np.vstack([w[1:], w[-1:]])
    drive_lin = w @ g0_l.T + w_next @ g1_l.T
    drive_sat = w @ g0_s[:, :3].T + w_next @ g1_s[:, :3].T
    const = (g0_s[:, 3] + g1_s[:, 3]) * limit
    # State at `start` from the linear run: solve C x = y - D w is not possible in
    # general, so re-run the recursion in state form up to `start`.
    x = np.zeros(loop.A.shape[0])
    for k in range(start):
        x = phi_l @ x + drive_lin[k]
    X = np.empty((N - start, x.size))
    sat = np.zeros(N, dtype=bool)
    for k in range(start, N):
        X[k - start] = x
        request = c_w @ x + d_w @ w[k]
        if request > limit:
            sat[k] = True
            x = phi_s @ x + drive_sat[k] + const
        elif request < -limit:
            sat[k] = True
            x = phi_s @ x + drive_sat[k] - const
        else:
            x = phi_l @ x + drive_lin[k]
    y = y_lin.copy()
    y[start:] = X @ loop.C.T + w[start:] @ loop.D.T
    return y, sat


def _signal(name: str, unit: str, value: Signal, t: np.ndarray) -> np.ndarray:
    if value is None:
        return np.zeros_like(t)
    if callable(value):
        out = np.asarray(value(t), dtype=float)
        if out.shape == ():
            out = np.full_like(t, float(out))
    elif isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool):
        out = np.full_like(t, float(value))
    else:
        try:
            out = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"{name} must be a number, one value per sample, or a function of t ({unit}); "
                f"got {type(value).__name__}."
            ) from None
    if out.shape != t.shape:
        raise DimensionError(
            f"{name} must give one value per time sample ({t.size}), got shape {out.shape}; "
            f"pass an array of length {t.size} or a callable of t (s) returning {unit}."
        )
    if not np.all(np.isfinite(out)):
        i = int(np.flatnonzero(~np.isfinite(out))[0])
        raise InvalidParameterError(
            f"{name} is not finite at t = {t[i]:.6g} s ({float(out[i])!r}); give finite values."
        )
    return out


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class SimulationMetrics:
    """Steady-state figures of a simulation, over ``t >= settle``.

    Attributes
    ----------
    settle : float
        Start of the steady-state window, s.
    max_tracking_error : float
        max ``|tau_d - tau_L|`` with the implementable tau_d, Nm (the paper's
        "worst tracking error", Section 4.1).
    rms_tracking_error : float
        RMS of tau_d - tau_L, Nm.
    max_ideal_tracking_error : float or None
        max ``|(-P_d phi_L) - tau_L|``, Nm; None when the ideal torque is not known
        (a recording with a non-stiffness target).
    max_velocity_command : float
        max ``|omega_d|``, rad/s, the controller's request (the paper's "max
        control input").
    max_motor_velocity : float
        max ``|omega_A|``, rad/s.
    peak_desired_torque : float
        max ``|tau_d|``, Nm.
    peak_interaction_torque : float
        max ``|tau_L|``, Nm.
    velocity_limit : float
        Motor velocity limit, rad/s.
    velocity_limit_reached : bool
        Whether the command reached the limit, ``max_velocity_command >= velocity_limit``.

    See Also
    --------
    SimulationResult.metrics : Makes them.

    References
    ----------
    Yu and Zou (2017), Section 4.1 and Fig. 6.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_passivity_rule(p, target)
    >>> m = simulate(K, si.Sinusoid(), duration=2.0, params=p, target=target).metrics()
    >>> round(m.max_tracking_error, 4), round(m.max_velocity_command, 2), m.velocity_limit_reached
    (0.0069, 10.77, False)
    """

    settle: float
    max_tracking_error: float
    rms_tracking_error: float
    max_ideal_tracking_error: float | None
    max_velocity_command: float
    max_motor_velocity: float
    peak_desired_torque: float
    peak_interaction_torque: float
    velocity_limit: float
    velocity_limit_reached: bool

    def summary(self) -> str:
        """One line per figure, with units.

        Returns
        -------
        str
            The window's start, the tracking errors, the velocity command
            against the limit, the motor velocity and the peak torques.
        """
        ideal = ("-" if self.max_ideal_tracking_error is None
                 else f"{self.max_ideal_tracking_error:.4g} Nm")
        return "\n".join([
            f"steady state after {self.settle:.3g} s",
            f"  max |tau_d - tau_L|   {self.max_tracking_error:.4g} Nm "
            f"(RMS {self.rms_tracking_error:.4g} Nm; vs ideal -P_d phi_L: {ideal})",
            f"  max |omega_d|         {self.max_velocity_command:.4g} rad/s "
            f"(limit {self.velocity_limit:.4g} rad/s, reached: {self.velocity_limit_reached})",
            f"  max |omega_A|         {self.max_motor_velocity:.4g} rad/s",
            f"  peak tau_d / tau_L    {self.peak_desired_torque:.4g} / "
            f"{self.peak_interaction_torque:.4g} Nm",
        ])


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of a closed-loop simulation.

    Attributes
    ----------
    t : numpy.ndarray
        Time, s.
    phi_L : numpy.ndarray
        Hand (handle) position, rad.
    d, n : numpy.ndarray
        Velocity disturbance, rad/s, and position noise, rad.
    tau_d : numpy.ndarray
        Implementable desired torque -P_d W_phi phi_L, Nm.
    tau_L : numpy.ndarray
        Interaction torque, Nm.
    e : numpy.ndarray
        Matching error tau_d - tau_L, Nm.
    omega_d : numpy.ndarray
        Velocity command requested by the controller, rad/s.
    omega_command : numpy.ndarray
        Velocity command applied to the motor loop (saturated when
        ``nonlinear``), rad/s.
    omega_A : numpy.ndarray
        Motor velocity, rad/s.
    tau_ideal : numpy.ndarray or None
        Ideal desired torque -P_d phi_L, Nm, where it can be computed exactly.
    saturated : numpy.ndarray
        Boolean per sample: the command was clipped (always False when linear).
    settle : float
        Default start of the steady-state window for :meth:`metrics`, s.
    velocity_limit : float
        Motor velocity limit, rad/s.
    nonlinear : bool
        Whether the command was saturated.
    method : str
        Hold used for the inputs, ``"foh"`` or ``"zoh"``.
    stable : bool
        Whether the (linear) closed loop is stable.
    scenario : Scenario
        The hand motion.

    See Also
    --------
    simulate : Makes it.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_passivity_rule(p, target)
    >>> r = simulate(K, si.Sinusoid(), duration=2.0, params=p, target=target)
    >>> r.t.size, r.dt, r.stable, bool(r.saturated.any())
    (2001, 0.001, True, False)
    """

    t: np.ndarray
    phi_L: np.ndarray
    d: np.ndarray
    n: np.ndarray
    tau_d: np.ndarray
    tau_L: np.ndarray
    e: np.ndarray
    omega_d: np.ndarray
    omega_command: np.ndarray
    omega_A: np.ndarray
    tau_ideal: np.ndarray | None
    saturated: np.ndarray
    settle: float
    velocity_limit: float
    nonlinear: bool
    method: str
    stable: bool
    scenario: Scenario

    @property
    def dt(self) -> float:
        """Sample time, s."""
        return float(self.t[1] - self.t[0])

    def metrics(self, *, settle: float | None = None) -> SimulationMetrics:
        """Steady-state metrics over ``t >= settle``; see :class:`SimulationMetrics`.

        Parameters
        ----------
        settle : float, optional
            Start of the steady-state window, s, >= 0; default :attr:`settle`.

        Returns
        -------
        SimulationMetrics
            Peaks and RMS over the window, Nm and rad/s.

        Raises
        ------
        InvalidParameterError
            If ``settle`` is negative or not finite, or leaves no sample.
        """
        s = self.settle if settle is None else finite_float("settle (s)", settle,
                                                            nonnegative=True)
        mask = self.t >= s - 1e-12
        if not np.any(mask):
            raise InvalidParameterError(
                f"settle = {s} s leaves no samples: the simulation ends at {self.t[-1]:.6g} s."
            )
        e = self.e[mask]
        ideal = (None if self.tau_ideal is None
                 else float(np.max(np.abs(self.tau_ideal[mask] - self.tau_L[mask]))))
        max_cmd = float(np.max(np.abs(self.omega_d[mask])))
        return SimulationMetrics(
            settle=float(s),
            max_tracking_error=float(np.max(np.abs(e))),
            rms_tracking_error=float(np.sqrt(np.mean(e * e))),
            max_ideal_tracking_error=ideal,
            max_velocity_command=max_cmd,
            max_motor_velocity=float(np.max(np.abs(self.omega_A[mask]))),
            peak_desired_torque=float(np.max(np.abs(self.tau_d[mask]))),
            peak_interaction_torque=float(np.max(np.abs(self.tau_L[mask]))),
            velocity_limit=self.velocity_limit,
            velocity_limit_reached=bool(max_cmd >= self.velocity_limit),
        )

    def plot(self, *, window_s: tuple[float, float] | None = None) -> Figure:
        """Desired vs actual torque and motor velocity; see :func:`~sea_impedance.plot_simulation`.

        Parameters
        ----------
        window_s : (float, float), optional
            Time window to show, s; default the whole run.

        Returns
        -------
        matplotlib.figure.Figure
            Torques (Nm) and velocities (rad/s) over time (s).
        """
        from ..report.plots import plot_simulation

        return plot_simulation(self, window_s=window_s)


# --------------------------------------------------------------------------- simulate


_MAX_SAMPLES = 2e7  # about 1 GiB of histories at 7 states


def simulate(design: DesignLike, scenario: Scenario, *, duration: float,
             params: SEAParameters | None = None, target: ImpedanceTarget | None = None,
             weights: Weights | None = None, dt: float = 1e-3,
             settle: float | None = None, nonlinear: bool = False, disturbance: Signal = None,
             noise: Signal = None, method: str = "foh") -> SimulationResult:
    """Simulate the physical closed loop from rest.

    The loop is that of :func:`~sea_impedance.loop.closed_loop_physical`.

    Parameters
    ----------
    design : ImpedanceDesign, SynthesisResult, control.StateSpace or control.TransferFunction
        A design (which carries its actuator, target and weights), or a bare
        controller ``[tau_L, e] -> omega_d`` given with ``params`` and ``target``.
    scenario : Scenario
        The hand motion, e.g. ``Sinusoid()`` (the paper's 2 rad at 2 Hz).
    duration : float
        Simulated time, s, > 0; samples at ``0, dt, ..., duration``.
    params : SEAParameters, optional
        For a design: evaluate it on another actuator (default the design's
        own). Required with a bare controller.
    target : ImpedanceTarget, optional
        Likewise, the target.
    weights : Weights, optional
        Supplies ``W_phi`` (the shaping of the desired torque); default the
        design's. A bare controller on a damping or inertia target needs it;
        on a pure stiffness target None means ``W_phi = 1``.
    dt : float
        Sample time, s, > 0 and at most ``duration`` (default 1 ms); at most
        2e7 samples.
    settle : float, optional
        Start of the steady-state window used by ``metrics()``, s. Default:
        five time constants of the slowest closed-loop pole, at most half the
        duration.
    nonlinear : bool
        Saturate the velocity command at ``params.velocity_limit``. The
        controller keeps running on the true measurements while its output is
        clipped (no anti-windup). The linear run is used up to the first sample
        where the request exceeds the limit, then the loop is stepped with a
        mode (linear or saturated at +-limit) chosen at each sample and held
        for the step, so the switching instants are resolved to ``dt``.
    disturbance : float, array or callable, optional
        Velocity disturbance d(t), rad/s: a constant, one value per sample, or
        a function of the time array.
    noise : float, array or callable, optional
        Position noise n(t), rad, likewise.
    method : {"foh", "zoh"}
        Inputs linear (default, exact for piecewise-linear inputs) or constant
        between samples.

    Returns
    -------
    SimulationResult
        The time histories (s, rad, Nm, rad/s) and :meth:`~SimulationResult.metrics`.

    Raises
    ------
    InvalidParameterError
        If ``duration``, ``dt`` or ``settle`` is not a positive (``settle``:
        non-negative) finite number, ``dt`` exceeds ``duration``, the run has
        more than 2e7 samples, ``settle`` leaves no sample, ``method`` is not
        ``"foh"`` or ``"zoh"``, ``scenario`` is not a :class:`~sea_impedance.Scenario` or gives
        values that are not finite, ``nonlinear`` is not a bool, a disturbance
        or noise is not finite or not a number, array or function, or the loop
        cannot be closed (see :func:`~sea_impedance.loop.resolve_design`).
    DimensionError
        If a disturbance or noise does not give one value per sample.

    Notes
    -----
    The closed loop is discretized exactly with the matrix exponential and
    propagated in blocks (see ``_propagate``); it agrees with
    :func:`control.forced_response` on the same loop to round-off and is
    much faster. A 10 s run at 1 kHz takes a few milliseconds.

    "Exact" means exact for inputs that are linear between samples. A smooth
    motion differs from its linear interpolation by about
    ``dt**2 |phi_L''| / 8``. This is negligible except where the loop
    differentiates the input: for a target with inertia, ``tau_d`` contains
    ``M_d s^2 W_phi phi_L``, and with the paper's ``W_phi = (500/(s+500))^2``
    the interpolation error reaches ``tau_d`` amplified by about
    ``M_d 500**2``. For the paper's general target at 2 Hz that is 4.5e-4 Nm
    at ``dt = 1e-3`` (0.5 % of tau_d) and 4.5e-6 Nm at ``dt = 1e-4``. Use a
    smaller ``dt`` when such ripple matters; stiffness targets are unaffected.

    References
    ----------
    Yu and Zou (2017), Section 4.1 and Fig. 6.

    Examples
    --------
    The paper's hand motion (2 rad at 2 Hz) on a baseline PI cascade:

    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_passivity_rule(p, target)
    >>> r = simulate(K, si.Sinusoid(), duration=2.0, params=p, target=target)
    >>> round(r.settle, 3), round(r.metrics().max_tracking_error, 4)    # s, Nm
    (0.355, 0.0069)
    """
    duration = finite_float("duration (s)", duration, positive=True)
    dt = finite_float("dt (s)", dt, positive=True)
    if dt > duration:
        raise InvalidParameterError(f"dt = {dt} s exceeds the duration {duration} s.")
    if duration / dt > _MAX_SAMPLES:
        raise InvalidParameterError(
            f"duration / dt = {duration / dt:.3g} samples is more than {_MAX_SAMPLES:.0e}; "
            f"use a larger dt (at least {duration / _MAX_SAMPLES:.3g} s) or a shorter duration."
        )
    if method not in ("foh", "zoh"):
        raise InvalidParameterError(f"method must be 'foh' or 'zoh', got {method!r}.")
    if not isinstance(scenario, Scenario):
        raise InvalidParameterError(
            f"scenario must provide phi_L(t) and derivatives(t) (e.g. Sinusoid(), Multisine(), "
            f"Chirp(), RecordedMotion.from_csv(path)), got {type(scenario).__name__}."
        )
    if not isinstance(nonlinear, bool):
        raise InvalidParameterError(f"nonlinear must be True or False, got {nonlinear!r}.")
    loop = physical_loop(design, params=params, target=target, weights=weights)
    params, target = loop.parts.params, loop.parts.target
    poles = np.linalg.eigvals(loop.A)
    stable = bool(np.all(poles.real < 0.0))
    n_samples = int(math.floor(duration / dt + 1e-9)) + 1
    t = np.arange(n_samples) * dt
    if settle is None:
        slowest = float(np.min(np.abs(poles.real))) if (stable and poles.size) else 0.0
        settle = min(0.5 * duration, 5.0 / slowest) if slowest > 0 else 0.5 * duration
    settle = finite_float("settle (s)", settle, nonnegative=True)
    if settle >= t[-1]:
        raise InvalidParameterError(
            f"settle = {settle} s leaves no steady-state samples in a {t[-1]:.6g} s run; "
            "choose settle < duration."
        )
    phi = np.asarray(scenario.phi_L(t), dtype=float)
    if phi.shape != t.shape or not np.all(np.isfinite(phi)):
        raise InvalidParameterError(
            f"scenario {type(scenario).__name__}.phi_L(t) must return {t.size} finite values."
        )
    d = _signal("disturbance d (rad/s)", "rad/s", disturbance, t)
    nz = _signal("noise n (rad)", "rad", noise, t)
    w = np.column_stack([phi, d, nz])
    y = _linear_response(loop, w, dt, method)
    limit = params.velocity_limit
    saturated = np.zeros(n_samples, dtype=bool)
    if nonlinear:
        over = np.flatnonzero(np.abs(y[:, 3]) > limit)
        if over.size:
            y, saturated = _saturated_response(loop, w, dt, method, limit, y, int(over[0]))
    omega_cmd = np.clip(y[:, 3], -limit, limit) if nonlinear else y[:, 3].copy()
    return SimulationResult(
        t=t, phi_L=phi, d=d, n=nz, tau_d=y[:, 1].copy(), tau_L=y[:, 0].copy(), e=y[:, 2].copy(),
        omega_d=y[:, 3].copy(), omega_command=omega_cmd, omega_A=y[:, 4].copy(),
        tau_ideal=ideal_desired_torque(target, scenario, t), saturated=saturated,
        settle=float(settle), velocity_limit=limit, nonlinear=nonlinear, method=method,
        stable=stable, scenario=scenario,
    )

