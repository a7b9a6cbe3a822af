"""Closed-loop simulation of an SEA impedance controller: scenarios, runs, metrics.

The *physical* closed loop differs from the design model of
:func:`~sea_impedance.build_impedance_plant` in one place only: the real hand
position ``phi_L`` drives the spring directly, whereas the design model lets
the spring see ``W_phi phi_L``. The controller still receives the error
against the implementable desired torque ``tau_d = -P_d W_phi phi_L`` (it
cannot differentiate ``phi_L`` twice), so for a stiffness target with
``W_phi = 1`` the physical loop and the design model coincide. The
disturbance ``d`` (rad/s, added to the velocity command) and the noise ``n``
(rad, subtracted from ``phi_L`` where it enters the spring, as in the paper's
eq. 1) are in physical units: the design model's normalized inputs are
``d / W_d`` and ``n / W_n``.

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

import csv
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import control
import numpy as np

from ._validation import finite_float
from .errors import DimensionError, InvalidParameterError
from .generalized import desired_torque_filter
from .parameters import ImpedanceTarget, SEAParameters
from .plant import sea_state_space
from .synthesis import SynthesisResult
from .weights import Weights

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "Scenario",
    "Sinusoid",
    "Multisine",
    "Chirp",
    "RecordedMotion",
    "closed_loop_physical",
    "ideal_desired_torque",
    "simulate",
    "SimulationResult",
    "SimulationMetrics",
    "plot_simulation",
    "PHYSICAL_INPUTS",
    "PHYSICAL_OUTPUTS",
]

PHYSICAL_INPUTS = ("phi_L", "d", "n")
PHYSICAL_OUTPUTS = ("tau_L", "tau_d", "e", "omega_d", "omega_A")

Signal = float | np.ndarray | Callable[[np.ndarray], Any] | None


# --------------------------------------------------------------------------- scenarios


@runtime_checkable
class Scenario(Protocol):
    """A hand motion: anything with ``phi_L(t)`` and ``derivatives(t)``.

    ``phi_L(t)`` returns the handle position in rad at the times ``t`` (s);
    ``derivatives(t)`` returns ``(phi_L, dphi_L/dt, d2phi_L/dt2)`` in rad,
    rad/s and rad/s^2, or None when they are not known exactly (a recording).
    """

    def phi_L(self, t: np.ndarray) -> np.ndarray: ...

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None: ...


@dataclass(frozen=True)
class Sinusoid:
    """Sinusoidal hand motion ``phi_L = A sin(2 pi f t + phase)``.

    The defaults are the paper's simulated hand motion, 2 rad at 2 Hz
    (Section 4.1).

    Attributes
    ----------
    amplitude_rad : float
        Amplitude A, rad (> 0).
    frequency_hz : float
        Frequency f, Hz (> 0).
    phase_rad : float
        Phase at t = 0, rad.
    """

    amplitude_rad: float = 2.0
    frequency_hz: float = 2.0
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        _set(self, "amplitude_rad", finite_float("Sinusoid.amplitude_rad (rad)",
                                                 self.amplitude_rad, positive=True))
        _set(self, "frequency_hz", finite_float("Sinusoid.frequency_hz (Hz)", self.frequency_hz,
                                                positive=True))
        _set(self, "phase_rad", finite_float("Sinusoid.phase_rad (rad)", self.phase_rad))

    @property
    def omega(self) -> float:
        """Angular frequency, rad/s."""
        return 2.0 * math.pi * self.frequency_hz

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t`` (s), rad."""
        return self.amplitude_rad * np.sin(self.omega * np.asarray(t, dtype=float)
                                           + self.phase_rad)

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s^2."""
        arg = self.omega * np.asarray(t, dtype=float) + self.phase_rad
        a, w = self.amplitude_rad, self.omega
        return a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)


@dataclass(frozen=True)
class Multisine:
    """A sum of ``n_components`` sines spread evenly over a frequency band.

    The component frequencies are ``f_lo + k (f_hi - f_lo) / n_components``
    for ``k = 1 .. n_components`` (no DC component), each with amplitude
    ``amplitude_rad / n_components`` and a phase drawn uniformly from
    ``[0, 2 pi)`` by ``numpy.random.default_rng(seed)``. Hence
    ``|phi_L(t)| <= amplitude_rad`` for every t.

    Attributes
    ----------
    band_hz : (float, float)
        Frequency band ``(f_lo, f_hi)``, Hz, ``0 <= f_lo < f_hi``. The default
        (0, 5) is the paper's human-motion band (Section 4.2).
    amplitude_rad : float
        Bound on |phi_L|, rad (> 0).
    n_components : int
        Number of sines (>= 1).
    seed : int
        Seed of the random phases.
    """

    band_hz: tuple[float, float] = (0.0, 5.0)
    amplitude_rad: float = 1.0
    n_components: int = 10
    seed: int = 0
    _freqs: np.ndarray = field(init=False, repr=False, compare=False)
    _phases: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            lo, hi = self.band_hz
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"Multisine.band_hz must be a pair (f_lo, f_hi) in Hz, got {self.band_hz!r}."
            ) from None
        lo = finite_float("Multisine.band_hz[0] (Hz)", lo, nonnegative=True)
        hi = finite_float("Multisine.band_hz[1] (Hz)", hi, positive=True)
        if hi <= lo:
            raise InvalidParameterError(
                f"Multisine.band_hz must have f_lo < f_hi, got ({lo}, {hi}) Hz."
            )
        _set(self, "band_hz", (lo, hi))
        _set(self, "amplitude_rad", finite_float("Multisine.amplitude_rad (rad)",
                                                 self.amplitude_rad, positive=True))
        for name in ("n_components", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise InvalidParameterError(f"Multisine.{name} must be an integer, got {value!r}.")
        if self.n_components < 1:
            raise InvalidParameterError(
                f"Multisine.n_components must be at least 1, got {self.n_components}."
            )
        if self.seed < 0:
            raise InvalidParameterError(f"Multisine.seed must be zero or positive, got {self.seed}.")
        k = np.arange(1, int(self.n_components) + 1)
        freqs = lo + k * (hi - lo) / int(self.n_components)
        phases = np.random.default_rng(int(self.seed)).uniform(0.0, 2 * np.pi, freqs.size)
        freqs.flags.writeable = False
        phases.flags.writeable = False
        _set(self, "_freqs", freqs)
        _set(self, "_phases", phases)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Component frequencies, Hz (read-only)."""
        return self._freqs

    @property
    def phases_rad(self) -> np.ndarray:
        """Component phases, rad (read-only)."""
        return self._phases

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t`` (s), rad."""
        return self.derivatives(t)[0]

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s^2."""
        t = np.asarray(t, dtype=float)
        w = 2 * np.pi * self._freqs
        arg = np.multiply.outer(t, w) + self._phases
        a = self.amplitude_rad / int(self.n_components)
        s, c = np.sin(arg), np.cos(arg)
        return a * s.sum(-1), a * (c * w).sum(-1), -a * (s * w * w).sum(-1)


