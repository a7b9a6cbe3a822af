"""Discretization of an impedance controller for a fixed loop rate.

A continuous controller ``K(s)`` from :func:`~sea_impedance.design_impedance_controller`
runs on a real-time target at a fixed loop rate. :func:`discretize` turns it
into a :class:`DiscreteController` (Tustin with pre-warping, or zero-order
hold) and refuses rates too low for the controller's own dynamics;
:func:`~sea_impedance.loop.sampled.sampled_data_check` then closes the
loop around the sampled SEA.

References
----------
K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
Sections 8.2 (Tustin with pre-warping) and 2.3 (zero-order-hold sampling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, TypeAlias, runtime_checkable

import control
import numpy as np
from scipy.signal import cont2discrete

from .._validation import finite_float
from ..errors import DimensionError, DiscretizationError, InvalidParameterError

__all__ = [
    "CarriesController",
    "DiscreteController",
    "discretize",
    "bilinear",
    "default_prewarp_hz",
    "tustin_points",
    "warped_period",
    "minimum_rate_hz",
    "NYQUIST_MARGIN",
]

NYQUIST_MARGIN = 5.0
"""Default margin factor over the Nyquist rate of the fastest controller pole.

The loop rate must satisfy ``rate_hz >= 2 * NYQUIST_MARGIN * f_fast`` with
``f_fast = max|p_i| / (2 pi)``, i.e. at least ten samples per period of the
fastest controller mode (``|p| T <= 0.63``), inside the range
``omega T = 0.1 ... 0.6`` that Astrom and Wittenmark recommend for
discretized continuous designs.
"""

_METHODS = ("tustin", "zoh")


@runtime_checkable
class CarriesController(Protocol):
    """A value that holds a continuous controller in its ``controller`` attribute.

    A ``SynthesisResult`` or an ``ImpedanceDesign`` (named by the attribute: this
    layer imports no SEA code). A runtime-checkable protocol:
    ``isinstance(x, CarriesController)`` tells whether ``x`` has a ``controller``
    attribute. :func:`discretize`, :func:`minimum_rate_hz` and the loop engine
    (:mod:`sea_impedance.loop`) take such a value wherever they take a controller.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is not instantiated (calling it raises ``TypeError``).

    Returns
    -------
    CarriesController
        Nothing; see above.

    Attributes
    ----------
    controller : control.StateSpace
        The continuous controller; for the SEA's designs, inputs ``[tau_L, e]``
        (N·m), output ``omega_d`` (rad/s).

    Examples
    --------
    >>> import control
    >>> from types import SimpleNamespace
    >>> K = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    >>> isinstance(K, CarriesController)
    False
    >>> isinstance(SimpleNamespace(controller=K), CarriesController)
    True
    """

    @property
    def controller(self) -> control.StateSpace: ...


#: What :func:`discretize` and :func:`minimum_rate_hz` accept as the controller.
Controller: TypeAlias = CarriesController | control.StateSpace | control.TransferFunction


def _readonly(a: Any, shape: tuple[int, int]) -> np.ndarray:
    out = np.array(a, dtype=float).reshape(shape)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class DiscreteController:
    """A controller discretized for a fixed loop rate.

    ``x[k+1] = Ad x[k] + Bd y[k]``, ``u[k] = Cd x[k] + Dd y[k]`` with
    ``y = [tau_L (Nm), e (Nm)]`` and ``u = omega_d`` (rad/s) for the SEA.

    Built by :func:`discretize`; the constructor checks and stores the
    matrices as read-only float arrays of the shapes ``Dd`` implies.

    Attributes
    ----------
    Ad, Bd, Cd, Dd : numpy.ndarray
        Discrete state-space matrices (read-only), in the coordinates of the
        continuous source: shapes ``(n, n)``, ``(n, m)``, ``(p, n)``,
        ``(p, m)``; ``Bd`` and ``Dd`` map the inputs' units (Nm) to the
        output's (rad/s).
    dt : float
        Sample period, s (positive).
    method : str
        ``"tustin"`` or ``"zoh"``.
    prewarp_hz : float or None
        Frequency, Hz, where the Tustin map is exact (None for ZOH, for a
        static gain, and for the plain bilinear map).
    source : control.StateSpace
        The continuous controller that was discretized.
    velocity_limit : float or None
        Motor velocity limit, rad/s, the runtime saturates the output at
        (None when not given; the runtime then asks for one).

    Raises
    ------
    InvalidParameterError
        If ``dt`` is not a positive finite number, ``method`` is not
        ``"tustin"`` or ``"zoh"``, or ``prewarp_hz`` or ``velocity_limit`` is
        given and not a positive finite number.
    DimensionError
        If a matrix has a size other than its shape needs, or non-finite
        entries.

    See Also
    --------
    discretize : Build one from a continuous controller.

    Examples
    --------
    >>> import control
    >>> K = control.ss(control.tf([100.0], [1.0, 100.0]))
    >>> d = discretize(K, 1000.0, velocity_limit=44.0)
    >>> d.method, round(d.prewarp_hz, 3), d.rate_hz, d.nstates
    ('tustin', 15.915, 1000.0, 1)
    >>> d.Ad.flags.writeable
    False
    """

    Ad: np.ndarray
    Bd: np.ndarray
    Cd: np.ndarray
    Dd: np.ndarray
    dt: float
    method: str
    prewarp_hz: float | None
    source: control.StateSpace
    velocity_limit: float | None = None

    def __post_init__(self) -> None:
        dt = finite_float("DiscreteController.dt (s)", self.dt, positive=True)
        object.__setattr__(self, "dt", dt)
        if self.method not in _METHODS:
            raise InvalidParameterError(
                f"DiscreteController.method must be one of {list(_METHODS)}, got {self.method!r}."
            )
        Ad = np.atleast_2d(np.asarray(self.Ad, dtype=float))
        n = Ad.shape[0] if Ad.size else 0
        Dd = np.atleast_2d(np.asarray(self.Dd, dtype=float))
        p, m = Dd.shape
        mats = {"Ad": (self.Ad, (n, n)), "Bd": (self.Bd, (n, m)), "Cd": (self.Cd, (p, n)),
                "Dd": (self.Dd, (p, m))}
        for name, (value, shape) in mats.items():
            arr = np.asarray(value, dtype=float)
            if arr.size != shape[0] * shape[1]:
                raise DimensionError(
                    f"DiscreteController.{name} has {arr.size} entries; expected shape {shape}."
                )
            arr = _readonly(arr, shape)
            if not np.all(np.isfinite(arr)):
                raise DimensionError(f"DiscreteController.{name} has non-finite entries.")
            object.__setattr__(self, name, arr)
        if self.prewarp_hz is not None:
            object.__setattr__(self, "prewarp_hz",
                               finite_float("prewarp_hz (Hz)", self.prewarp_hz, positive=True))
        if self.velocity_limit is not None:
            object.__setattr__(self, "velocity_limit", finite_float(
                "velocity_limit (rad/s)", self.velocity_limit, positive=True))

    @property
    def rate_hz(self) -> float:
        """Loop rate, Hz."""
        return 1.0 / self.dt

    @property
    def nstates(self) -> int:
        """Number of states ``n``."""
        return int(self.Ad.shape[0])

    @property
    def ninputs(self) -> int:
        """Number of inputs ``m`` (2 for the SEA: ``tau_L``, ``e``)."""
        return int(self.Dd.shape[1])

    @property
    def noutputs(self) -> int:
        """Number of outputs ``p`` (1 for the SEA: ``omega_d``)."""
        return int(self.Dd.shape[0])

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of ``Ad`` (z-plane)."""
        return np.linalg.eigvals(self.Ad) if self.nstates else np.array([], dtype=complex)

    def to_statespace(self) -> control.StateSpace:
        """The controller as a discrete-time python-control ``StateSpace``.

        Returns
        -------
        control.StateSpace
            ``(Ad, Bd, Cd, Dd)`` with sample time ``dt`` (s) and the input and
            output labels of ``source``.
        """
        return control.ss(self.Ad, self.Bd, self.Cd, self.Dd, self.dt,
                          inputs=list(self.source.input_labels),
                          outputs=list(self.source.output_labels))


