"""Hand motions: the position ``phi_L(t)`` of the human hand that drives the SEA.

Every consumer (the linear simulation, the sampled-data hardware stand-in, the
experiments, the metrics) takes the same :class:`Scenario` protocol:
``phi_L(t)`` and, where known exactly, ``derivatives(t)``. The analytic
motions are the paper's sinusoid (2 rad at 2 Hz, Section 4.1), band-limited
multisines (the paper's human-motion band is below 5 Hz, Section 4.2) and
chirps; a recording is read from CSV.

References
----------
Yu and Zou (2017), Section 4.1 (``phi_L = 2 sin(2 pi 2 t)``), Section 4.2
(interaction band), eq. (5)-(6) (the ideal desired torque).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .._validation import finite_float
from ..errors import DimensionError, InvalidParameterError
from .parameters import ImpedanceTarget

__all__ = ["Scenario", "Sinusoid", "Multisine", "Chirp", "RecordedMotion",
           "ideal_desired_torque"]

_SPECTRA = ("flat", "1/f")


@runtime_checkable
class Scenario(Protocol):
    """A hand motion: anything with ``phi_L(t)`` and ``derivatives(t)``.

    ``phi_L(t)`` returns the handle position in rad at the times ``t`` (s);
    ``derivatives(t)`` returns ``(phi_L, dphi_L/dt, d2phi_L/dt2)`` in rad,
    rad/s and rad/s², or None when they are not known exactly (a recording).
    The protocol is runtime-checkable: ``isinstance(obj, Scenario)`` tests
    that ``obj`` has both methods (not their signatures).

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is a type, not instantiated (``Scenario()`` raises
        ``TypeError``).

    Returns
    -------
    Scenario
        Never constructed: use :class:`Sinusoid`, :class:`Multisine`, :class:`Chirp`,
        :class:`RecordedMotion` or any object with the two methods.

    Examples
    --------
    >>> from sea_impedance import RecordedMotion, Scenario, Sinusoid
    >>> isinstance(Sinusoid(), Scenario)
    True
    >>> isinstance(RecordedMotion([0.0, 1.0], [0.0, 0.5]), Scenario)
    True
    """

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t``, rad.

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        numpy.ndarray
            ``phi_L(t)``, rad, the shape of ``t``.
        """
        ...

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The exact ``(phi_L, dphi_L/dt, d2phi_L/dt2)`` at the times ``t``, or None.

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        tuple of numpy.ndarray, or None
            Position (rad), velocity (rad/s) and acceleration (rad/s²), each
            the shape of ``t``; None when they are not known exactly.
        """
        ...


@dataclass(frozen=True)
class Sinusoid:
    """Sinusoidal hand motion ``phi_L = A sin(2 pi f t + phase)``.

    The defaults are the paper's simulated hand motion, 2 rad at 2 Hz
    (Section 4.1).

    Attributes
    ----------
    amplitude_rad : float
        Amplitude A, rad (> 0; default 2).
    frequency_hz : float
        Frequency f, Hz (> 0; default 2).
    phase_rad : float
        Phase at t = 0, rad (default 0).

    Raises
    ------
    InvalidParameterError
        If the amplitude or the frequency is not a finite positive number, or
        the phase is not finite.

    References
    ----------
    Yu & Zou (2017), Section 4.1 (``phi_L = 2 sin(2 pi 2 t)`` rad).

    Examples
    --------
    >>> from sea_impedance import Sinusoid
    >>> hand = Sinusoid()
    >>> float(hand.phi_L(0.125))
    2.0
    >>> round(float(hand.derivatives(0.0)[1]), 3)  # peak velocity 2 rad x 4 pi rad/s
    25.133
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
        """Handle position at the times ``t`` (s), rad.

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        numpy.ndarray
            ``A sin(2 pi f t + phase)``, rad, the shape of ``t``.
        """
        return self.amplitude_rad * np.sin(self.omega * np.asarray(t, dtype=float)
                                           + self.phase_rad)

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s².

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        tuple of numpy.ndarray
            Position (rad), velocity (rad/s) and acceleration (rad/s²), each
            the shape of ``t``.
        """
        arg = self.omega * np.asarray(t, dtype=float) + self.phase_rad
        a, w = self.amplitude_rad, self.omega
        return a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)


@dataclass(frozen=True)
class Multisine:
    """A sum of ``n_components`` sines spread evenly over a frequency band.

    The component frequencies are ``f_k = f_lo + k (f_hi - f_lo) / n_components``
    for ``k = 1 .. n_components`` (no DC component), with phases drawn
    uniformly from ``[0, 2 pi)`` by ``numpy.random.default_rng(seed)``. The
    amplitudes ``a_k`` follow ``spectrum`` and sum to ``amplitude_rad``, so
    ``|phi_L(t)| <= amplitude_rad`` for every t:

    * ``"flat"``: equal amplitudes ``amplitude_rad / n_components``;
    * ``"1/f"``: ``a_k`` proportional to ``1 / f_k``, i.e. equal velocity per
      component, so slow sweeps dominate as in human arm motion.

    With ``fade_in_s > 0`` the sum is multiplied by the raised cosine
    ``r(t) = (1 - cos(pi t / fade_in_s)) / 2`` up to ``fade_in_s`` (1 after), so
    a random-phase motion starts from rest at ``phi_L = 0``.
    :meth:`with_peak` scales a multisine so that its largest ``|phi_L|`` over a
    run equals a given peak.

    Attributes
    ----------
    band_hz : (float, float)
        Frequency band ``(f_lo, f_hi)``, Hz, ``0 <= f_lo < f_hi``. The default
        (0, 5) is the paper's human-motion band (Section 4.2).
    amplitude_rad : float
        Sum of the amplitudes, a bound on ``|phi_L|``, rad (> 0).
    n_components : int
        Number of sines (>= 1).
    seed : int
        Seed of the random phases.
    spectrum : {"flat", "1/f"}
        How the amplitude is shared between the components.
    fade_in_s : float
        Length of the raised-cosine fade-in, s (>= 0; 0 is none).

    Raises
    ------
    InvalidParameterError
        If ``band_hz`` is not a pair with ``0 <= f_lo < f_hi``, the amplitude
        is not a finite positive number, ``fade_in_s`` is negative,
        ``n_components`` is not an integer >= 1, ``seed`` is not an integer
        >= 0, or ``spectrum`` is not ``"flat"`` or ``"1/f"``.

    References
    ----------
    Yu & Zou (2017), Section 4.2 (human motion below 5 Hz).

    Examples
    --------
    >>> from sea_impedance import Multisine
    >>> hand = Multisine(band_hz=(0.0, 4.0), n_components=4, spectrum="1/f")
    >>> hand.frequencies_hz.tolist(), hand.amplitudes_rad.round(3).tolist()
    ([1.0, 2.0, 3.0, 4.0], [0.48, 0.24, 0.16, 0.12])
    """

    band_hz: tuple[float, float] = (0.0, 5.0)
    amplitude_rad: float = 1.0
    n_components: int = 10
    seed: int = 0
    spectrum: str = "flat"
    fade_in_s: float = 0.0
    _freqs: np.ndarray = field(init=False, repr=False, compare=False)
    _phases: np.ndarray = field(init=False, repr=False, compare=False)
    _amps: np.ndarray = field(init=False, repr=False, compare=False)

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
        _set(self, "fade_in_s", finite_float("Multisine.fade_in_s (s)", self.fade_in_s,
                                             nonnegative=True))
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
        if self.spectrum not in _SPECTRA:
            raise InvalidParameterError(
                f"Multisine.spectrum must be one of {_SPECTRA}, got {self.spectrum!r}.")
        k = np.arange(1, int(self.n_components) + 1)
        freqs = lo + k * (hi - lo) / int(self.n_components)
        phases = np.random.default_rng(int(self.seed)).uniform(0.0, 2 * np.pi, freqs.size)
        shape = np.ones_like(freqs) if self.spectrum == "flat" else 1.0 / freqs
        amps = self.amplitude_rad * shape / shape.sum()
        for arr, name in ((freqs, "_freqs"), (phases, "_phases"), (amps, "_amps")):
            arr.flags.writeable = False
            _set(self, name, arr)

    @classmethod
    def with_peak(cls, peak_rad: float, duration_s: float, **options: Any) -> Multisine:
        """The multisine of ``options`` scaled so that max ``|phi_L|`` over the run is ``peak_rad``.

        The maximum is taken on a grid of at least 40 points per period of the
        highest component over ``[0, duration_s]`` (and at least 2001 points).

        Parameters
        ----------
        peak_rad : float
            The largest ``|phi_L|`` over the run, rad, > 0.
        duration_s : float
            Length of the run, s, > 0.
        **options
            The other fields of :class:`Multisine` (``band_hz``,
            ``n_components``, ``seed``, ``spectrum``, ``fade_in_s``); an
            ``amplitude_rad`` is ignored.

        Returns
        -------
        Multisine
            The multisine, its ``amplitude_rad`` chosen to reach ``peak_rad``.

        Raises
        ------
        InvalidParameterError
            If ``peak_rad`` or ``duration_s`` is not a finite positive number,
            or the constructor refuses ``options``.

        Examples
        --------
        >>> hand = Multisine.with_peak(2.0, 10.0, band_hz=(0.2, 5.0), n_components=25,
        ...                            spectrum="1/f", fade_in_s=0.5, seed=3)
        >>> t = np.linspace(0.0, 10.0, 20001)
        >>> round(float(np.max(np.abs(hand.phi_L(t)))), 3)
        2.0
        """
        peak = finite_float("peak (rad)", peak_rad, positive=True)
        T = finite_float("duration (s)", duration_s, positive=True)
        options.pop("amplitude_rad", None)
        unit = cls(amplitude_rad=1.0, **options)
        t = np.linspace(0.0, T, max(2001, int(T * 40 * unit.band_hz[1]) + 1))
        reached = float(np.max(np.abs(unit.phi_L(t))))
        return cls(amplitude_rad=peak / reached, **options)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Component frequencies, Hz (read-only)."""
        return self._freqs

    @property
    def phases_rad(self) -> np.ndarray:
        """Component phases, rad (read-only)."""
        return self._phases

    @property
    def amplitudes_rad(self) -> np.ndarray:
        """Component amplitudes, rad (read-only); they sum to ``amplitude_rad``."""
        return self._amps

    def phi_L(self, t: np.ndarray) -> np.ndarray:
        """Handle position at the times ``t`` (s), rad.

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        numpy.ndarray
            The sum of the sines (times the fade-in), rad, the shape of ``t``.
        """
        return self.derivatives(t)[0]

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s².

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        tuple of numpy.ndarray
            Position (rad), velocity (rad/s) and acceleration (rad/s²), each
            the shape of ``t``, the fade-in included.
        """
        t = np.asarray(t, dtype=float)
        w = 2 * np.pi * self._freqs
        arg = np.multiply.outer(t, w) + self._phases
        s, c = np.sin(arg) * self._amps, np.cos(arg) * self._amps
        x, dx, ddx = s.sum(-1), (c * w).sum(-1), -(s * w * w).sum(-1)
        if self.fade_in_s == 0.0:
            return x, dx, ddx
        rate = np.pi / self.fade_in_s
        u = rate * np.clip(t, 0.0, self.fade_in_s)
        fading = (t > 0.0) & (t < self.fade_in_s)
        r = 0.5 * (1.0 - np.cos(u))
        dr = np.where(fading, 0.5 * rate * np.sin(u), 0.0)
        ddr = np.where(fading, 0.5 * rate * rate * np.cos(u), 0.0)
        return r * x, dr * x + r * dx, ddr * x + 2.0 * dr * dx + r * ddx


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

    Raises
    ------
    InvalidParameterError
        If ``f0_hz`` is negative, or ``f1_hz``, the amplitude or the sweep
        time is not a finite positive number (every field must be finite).

    Examples
    --------
    >>> from sea_impedance import Chirp
    >>> sweep = Chirp(f0_hz=0.1, f1_hz=5.0, amplitude_rad=1.0, sweep_time_s=10.0)
    >>> round(float(sweep.derivatives(0.0)[1]), 4)  # 2 pi f0 A, rad/s
    0.6283
    >>> round(float(sweep.derivatives(20.0)[1]), 4)  # at f1 after the sweep
    -31.4159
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
        """Handle position at the times ``t`` (s), rad.

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        numpy.ndarray
            ``A sin(theta(t))``, rad, the shape of ``t``.
        """
        return self.derivatives(t)[0]

    def derivatives(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(phi_L, dphi_L/dt, d2phi_L/dt2)`` exactly, rad, rad/s, rad/s².

        Parameters
        ----------
        t : array_like
            Times, s (any shape).

        Returns
        -------
        tuple of numpy.ndarray
            Position (rad), velocity (rad/s) and acceleration (rad/s²), each
            the shape of ``t``.
        """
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
        Where the data came from (file name), for messages and reports
        (default ``"array"``).

    Raises
    ------
    InvalidParameterError
        If the arrays are not numbers, hold fewer than two samples or a
        non-finite value, or the times do not strictly increase.
    DimensionError
        If ``time_s`` and ``phi_L_rad`` differ in length.

    Examples
    --------
    >>> from sea_impedance import RecordedMotion
    >>> rec = RecordedMotion(time_s=[0.0, 0.5, 1.0], phi_L_rad=[0.0, 1.0, 0.0])
    >>> rec.duration, rec.phi_L([0.25, 0.75]).tolist()
    (1.0, [0.5, 0.5])
    >>> print(rec.derivatives(0.25))
    None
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

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file (UTF-8, a byte-order mark allowed).

        Returns
        -------
        RecordedMotion
            The recording, its ``source`` the file name.

        Raises
        ------
        InvalidParameterError
            If the file is missing, unreadable or empty, lacks a column, has a
            row of the wrong length, or holds a value that is not a finite
            number, or if it has fewer than two rows or the times do not
            strictly increase.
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
        """Handle position at the times ``t`` (s, from the first sample), rad.

        Parameters
        ----------
        t : array_like
            Times, s, from 0 (the first sample) to :attr:`duration`.

        Returns
        -------
        numpy.ndarray
            The recording linearly interpolated at ``t``, rad.

        Raises
        ------
        InvalidParameterError
            If a time lies outside ``[0, duration]``.
        """
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < 0.0 or t.max() > self.duration * (1 + 1e-12)):
            raise InvalidParameterError(
                f"times from {t.min():.6g} s to {t.max():.6g} s lie outside the recording "
                f"{self.source!r}, which lasts {self.duration:.6g} s; shorten the duration."
            )
        return np.interp(t + self.time_s[0], self.time_s, self.phi_L_rad)

    def derivatives(self, t: np.ndarray) -> None:
        """None: a recording has no exact derivatives.

        Parameters
        ----------
        t : array_like
            Times, s (unused).
        """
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

    Parameters
    ----------
    target : ImpedanceTarget
        The desired impedance ``P_d = M_d s^2 + B_d s + K_d``.
    scenario : Scenario
        The hand motion.
    t : numpy.ndarray
        Times, s.

    Returns
    -------
    numpy.ndarray or None
        The torque, N·m, the shape of ``t``; None when the target has damping
        or inertia and the scenario has no exact derivatives (a recording).

    See Also
    --------
    sea_impedance.desired_torque_filter : The implementable desired torque.

    References
    ----------
    Yu & Zou (2017), Eq. (5)-(6).

    Examples
    --------
    >>> import numpy as np
    >>> from sea_impedance import ImpedanceTarget, Sinusoid
    >>> from sea_impedance.model.motion import ideal_desired_torque
    >>> ideal_desired_torque(ImpedanceTarget(K_d=0.04), Sinusoid(), np.array([0.125])).tolist()
    [-0.08]
    """
    t = np.asarray(t, dtype=float)
    if target.is_stiffness:
        return -target.K_d * np.asarray(scenario.phi_L(t), dtype=float)
    derivs = scenario.derivatives(t)
    if derivs is None:
        return None
    phi, dphi, ddphi = derivs
    return -(target.K_d * phi + target.B_d * dphi + target.M_d * ddphi)