@dataclass(frozen=True)
class Chirp:
    """Linear frequency sweep ``phi_L = A sin(theta(t))``.

    The instantaneous frequency rises linearly from ``f0_hz`` at t = 0 to
    ``f1_hz`` at ``sweep_time_s`` and stays at ``f1_hz`` afterwards (the phase
    is continuous).

    Attributes
    ----------
    f0_hz, f1_hz : float
        Start and end frequency, Hz (``f0_hz >= 0``, ``f1_hz > 0``).
    amplitude_rad : float
        Amplitude A, rad (> 0).
    sweep_time_s : float
        Duration of the sweep, s (> 0).
    """

    f0_hz: float = 0.1
    f1_hz: float = 5.0
    amplitude_rad: float = 1.0
    sweep_time_s: float = 10.0

    def __post_init__(self) -> None:
        _set(self, "f0_hz", finite_float("Chirp.f0_hz (Hz)", self.f0_hz, nonnegative=True))
        _set(self, "f1_hz", finite_float("Chirp.f1_hz (Hz)", self.f1_hz, positive=True))
        _set(self, "amplitude_rad", finite_float("Chirp.amplitude_rad (rad)", self.amplitude_rad,
                                                 positive=True))
        _set(self, "sweep_time_s", finite_float("Chirp.sweep_time_s (s)", self.sweep_time_s,
                                                positive=True))

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t`` (s), rad."""
        return self.derivatives(t)[0]

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s^2."""
        t = np.asarray(t, dtype=float)
        T, f0, f1 = self.sweep_time_s, self.f0_hz, self.f1_hz
        rate = (f1 - f0) / T                          # Hz/s
        ts = np.minimum(t, T)
        theta = 2 * np.pi * (f0 * ts + 0.5 * rate * ts**2 + f1 * np.maximum(t - T, 0.0))
        dtheta = 2 * np.pi * np.where(t < T, f0 + rate * ts, f1)
        ddtheta = np.where(t < T, 2 * np.pi * rate, 0.0)
        a = self.amplitude_rad
        s, c = np.sin(theta), np.cos(theta)
        return a * s, a * c * dtheta, a * (c * ddtheta - s * dtheta**2)


