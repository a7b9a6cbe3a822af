"""Non-parametric frequency response of a rig log, with its coherence.

Welch's averaged periodograms (Hann window, half overlap) give the H1
estimate ``H = S_uy / S_uu`` and the magnitude-squared coherence
``gamma^2 = |S_uy|^2 / (S_uu S_yy)``, which is 1 where the output is all the
linear response to the input and falls where noise, nonlinearity or a lack of
excitation dominate (Bendat & Piersol, *Random Data*, 4th ed., 2010, ch. 9).
It is what the parametric fit is compared against in the report, and it tells
the band the log actually excites.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..errors import InvalidParameterError

__all__ = ["FrequencyResponse", "frequency_response", "COHERENT"]

#: Coherence above which a frequency counts as determined by the log.
COHERENT = 0.8
#: Input power, relative to its peak, below which a frequency is not excited at all.
EXCITED = 1e-6


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """An estimated frequency response.

    Attributes
    ----------
    f : numpy.ndarray
        The excited frequencies, Hz: input power above ``EXCITED`` times its peak.
    H : numpy.ndarray
        Complex response, output unit per input unit.
    coherence : numpy.ndarray
        Magnitude-squared coherence, 0 to 1.
    averages : int
        Number of (overlapping) segments averaged.
    """

    f: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    averages: int

    def coherent_band(self, level: float = COHERENT) -> tuple[float, float] | None:
        """Lowest and highest frequency with coherence at least ``level``, Hz."""
        good = self.f[self.coherence >= level]
        return (float(good[0]), float(good[-1])) if good.size else None


def frequency_response(u: np.ndarray, y: np.ndarray, rate_hz: float, *,
                       resolution_hz: float = 0.1) -> FrequencyResponse:
    """Welch H1 estimate of ``y / u`` and its coherence.

    Parameters
    ----------
    u, y : numpy.ndarray
        Input and output, sampled at ``rate_hz``.
    rate_hz : float
        Hz.
    resolution_hz : float
        Frequency step asked for; a log too short for four segments at that
        step gets the finest step that gives four.
    """
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    if u.shape != y.shape or u.ndim != 1:
        raise InvalidParameterError(
            f"u and y must be 1-D arrays of one length, got shapes {u.shape} and {y.shape}.")
    n = u.size
    nperseg = int(min(round(rate_hz / resolution_hz), n // 2.5))
    if nperseg < 16:
        raise InvalidParameterError(f"{n} samples are too few for a frequency response; log "
                                    "at least a few thousand.")
    f, Puu = signal.welch(u, fs=rate_hz, nperseg=nperseg)
    _, Puy = signal.csd(u, y, fs=rate_hz, nperseg=nperseg)
    _, Pyy = signal.welch(y, fs=rate_hz, nperseg=nperseg)
    # Where the input has no power (between a multisine's lines, above its band) H is
    # noise over rounding error: only the excited frequencies are kept.
    keep = (f > 0) & (Puu > EXCITED * float(np.max(Puu)))
    with np.errstate(divide="ignore", invalid="ignore"):
        coh = np.abs(Puy) ** 2 / (Puu * Pyy)
    averages = 1 + 2 * (n - nperseg) // nperseg
    return FrequencyResponse(f=f[keep], H=(Puy / np.where(Puu > 0, Puu, 1.0))[keep],
                             coherence=np.nan_to_num(coh[keep], nan=0.0), averages=averages)