def _as_continuous(controller: Any) -> control.StateSpace:
    sys = getattr(controller, "controller", controller)  # accept a SynthesisResult
    if isinstance(sys, control.TransferFunction):
        sys = control.tf2ss(sys)
    if not isinstance(sys, control.StateSpace):
        raise InvalidParameterError(
            "expected a control.StateSpace controller or a SynthesisResult, got "
            f"{type(controller).__name__}."
        )
    if not sys.isctime():  # dt=0, or None for a static gain
        raise InvalidParameterError(
            f"the controller to discretize must be continuous-time (dt=0), got dt={sys.dt}."
        )
    for m in (sys.A, sys.B, sys.C, sys.D):
        if not np.all(np.isfinite(np.asarray(m, dtype=float))):
            raise InvalidParameterError("the controller has non-finite entries (NaN or inf).")
    return sys


def fastest_pole(sys: Any) -> float:
    """The largest pole magnitude of a state-space system, rad/s (0 without states): the
    measure of the loop-rate rule."""
    A = np.asarray(sys.A, dtype=float)
    return float(np.max(np.abs(np.linalg.eigvals(A)))) if A.size else 0.0


def default_prewarp_hz(fastest_pole_hz: float, rate_hz: float) -> float | None:
    """The pre-warp :func:`discretize` uses by default.

    Parameters
    ----------
    fastest_pole_hz : float
        Magnitude of the controller's fastest pole, Hz (``max|p_i| / (2 pi)``;
        0 for a static gain).
    rate_hz : float
        Loop rate, Hz.

    Returns
    -------
    float or None
        ``fastest_pole_hz`` (Hz) when ``0 < fastest_pole_hz < rate_hz / 4``,
        else None (the plain bilinear map).

    Examples
    --------
    >>> default_prewarp_hz(26.0, 1000.0), default_prewarp_hz(300.0, 1000.0)
    (26.0, None)
    """
    return fastest_pole_hz if 0.0 < fastest_pole_hz < rate_hz / 4.0 else None