@dataclass(frozen=True, eq=False)
class RecordedMotion:
    """A recorded hand motion, linearly interpolated between samples.

    Simulation time 0 is the first sample. The arrays are stored read-only.

    Attributes
    ----------
    time_s : numpy.ndarray
        Sample times, s, strictly increasing, at least two.
    phi_L_rad : numpy.ndarray
        Handle position at those times, rad, finite.
    source : str
        Where the data came from (file name), for messages and reports.
    """

    time_s: np.ndarray
    phi_L_rad: np.ndarray
    source: str = "array"

    def __post_init__(self) -> None:
        try:
            t = np.array(self.time_s, dtype=float, copy=True).ravel()
            x = np.array(self.phi_L_rad, dtype=float, copy=True).ravel()
        except (TypeError, ValueError):
            raise InvalidParameterError(
                "RecordedMotion: time_s and phi_L_rad must be sequences of numbers (s, rad)."
            ) from None
        if t.size != x.size:
            raise DimensionError(
                f"RecordedMotion: time_s has {t.size} samples but phi_L_rad has {x.size}; "
                "give one position per time."
            )
        _check_motion(t, x, lambda i: f"sample {i}", f"RecordedMotion ({self.source})")
        t.flags.writeable = False
        x.flags.writeable = False
        _set(self, "time_s", t)
        _set(self, "phi_L_rad", x)

    @classmethod
    def from_csv(cls, path: str | Path) -> RecordedMotion:
        """Read a CSV file with a header line naming the columns ``time`` (s) and ``phi_L`` (rad).

        Other columns are ignored; blank lines are skipped. Errors name the
        file line (the header is line 1).

        Raises
        ------
        InvalidParameterError
            If the file is missing, lacks a column, or holds a value that is not
            a finite number, or if the times do not strictly increase.
        """
        path = Path(path)
        where = f"motion file {str(path)!r}"
        try:
            text = path.read_text(encoding="utf-8-sig")
        except FileNotFoundError:
            raise InvalidParameterError(f"{where} does not exist.") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InvalidParameterError(f"{where} cannot be read as UTF-8 text: {exc}.") from None
        rows = [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1)
                if any(cell.strip() for cell in row)]
        if not rows:
            raise InvalidParameterError(f"{where} is empty; it needs a header 'time,phi_L' "
                                        "and at least two rows.")
        header_line, header = rows[0]
        names = [h.strip() for h in header]
        missing = [c for c in ("time", "phi_L") if c not in names]
        if missing:
            raise InvalidParameterError(
                f"{where}: the header (line {header_line}) lacks the column(s) {missing}; "
                f"found {names}. Name the columns 'time' (s) and 'phi_L' (rad)."
            )
        it, ix = names.index("time"), names.index("phi_L")
        lines, times, values = [], [], []
        for n, row in rows[1:]:
            if len(row) != len(names):
                raise InvalidParameterError(
                    f"{where}, line {n}: {len(row)} field(s) but the header has {len(names)}."
                )
            parsed = []
            for col, idx in (("time", it), ("phi_L", ix)):
                cell = row[idx].strip()
                try:
                    parsed.append(float(cell))
                except ValueError:
                    raise InvalidParameterError(
                        f"{where}, line {n}: {col} is {cell!r}, not a number."
                    ) from None
            lines.append(n)
            times.append(parsed[0])
            values.append(parsed[1])
        t, x = np.array(times), np.array(values)
        _check_motion(t, x, lambda i: f"line {lines[i]}", where)
        return cls(time_s=t, phi_L_rad=x, source=str(path))

    @property
    def duration(self) -> float:
        """Length of the recording, s."""
        return float(self.time_s[-1] - self.time_s[0])

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t`` (s, from the first sample), rad."""
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < 0.0 or t.max() > self.duration * (1 + 1e-12)):
            raise InvalidParameterError(
                f"times from {t.min():.6g} s to {t.max():.6g} s lie outside the recording "
                f"{self.source!r}, which lasts {self.duration:.6g} s; shorten the duration."
            )
        return np.interp(t + self.time_s[0], self.time_s, self.phi_L_rad)

    def derivatives(self, t: np.ndarray) -> None:
        """None: a recording has no exact derivatives."""
        return None


def _check_motion(t: np.ndarray, x: np.ndarray, where: Callable[[int], str], source: str) -> None:
    if t.size < 2:
        raise InvalidParameterError(
            f"{source}: a recorded motion needs at least two samples, got {t.size}."
        )
    for name, arr in (("time", t), ("phi_L", x)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            i = int(bad[0])
            raise InvalidParameterError(
                f"{source}, {where(i)}: {name} is {float(arr[i])!r}; every value must be finite."
            )
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        i = int(bad[0]) + 1
        raise InvalidParameterError(
            f"{source}, {where(i)}: time {float(t[i])!r} s does not increase from the previous "
            f"sample's {float(t[i - 1])!r} s; times must be strictly increasing."
        )


def _set(obj: object, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def ideal_desired_torque(target: ImpedanceTarget, scenario: Scenario,
                         t: np.ndarray) -> np.ndarray | None:
    """The ideal desired torque ``-P_d phi_L = -(K_d phi_L + B_d phi_L' + M_d phi_L'')``, Nm.

    Unlike the implementable ``-P_d W_phi phi_L`` this needs the derivatives
    of the motion, which the analytic scenarios provide exactly.

    Returns
    -------
    numpy.ndarray or None
        None when the target has damping or inertia and the scenario has no
        exact derivatives (a recording).

    References
    ----------
    Yu and Zou (2017), eq. (5)-(6).
    """
    t = np.asarray(t, dtype=float)
    if target.is_stiffness:
        return -target.K_d * np.asarray(scenario.phi_L(t), dtype=float)
    derivs = scenario.derivatives(t)
    if derivs is None:
        return None
    phi, dphi, ddphi = derivs
    return -(target.K_d * phi + target.B_d * dphi + target.M_d * ddphi)


# --------------------------------------------------------------------------- closed loop


def _resolve_design(design: Any, params: SEAParameters | None, target: ImpedanceTarget | None,
                    weights: Weights | None
                    ) -> tuple[Any, SEAParameters, ImpedanceTarget, Weights | None]:
    """The controller, actuator, target and weights of a design, with the overrides given."""
    from .impedance_design import ImpedanceDesign

    if isinstance(design, ImpedanceDesign):
        return (design.controller, params if params is not None else design.params,
                target if target is not None else design.target,
                weights if weights is not None else design.weights)
    if params is None or target is None:
        raise InvalidParameterError(
            f"a bare controller ({type(design).__name__}) needs params= and target= (and "
            "weights= for W_phi); or pass the ImpedanceDesign that design_impedance_controller "
            "or load_design returns, which carries them.")
    return design, params, target, weights


def _as_controller(controller: Any) -> control.StateSpace:
    if isinstance(controller, SynthesisResult):
        controller = controller.controller
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    if not isinstance(controller, control.StateSpace):
        raise InvalidParameterError(
            f"controller must be a control.StateSpace, TransferFunction or SynthesisResult, "
            f"got {type(controller).__name__}."
        )
    if controller.ninputs != 2 or controller.noutputs != 1:
        raise DimensionError(
            f"the impedance controller must map [tau_L, e] (2 inputs) to omega_d (1 output), "
            f"got {controller.ninputs} input(s) and {controller.noutputs} output(s)."
        )
    if not controller.isctime():
        raise InvalidParameterError(
            f"the controller must be continuous-time (dt=0), got dt={controller.dt}; simulate "
            "the continuous design, or use the deployment tools for a discrete controller."
        )
    return controller


@dataclass(frozen=True)
class _Loop:
    """Matrices of the physical closed loop and where the velocity command enters."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    b_v: np.ndarray    # column of dx/dt per unit of applied velocity command
    states: tuple[str, ...]


@functools.lru_cache(maxsize=32)
def _paper_weights(params: SEAParameters, target: ImpedanceTarget) -> Weights:
    return Weights.paper(params, target)


def _physical_loop(params: SEAParameters, target: ImpedanceTarget, weights: Weights | None,
                   controller: Any) -> _Loop:
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}."
        )
    if weights is None:
        weights = _paper_weights(params, target)
    if not isinstance(weights, Weights):
        raise InvalidParameterError(f"weights must be Weights, got {type(weights).__name__}.")
    K = _as_controller(controller)
    sea = sea_state_space(params)
    Ap, Bp, Cp, Dp = (np.asarray(m, dtype=float) for m in (sea.A, sea.B, sea.C, sea.D))
    F = desired_torque_filter(target, weights.W_phi)
    Af, Bf, Cf, Df = (np.asarray(m, dtype=float) for m in (F.A, F.B, F.C, F.D))
    nk = K.nstates
    Ak = np.asarray(K.A, dtype=float).reshape(nk, nk)
    Bk = np.asarray(K.B, dtype=float).reshape(nk, 2)
    Ck = np.asarray(K.C, dtype=float).reshape(1, nk)
    Dk = np.asarray(K.D, dtype=float).reshape(1, 2)
    nf = Af.shape[0]
    n = 3 + nf + nk
    sp, sf, sk = slice(0, 3), slice(3, 3 + nf), slice(3 + nf, n)
    # Each signal is a pair (row over the states, row over w = [phi_L, d, n]).
    phi_s_w = np.array([1.0, 0.0, -1.0])
    tau_x, tau_w = np.zeros(n), Dp[0, 1] * phi_s_w
    tau_x[sp] = Cp[0]
    om_x, om_w = np.zeros(n), np.zeros(3)
    om_x[sp] = Cp[1]
    td_x, td_w = np.zeros(n), -Df[1, 0] * np.array([1.0, 0.0, 0.0])
    td_x[sf] = -Cf[1]
    e_x, e_w = td_x - tau_x, td_w - tau_w
    y_x, y_w = np.vstack([tau_x, e_x]), np.vstack([tau_w, e_w])
    wd_x, wd_w = (Dk @ y_x).ravel(), (Dk @ y_w).ravel()
    wd_x[sk] += Ck[0]
    A = np.zeros((n, n))
    B = np.zeros((n, 3))
    b_v = np.zeros(n)
    b_v[sp] = Bp[:, 0]
    A[sp, sp] = Ap
    A[sp] += np.outer(Bp[:, 0], wd_x)
    B[sp] += np.outer(Bp[:, 0], wd_w + np.array([0.0, 1.0, 0.0])) + np.outer(Bp[:, 1], phi_s_w)
    if nf:
        A[sf, sf] = Af
        B[sf, 0] = Bf[:, 0]
    A[sk, sk] += Ak
    A[sk] += Bk @ y_x
    B[sk] += Bk @ y_w
    C = np.vstack([tau_x, td_x, e_x, wd_x, om_x])
    D = np.vstack([tau_w, td_w, e_w, wd_w, om_w])
    states = (("phi_A", "omega_A", "xi") + tuple(f"w_phi[{i}]" for i in range(nf))
              + tuple(f"k[{i}]" for i in range(nk)))
    return _Loop(A=A, B=B, C=C, D=D, b_v=b_v, states=states)


