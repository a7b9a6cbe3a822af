"""A nonlinear SEA "hardware stand-in" running against the discrete controller.

The stand-in replaces the bench of the paper's Fig. 2 for tests and
experiments: the controller runs at the loop rate exactly as it would on the
real-time target, while the continuous physics of the SEA (motor inertia, PI
velocity loop, spring, hand) is integrated between samples with fixed-step
fourth-order Runge-Kutta substeps. Non-idealities, each of which can be
switched off (:meth:`HardwareConfig.ideal`):

* motor velocity saturation: the servo's velocity set-point is clipped at
  ``velocity_limit`` (the spring can still back-drive the motor beyond it);
* encoder quantization of the spring deflection (hence the torque
  measurement ``tau_L = K_s * deflection``) and of the hand position
  ``phi_L``, ``counts_per_revolution`` counts per joint revolution, rounded to
  the nearest count;
* white Gaussian sensor noise on both measurements (seeded
  :class:`numpy.random.Generator`);
* Coulomb friction ``tau_c tanh(omega_A / omega_c)`` on the motor side and a
  settable viscous friction (the linear model's ``b_f`` by default);
* a one-sample computation delay: the command computed from the samples at
  ``t_k`` is applied over ``[t_{k+1}, t_{k+2})``.

With every non-ideality off the stand-in reproduces the linear sampled-data
loop of :func:`~sea_impedance.loop.sampled.discrete_loop` (tested to
1e-9).

Defaults and where they come from
---------------------------------
The linear part is the paper's Table 1 (:class:`~sea_impedance.SEAParameters`).
The rest is **assumed**; the paper does not report it:

* ``velocity_limit``: the motor velocity threshold of the paper, 44 rad/s
  (``params.velocity_limit``).
* ``counts_per_revolution = 28000``: a Maxon MR encoder with 500 counts per
  turn read in quadrature (2000 edges per motor turn) behind the 14:1 gear
  head of Table 1 (``K_g``), i.e. 2.24e-4 rad per count on the joint side.
* noise ``2.2e-4`` rad (about one count) standard deviation on each channel,
  an assumed jitter of magnetic encoders on a vibrating cable drive.
* ``coulomb_friction = 0.01`` Nm on the joint side: the no-load current of a
  25 mm Maxon RE-class motor (about 25 mA at about 25 mNm/A, 0.6 mNm)
  reflected through the 14:1 gear head with its losses; smoothed over
  ``coulomb_velocity = 0.01`` rad/s.
* ``computation_delay = True`` (output written at the next tick) and 10 RK4
  substeps per sample.

References
----------
Yu and Zou (2017), Fig. 2-3, Table 1 and Section 4.3 (experiments).
Maxon Motor, "Encoder MR, type M, 128-1000 CPT" and "RE 25" data sheets
(typical values only).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import control
import numpy as np
from scipy.signal import cont2discrete

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..loop import resolve_design
from ..lti.discretize import DiscreteController
from ..model.motion import Scenario
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.plant import SeaMotion
from ..model.reference import desired_torque_filter
from ..model.weights import Weights
from .runtime import DiscreteImpedanceController

__all__ = ["HardwareConfig", "HardwareRun", "OpenLoopRun", "simulate_hardware", "simulate_open_loop"]


# ----------------------------------------------------------------------------------------------
# Configuration
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HardwareConfig:
    """Non-idealities of the stand-in (see the module docstring for the sources).

    Attributes
    ----------
    velocity_limit : float or None
        Servo velocity set-point saturation, rad/s; None takes
        ``params.velocity_limit`` (44 rad/s in the paper), ``math.inf`` is off.
    counts_per_revolution : int
        Encoder counts per joint revolution for the deflection and ``phi_L``
        measurements; 0 is off.
    deflection_noise_std : float
        Standard deviation of the deflection measurement noise, rad.
    hand_noise_std : float
        Standard deviation of the ``phi_L`` measurement noise, rad.
    coulomb_friction : float
        Coulomb friction on the motor side (joint frame), Nm.
    coulomb_velocity : float
        Smoothing velocity of the friction's ``tanh``, rad/s.
    viscous_friction : float or None
        Motor-side viscous friction, Nm/(rad/s); None uses ``params.b_f``.
    computation_delay : bool
        Apply each command one sample late.
    substeps : int
        RK4 substeps per sample period, >= 1.

    Raises
    ------
    InvalidParameterError
        If a field is out of range: a velocity limit that is not positive (or
        ``math.inf``), a count or substep number that is not an integer
        (>= 0, >= 1), a negative noise or friction, a ``coulomb_velocity``
        that is not positive, or a ``computation_delay`` that is not a bool.

    See Also
    --------
    simulate_hardware, simulate_open_loop

    Examples
    --------
    >>> cfg = HardwareConfig()
    >>> cfg.counts_per_revolution, cfg.coulomb_friction, cfg.computation_delay
    (28000, 0.01, True)
    >>> HardwareConfig.ideal().velocity_limit
    inf
    """

    velocity_limit: float | None = None
    counts_per_revolution: int = 28_000
    deflection_noise_std: float = 2.2e-4
    hand_noise_std: float = 2.2e-4
    coulomb_friction: float = 0.01
    coulomb_velocity: float = 0.01
    viscous_friction: float | None = None
    computation_delay: bool = True
    substeps: int = 10

    def __post_init__(self) -> None:
        if self.velocity_limit is not None and self.velocity_limit != math.inf:
            finite_float("HardwareConfig.velocity_limit (rad/s)", self.velocity_limit,
                         positive=True, hint="Use math.inf to switch the saturation off.")
        for name in ("counts_per_revolution", "substeps"):
            value = getattr(self, name)
            low = 1 if name == "substeps" else 0
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise InvalidParameterError(
                    f"HardwareConfig.{name} must be an integer >= {low}, got {value!r}."
                )
        for name, positive in (("deflection_noise_std", False), ("hand_noise_std", False),
                               ("coulomb_friction", False), ("coulomb_velocity", True)):
            finite_float(f"HardwareConfig.{name}", getattr(self, name), positive=positive,
                         nonnegative=not positive)
        if self.viscous_friction is not None:
            finite_float("HardwareConfig.viscous_friction (Nm/(rad/s))", self.viscous_friction,
                         nonnegative=True)
        if not isinstance(self.computation_delay, bool):
            raise InvalidParameterError(
                f"HardwareConfig.computation_delay must be True or False, got "
                f"{self.computation_delay!r}."
            )

    @classmethod
    def ideal(cls, *, computation_delay: bool = False, substeps: int = 10) -> HardwareConfig:
        """Every non-ideality off: the linear sampled-data loop.

        No saturation (``velocity_limit = math.inf``), no quantization, no
        noise, no Coulomb friction, the viscous friction of ``params.b_f``.

        Parameters
        ----------
        computation_delay : bool
            Apply each command one sample late; default False.
        substeps : int
            RK4 substeps per sample period, >= 1; default 10.

        Returns
        -------
        HardwareConfig
            The ideal configuration.
        """
        return cls(velocity_limit=math.inf, counts_per_revolution=0, deflection_noise_std=0.0,
                   hand_noise_std=0.0, coulomb_friction=0.0, viscous_friction=None,
                   computation_delay=computation_delay, substeps=substeps)

    def with_changes(self, **changes: float | bool | None) -> HardwareConfig:
        """A copy with some fields changed; unknown names are refused.

        Parameters
        ----------
        **changes : float, int, bool or None
            New values by field name (units as in the class docstring).

        Returns
        -------
        HardwareConfig
            The copy, validated like a new configuration.

        Raises
        ------
        InvalidParameterError
            If a name is not a field, or a new value is out of range.
        """
        names = set(self.__dataclass_fields__)
        unknown = sorted(set(changes) - names)
        if unknown:
            raise InvalidParameterError(
                f"unknown HardwareConfig field(s) {unknown}; the fields are {sorted(names)}."
            )
        # the values are checked per field by __post_init__; mypy's replace() wants one type
        return replace(self, **changes)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------------------------
# Simulation
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class HardwareRun:
    """Signals of one stand-in run, one entry per sample ``t_k = k dt``.

    Attributes
    ----------
    t : numpy.ndarray
        s.
    phi_L, phi_L_measured : numpy.ndarray
        Hand position, true and measured, rad.
    tau_L, tau_L_measured : numpy.ndarray
        Interaction torque ``K_s (phi_A - phi_L)``, true and measured, Nm.
    tau_d : numpy.ndarray
        Desired torque computed from the measured ``phi_L``, Nm.
    error : numpy.ndarray
        The controller's input ``e = tau_d - tau_L_measured``, Nm.
    error_true : numpy.ndarray
        ``tau_d(true phi_L) - tau_L``, Nm.
    omega_d : numpy.ndarray
        Velocity command computed at each sample, rad/s.
    omega_A : numpy.ndarray
        Motor velocity, rad/s.
    fault : numpy.ndarray
        The controller's fault flag after each sample (bool).
    rate_hz : float
        Loop rate, Hz.
    config : HardwareConfig
        The non-idealities of the run.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> run = simulate_hardware(dc, p, target, si.Sinusoid(), 0.5)  # 2 rad at 2 Hz, 0.5 s
    >>> run.t.size, run.rate_hz, bool(run.fault.any())
    (500, 1000.0, False)
    >>> round(run.max_interaction_torque, 3)  # Nm
    0.051
    """

    t: np.ndarray
    phi_L: np.ndarray
    phi_L_measured: np.ndarray
    tau_L: np.ndarray
    tau_L_measured: np.ndarray
    tau_d: np.ndarray
    error: np.ndarray
    error_true: np.ndarray
    omega_d: np.ndarray
    omega_A: np.ndarray
    fault: np.ndarray
    rate_hz: float
    config: HardwareConfig = field(repr=False)

    @property
    def max_interaction_torque(self) -> float:
        """max ``|measured tau_L|``, Nm (the paper's "maximal interaction torque")."""
        return float(np.max(np.abs(self.tau_L_measured)))

    @property
    def max_velocity_command(self) -> float:
        """max ``|omega_d|``, rad/s (the paper's "maximal velocity")."""
        return float(np.max(np.abs(self.omega_d)))

    @property
    def max_motor_velocity(self) -> float:
        """max ``|omega_A|``, rad/s."""
        return float(np.max(np.abs(self.omega_A)))

    @property
    def max_tracking_error(self) -> float:
        """max ``|e|`` of the measured signals, Nm (the paper's "worst tracking error")."""
        return float(np.max(np.abs(self.error)))


class _Filter:
    """Plain-float SISO discrete filter for the desired torque."""

    def __init__(self, sys: control.StateSpace, discrete: DiscreteController):
        n = sys.nstates
        A = np.asarray(sys.A, dtype=float).reshape(n, n)
        B = np.asarray(sys.B, dtype=float).reshape(n, 1)
        C = np.asarray(sys.C, dtype=float).reshape(1, n)
        D = np.asarray(sys.D, dtype=float).reshape(1, 1)
        if n:
            how = "zoh" if discrete.method == "zoh" else "bilinear"
            A, B, C, D, _ = cont2discrete((A, B, C, D), discrete.dt, method=how)
        self.A = [list(map(float, row)) for row in A]
        self.B = [float(b) for b in B[:, 0]]
        self.C = [float(c) for c in C[0]]
        self.D = float(D[0, 0])
        self.x = [0.0] * n

    def __call__(self, u: float) -> float:
        x = self.x
        y = self.D * u
        for c, xi in zip(self.C, x, strict=True):
            y += c * xi
        if x:
            self.x = [sum(a * xj for a, xj in zip(row, x, strict=True)) + b * u
                      for row, b in zip(self.A, self.B, strict=True)]
        return y


def _motion(params: SEAParameters, cfg: HardwareConfig, h: float, m: int) -> SeaMotion:
    """The stand-in's physics: the linear SEA with the friction and saturation of ``cfg``."""
    b = params.b_f if cfg.viscous_friction is None else cfg.viscous_friction
    vlim = params.velocity_limit if cfg.velocity_limit is None else cfg.velocity_limit
    return SeaMotion(params.J_A, b, params.K_s, params.K_pv, params.K_iv, h=h, substeps=m,
                     coulomb_friction=cfg.coulomb_friction,
                     coulomb_velocity=cfg.coulomb_velocity, velocity_limit=vlim)


def simulate_hardware(controller: DiscreteImpedanceController | DiscreteController,
                      params: SEAParameters, target: ImpedanceTarget,
                      hand_motion: Scenario | Callable[[np.ndarray], np.ndarray],
                      duration: float, *, config: HardwareConfig | None = None,
                      weights: Weights | None = None, seed: int = 0) -> HardwareRun:
    """Run the discrete controller against the nonlinear SEA stand-in.

    Parameters
    ----------
    controller : DiscreteImpedanceController or DiscreteController
        The runtime controller (it is reset first), or a discrete controller
        for which one is built with its ``velocity_limit`` (else
        ``params.velocity_limit``) and the default anti-windup.
    params : SEAParameters
        The physical SEA (Table 1 for the paper's platform).
    target : ImpedanceTarget
        Desired impedance; ``tau_d = -(P_d W_phi) phi_L`` is computed at the
        loop rate from the measured hand position (static ``-K_d`` for a
        stiffness target, else discretized like the controller).
    hand_motion : Scenario or callable
        The hand motion (e.g. :class:`~sea_impedance.Sinusoid`,
        :class:`~sea_impedance.Multisine`), or any ``phi_L(t)``, rad,
        vectorized over t (s); the hand is a motion source.
    duration : float
        s; ``round(duration * rate)`` samples from t = 0.
    config : HardwareConfig, optional
        Non-idealities; default :class:`HardwareConfig` (typical values).
    weights : Weights, optional
        Only ``W_phi`` is used (desired-torque filter); required unless the
        target is a pure stiffness (then ``W_phi = 1``).
    seed : int
        Seed of the sensor-noise generator (:func:`numpy.random.default_rng`);
        default 0.

    Returns
    -------
    HardwareRun
        The true and measured signals at each sample.

    Raises
    ------
    InvalidParameterError
        If ``controller``, ``params``, ``hand_motion``, ``target``, ``weights``
        or ``config`` is of the wrong type, if a damping or inertia target
        comes without ``weights``, if ``duration`` is not positive or shorter
        than one sample, or if the hand motion is not one finite value per
        time.

    References
    ----------
    Yu and Zou (2017), Fig. 3 (the velocity-sourced SEA), eq. (1)-(3) and
    Section 4.3 (experiments).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.deploy import discretize
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> K = cascade_pi(p, target, kp=200.0, ki=2000.0)
    >>> dc = discretize(K, 1000.0, velocity_limit=p.velocity_limit)
    >>> run = simulate_hardware(dc, p, target, si.Sinusoid(), 0.5,
    ...                         config=HardwareConfig.ideal())
    >>> round(run.max_interaction_torque, 4), round(run.max_velocity_command, 1)  # Nm, rad/s
    (0.0513, 11.7)
    """
    if isinstance(controller, DiscreteController):
        limit = (controller.velocity_limit if controller.velocity_limit is not None
                 else params.velocity_limit)
        controller = DiscreteImpedanceController(controller, velocity_limit=limit)
    if not isinstance(controller, DiscreteImpedanceController):
        raise InvalidParameterError(
            "controller must be a DiscreteImpedanceController or a DiscreteController, got "
            f"{type(controller).__name__}."
        )
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if isinstance(hand_motion, Scenario):
        motion: Callable[[np.ndarray], np.ndarray] = hand_motion.phi_L
    elif callable(hand_motion):
        motion = hand_motion
    else:
        raise InvalidParameterError(
            "hand_motion must be a Scenario (e.g. Sinusoid(), Multisine()) or a callable "
            f"phi_L(t), got {type(hand_motion).__name__}.")
    parts = resolve_design(controller.discrete.source, params=params, target=target,
                           weights=weights)
    cfg = config if config is not None else HardwareConfig()
    if not isinstance(cfg, HardwareConfig):
        raise InvalidParameterError(f"config must be a HardwareConfig, got {type(cfg).__name__}.")
    T = finite_float("duration (s)", duration, positive=True)
    dt = controller.dt
    n_samples = int(round(T / dt))
    if n_samples < 1:
        raise InvalidParameterError(f"duration {T:g} s is shorter than one sample ({dt:g} s).")
    m = cfg.substeps
    h = dt / m

    # Hand motion on the half-substep grid: index 2*(k*m + j) + {0, 1, 2}.
    grid = np.arange(2 * n_samples * m + 1) * (h / 2.0)
    phi_grid = np.asarray(motion(grid), dtype=float).reshape(-1)
    if phi_grid.shape != grid.shape or not np.all(np.isfinite(phi_grid)):
        raise InvalidParameterError(
            "hand_motion(t) must return one finite value per time (rad)."
        )
    phi_list = phi_grid.tolist()
    rng = np.random.default_rng(seed)
    noise_d = (rng.normal(0.0, cfg.deflection_noise_std, n_samples).tolist()
               if cfg.deflection_noise_std > 0 else [0.0] * n_samples)
    noise_h = (rng.normal(0.0, cfg.hand_noise_std, n_samples).tolist()
               if cfg.hand_noise_std > 0 else [0.0] * n_samples)
    q = 2.0 * math.pi / cfg.counts_per_revolution if cfg.counts_per_revolution else 0.0

    Ks = params.K_s
    sea = _motion(params, cfg, h, m)

    ref_sys = desired_torque_filter(parts.target, parts.W_phi)
    ref_meas = _Filter(ref_sys, controller.discrete)
    ref_true = _Filter(ref_sys, controller.discrete)

    controller.reset()
    step = controller.step
    rows: list[tuple[float, ...]] = []
    record = rows.append
    pending = 0.0  # command applied during the current period (delay: last sample's)

    for k in range(n_samples):
        base = 2 * k * m
        phiL = phi_list[base]
        deflection = sea.phiA - phiL
        d_meas = (q * round(deflection / q) if q else deflection) + noise_d[k]
        h_meas = (q * round(phiL / q) if q else phiL) + noise_h[k]
        tau_meas = Ks * d_meas
        tau_d = ref_meas(h_meas)
        e = tau_d - tau_meas
        u = step(tau_meas, e)
        tau_true = Ks * deflection
        record((phiL, h_meas, tau_true, tau_meas, tau_d, e, ref_true(phiL) - tau_true,
                     u, sea.omega, 1.0 if controller.fault else 0.0))
        if cfg.computation_delay:
            v_cmd, pending = pending, u
        else:
            v_cmd = u
        sea.advance(v_cmd, phi_list, base)

    t = np.arange(n_samples) * dt
    out = np.array(rows).T
    return HardwareRun(t=t, phi_L=out[0], phi_L_measured=out[1], tau_L=out[2],
                       tau_L_measured=out[3], tau_d=out[4], error=out[5], error_true=out[6],
                       omega_d=out[7], omega_A=out[8], fault=out[9].astype(bool), config=cfg,
                       rate_hz=1.0 / dt)


@dataclass(frozen=True, eq=False)
class OpenLoopRun:
    """The stand-in driven by a recorded velocity command (no controller): a rig log.

    The physics is integrated once; :meth:`measured` draws the sensors
    (encoder quantization and noise of :class:`HardwareConfig`) for a seed, so
    repeated noisy logs of one run cost no new integration, and are what the
    rig would give, since in open loop the sensor noise does not act on the
    motion.

    Attributes
    ----------
    t, omega_d : numpy.ndarray
        Sample times (s) and the velocity command logged at each (rad/s); with
        ``computation_delay`` it reaches the servo one sample later.
    phi_L, phi_A, tau_L, omega_A : numpy.ndarray
        True hand and motor-side positions (rad), spring torque
        ``K_s (phi_A - phi_L)`` (Nm) and motor velocity (rad/s) at each sample.
    link_clamped : bool
        True when no hand motion was given (``phi_L = 0``).
    params : SEAParameters
        The actuator simulated.
    config : HardwareConfig
        The non-idealities (its sensors are applied by :meth:`measured`).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> log = simulate_open_loop(si.PAPER_PLATFORM, np.full(200, 1.0), 1000.0)
    >>> log.link_clamped, log.t.size
    (True, 200)
    >>> sorted(log.measured(seed=1))
    ['omega_d', 'phi_A', 't', 'tau_L']
    """

    t: np.ndarray
    omega_d: np.ndarray
    phi_L: np.ndarray
    phi_A: np.ndarray
    tau_L: np.ndarray
    omega_A: np.ndarray
    link_clamped: bool
    params: SEAParameters = field(repr=False)
    config: HardwareConfig = field(repr=False)

    def measured(self, seed: int = 0) -> dict[str, np.ndarray]:
        """The logged columns ``t, omega_d, tau_L, phi_A`` (and ``phi_L`` unless clamped).

        ``tau_L`` is ``K_s`` times the quantized, noisy spring deflection (as
        in :func:`simulate_hardware`); ``phi_A`` and ``phi_L`` are quantized
        and carry ``hand_noise_std`` of noise. Each encoder's zero is a random
        fraction of a count (as after any power-up), so the quantization error
        differs from one seed to the next, as between two runs on a rig.

        Parameters
        ----------
        seed : int
            Seed of the encoder zeros and the noise
            (:func:`numpy.random.default_rng`); default 0.

        Returns
        -------
        dict of str to numpy.ndarray
            ``"t"`` (s), ``"omega_d"`` (rad/s), ``"tau_L"`` (Nm), ``"phi_A"``
            (rad) and, unless the link is clamped, ``"phi_L"`` (rad), one
            value per sample (copies).
        """
        cfg = self.config
        rng = np.random.default_rng(seed)
        n = self.t.size
        q = 2.0 * math.pi / cfg.counts_per_revolution if cfg.counts_per_revolution else 0.0

        def sensor(x: np.ndarray, std: float) -> np.ndarray:
            zero = float(rng.uniform(0.0, q)) if q else 0.0
            noise = rng.normal(0.0, std, n) if std > 0 else np.zeros(n)
            return (q * np.round((x + zero) / q) if q else x) + noise

        out = {"t": self.t.copy(), "omega_d": self.omega_d.copy(),
               "tau_L": self.params.K_s * sensor(self.phi_A - self.phi_L,
                                                 cfg.deflection_noise_std),
               "phi_A": sensor(self.phi_A, cfg.hand_noise_std)}
        if not self.link_clamped:
            out["phi_L"] = sensor(self.phi_L, cfg.hand_noise_std)
        return out


def simulate_open_loop(params: SEAParameters, omega_d: np.ndarray, rate_hz: float, *,
                       hand_motion: Scenario | Callable[[np.ndarray], np.ndarray] | None = None,
                       config: HardwareConfig | None = None) -> OpenLoopRun:
    """Play a velocity command on the stand-in, as an identification experiment would.

    Parameters
    ----------
    params : SEAParameters
        The (true) actuator.
    omega_d : array_like
        Velocity command, one value per sample at ``rate_hz``, rad/s (e.g.
        :func:`sea_impedance.identify.excitation`'s ``omega_d``).
    rate_hz : float
        Rate at which the command is sent, Hz.
    hand_motion : Scenario or callable, optional
        The link's motion ``phi_L(t)`` in rad; None clamps the link (``phi_L = 0``).
    config : HardwareConfig, optional
        Non-idealities (saturation, friction, delay, sensors); default
        :class:`HardwareConfig`.

    Returns
    -------
    OpenLoopRun
        The true signals at each sample; :meth:`OpenLoopRun.measured` draws
        the sensors.

    Raises
    ------
    InvalidParameterError
        If ``params`` or ``config`` is of the wrong type, ``rate_hz`` is not
        positive, ``omega_d`` is empty or not finite, or the hand motion is
        not one finite value per time.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> log = simulate_open_loop(si.PAPER_PLATFORM, np.full(200, 1.0), 1000.0,
    ...                          config=HardwareConfig.ideal())  # 1 rad/s for 0.2 s
    >>> round(float(log.omega_A[-1]), 3), round(float(log.tau_L[-1]), 4)  # rad/s, Nm
    (0.964, 0.0092)
    """
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    rate = finite_float("rate_hz (Hz)", rate_hz, positive=True)
    cmd = np.asarray(omega_d, dtype=float).reshape(-1)
    if cmd.size < 1 or not np.all(np.isfinite(cmd)):
        raise InvalidParameterError(
            "omega_d must hold one finite velocity command (rad/s) per sample; got "
            f"{cmd.size} values, {int(np.sum(~np.isfinite(cmd)))} not finite.")
    cfg = config if config is not None else HardwareConfig()
    if not isinstance(cfg, HardwareConfig):
        raise InvalidParameterError(f"config must be a HardwareConfig, got {type(cfg).__name__}.")
    n, m = cmd.size, cfg.substeps
    dt = 1.0 / rate
    h = dt / m
    if hand_motion is None:
        phi_grid = np.zeros(2 * n * m + 1)
    else:
        motion = hand_motion.phi_L if isinstance(hand_motion, Scenario) else hand_motion
        grid = np.arange(2 * n * m + 1) * (h / 2.0)
        phi_grid = np.asarray(motion(grid), dtype=float).reshape(-1)
        if phi_grid.shape != grid.shape or not np.all(np.isfinite(phi_grid)):
            raise InvalidParameterError(
                "hand_motion(t) must return one finite value per time (rad).")
    # With the computation delay each period applies the last sample's command.
    applied = np.concatenate([[0.0], cmd[:-1]]) if cfg.computation_delay else cmd
    states = _motion(params, cfg, h, m).run(applied, phi_grid)
    phi_L = phi_grid[:2 * n * m:2 * m]
    return OpenLoopRun(t=np.arange(n) * dt, omega_d=cmd, phi_L=phi_L, phi_A=states[:, 0],
                       tau_L=params.K_s * (states[:, 0] - phi_L), omega_A=states[:, 1],
                       link_clamped=hand_motion is None, params=params, config=cfg)
