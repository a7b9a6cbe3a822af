"""A hand motion as the lines the judge evaluates a loop at.

The judge (:class:`~sea_impedance.loop.ModelGrid`, the robust analysis) reads
a controller's loop at a few frequencies, the motion's *lines*, and from the
loop's responses ``H_k`` there (the error or the velocity command per rad of
hand motion) it forms two figures of the steady state on the motion:

* the RMS, ``sqrt(sum_k (a_k |H_k|)^2 / 2)`` (Parseval);
* the peak.

A tone and a multisine are lines already: their amplitudes ``a_k`` are exact,
and the peak is bounded by ``sum_k a_k |H_k|``, reached for some phases.

Any other motion (a chirp, a recording) is taken as one period of a periodic
motion (with a ramp that takes away the jump at the seam of a record that
ends elsewhere than it starts): its FFT over the record, without its mean, has a line
at every multiple of ``1 / duration``, thousands of them. They are gathered into at
most ``max_lines`` bands spaced evenly in log frequency; each band is one line
at the band's RMS frequency ``sqrt(sum a_k^2 f_k^2 / sum a_k^2)`` with the
band's RMS amplitude ``sqrt(sum a_k^2)``, so that the motion's RMS position
and RMS velocity are kept exactly and an error that varies slowly across a
band is read at its centre. The peak is then that of the motion's time
course: each band's component ``x_b(t)`` (the inverse FFT of its lines, as
an analytic signal ``z_b``) is scaled and shifted by the band's response,
``y(t) = Re sum_b H_b z_b(t)``, and ``max |y|`` is taken over the record. A
bound summed over the bands would count a chirp's bands, which pass one
after another, as if they peaked together.

Lines above ``top_hz`` (the specification's tracking band) are dropped;
:attr:`MotionLines.dropped_fraction` says how much of the motion's power they
held.

References
----------
Yu and Zou (2017), Section 4.1-4.2 (the hand motion, the interaction band
below 5 Hz). R. Pintelon and J. Schoukens, *System Identification: A
Frequency Domain Approach*, 2nd ed., 2012, chapter 2 (periodic signals, DFT
lines, leakage).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidParameterError
from .motion import Chirp, Multisine, RecordedMotion, Scenario, Sinusoid

__all__ = ["MotionLines", "motion_lines", "motion_rms", "motion_peak", "describe_motion",
           "MAX_LINES"]

#: Bands a sampled motion (a chirp, a recording) is gathered into at most.
MAX_LINES = 24
#: A line holding less than this share of the motion's power is left out (the FFT's rounding).
_NEGLIGIBLE = 1e-12
#: Samples per period of ``top_hz`` on which a sampled motion's time course is kept.
_SAMPLES_PER_PERIOD = 12


@dataclass(frozen=True)
class MotionLines:
    """A motion's lines: where the judge reads the loop, and how it sums them.

    Attributes
    ----------
    frequencies_hz : numpy.ndarray
        The lines, Hz, increasing, ``(k,)``.
    amplitudes_rad : numpy.ndarray
        Their amplitudes, rad, ``(k,)``: the RMS of the motion is
        ``sqrt(sum a_k^2 / 2)``.
    components : numpy.ndarray or None
        For a sampled motion, each line's band as an analytic signal over the
        record, ``(k, samples)`` complex (rad): the motion is ``Re sum_k
        components[k]``; None for a tone or a multisine (lines with
        independent phases: the peak is the bound over all phases).
    dropped_fraction : float
        Share of the motion's power (about its mean) above ``top_hz``, not
        in the lines (0 for a tone or a multisine).
    source : str
        What the lines are of, for reports.

    Examples
    --------
    >>> import sea_impedance as si
    >>> lines = motion_lines(si.Sinusoid(amplitude_rad=2.0, frequency_hz=2.0), top_hz=5.0)
    >>> lines.frequencies_hz.tolist(), lines.amplitudes_rad.tolist(), lines.components
    ([2.0], [2.0], None)
    >>> round(float(lines.rms([1.0])), 4), float(lines.peak([1.0]))   # the motion itself
    (1.4142, 2.0)
    """

    frequencies_hz: np.ndarray
    amplitudes_rad: np.ndarray
    components: np.ndarray | None = None
    dropped_fraction: float = 0.0
    source: str = ""

    def rms(self, response: ArrayLike) -> np.ndarray:
        """The RMS of a signal's steady state on the motion (Parseval over the lines).

        Parameters
        ----------
        response : array_like of complex
            The signal per rad of hand motion at each line (last axis), e.g.
            the error in N·m/rad.

        Returns
        -------
        numpy.ndarray
            ``sqrt(sum_k (a_k |H_k|)^2 / 2)``, in the signal's unit, of the
            shape of ``response`` without its last axis.
        """
        return motion_rms(response, self.amplitudes_rad)

    def peak(self, response: ArrayLike) -> np.ndarray:
        """The peak of a signal's steady state on the motion.

        For lines (a tone, a multisine) the bound ``sum_k a_k |H_k|`` over every
        phase; for a sampled motion ``max_t |Re sum_k H_k z_k(t)|`` over the
        record (see the module docstring).

        Parameters
        ----------
        response : array_like of complex
            The signal per rad of hand motion at each line (last axis), e.g.
            the velocity command in (rad/s)/rad.

        Returns
        -------
        numpy.ndarray
            The peak, in the signal's unit, of the shape of ``response``
            without its last axis.
        """
        h = np.asarray(response)
        if self.components is None:
            return motion_peak(h, self.amplitudes_rad)
        # Re(H z) = Re(H) Re(z) - Im(H) Im(z): two real products, not a complex one.
        z = self.components
        y = np.real(h) @ z.real - np.imag(h) @ z.imag
        return np.max(np.abs(y), axis=-1)


def motion_rms(response: ArrayLike, amplitudes: ArrayLike) -> np.ndarray:
    """The RMS of a signal's steady state on a sum of sines (Parseval).

    ``sqrt(sum_k (a_k |H_k|)^2 / 2)`` over the lines of the motion (the last axis).

    Parameters
    ----------
    response : array_like of complex
        The signal's response per unit amplitude at each line (last axis), in the
        signal's unit per rad (N·m/rad for a torque, (rad/s)/rad for a velocity).
    amplitudes : array_like of float
        The lines' amplitudes ``a_k``, rad; broadcast against ``response``.

    Returns
    -------
    numpy.ndarray
        The RMS, in the signal's unit (N·m, rad/s), of the shape of ``response``
        without its last axis.

    Examples
    --------
    >>> float(motion_rms([1.0], [2.0]))  # one line: the amplitude over sqrt(2)
    1.4142135623730951
    >>> round(float(motion_rms([0.5, 0.1], [2.0, 1.0])), 4)
    0.7106
    """
    return np.sqrt(np.sum((np.abs(response) * amplitudes) ** 2, axis=-1) / 2)


def motion_peak(response: ArrayLike, amplitudes: ArrayLike) -> np.ndarray:
    """The largest peak of a signal's steady state on a sum of sines, over all phases.

    ``sum_k a_k |H_k|`` over the lines of the motion (the last axis): the bound is
    reached when the lines' peaks coincide.

    Parameters
    ----------
    response : array_like of complex
        The signal's response per unit amplitude at each line (last axis), in the
        signal's unit per rad.
    amplitudes : array_like of float
        The lines' amplitudes ``a_k``, rad; broadcast against ``response``.

    Returns
    -------
    numpy.ndarray
        The peak, in the signal's unit (N·m, rad/s), of the shape of ``response``
        without its last axis.

    Examples
    --------
    >>> float(motion_peak([0.5, 0.1], [2.0, 1.0]))
    1.1
    """
    return np.sum(np.abs(response) * amplitudes, axis=-1)


def _line_set(motion: Sinusoid | Multisine, top_hz: float, source: str) -> MotionLines:
    if isinstance(motion, Sinusoid):
        f, a = np.array([motion.frequency_hz]), np.array([motion.amplitude_rad])
    else:
        f = np.asarray(motion.frequencies_hz, dtype=float)
        a = np.asarray(motion.amplitudes_rad, dtype=float)
    if f.max() > top_hz * (1 + 1e-12):
        raise InvalidParameterError(
            f"the motion has a line at {f.max():g} Hz, above the {top_hz:g} Hz the loop is "
            "judged up to (the tracking band); narrow the motion or raise tracking_band_hz.")
    return MotionLines(f, a, None, 0.0, source)


def _samples(motion: Scenario, duration_s: float | None, top_hz: float
             ) -> tuple[np.ndarray, float]:
    """The motion on an even grid over one record, and the record's length, s."""
    if isinstance(motion, RecordedMotion):
        # n samples of a period P lie at 0, T, ..., P - T: the record is a period of n T
        step = float(np.median(np.diff(motion.time_s)))
        n = int(round(motion.duration / step)) + 1
        t = np.minimum(np.arange(n) * step, motion.duration)
        return np.asarray(motion.phi_L(t), dtype=float), n * step
    elif isinstance(motion, Chirp):
        length = motion.sweep_time_s if duration_s is None else duration_s
        step = 1.0 / (40.0 * max(motion.f1_hz, top_hz))
    else:
        if duration_s is None:
            raise InvalidParameterError(
                f"a motion of type {type(motion).__name__} needs duration_s (s): the record "
                "its lines are taken from.")
        length, step = duration_s, 1.0 / (40.0 * top_hz)
    n = int(round(length / step))
    if n < 8:
        raise InvalidParameterError(
            f"the motion's record ({length:g} s) holds {n} samples at {step:g} s; it needs at "
            "least 8.")
    t = np.arange(n) * (length / n)
    return np.asarray(motion.phi_L(t), dtype=float), length