def warped_period(dt: float, prewarp_hz: float | None) -> float:
    """The period that turns the plain bilinear map into Tustin with pre-warping.

    Tustin with pre-warp, ``s = (w1 / tan(w1 T / 2)) (z - 1)/(z + 1)``, is the
    plain bilinear map ``s = (2 / T_w) (z - 1)/(z + 1)`` with
    ``T_w = 2 tan(w1 T / 2) / w1`` in place of ``T``: ``w1`` maps exactly.

    Parameters
    ----------
    dt : float
        Sample period ``T``, s.
    prewarp_hz : float or None
        Pre-warp frequency ``w1 / (2 pi)``, Hz, below the Nyquist frequency
        ``1 / (2 dt)``; None for the plain bilinear map.

    Returns
    -------
    float
        ``T_w``, s; ``dt`` itself when ``prewarp_hz`` is None.

    References
    ----------
    K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
    Section 8.2.

    Examples
    --------
    >>> warped_period(1e-3, None)
    0.001
    >>> f"{warped_period(1e-3, 50.0):.6g}"
    '0.00100831'
    """
    if prewarp_hz is None:
        return dt
    w1 = 2.0 * math.pi * prewarp_hz
    return 2.0 * math.tan(w1 * dt / 2.0) / w1


def bilinear(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, period: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The bilinear (Tustin) map of a state-space realization, without validation.

    ``s = (2 / T) (z - 1)/(z + 1)``: with ``E = I - A T / 2``,
    ``A_d = E^-1 (I + A T / 2)``, ``B_d = E^-1 B T``, ``C_d = C E^-1``,
    ``D_d = D + C B_d / 2``, the generalized bilinear transformation with
    ``alpha = 1/2`` (Zhang, Chen and Chen 2009), the realization
    :func:`scipy.signal.cont2discrete` returns for ``method="bilinear"``, made
    for the hot loops that discretize one small controller at a time (the
    specification design's stability margins). Give :func:`warped_period`'s
    period for Tustin with pre-warping.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        Shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    period : float
        ``T``, s.

    Returns
    -------
    Ad, Bd, Cd, Dd : numpy.ndarray
        The discrete realization, same shapes.

    References
    ----------
    G. Zhang, X. Chen and T. Chen, "Digital redesign via the generalized bilinear
    transformation", Int. J. Control 82(4), 2009.

    Examples
    --------
    >>> Ad, Bd, Cd, Dd = bilinear(np.array([[-2.0]]), np.array([[1.0]]), np.array([[1.0]]),
    ...                           np.array([[0.0]]), 0.1)
    >>> float(Ad[0, 0]), float(Bd[0, 0])     # (1 - 0.1) / (1 + 0.1), 0.1 / 1.1
    (0.8181818181818181, 0.09090909090909091)
    """
    n = A.shape[0]
    E = np.eye(n) - (0.5 * period) * A
    Ad = np.linalg.solve(E, np.eye(n) + (0.5 * period) * A)
    Bd = np.linalg.solve(E, period * B)
    Cd = np.linalg.solve(E.T, C.T).T
    return Ad, Bd, Cd, D + 0.5 * (C @ Bd)


def tustin_points(frequency_hz: np.ndarray, rate_hz: float,
                  prewarp_hz: float | None = None) -> np.ndarray:
    """The points ``s`` where a continuous system responds as its Tustin discretization at
    ``rate_hz`` (with ``prewarp_hz``) does at ``z = exp(2 pi j f / rate_hz)``.

    ``s = (2 / T_w) j tan(pi f / rate_hz)``, ``T_w`` the pre-warped period
    (:func:`warped_period`).

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        Frequencies ``f``, Hz, below the Nyquist frequency ``rate_hz / 2``.
    rate_hz : float
        Loop rate, Hz.
    prewarp_hz : float, optional
        Pre-warp frequency, Hz; None (default) for the plain bilinear map.

    Returns
    -------
    numpy.ndarray
        Complex points on the imaginary axis, rad/s, the shape of
        ``frequency_hz``.

    Examples
    --------
    >>> import numpy as np
    >>> s = tustin_points(np.array([50.0]), 1000.0, prewarp_hz=50.0)
    >>> bool(np.isclose(s[0], 2j * np.pi * 50.0))
    True
    """
    dt = 1.0 / rate_hz
    return 2j / warped_period(dt, prewarp_hz) * np.tan(np.pi * np.asarray(frequency_hz) * dt)


def minimum_rate_hz(controller: Controller, *, nyquist_margin: float = NYQUIST_MARGIN) -> float:
    """Lowest loop rate, Hz, :func:`discretize` accepts for this controller.

    ``2 * nyquist_margin * max|p_i| / (2 pi)`` over the controller poles
    ``p_i`` (rad/s); 0 for a static gain.

    Parameters
    ----------
    controller : control.StateSpace, control.TransferFunction or SynthesisResult
        Continuous controller, or any object with a ``controller`` attribute
        holding one.
    nyquist_margin : float
        Margin factor over the Nyquist rate, positive; default
        :data:`NYQUIST_MARGIN` (5).

    Returns
    -------
    float
        The lowest accepted rate, Hz.

    Raises
    ------
    InvalidParameterError
        If ``controller`` is not a continuous-time system with finite entries,
        or ``nyquist_margin`` is not a positive finite number.

    Examples
    --------
    >>> import control
    >>> round(minimum_rate_hz(control.tf([100.0], [1.0, 100.0])), 2)
    159.15
    """
    margin = finite_float("nyquist_margin", nyquist_margin, positive=True)
    return 2.0 * margin * fastest_pole(_as_continuous(controller)) / (2.0 * math.pi)


def discretize(controller: Controller, rate_hz: float, *, method: str = "tustin",
               prewarp_hz: float | None = None, velocity_limit: float | None = None,
               nyquist_margin: float = NYQUIST_MARGIN) -> DiscreteController:
    """Discretize a continuous controller for a loop running at ``rate_hz``.

    Parameters
    ----------
    controller : control.StateSpace, control.TransferFunction or SynthesisResult
        Continuous controller (for the SEA: ``[tau_L, e] -> omega_d``), or any
        object with a ``controller`` attribute holding one.
    rate_hz : float
        Loop rate, Hz (sample period ``dt = 1 / rate_hz`` s).
    method : {"tustin", "zoh"}
        ``"tustin"``: bilinear map with pre-warping (default), which keeps
        stability and maps the frequency ``prewarp_hz`` exactly.
        ``"zoh"``: zero-order hold on the controller inputs (step invariant;
        a strictly proper controller stays strictly proper, ``Dd = 0``).
    prewarp_hz : float, optional
        Tustin only: frequency, Hz, where the discrete and continuous
        frequency responses agree exactly; must lie below the Nyquist
        frequency ``rate_hz / 2``. Default: the magnitude of the fastest
        controller pole, ``max|p_i| / (2 pi)`` (about 26 Hz for the paper's
        0.6 K_s design), where Tustin's frequency warping
        ``omega -> (2/T) atan(omega T / 2)`` is largest within the
        controller's dynamics; below it the relative frequency error stays
        under ``(|p| T)^2 / 12`` (0.2 % at 1 kHz). For a static gain the
        pre-warp is irrelevant and recorded as None; so it is when the fastest
        pole lies above a quarter of the rate (only possible with
        ``nyquist_margin < 2``), where the plain bilinear map is used.
    velocity_limit : float, optional
        Motor velocity limit, rad/s, stored for the runtime's saturation.
    nyquist_margin : float
        Rate rule: ``rate_hz >= 2 * nyquist_margin * max|p_i| / (2 pi)``;
        see :data:`NYQUIST_MARGIN`.

    Returns
    -------
    DiscreteController
        The discretized controller at ``dt = 1 / rate_hz`` s, with the
        pre-warp used (None for ZOH, a static gain or the plain bilinear map).

    Raises
    ------
    DiscretizationError
        If ``rate_hz`` is below the rate rule (the message names the fastest
        pole in rad/s and Hz and the lowest acceptable rate), or if
        ``prewarp_hz`` is not below the Nyquist frequency.
    InvalidParameterError
        For an unknown method, a controller that is not a continuous-time
        system with finite entries, a ``rate_hz``, ``nyquist_margin``,
        ``prewarp_hz`` or ``velocity_limit`` that is not a positive finite
        number, or a ``prewarp_hz`` with ``method="zoh"``.

    References
    ----------
    K. J. Astrom and B. Wittenmark, *Computer-Controlled Systems*, 3rd ed.,
    Sections 8.2 (Tustin with pre-warping) and 2.3 (zero-order-hold sampling).

    Examples
    --------
    >>> import control
    >>> K = control.ss(control.tf([100.0], [1.0, 100.0]))
    >>> d = discretize(K, 1000.0, method="zoh")
    >>> round(float(d.Ad[0, 0]), 6)  # exp(-100 * 0.001)
    0.904837
    """
    sys = _as_continuous(controller)
    rate = finite_float("rate_hz (loop rate, Hz)", rate_hz, positive=True,
                        hint="Give the real-time loop rate, e.g. 1000.0.")
    if method not in _METHODS:
        raise InvalidParameterError(
            f"unknown discretization method {method!r}; use 'tustin' or 'zoh'."
        )
    margin = finite_float("nyquist_margin", nyquist_margin, positive=True)
    fastest = fastest_pole(sys)
    needed = 2.0 * margin * fastest / (2.0 * math.pi)
    if rate < needed:
        raise DiscretizationError(
            f"loop rate {rate:g} Hz is too low for this controller: its fastest pole is at "
            f"{fastest:.4g} rad/s ({fastest / (2 * math.pi):.4g} Hz), and the rule rate >= "
            f"2 x {margin:g} x {fastest / (2 * math.pi):.4g} Hz (Nyquist with a margin factor "
            f"of {margin:g}) needs at least {needed:.4g} Hz. Run the loop at "
            f"{math.ceil(needed)} Hz or faster, or design a slower controller."
        )
    dt = 1.0 / rate
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0] if A.size else 0
    A = A.reshape(n, n)
    B = B.reshape(n, sys.ninputs)
    C = C.reshape(sys.noutputs, n)
    used_prewarp: float | None = None
    if method == "zoh":
        if prewarp_hz is not None:
            raise InvalidParameterError(
                "prewarp_hz applies to method='tustin' only; drop it for method='zoh'."
            )
        Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), dt, method="zoh")
    else:
        if prewarp_hz is not None:
            used_prewarp = finite_float("prewarp_hz (Hz)", prewarp_hz, positive=True)
        else:
            used_prewarp = default_prewarp_hz(fastest / (2.0 * math.pi), rate)
        if used_prewarp is not None and used_prewarp >= rate / 2.0:
            raise DiscretizationError(
                f"prewarp_hz={used_prewarp:.4g} Hz is not below the Nyquist frequency "
                f"{rate / 2:g} Hz of the {rate:g} Hz loop; choose a pre-warp frequency in "
                "the controller's band, e.g. its crossover."
            )
        warped_dt = warped_period(dt, used_prewarp if n else None)
        Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), warped_dt, method="bilinear")
        if n == 0:
            used_prewarp = None
    return DiscreteController(Ad=Ad, Bd=Bd, Cd=Cd, Dd=Dd, dt=dt, method=method,
                              prewarp_hz=used_prewarp, source=sys, velocity_limit=velocity_limit)