def closed_loop_physical(params: SEAParameters, target: ImpedanceTarget,
                         weights: Weights | None, controller: Any) -> control.StateSpace:
    """The physical closed loop from ``[phi_L, d, n]`` to ``[tau_L, tau_d, e, omega_d, omega_A]``.

    The hand position ``phi_L`` (rad) drives the spring directly; the
    controller measures ``tau_L`` and ``e = tau_d - tau_L`` with the
    implementable desired torque ``tau_d = -P_d W_phi phi_L`` (for a stiffness
    target with ``W_phi = 1`` this is ``-K_d phi_L`` and the loop equals the
    design model). ``d`` (rad/s) adds to the velocity command, ``n`` (rad) is
    subtracted from ``phi_L`` where it enters the spring (paper eq. 1); both in
    physical units, i.e. ``W_d`` and ``W_n`` are not applied.

    Parameters
    ----------
    params : SEAParameters
    target : ImpedanceTarget
    weights : Weights or None
        Only ``W_phi`` is used. None means :meth:`Weights.paper` for this
        target, the default of the design function.
    controller : control.StateSpace or SynthesisResult
        Maps ``[tau_L, e]`` to ``omega_d``; a feedthrough is allowed.

    Returns
    -------
    control.StateSpace
        Inputs ``phi_L`` (rad), ``d`` (rad/s), ``n`` (rad); outputs ``tau_L``,
        ``tau_d``, ``e`` (Nm), ``omega_d``, ``omega_A`` (rad/s). States are the
        SEA's ``[phi_A, omega_A, xi]``, those of ``W_phi`` and the controller's.

    References
    ----------
    Yu and Zou (2017), Fig. 3-4, eq. (1)-(3) and (9)-(10).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> target = si.paper_case("stiffness-0.6").target(p)
    >>> r = si.design_impedance_controller(p, target, gamma_e=0.033, gamma_u=29.9)
    >>> cl = closed_loop_physical(p, target, None, r)
    >>> cl.output_labels
    ['tau_L', 'tau_d', 'e', 'omega_d', 'omega_A']
    """
    loop = _physical_loop(params, target, weights, controller)
    return control.ss(loop.A, loop.B, loop.C, loop.D, inputs=list(PHYSICAL_INPUTS),
                      outputs=list(PHYSICAL_OUTPUTS), states=list(loop.states),
                      name="physical_loop")