def motion_lines(motion: Scenario, *, top_hz: float, max_lines: int = MAX_LINES,
                 duration_s: float | None = None) -> MotionLines:
    """The lines of a hand motion the judge reads a loop at (see the module docstring).

    Parameters
    ----------
    motion : Scenario
        A :class:`~sea_impedance.Sinusoid` or :class:`~sea_impedance.Multisine`
        (its own lines), or any other motion: a
        :class:`~sea_impedance.Chirp` (over its sweep), a
        :class:`~sea_impedance.RecordedMotion` (over the record), or an object
        with ``phi_L(t)`` over ``[0, duration_s]``.
    top_hz : float
        The highest frequency kept, Hz (the specification's tracking band).
    max_lines : int
        Bands a sampled motion is gathered into at most (default
        :data:`MAX_LINES`).
    duration_s : float, optional
        The record's length for a motion that has none of its own, s.

    Returns
    -------
    MotionLines
        The lines, their amplitudes and (a sampled motion) its components.

    Raises
    ------
    InvalidParameterError
        If ``top_hz`` is not positive, ``max_lines`` is not an integer >= 1,
        a tone or multisine has a line above ``top_hz``, the record is too
        short, or it holds no motion below ``top_hz``.

    Examples
    --------
    A chirp over 0.1-3 Hz, gathered into bands: its RMS (``0.5 / sqrt 2``) is kept,
    and its peak is the chirp's 0.5 but for the ripple of a record cut at 5 Hz and
    taken as periodic (the sweep ends mid-swing, its slope jumps at the seam):

    >>> import sea_impedance as si
    >>> lines = motion_lines(si.Chirp(f0_hz=0.1, f1_hz=3.0, amplitude_rad=0.5,
    ...                               sweep_time_s=40.0), top_hz=5.0)
    >>> ones = [1.0] * len(lines.frequencies_hz)
    >>> len(ones) <= MAX_LINES, round(float(lines.rms(ones)), 3), round(float(lines.peak(ones)), 3)
    (True, 0.352, 0.523)
    """
    top = float(top_hz)
    if not math.isfinite(top) or top <= 0.0:
        raise InvalidParameterError(f"top_hz must be a positive frequency, Hz; got {top_hz!r}.")
    if isinstance(max_lines, bool) or not isinstance(max_lines, int) or max_lines < 1:
        raise InvalidParameterError(
            f"max_lines must be an integer >= 1 (bands of a sampled motion), got {max_lines!r}.")
    source = type(motion).__name__ if not isinstance(motion, RecordedMotion) else motion.source
    if isinstance(motion, Sinusoid | Multisine):
        return _line_set(motion, top, source)
    x, length = _samples(motion, duration_s, top)
    n = x.size
    # Taken as periodic, a record that ends elsewhere than it starts jumps at the seam, and
    # the jump's spectrum is not the motion's: a ramp over the record takes the seam's step
    # to the mean of its neighbours' (a periodic record is left as it is, to rounding).
    jump = (x[0] - x[-1]) - 0.5 * ((x[1] - x[0]) + (x[-1] - x[-2]))
    x = x + jump * np.arange(n) / n
    X = np.fft.rfft(x - x.mean()) / n
    X[1:] *= 2.0                         # one-sided: a_k = 2 |X_k|, the DC line dropped
    X[0] = 0.0
    if n % 2 == 0:
        X[-1] /= 2.0                     # the Nyquist line is its own mirror
    f = np.arange(X.size) / length
    power = np.abs(X) ** 2
    total = float(power.sum())
    keep = (f > 0.0) & (f <= top)
    if total == 0.0 or not np.any(power[keep] > 0.0):
        raise InvalidParameterError(
            f"the motion {source!r} holds no motion between {1.0 / length:g} and {top:g} Hz "
            "(after its mean is removed); give a motion that moves in the band.")
    dropped = 1.0 - float(power[keep].sum()) / total
    keep &= power > _NEGLIGIBLE * total       # the rounding of the FFT is not a motion
    edges = np.geomspace(f[keep][0], top, max_lines + 1)
    edges[0], edges[-1] = 0.0, top * (1 + 1e-12)
    which = np.searchsorted(edges, f, side="right") - 1
    # the record's time course at _SAMPLES_PER_PERIOD points per period of the top line
    m = max(16, int(math.ceil(_SAMPLES_PER_PERIOD * top * length)))
    t = np.arange(m) * (length / m)
    freqs, amps, comps = [], [], []
    for b in range(max_lines):
        lines = np.flatnonzero(keep & (which == b))
        if not lines.size:
            continue
        p = power[lines]
        freqs.append(math.sqrt(float(np.sum(p * f[lines] ** 2) / p.sum())))
        amps.append(math.sqrt(float(p.sum())))
        # the band's analytic signal: sum_k X_k exp(j 2 pi f_k t), its real part the band
        comps.append(np.exp(2j * np.pi * np.outer(t, f[lines])) @ X[lines])
    out = MotionLines(np.array(freqs), np.array(amps), np.array(comps), dropped, source)
    for name in ("frequencies_hz", "amplitudes_rad", "components"):
        getattr(out, name).flags.writeable = False
    return out


