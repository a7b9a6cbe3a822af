"""The smallest sensitivity at one frequency any admissible feedback reaches (Youla program).

Part of the lower bounds of :mod:`~sea_impedance.analysis.limits` (read its docstring
for the derivation): for a plant ``P`` (here the sampled SEA ``G1 z^-d``)
:func:`min_sensitivity` minimizes ``|S(z0)|`` over every feedback that
stabilizes ``P`` and keeps ``|S| <= max_sensitivity`` at every frequency and
the controller's gain bounded above a band, by the Youla-Kucera
parametrization around a stabilizing constant gain with a Laguerre basis,
the constraints imposed on a frequency grid. It uses no part of the design
engine.

References
----------
D. C. Youla, H. A. Jabr and J. J. Bongiorno, IEEE TAC 21(3), 1976. B.
Wahlberg, IEEE TAC 36(5), 1991.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import control
import cvxpy as cp
import numpy as np

from .._validation import finite_float
from ..errors import InfeasibleSpecificationError, InvalidParameterError, SolverError
from ..lti import siso_response, state_matrices
from ..model.spec import ImpedanceSpec

__all__ = ["SensitivityFloor", "min_sensitivity", "gain_band_top_hz",
           "constraint_grids", "basis_size", "CHECK_GRID_POINTS"]

_GRID_POINTS = 600       # log grid of the |S| constraint, from 1e-3 Hz to the top
_GAIN_POINTS = 200       # log grid of the |Q| constraint over the gain band
_DENSER = 4              # the check grid is this many times denser
_CONTINUOUS_TOP_HZ = 1e5
#: Points of the denser grid on which a minimizer's ``|S|`` and ``|Q|`` are checked.
CHECK_GRID_POINTS = _GRID_POINTS * _DENSER


def gain_band_top_hz(spec: ImpedanceSpec) -> float:
    """Top of the band where the controller-gain bound is read, Hz.

    Sampled (``spec.rate_hz`` given): ``(rate / pi) atan(pi / 2)``, about
    0.32 rate, the discrete frequency onto which Tustin's map sends the
    continuous Nyquist frequency, up to which a continuous controller's gain is
    checked. Continuous: ``10 gain_band_hz``.

    Parameters
    ----------
    spec : ImpedanceSpec
        Its ``rate_hz`` (Hz, or None) and ``gain_band_hz`` (Hz) are used.

    Returns
    -------
    float
        The top of the band, Hz.

    Examples
    --------
    >>> import sea_impedance as si
    >>> round(gain_band_top_hz(si.ImpedanceSpec()), 1)    # at 1 kHz
    319.5
    >>> gain_band_top_hz(si.ImpedanceSpec(rate_hz=None))   # 10 x 20 Hz
    200.0
    """
    if spec.rate_hz is None:
        return 10.0 * spec.gain_band_hz
    return spec.rate_hz / math.pi * math.atan(math.pi / 2.0)


# -- the per-model program: the smallest |S| at one frequency -----------------------------

def _decay(poles: np.ndarray, discrete: bool) -> float:
    """Spectral radius (discrete) or spectral abscissa relative to the fastest pole
    (continuous): below 1, or below 0, when stable."""
    if poles.size == 0:
        return 0.0
    if discrete:
        return float(np.max(np.abs(poles)))
    return float(np.max(poles.real)) / max(1.0, float(np.max(np.abs(poles))))


def _stable(poles: np.ndarray, discrete: bool) -> bool:
    return _decay(poles, discrete) < (1.0 - 1e-12 if discrete else -1e-12)


def _stabilizing_gain(plant: Any, lam: np.ndarray) -> float:
    """A constant feedback gain k that stabilizes ``plant`` (0 when it is stable).

    Among ``k = +-10^(m/4) / |P|`` (``|P|`` the median magnitude on ``lam``,
    ``m = -40 ... 12``), the one whose closed loop decays fastest (smallest
    spectral radius or abscissa): a well-conditioned centre for the
    parametrization, with no closed-loop pole near the integrator's.
    """
    A, B, C, D = state_matrices(plant)
    discrete = bool(plant.isdtime())
    if _stable(np.linalg.eigvals(A) if A.size else np.zeros(0), discrete):
        return 0.0
    ref = 1.0 / max(float(np.median(np.abs(siso_response(plant, lam)))), 1e-300)
    best: tuple[float, float] | None = None
    for sign in (1.0, -1.0):
        for m in range(-40, 13):
            k = sign * ref * 10.0 ** (m / 4)
            den = 1.0 + k * float(D[0, 0])
            if abs(den) < 1e-12:
                continue
            # u = -k y, y = C x + D u: u = -k/(1 + k D) C x
            poles = np.linalg.eigvals(A - (k / den) * B[:, :1] @ C[:1])
            decay = _decay(poles, discrete)
            if _stable(poles, discrete) and (best is None or decay < best[1]):
                best = (k, decay)
    if best is None:
        raise SolverError(
            "no constant feedback gain stabilizes the plant (tried +-10^(m/4) / |P|, m = -40 ... "
            "12); min_sensitivity needs a plant that a constant gain stabilizes, such as the SEA "
            "of plant.py.")
    return best[0]


def _laguerre(lam: np.ndarray, n: int, pole: float, dt: float | None) -> np.ndarray:
    """A constant and ``n`` Laguerre functions at the points ``lam``, shape ``(len(lam), n + 1)``.

    Discrete (pole ``a``): ``sqrt(1 - a^2) / (z - a) ((1 - a z) / (z - a))^k``.
    Continuous (pole ``-p``): ``sqrt(2 p) / (s + p) ((p - s) / (s + p))^k``.
    """
    if dt is None:
        first, turn = math.sqrt(2 * pole) / (lam + pole), (pole - lam) / (lam + pole)
    else:
        first, turn = math.sqrt(1 - pole**2) / (lam - pole), (1 - pole * lam) / (lam - pole)
    cols = [np.ones_like(lam)]
    for k in range(n):
        cols.append(first * turn**k)
    return np.column_stack(cols)


def _laguerre_ss(theta: np.ndarray, pole: float, dt: float | None) -> control.StateSpace:
    """``theta[0] + sum_k theta[k + 1] L_k`` as a state space (a chain of first-order sections)."""
    n = theta.size - 1
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    Cs = np.zeros((n, n))  # row k: the output of section k over the states
    for k in range(n):
        if dt is None:   # x_k' = -p x_k + y_{k-1} (y_{-1} = sqrt(2p) u); y_k = 2p x_k - y_{k-1}
            A[k, k] = -pole
        else:            # x_k[+] = a x_k + y_{k-1} (y_{-1} = sqrt(1-a^2) u); y_k = (1-a^2) x_k - a y_{k-1}
            A[k, k] = pole
        if k == 0:
            B[0, 0] = math.sqrt(2 * pole) if dt is None else math.sqrt(1 - pole**2)
            Cs[0, 0] = 1.0
        else:
            A[k] += Cs[k - 1]
            Cs[k] = -(1.0 if dt is None else pole) * Cs[k - 1]
            Cs[k, k] += 2 * pole if dt is None else 1 - pole**2
    C = (theta[1:] @ Cs).reshape(1, n) if n else np.zeros((1, 0))
    args = (A, B, C, np.array([[theta[0]]]))
    return control.ss(*args, dt) if dt is not None else control.ss(*args)


@dataclass(frozen=True, eq=False)
class SensitivityFloor:
    """The smallest ``|S(jw0)|`` one stabilizing feedback reaches on one plant, and its evidence.

    Attributes
    ----------
    value : float
        ``|S|`` at the frequency, the program's minimum (an upper estimate of
        the infimum over all stabilizing feedback, see the module docstring).
    theta : numpy.ndarray
        Coefficients of the Youla parameter ``Y`` (a constant, then the
        Laguerre functions), read-only.
    gain : float
        The constant gain ``k`` that stabilizes the plant, the centre of the
        parametrization ((rad/s)/Nm for the SEA).
    pole : float
        The Laguerre pole: ``a`` in the z-plane, or ``p`` (rad/s) for ``-p``.
    plant : control.StateSpace
        The plant ``P`` (for the SEA from the velocity command, rad/s, to
        ``tau_L``, Nm), delay included.
    peak_sensitivity, peak_gain : float
        Largest ``|S|`` and ``|Q|`` of the minimizer on a grid four times
        denser than the program's (``|Q|`` over the gain band only; 0 without
        a gain bound).
    status : str
        The solver status.

    See Also
    --------
    min_sensitivity : Makes it.

    Examples
    --------
    The sampled SEA of the paper's platform at 1 kHz with one sample of delay:

    >>> import sea_impedance as si
    >>> from sea_impedance.analysis.limits import sea_plant
    >>> P = sea_plant(si.PAPER_PLATFORM, si.ImpedanceSpec())
    >>> round(min_sensitivity(P, 2.0, max_sensitivity=2.0, basis=0).value, 3)    # Y constant
    0.146
    >>> floor = min_sensitivity(P, 2.0, max_sensitivity=2.0, basis=4)
    >>> floor.value < 1e-7, floor.peak_sensitivity <= 2.0 + 1e-6, floor.youla().nstates
    (True, True, 4)
    """

    value: float
    theta: np.ndarray
    gain: float
    pole: float
    plant: control.StateSpace
    peak_sensitivity: float
    peak_gain: float
    status: str

    @property
    def dt(self) -> float | None:
        """Sample time of the plant, s; None for a continuous plant."""
        return float(self.plant.dt) if self.plant.isdtime() else None

    def youla(self) -> control.StateSpace:
        """The Youla parameter ``Y`` as a state space.

        Returns
        -------
        control.StateSpace
            SISO, a chain of ``theta.size - 1`` first-order Laguerre sections
            and the constant ``theta[0]`` as feedthrough; discrete with the
            plant's ``dt`` or continuous.
        """
        return _laguerre_ss(np.asarray(self.theta), self.pole, self.dt)

    def controller(self) -> control.StateSpace:
        """The feedback ``C`` (``S = 1 / (1 + P C)``), ``(k + S0 Y) / (1 - N Y)``, not minimal.

        Returns
        -------
        control.StateSpace
            SISO feedback from ``tau_L`` (Nm) to the velocity command (rad/s)
            for the SEA, with the plant's ``dt``; its sensitivity at the
            frequency is :attr:`value`.
        """
        k, P = self.gain, self.plant
        one = control.ss([], [], [], [[1.0]], P.dt)
        S0 = control.feedback(one, k * P)
        N = control.feedback(P, k)
        Y = self.youla()
        return (S0 * Y + k) * control.feedback(one, N * Y, sign=1)


def constraint_grids(dt: float | None, frequency_hz: float, gain_band_hz: tuple[float, float] | None,
           points: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``|S|`` grid (with the hand frequency) and the gain-band grid, Hz.

    Parameters
    ----------
    dt : float or None
        Sample time, s: the ``|S|`` grid ends at ``0.4999 / dt`` Hz (just below
        Nyquist); None: continuous, up to 1e5 Hz.
    frequency_hz : float
        The hand frequency, Hz; 41 points over 0.8 to 1.2 times it are added.
    gain_band_hz : (float, float) or None
        The band of the gain bound, Hz; None: no gain grid.
    points : int
        Log-spaced points of the ``|S|`` grid from 1e-3 Hz; the gain grid has
        ``max(points // 3, 20)``.

    Returns
    -------
    f : numpy.ndarray
        The ``|S|`` grid, Hz, sorted, unique.
    fq : numpy.ndarray
        The gain grid, Hz (with ``frequency_hz`` when it lies in the band);
        empty without ``gain_band_hz``.

    Examples
    --------
    >>> f, fq = constraint_grids(0.001, 2.0, (20.0, 300.0), 600)
    >>> f.size, float(f[-1]), fq.size
    (641, 499.9, 200)
    """
    top = 0.4999 / dt if dt is not None else _CONTINUOUS_TOP_HZ
    f = np.unique(np.concatenate([np.geomspace(1e-3, top, points),
                                  frequency_hz * np.linspace(0.8, 1.2, 41)]))
    if gain_band_hz is None:
        return f, np.zeros(0)
    lo, hi = gain_band_hz
    fq = np.geomspace(lo, hi, max(points // 3, 20))
    if lo <= frequency_hz <= hi:
        fq = np.unique(np.append(fq, frequency_hz))
    return f, fq


def min_sensitivity(plant: control.StateSpace | control.TransferFunction, frequency_hz: float, *,
                    max_sensitivity: float,
                    max_gain: float | None = None,
                    gain_band_hz: tuple[float, float] | None = None, basis: int = 16,
                    pole_hz: float = 20.0) -> SensitivityFloor:
    """The smallest ``|S|`` at one frequency over the stabilizing feedback of a SISO plant.

    Minimizes ``|S(lam0)|``, ``S = 1 / (1 + P C)``, over the feedback ``C``
    that stabilizes ``plant`` with ``|S| <= max_sensitivity`` at every
    frequency and ``|Q| = |C S| <= max_gain`` over ``gain_band_hz``, both on a
    frequency grid, with ``lam0 = exp(j 2 pi f T)`` (discrete plant) or
    ``j 2 pi f`` (continuous). The feedback is parametrized as in the module
    docstring, ``Y`` a constant plus ``basis`` Laguerre functions.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Strictly proper SISO plant (discrete with its ``dt``, or continuous)
        that a constant gain stabilizes; delays are part of it (``z^-1``).
    frequency_hz : float
        Where ``|S|`` is minimized, Hz (below the Nyquist frequency).
    max_sensitivity : float
        Bound on ``|S|`` at every frequency of the grid (> 1), dimensionless.
    max_gain : float, optional
        Bound on ``|Q|`` over ``gain_band_hz``, in the plant's input unit per
        output unit ((rad/s)/Nm for the SEA); None: no bound.
    gain_band_hz : (float, float), optional
        The band of ``max_gain``, Hz; given with ``max_gain`` or not at all.
    basis : int
        Number of Laguerre functions (>= 0), default 16.
    pole_hz : float
        Laguerre pole, Hz, > 0: ``a = exp(-2 pi pole_hz T)`` or
        ``p = 2 pi pole_hz``; default 20 Hz.

    Returns
    -------
    SensitivityFloor
        The minimum, the Youla coefficients and the check of the minimizer.

    Raises
    ------
    InvalidParameterError
        If ``plant`` is not a SISO ``control.StateSpace`` or
        ``TransferFunction``, a number is not positive and finite,
        ``frequency_hz`` is not below the Nyquist frequency, ``basis`` is not
        an integer >= 0, only one of ``max_gain`` and ``gain_band_hz`` is
        given, or the band has ``lo >= hi``.
    InfeasibleSpecificationError
        When no feedback in the basis meets the bounds on the grid.
    SolverError
        When the solver fails, or no constant gain stabilizes the plant.

    References
    ----------
    D. C. Youla, H. A. Jabr and J. J. Bongiorno, "Modern Wiener-Hopf design of
    optimal controllers, part II", IEEE TAC 21(3), 1976. B. Wahlberg, "System
    identification using Laguerre models", IEEE TAC 36(5), 1991.

    Examples
    --------
    A plant with a transmission zero at the frequency: no feedback changes
    ``S`` there (``S = 1 - P Q`` and ``P = 0``).

    >>> import control, math
    >>> w0 = 2 * math.pi * 2.0
    >>> P = control.tf([1.0, 0.0, w0**2], [1.0, 6.0, 11.0, 6.0, 0.0])
    >>> round(min_sensitivity(P, 2.0, max_sensitivity=2.0, basis=8).value, 6)
    1.0
    """
    if not isinstance(plant, control.StateSpace | control.TransferFunction):
        raise InvalidParameterError(
            f"plant must be a control.StateSpace or TransferFunction, got {type(plant).__name__}.")
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise InvalidParameterError(
            f"plant must be SISO, got {plant.ninputs} input(s) and {plant.noutputs} output(s).")
    plant = control.ss(plant)
    f0 = finite_float("frequency_hz (Hz)", frequency_hz, positive=True)
    s_max = finite_float("max_sensitivity", max_sensitivity, positive=True)
    n = basis_size(basis)
    pole_f = finite_float("pole_hz (Laguerre pole, Hz)", pole_hz, positive=True)
    dt = float(plant.dt) if plant.isdtime() else None
    if dt is not None and not f0 < 0.5 / dt:
        raise InvalidParameterError(
            f"frequency_hz={f0:g} Hz is not below the Nyquist frequency {0.5 / dt:g} Hz of the "
            "plant; give a lower frequency.")
    if (max_gain is None) != (gain_band_hz is None):
        raise InvalidParameterError(
            "max_gain and gain_band_hz go together: give both (a bound on |Q| over a band) or "
            "neither.")
    q_max = None if max_gain is None else finite_float("max_gain", max_gain, positive=True)
    band = None
    if gain_band_hz is not None:
        lo, hi = (finite_float("gain_band_hz (Hz)", v, positive=True) for v in gain_band_hz)
        if not lo < hi:
            raise InvalidParameterError(f"gain_band_hz must have lo < hi, got ({lo:g}, {hi:g}) Hz.")
        band = (lo, hi)
    pole = math.exp(-2 * math.pi * pole_f * dt) if dt is not None else 2 * math.pi * pole_f

    def at(f_hz: np.ndarray) -> np.ndarray:
        return np.exp(2j * np.pi * f_hz * dt) if dt is not None else 2j * np.pi * f_hz

    f, fq = constraint_grids(dt, f0, band, _GRID_POINTS)
    k = _stabilizing_gain(plant, at(f[:: max(1, f.size // 100)]))

    def affine(f_hz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        lam = at(f_hz)
        p = siso_response(plant, lam)
        s0 = 1.0 / (1.0 + k * p)
        basis_values = _laguerre(lam, n, pole, dt)
        # S = S0 - S0 N Phi theta,  Q = k S0 + S0^2 Phi theta
        return s0, -(s0 * p * s0)[:, None] * basis_values, k * s0, (s0**2)[:, None] * basis_values

    bS, AS, _, _ = affine(f)
    b0, A0, _, _ = affine(np.array([f0]))
    scale = 1.0 / max(float(np.max(np.abs(AS))), 1e-300)     # theta in units where |AS| ~ 1
    theta = cp.Variable(n + 1)

    def parts(A: np.ndarray, b: np.ndarray) -> Any:
        A = A * scale
        return cp.vstack([A.real @ theta + b.real, A.imag @ theta + b.imag])

    cons = [cp.norm(parts(AS, bS), axis=0) <= s_max]
    if q_max is not None and fq.size:
        _, _, bQ, AQ = affine(fq)
        cons.append(cp.norm(parts(AQ, bQ) / q_max, axis=0) <= 1.0)
    prob = cp.Problem(cp.Minimize(cp.norm(parts(A0, b0))), cons)
    try:
        with warnings.catch_warnings():    # an inaccurate solution is kept in .status
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            prob.solve(solver="CLARABEL")
    except cp.SolverError as exc:
        raise SolverError(f"Clarabel failed on the sensitivity program at {f0:g} Hz: {exc}") from exc
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        raise InfeasibleSpecificationError(
            f"no feedback in the basis ({n} Laguerre functions) keeps |S| <= {s_max:g}"
            + (f" and |Q| <= {q_max:g} over {band[0]:g}-{band[1]:g} Hz" if band else "")
            + " on the grid; relax the bounds or enlarge the basis.",
            quantity="sensitivity")
    if prob.status not in ("optimal", "optimal_inaccurate") or theta.value is None:
        raise SolverError(f"Clarabel returned {prob.status!r} on the sensitivity program at "
                          f"{f0:g} Hz; nothing is returned from an unsolved program.")
    th = np.asarray(theta.value, dtype=float) * scale
    th.flags.writeable = False
    fd, fqd = constraint_grids(dt, f0, band, _GRID_POINTS * _DENSER)
    bSd, ASd, _, _ = affine(fd)
    peak_s = float(np.max(np.abs(bSd + ASd @ th)))
    peak_q = 0.0
    if q_max is not None and fqd.size:
        _, _, bQd, AQd = affine(fqd)
        peak_q = float(np.max(np.abs(bQd + AQd @ th)))
    return SensitivityFloor(value=float(abs(b0[0] + A0[0] @ th)), theta=th, gain=k, pole=pole,
                            plant=plant, peak_sensitivity=peak_s, peak_gain=peak_q,
                            status=str(prob.status))


def basis_size(basis: object) -> int:
    """The number of Laguerre functions, checked.

    Parameters
    ----------
    basis : int
        Laguerre functions per model, an integer >= 0 (a NumPy integer is
        accepted, a bool is not).

    Returns
    -------
    int
        ``basis`` as a Python int.

    Raises
    ------
    InvalidParameterError
        If ``basis`` is not an integer >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> basis_size(np.int64(16))
    16
    """
    if isinstance(basis, bool) or not isinstance(basis, int | np.integer) or basis < 0:
        raise InvalidParameterError(
            f"basis must be the number of Laguerre functions, an integer >= 0 such as 16; got "
            f"{basis!r}.")
    return int(basis)


# -- the models at the hand frequency -------------------------------------------------------
