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

    Returned by :func:`frequency_response`.

    Attributes
    ----------
    f : numpy.ndarray
        The excited frequencies, Hz: input power above ``EXCITED`` (1e-6)
        times its peak.
    H : numpy.ndarray
        Complex response at ``f``, output unit per input unit (e.g.
        Nm/(rad/s) for ``tau_L`` over ``omega_d``).
    coherence : numpy.ndarray
        Magnitude-squared coherence at ``f``, 0 to 1 (0 where undefined).
    averages : int
        Number of (overlapping) segments averaged.

    Examples
    --------
    >>> import numpy as np
    >>> fr = FrequencyResponse(f=np.array([1.0, 2.0, 3.0]), H=np.ones(3, complex),
    ...                        coherence=np.array([0.5, 0.9, 0.95]), averages=4)
    >>> fr.coherent_band(), fr.coherent_band(0.99)
    ((2.0, 3.0), None)
    """

    f: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    averages: int

    def coherent_band(self, level: float = COHERENT) -> tuple[float, float] | None:
        """Lowest and highest frequency with coherence at least ``level``, Hz.

        Parameters
        ----------
        level : float
            Least coherence, 0 to 1; default ``COHERENT`` (0.8).

        Returns
        -------
        tuple of float or None
            ``(low, high)``, Hz: the first and last frequency that reach
            ``level`` (frequencies between them may not); None when none does.
        """
        good = self.f[self.coherence >= level]
        return (float(good[0]), float(good[-1])) if good.size else None


def frequency_response(u: np.ndarray, y: np.ndarray, rate_hz: float, *,
                       resolution_hz: float = 0.1) -> FrequencyResponse:
    """Welch H1 estimate of ``y / u`` and its coherence.

    Hann-windowed segments of ``rate_hz / resolution_hz`` samples with half
    overlap (``scipy.signal.welch`` and ``csd``); ``H = S_uy / S_uu`` and
    ``gamma^2 = |S_uy|^2 / (S_uu S_yy)`` at the frequencies the input excites.

    Parameters
    ----------
    u, y : numpy.ndarray
        Input and output, 1-D of one length, sampled at ``rate_hz`` (e.g.
        ``omega_d`` in rad/s and ``tau_L`` in Nm).
    rate_hz : float
        Sampling rate, Hz.
    resolution_hz : float
        Frequency step asked for, Hz (default 0.1); a log too short for four
        segments at that step gets the finest step that gives four.

    Returns
    -------
    FrequencyResponse
        The excited frequencies (Hz, above 0), the complex response (unit of
        ``y`` per unit of ``u``), its coherence and the number of segments.

    Raises
    ------
    InvalidParameterError
        If ``u`` and ``y`` are not 1-D arrays of one length, or are too short
        for segments of 16 samples.

    References
    ----------
    J. S. Bendat and A. G. Piersol, *Random Data: Analysis and Measurement
    Procedures*, 4th ed., Wiley, 2010, ch. 9.

    Examples
    --------
    The torque of the paper's actuator, link clamped, to a multisine command
    (the sampled model of :func:`~sea_impedance.identify.model.simulate`),
    with 1 mNm of sensor noise, against ``G1`` at 5 Hz:

    >>> import numpy as np
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.identify import excitation
    >>> from sea_impedance.identify.model import simulate
    >>> from sea_impedance.lti import siso_response
    >>> from sea_impedance.model.plant import G1
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=20.0, rate_hz=200.0)
    >>> tau_L = simulate(p, e.omega_d, None, 1 / e.rate_hz, 0)["tau_L"]
    >>> tau_L += 1e-3 * np.random.default_rng(0).standard_normal(tau_L.size)
    >>> fr = frequency_response(e.omega_d, tau_L, e.rate_hz, resolution_hz=0.5)
    >>> fr.averages, fr.coherent_band()
    (19, (0.5, 23.0))
    >>> k = int(np.argmin(abs(fr.f - 5.0)))
    >>> f"{abs(fr.H[k]):.2g}", f"{abs(siso_response(G1(p), [2j * np.pi * 5.0])[0]):.2g}"
    ('0.0017', '0.0017')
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