def describe_motion(motion: Scenario) -> str:
    """A hand motion in a few words, for reports.

    Parameters
    ----------
    motion : Scenario
        The motion.

    Returns
    -------
    str
        E.g. ``"2 rad at 2 Hz"``, ``"a 1/f multisine of 10 lines over 0.1-5 Hz (0.3 rad)"``,
        ``"a chirp 0.1-5 Hz (0.3 rad)"`` or ``"recorded in hand.csv (20 s)"``.

    Examples
    --------
    >>> import sea_impedance as si
    >>> describe_motion(si.Sinusoid())
    '2 rad at 2 Hz'
    >>> describe_motion(si.Multisine(band_hz=(0.1, 5.0), amplitude_rad=0.3, spectrum="1/f"))
    'a 1/f multisine of 10 lines over 0.1-5 Hz (amplitudes summing to 0.3 rad)'
    """
    if isinstance(motion, Sinusoid):
        return f"{motion.amplitude_rad:.4g} rad at {motion.frequency_hz:g} Hz"
    if isinstance(motion, Multisine):
        lo, hi = motion.band_hz
        return (f"a {motion.spectrum} multisine of {motion.n_components} lines over "
                f"{lo:g}-{hi:g} Hz (amplitudes summing to {motion.amplitude_rad:.4g} rad)")
    if isinstance(motion, Chirp):
        return (f"a chirp {motion.f0_hz:g}-{motion.f1_hz:g} Hz over {motion.sweep_time_s:g} s "
                f"({motion.amplitude_rad:.4g} rad)")
    if isinstance(motion, RecordedMotion):
        return f"recorded in {Path(motion.source).name} ({motion.duration:.4g} s)"
    return type(motion).__name__
