"""Velocity-command excitation signals for identifying a series elastic actuator.

Each signal is a motor velocity command ``omega_d`` (rad/s) sampled at the rig's
loop rate, kept below the motor velocity limit so that the velocity servo never
saturates (saturation is a nonlinearity that biases a linear estimate).

The default is a **multisine**: a sum of cosines at every harmonic of a base
frequency ``f0`` inside the band, with equal amplitudes. It is periodic, so an
FFT over a whole number of periods has no leakage and puts all the power on the
excited lines; the other lines measure noise and nonlinear distortion. Its
phases are chosen for a low crest factor (peak / rms), so that much more power
fits under the velocity limit than with random phases (crest factor about 3.5
for 400 lines): Schroeder phases give about 1.7, and iterative clipping in the
time domain (Van der Ouderaa et al.) lowers it to about 1.5, close to the sqrt(2)
of a chirp, while every line is excited in every period, unlike in a sweep.

A logarithmic **chirp** (not periodic, faded in and out) and a **prbs**
(maximum-length binary sequence, periodic, two-level) are offered for comparison.

References
----------
M. R. Schroeder, "Synthesis of low-peak-factor signals and binary sequences
with low autocorrelation", IEEE Trans. Inf. Theory 16(1), 85-89, 1970
(phases ``-pi k (k - 1) / K`` for a flat spectrum).

E. Van der Ouderaa, J. Schoukens and J. Renneboog, "Peak factor minimization
using a time-frequency domain swapping algorithm", IEEE Trans. Instrum. Meas.
37(1), 145-147, 1988.

R. Pintelon and J. Schoukens, *System Identification: A Frequency Domain
Approach*, 2nd ed., Wiley/IEEE Press, 2012: chapter 5 (design of excitation
signals: multisines, crest factor, PRBS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from .._validation import finite_float
from ..errors import InvalidParameterError
from ..model.parameters import SEAParameters

__all__ = ["Excitation", "KINDS", "excitation", "excitation_reference", "reference_path"]

KINDS = ("multisine", "chirp", "prbs")

#: PRBS bit rate over the band's high edge: the sinc^2 spectrum of a held PRBS has its
#: first null at the bit rate and is down sinc^2(0.4) = 0.57 (-2.4 dB) at 1/2.5 of it.
PRBS_BIT_RATE_OVER_BAND = 2.5
#: Fraction of the chirp's duration faded in (and out) with a raised cosine.
CHIRP_FADE = 0.02
#: Iterations of the clipping algorithm, and the clip level relative to the peak.
CLIP_ITERATIONS = 40
CLIP_LEVEL = 0.85


@dataclass(frozen=True, eq=False)
class Excitation:
    """A sampled velocity command for an identification experiment.

    Built by :func:`excitation`; the constructor stores ``t``, ``omega_d``
    and ``lines_hz`` as read-only float arrays.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, s: ``t[k] = k / rate_hz``.
    omega_d : numpy.ndarray
        Motor velocity command, rad/s, same shape as ``t``.
    kind : str
        ``"multisine"``, ``"chirp"`` or ``"prbs"``.
    band_hz : tuple of float
        The requested band ``(low, high)``, Hz.
    rate_hz : float
        Sampling rate, Hz.
    amplitude : float
        Peak of ``abs(omega_d)``, rad/s.
    period_s : float or None
        Period of a periodic signal (multisine, prbs), s; None for the chirp.
    lines_hz : numpy.ndarray or None
        Excited frequencies of the multisine, Hz; None for the other kinds.

    Raises
    ------
    InvalidParameterError
        If ``t`` and ``omega_d`` are not 1-D arrays of one length.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> e = excitation(band_hz=(0.5, 20.0), duration=10.0, rate_hz=200.0)
    >>> e.kind, e.t.size, e.period_s, len(e.lines_hz), round(e.crest_factor, 2)
    ('multisine', 2000, 2.0, 40, 1.52)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = e.to_csv(Path(tmp) / "excitation.csv")
    ...     np.loadtxt(path, delimiter=",", skiprows=1).shape
    (2000, 2)
    """

    t: np.ndarray
    omega_d: np.ndarray
    kind: str
    band_hz: tuple[float, float]
    rate_hz: float
    amplitude: float
    period_s: float | None
    lines_hz: np.ndarray | None

    def __post_init__(self) -> None:
        for name in ("t", "omega_d", "lines_hz"):
            value = getattr(self, name)
            if value is not None:
                value = np.array(value, dtype=float)
                value.flags.writeable = False
                object.__setattr__(self, name, value)
        if self.t.ndim != 1 or self.t.shape != self.omega_d.shape:
            raise InvalidParameterError(
                f"Excitation.t and Excitation.omega_d must be 1-D arrays of the same length, got "
                f"shapes {self.t.shape} and {self.omega_d.shape}; give one command per sample time.")

    @property
    def crest_factor(self) -> float:
        """Peak over root-mean-square of ``omega_d`` (1 for a square wave, sqrt(2) for a sine)."""
        return _crest(self.omega_d)

    def to_csv(self, path: str | Path, reference: SEAParameters | None = None) -> Path:
        """Write ``t,omega_d`` (s, rad/s), one row per sample, repr-exact; return the path.

        Read it back with ``numpy.loadtxt(path, delimiter=",", skiprows=1)``.

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file to write (overwritten); its folder must exist.
        reference : SEAParameters, optional
            The actuator the command was sized for (the guess a fit of the rig's
            log starts from): written beside the CSV as a parameter file,
            :func:`reference_path`, which :func:`excitation_reference` reads.

        Returns
        -------
        pathlib.Path
            ``path``. The file has the header ``t,omega_d`` and the floats as
            ``%.17g``.

        Raises
        ------
        InvalidParameterError
            If ``reference`` is given and is not :class:`SEAParameters`.
        """
        if reference is not None and not isinstance(reference, SEAParameters):
            raise InvalidParameterError(
                f"reference must be SEAParameters, got {type(reference).__name__}.")
        path = Path(path)
        np.savetxt(path, np.column_stack([self.t, self.omega_d]), fmt="%.17g", delimiter=",",
                   header="t,omega_d", comments="")
        if reference is not None:
            reference_path(path).write_text(
                f"# The actuator {path.name} was sized for: the fit of its rig log starts "
                "here\n# (sea-impedance identify LOG.csv --excitation "
                f"{path.name} ...).\n[sea]\n"
                + "".join(f"{k} = {v!r}\n" for k, v in reference.to_dict().items()),
                encoding="utf-8")
        return path


def reference_path(csv_path: str | Path) -> Path:
    """The parameter file written beside an excitation: ``NAME.csv`` -> ``NAME.reference.toml``.

    Parameters
    ----------
    csv_path : str or pathlib.Path
        The excitation's CSV file.

    Returns
    -------
    pathlib.Path
        The parameter file's path, in the CSV's folder.

    Examples
    --------
    >>> reference_path("runs/excite.csv").as_posix()
    'runs/excite.reference.toml'
    """
    path = Path(csv_path)
    return path.with_name(f"{path.stem}.reference.toml")


def excitation_reference(csv_path: str | Path) -> SEAParameters:
    """The actuator an excitation was sized for, read from its :func:`reference_path`.

    :meth:`Excitation.to_csv` writes it (``sea-impedance excite`` always does),
    so that the fit of the rig's log (:func:`~sea_impedance.identify.identify`,
    ``identify --excitation``) starts from the guess the command was made for,
    not the paper's actuator.

    Parameters
    ----------
    csv_path : str or pathlib.Path
        The excitation's CSV file.

    Returns
    -------
    SEAParameters
        The actuator of the parameter file beside it.

    Raises
    ------
    InvalidParameterError
        If there is no parameter file beside the CSV (the message names the
        file looked for and the fix), or it is refused by
        :meth:`~sea_impedance.SEAParameters.from_toml`.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import sea_impedance as si
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     e = excitation(duration=2.0, band_hz=(1.0, 20.0), rate_hz=200.0)
    ...     path = e.to_csv(Path(tmp) / "excite.csv", reference=si.PAPER_PLATFORM)
    ...     excitation_reference(path) == si.PAPER_PLATFORM
    True
    """
    path = reference_path(csv_path)
    if not path.is_file():
        raise InvalidParameterError(
            f"the excitation {str(csv_path)!r} has no parameter file beside it ({path.name} "
            "is missing; sea-impedance excite writes it with the CSV); give the actuator's "
            "guess as --reference FILE.toml instead.")
    return SEAParameters.from_toml(path)


def excitation(kind: str = "multisine", *, band_hz: tuple[float, float] = (0.1, 40.0),
               duration: float = 60.0, rate_hz: float = 1000.0, amplitude: float | None = None,
               params: SEAParameters | None = None, fraction: float = 0.25,
               seed: int = 0) -> Excitation:
    """Build a velocity-command excitation signal.

    Parameters
    ----------
    kind : {"multisine", "chirp", "prbs"}
        Signal family; see the module docstring for when to use which.
    band_hz : tuple of float
        ``(low, high)``, Hz, with ``0 < low < high < rate_hz / 2``.
    duration : float
        Requested length, s. The periodic kinds keep the largest whole number of
        periods that fits (at least two, so that one can be dropped as transient);
        the chirp lasts ``round(duration * rate_hz)`` samples.
    rate_hz : float
        Sampling (loop) rate, Hz.
    amplitude : float, optional
        Peak of ``abs(omega_d)``, rad/s; must stay below ``params.velocity_limit``.
        Default: ``fraction * params.velocity_limit``.
    params : SEAParameters, optional
        Actuator whose velocity limit bounds the command; default
        ``SEAParameters.paper()`` (44 rad/s).
    fraction : float
        Default amplitude as a fraction of the velocity limit, in (0, 1).
    seed : int
        Non-negative; selects the initial state of the PRBS register (a circular
        shift of the sequence). The multisine and the chirp are deterministic.

    Returns
    -------
    Excitation
        The command ``omega_d`` (rad/s) at ``t = k / rate_hz`` (s), with peak
        ``abs(omega_d)`` equal to the amplitude.

    Raises
    ------
    InvalidParameterError
        If ``kind`` is unknown; ``rate_hz`` or ``duration`` is not a positive
        finite number; ``band_hz`` is not a pair with
        ``0 < low < high < rate_hz / 2``; ``seed`` is not a non-negative
        integer; ``params`` is not ``SEAParameters``; ``fraction`` is not in
        (0, 1); ``amplitude`` is not positive or not below the velocity limit;
        the band holds no harmonic of ``f0`` (multisine); ``duration`` holds
        fewer than two periods (multisine, prbs) or of the low edge (chirp);
        or a PRBS would need a register of more than 32 bits.

    Notes
    -----
    Multisine: ``f0 = rate_hz / floor(rate_hz / low)``, the smallest frequency
    not below ``low`` whose period is a whole number of samples; every harmonic
    ``k f0 <= high`` is excited with the same amplitude.

    PRBS: each bit is held for ``max(1, floor(rate_hz / (2.5 high)))`` samples, so
    the bit rate is >= 2.5 high (power at ``high`` within about 2.4 dB of the low-
    frequency power); the shortest register whose period lasts >= ``1 / low``.

    References
    ----------
    M. R. Schroeder, "Synthesis of low-peak-factor signals and binary sequences
    with low autocorrelation", IEEE Trans. Inf. Theory 16(1), 85-89, 1970.
    E. Van der Ouderaa, J. Schoukens and J. Renneboog, "Peak factor
    minimization using a time-frequency domain swapping algorithm", IEEE
    Trans. Instrum. Meas. 37(1), 145-147, 1988.

    Examples
    --------
    >>> e = excitation()
    >>> e.amplitude, e.period_s, len(e.lines_hz)
    (11.0, 10.0, 400)
    >>> bool(e.crest_factor < 1.7)
    True

    A PRBS keeps three whole periods (of 2.54 s) of the 10 s asked for:

    >>> p = excitation("prbs", band_hz=(0.5, 20.0), duration=10.0, rate_hz=200.0)
    >>> p.period_s, p.t.size
    (2.54, 1524)
    """
    if not isinstance(kind, str) or kind not in KINDS:
        raise InvalidParameterError(
            f"unknown excitation kind {kind!r}; choose one of {', '.join(KINDS)}.")
    rate = finite_float("rate_hz (sampling rate, Hz)", rate_hz, positive=True,
                        range_hint="give the loop rate of the rig, e.g. 1000 Hz")
    low, high = _band(band_hz, rate)
    duration = finite_float("duration (length of the experiment, s)", duration, positive=True,
                            range_hint="give the length of the experiment in seconds, e.g. 60 s")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidParameterError(
            f"seed must be a non-negative integer, got {seed!r}; give e.g. seed=0.")
    amp = _amplitude(amplitude, params, fraction)
    n_total = int(round(duration * rate))
    band = (low, high)
    if kind == "chirp":
        return _chirp(band, duration, rate, n_total, amp)
    lines: np.ndarray | None = None
    if kind == "multisine":
        n_period = math.floor(rate / low * (1 + 1e-12))
        lines = np.arange(1, math.floor(high * n_period / rate * (1 + 1e-12)) + 1)
        if lines.size == 0:
            raise InvalidParameterError(
                f"band_hz {band} Hz holds no harmonic of f0 = {rate / n_period!r} Hz (the low edge "
                f"rounded to a whole number of samples at {rate!r} Hz); widen the band or raise "
                "rate_hz.")
    else:
        hold, nbits = _prbs_layout(low, high, rate)
        n_period = hold * (2 ** nbits - 1)
    periods = n_total // n_period
    if periods < 2:
        raise InvalidParameterError(
            f"duration {duration!r} s holds fewer than 2 periods of the {kind} "
            f"({n_period / rate!r} s each, set by the band's low edge {low!r} Hz); give duration "
            f">= {2 * n_period / rate!r} s or raise the low edge.")
    period = _prbs(hold, nbits, seed) if lines is None else _multisine_period(n_period, lines)
    period *= amp / np.max(np.abs(period))
    omega_d = np.tile(period, periods)
    return Excitation(t=np.arange(omega_d.size) / rate, omega_d=omega_d, kind=kind, band_hz=band,
                      rate_hz=rate, amplitude=amp, period_s=n_period / rate,
                      lines_hz=None if lines is None else lines * rate / n_period)


def _band(band_hz: Any, rate: float) -> tuple[float, float]:
    """Check ``band_hz`` against the sampling rate; return ``(low, high)`` in Hz."""
    try:
        low_raw, high_raw = band_hz
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"band_hz must be a pair (low, high) in Hz, got {band_hz!r}; give e.g. (0.1, 40.0)."
        ) from None
    low = finite_float("band_hz low edge (Hz)", low_raw, positive=True,
                       range_hint="give a low edge above 0 Hz, e.g. 0.1 Hz")
    high = finite_float("band_hz high edge (Hz)", high_raw)
    if not low < high:
        raise InvalidParameterError(
            f"band_hz must satisfy 0 < low < high, got low {low!r} Hz and high {high!r} Hz; give the "
            "lower edge first, e.g. (0.1, 40.0).")
    if high >= rate / 2:
        raise InvalidParameterError(
            f"band_hz high edge {high!r} Hz is at or above the Nyquist frequency {rate / 2!r} Hz "
            f"(half of rate_hz {rate!r} Hz); give a high edge below {rate / 2!r} Hz or raise "
            "rate_hz.")
    return low, high


def _amplitude(amplitude: float | None, params: SEAParameters | None, fraction: float) -> float:
    """Peak command, rad/s, checked against the actuator's velocity limit."""
    if params is None:
        params = SEAParameters.paper()
    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(
            f"params must be SEAParameters, got {type(params).__name__}; give e.g. "
            "SEAParameters.paper() or SEAParameters.from_toml(path).")
    limit = params.velocity_limit
    fraction = finite_float("fraction (of the velocity limit)", fraction)
    if not 0 < fraction < 1:
        raise InvalidParameterError(
            f"fraction must lie in (0, 1), got {fraction!r}; give e.g. 0.25 for a peak of "
            f"{0.25 * limit!r} rad/s with the velocity limit {limit!r} rad/s.")
    if amplitude is None:
        return fraction * limit
    amp = finite_float("amplitude (peak velocity command, rad/s)", amplitude, positive=True,
                       range_hint=f"give a peak velocity in rad/s, e.g. {0.25 * limit!r} rad/s")
    if amp >= limit:
        raise InvalidParameterError(
            f"amplitude {amp!r} rad/s is at or above the motor velocity limit {limit!r} rad/s; the "
            "velocity servo would saturate, which biases the identification. Give an amplitude "
            f"below {limit!r} rad/s, e.g. {0.25 * limit!r} rad/s.")
    return amp