# --------------------------------------------------------------------------- propagation


def _expm(M: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a degree-18 Taylor polynomial.

    The matrix is scaled to a 1-norm of at most 1/2, where the truncation error
    is below 0.5**19 / 19! < 1e-22, so the result is as accurate as
    :func:`scipy.linalg.expm` (the tests compare the two). It exists because on a
    busy machine scipy's expm of a 13 x 13 matrix was measured at 3-12 ms
    (threaded BLAS/LAPACK calls contending for cores) against 0.05 ms here with
    plain numpy products.
    """
    norm = float(np.linalg.norm(M, 1))
    squarings = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    X = M / (2.0 ** squarings)
    E = np.eye(M.shape[0]) + X
    term = X
    for k in range(2, 19):
        term = term @ X / k
        E = E + term
    for _ in range(squarings):
        E = E @ E
    return E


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
        E = _expm(M)
        return E[:n, :n], E[:n, n:], np.zeros((n, p))
    M = np.zeros((n + 2 * p, n + 2 * p))
    M[:n, :n], M[:n, n:n + p] = A * dt, B * dt
    M[n:n + p, n + p:] = np.eye(p)
    E = _expm(M)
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


def _linear_response(loop: _Loop, w: np.ndarray, dt: float, method: str) -> np.ndarray:
    phi, g0, g1 = _discretize(loop.A, loop.B, dt, method)
    # Standard form with xi = x - G1 u: xi+ = Phi xi + (Phi G1 + G0) u, y = C xi + (D + C G1) u.
    Bd = phi @ g1 + g0
    Dd = loop.D + loop.C @ g1
    xi0 = -g1 @ w[0]
    return _propagate(phi, Bd, loop.C, Dd, w, xi0)


def _saturated_response(loop: _Loop, w: np.ndarray, dt: float, method: str, limit: float,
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
        max |tau_d - tau_L| with the implementable tau_d, Nm (the paper's
        "worst tracking error", Section 4.1).
    rms_tracking_error : float
        RMS of tau_d - tau_L, Nm.
    max_ideal_tracking_error : float or None
        max |(-P_d phi_L) - tau_L|, Nm; None when the ideal torque is not known
        (a recording with a non-stiffness target).
    max_velocity_command : float
        max |omega_d|, rad/s, the controller's request (the paper's "max
        control input").
    max_motor_velocity : float
        max |omega_A|, rad/s.
    peak_desired_torque : float
        max |tau_d|, Nm.
    peak_interaction_torque : float
        max |tau_L|, Nm.
    velocity_limit : float
        Motor velocity limit, rad/s.
    velocity_limit_reached : bool
        Whether the command reached the limit, ``max_velocity_command >= velocity_limit``.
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
        """One line per figure, with units."""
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
    scenario: Any

    @property
    def dt(self) -> float:
        """Sample time, s."""
        return float(self.t[1] - self.t[0])

    def metrics(self, *, settle: float | None = None) -> SimulationMetrics:
        """Steady-state metrics over ``t >= settle`` (default: ``self.settle``), see
        :class:`SimulationMetrics`."""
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
        """Desired vs actual torque and motor velocity; see :func:`plot_simulation`."""
        return plot_simulation(self, window_s=window_s)


# --------------------------------------------------------------------------- simulate


_MAX_SAMPLES = 2e7  # about 1 GiB of histories at 7 states


def simulate(design: Any, scenario: Scenario, *, duration: float,
             params: SEAParameters | None = None, target: ImpedanceTarget | None = None,
             weights: Weights | None = None, dt: float = 1e-3,
             settle: float | None = None, nonlinear: bool = False, disturbance: Signal = None,
             noise: Signal = None, method: str = "foh") -> SimulationResult:
    """Simulate the physical closed loop (see :func:`closed_loop_physical`) from rest.

    Parameters
    ----------
    design : ImpedanceDesign, control.StateSpace or SynthesisResult
        A design (which carries its actuator, target and weights), or a bare
        controller ``[tau_L, e] -> omega_d`` given with ``params`` and ``target``.
    scenario : Scenario
        The hand motion, e.g. ``Sinusoid()`` (the paper's 2 rad at 2 Hz).
    params, target : SEAParameters, ImpedanceTarget, optional
        For a design: evaluate it on another actuator or target (default the
        design's own). Required with a bare controller.
    weights : Weights, optional
        Supplies ``W_phi`` (the shaping of the desired torque); default the
        design's. With a bare controller None means the paper's weights for
        the target.
    duration : float
        Simulated time, s; samples at ``0, dt, ..., duration``.
    dt : float
        Sample time, s (default 1 ms).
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
    controller, params, target, weights = _resolve_design(design, params, target, weights)
    loop = _physical_loop(params, target, weights, controller)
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


# --------------------------------------------------------------------------- plotting


def _root_figure(ax: Axes) -> Figure:
    """The top-level Figure an Axes belongs to (also through a sub-figure)."""
    from matplotlib.figure import Figure

    fig = ax.figure
    root = getattr(fig, "figure", fig)      # a SubFigure knows its root Figure
    if not isinstance(root, Figure):
        raise InvalidParameterError("the axes given are not part of a matplotlib Figure.")
    return root


def plot_simulation(result: SimulationResult, *, window_s: tuple[float, float] | None = None,
                    axes: Sequence[Axes] | None = None, title: str | None = None,
                    legend: bool = True) -> Figure:
    """Plot desired vs actual torque (Nm) and the velocities (rad/s) over time (s).

    Parameters
    ----------
    result : SimulationResult
    window_s : (float, float), optional
        Time window to show, s; default the whole run. The transient before
        ``result.settle`` is shaded.
    axes : pair of matplotlib Axes, optional
        Draw into these (torque, velocity) instead of a new figure.
    title : str, optional
        Title above the torque axes.
    legend : bool
        Draw a legend in each axes (headroom is left for it).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 5.5), layout="constrained")
        ax_tau, ax_vel = fig.subplots(2, 1, sharex=True)
    else:
        ax_tau, ax_vel = axes
        fig = _root_figure(ax_tau)
    t = result.t
    mask = np.ones(t.size, dtype=bool)
    if window_s is not None:
        lo, hi = window_s
        mask = (t >= lo) & (t <= hi)
        if not np.any(mask):
            raise InvalidParameterError(
                f"window_s = {window_s} s contains no samples of the run [0, {t[-1]:.6g}] s."
            )
    tt = t[mask]
    ax_tau.plot(tt, result.tau_d[mask], "--", color="tab:blue", lw=1.6,
                label=r"desired $\tau_d$")
    ax_tau.plot(tt, result.tau_L[mask], color="tab:orange", lw=1.2, label=r"actual $\tau_L$")
    ax_tau.plot(tt, result.e[mask], color="0.45", lw=0.9, label=r"error $\tau_d-\tau_L$")
    ax_tau.set_ylabel("torque (Nm)")
    ax_vel.plot(tt, result.omega_d[mask], color="tab:green", lw=1.2,
                label=r"command $\omega_d$")
    if result.nonlinear and result.saturated.any():
        ax_vel.plot(tt, result.omega_command[mask], color="tab:olive", lw=1.0, ls="--",
                    label="applied (saturated)")
    ax_vel.plot(tt, result.omega_A[mask], color="tab:purple", lw=0.9, alpha=0.8,
                label=r"motor $\omega_A$")
    lim = result.velocity_limit
    peak = float(np.max(np.abs(result.omega_d[mask]))) if tt.size else 0.0
    if peak > 0.5 * lim:
        for sign in (1, -1):
            ax_vel.axhline(sign * lim, color="tab:red", ls=":", lw=1.0,
                           label="velocity limit" if sign > 0 else None)
    ax_vel.set_ylabel("velocity (rad/s)")
    ax_vel.set_xlabel("time (s)")
    for ax in (ax_tau, ax_vel):
        if tt.size and result.settle > tt[0]:
            ax.axvspan(tt[0], min(result.settle, tt[-1]), color="0.9", zorder=0,
                       label="transient" if ax is ax_tau else None)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(tt[0], tt[-1])
        if legend:
            lo, hi = ax.get_ylim()
            ax.set_ylim(lo, hi + 0.3 * (hi - lo))
            ax.legend(loc="upper right", fontsize=8, ncol=4)
    if title:
        ax_tau.set_title(title)
    return fig