def _multisine_period(n_period: int, lines: np.ndarray) -> np.ndarray:
    """One period, unit flat amplitude on ``lines`` (DFT bins), low crest factor."""
    count = lines.size
    phases = -np.pi * lines * (lines - 1) / count  # Schroeder (1970), flat spectrum

    def synthesize(phi: np.ndarray) -> np.ndarray:
        spectrum = np.zeros(n_period // 2 + 1, dtype=complex)
        spectrum[lines] = np.exp(1j * phi)
        return np.fft.irfft(spectrum, n_period)

    best = synthesize(phases)
    best_crest = _crest(best)
    for _ in range(CLIP_ITERATIONS):  # Van der Ouderaa et al. (1988): clip, keep the phases
        x = synthesize(phases)
        if _crest(x) < best_crest:
            best, best_crest = x, _crest(x)
        level = CLIP_LEVEL * np.max(np.abs(x))
        phases = np.angle(np.fft.rfft(np.clip(x, -level, level))[lines])
    x = synthesize(phases)
    return x if _crest(x) < best_crest else best


def _prbs_layout(low: float, high: float, rate: float) -> tuple[int, int]:
    """Samples per bit (bit rate >= 2.5 high) and register length (period >= 1 / low)."""
    hold = max(1, math.floor(rate / (PRBS_BIT_RATE_OVER_BAND * high)))
    nbits = max(2, math.ceil(math.log2(rate / (hold * low) + 1)))
    if nbits > 32:  # the longest register scipy.signal.max_len_seq has taps for
        raise InvalidParameterError(
            f"a PRBS covering {low!r} Hz at {rate!r} Hz would need a {nbits}-bit register; raise "
            "the band's low edge.")
    return hold, nbits


def _prbs(hold: int, nbits: int, seed: int) -> np.ndarray:
    """One period of a maximum-length sequence, mean removed, peak 1."""
    state = np.random.default_rng(seed).integers(0, 2, nbits)
    state[0] = 1 if not state.any() else state[0]
    bits = signal.max_len_seq(nbits, state=state)[0]
    levels = np.repeat(2.0 * bits - 1.0, hold)
    levels -= levels.mean()
    return levels / np.max(np.abs(levels))


def _chirp(band: tuple[float, float], duration: float, rate: float, n_total: int,
           amp: float) -> Excitation:
    """Logarithmic sweep over ``band`` with raised-cosine fades, peak ``amp``."""
    low, high = band
    if duration < 2 / low:
        raise InvalidParameterError(
            f"duration {duration!r} s is shorter than 2 periods of the band's low edge {low!r} Hz; "
            f"give duration >= {2 / low!r} s or raise the low edge.")
    t = np.arange(n_total) / rate
    x = signal.chirp(t, f0=low, t1=t[-1], f1=high, method="logarithmic", phi=-90.0)
    fade = max(1, round(CHIRP_FADE * n_total))
    ramp = 0.5 * (1 - np.cos(np.pi * np.arange(fade) / fade))
    x[:fade] *= ramp
    x[n_total - fade:] *= ramp[::-1]
    x *= amp / np.max(np.abs(x))
    return Excitation(t=t, omega_d=x, kind="chirp", band_hz=band, rate_hz=rate, amplitude=amp,
                      period_s=None, lines_hz=None)


def _crest(x: np.ndarray) -> float:
    return float(np.max(np.abs(x)) / np.sqrt(np.mean(x ** 2)))
