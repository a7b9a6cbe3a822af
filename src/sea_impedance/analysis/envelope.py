"""The rendered impedance over the models of the uncertainty: its Bode envelope against Z_d.

:func:`impedance_envelope` closes the design's controller around every model
of a :class:`~sea_impedance.ParameterUncertainty` (the nominal actuator, the
box vertices and random interior points, as :func:`~sea_impedance.robust_analysis`
does) and returns the minimum and maximum of the rendered impedance's
magnitude and phase at each frequency, beside the nominal curve and the
desired ``Z_d``. The loop is the continuous physical loop of
:mod:`~sea_impedance.loop` or, with ``sampled=True``, the sampled-data loop at
the spec's rate (:func:`~sea_impedance.loop.sampled.sampled_frequency_response`:
the SEA sampled exactly with a zero-order hold, the controller discretized,
one sample of computation delay when the spec says so).

It lives beside :mod:`~sea_impedance.analysis.robust` rather than in it: ``robust.py``
checks figures of merit per model, this module keeps whole frequency
responses, and the two together would pass the length a module should have.

References
----------
Yu and Zou (2017), eq. (4) (rendered impedance ``Z = tau_L / (-s phi_L)``),
eq. (7) (``Z_d``), Fig. 7a (its Bode plot against Z_d). J. E. Colgate and
N. Hogan (1988) (passivity: phase within +-90 degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidParameterError
from ..loop import DesignLike, physical_loop, resolve_design
from ..loop.sampled import sampled_frequency_response, sampled_spectral_radius
from ..lti.discretize import discretize
from ..model.parameters import SEAParameters
from ..model.spec import ImpedanceSpec, ParameterUncertainty
from .frequency import desired_impedance, frequency_grid_hz, rendered_impedance
from .robust import resolve_spec

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["ImpedanceEnvelope", "impedance_envelope"]

_POINTS = 400


def _phase_deg(Z: np.ndarray) -> np.ndarray:
    """Phase along the last axis, unwrapped, the first value in (-180, 180] degrees."""
    ph = np.degrees(np.unwrap(np.angle(Z), axis=-1))
    return ph - 360.0 * np.round((ph[..., :1] - 1e-9) / 360.0)


@dataclass(frozen=True, eq=False)
class ImpedanceEnvelope:
    """The rendered impedance of one design on every stable model, and its envelope.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Frequencies, Hz.
    Z_models : numpy.ndarray
        Rendered impedance ``Z(j 2 pi f)`` of each stable model (rows, in the
        order of ``kinds``), complex, Nm s/rad.
    kinds : tuple of str
        ``"nominal"``, ``"vertex"`` or ``"random"`` per row of ``Z_models``.
    Z_d : numpy.ndarray
        Desired impedance ``M_d s + B_d + K_d / s``, complex, Nm s/rad (eq. 7).
    unstable : tuple of SEAParameters
        The models whose loop is unstable (left out of the envelope: their
        frequency response is no steady state).
    rate_hz : float or None
        Loop rate of the sampled-data loop; None for the continuous loop.
    computation_delay : bool
        The sampled loop applies each command one sample late.
    uncertainty : ParameterUncertainty
        The set the models were drawn from.
    band_hz : (float, float)
        The spec's passivity band, Hz (shaded by :meth:`plot`).

    See Also
    --------
    impedance_envelope : Makes it.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> env = impedance_envelope(d, si.ParameterUncertainty.uniform(0.1, ("K_s",)), samples=0)
    >>> env.label, env.Z_models.shape
    ('3 models (±10 %, continuous)', (3, 400))
    >>> np.round(env.width((0.1, 5.0)), 2)    # dB, degrees
    array([ 0.81, 12.39])
    """

    frequency_hz: np.ndarray
    Z_models: np.ndarray
    kinds: tuple[str, ...]
    Z_d: np.ndarray
    unstable: tuple[SEAParameters, ...]
    rate_hz: float | None
    computation_delay: bool
    uncertainty: ParameterUncertainty
    band_hz: tuple[float, float]

    @property
    def Z_nominal(self) -> np.ndarray:
        """The nominal model's rendered impedance (NaN when the nominal loop is unstable)."""
        if not self.kinds or self.kinds[0] != "nominal":
            return np.full(self.frequency_hz.shape, np.nan + 0j)
        return self.Z_models[0]

    @property
    def models(self) -> int:
        """Number of stable models in the envelope."""
        return len(self.kinds)

    @property
    def magnitude_db(self) -> np.ndarray:
        """``20 log10 |Z|`` of each model, dB re 1 Nm s/rad."""
        return 20.0 * np.log10(np.abs(self.Z_models))

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of each model, unwrapped over frequency, degrees."""
        return _phase_deg(self.Z_models)

    def _extreme(self, values: np.ndarray, largest: bool) -> np.ndarray:
        if values.shape[0] == 0:
            return np.full(self.frequency_hz.shape, np.nan)
        return np.max(values, axis=0) if largest else np.min(values, axis=0)

    @property
    def magnitude_db_min(self) -> np.ndarray:
        """Lower edge of the magnitude envelope, dB (NaN without a stable model)."""
        return self._extreme(self.magnitude_db, False)

    @property
    def magnitude_db_max(self) -> np.ndarray:
        """Upper edge of the magnitude envelope, dB."""
        return self._extreme(self.magnitude_db, True)

    @property
    def phase_deg_min(self) -> np.ndarray:
        """Lower edge of the phase envelope, degrees."""
        return self._extreme(self.phase_deg, False)

    @property
    def phase_deg_max(self) -> np.ndarray:
        """Upper edge of the phase envelope, degrees."""
        return self._extreme(self.phase_deg, True)

    @property
    def phase_deg_nominal(self) -> np.ndarray:
        """The nominal phase, unwrapped as the envelope's."""
        return _phase_deg(self.Z_nominal)

    @property
    def label(self) -> str:
        """What the envelope spans, for a legend."""
        where = (f"sampled at {self.rate_hz:g} Hz" + (" + 1-sample delay"
                                                     if self.computation_delay else "")
                 if self.rate_hz is not None else "continuous")
        rel = self.uncertainty.relative
        spread = (f"±{100 * max(rel.values()):g} %" if rel else "no uncertainty")
        return f"{self.models} models ({spread}, {where})"

    def width(self, band_hz: tuple[float, float] | None = None) -> tuple[float, float]:
        """Widest spread of the models, (magnitude in dB, phase in degrees), over a band.

        Parameters
        ----------
        band_hz : (float, float), optional
            The band ``(lo, hi)``, Hz, edges included; default the whole grid.

        Returns
        -------
        magnitude_db : float
            Largest ``magnitude_db_max - magnitude_db_min`` in the band, dB
            (NaN without a stable model).
        phase_deg : float
            Largest ``phase_deg_max - phase_deg_min`` in the band, degrees.

        Raises
        ------
        InvalidParameterError
            If no frequency of the grid lies in ``band_hz``.
        """
        f = self.frequency_hz
        mask = np.ones(f.shape, bool) if band_hz is None else (f >= band_hz[0]) & (f <= band_hz[1])
        if not np.any(mask):
            raise InvalidParameterError(
                f"band_hz={band_hz} holds no frequency of the grid [{f[0]:.3g}, {f[-1]:.3g}] Hz.")
        return (float(np.max((self.magnitude_db_max - self.magnitude_db_min)[mask])),
                float(np.max((self.phase_deg_max - self.phase_deg_min)[mask])))

    def plot(self, *, axes: Sequence[Axes] | None = None, title: str | None = None) -> Figure:
        """The envelope Bode plot; see :func:`~sea_impedance.report.plots.plot_impedance_envelope`.

        The passivity band :attr:`band_hz` is shaded.

        Parameters
        ----------
        axes : pair of matplotlib.axes.Axes, optional
            (magnitude, phase) to draw into; default a new figure.
        title : str, optional
            Title above the magnitude axes.

        Returns
        -------
        matplotlib.figure.Figure
            Magnitude (dB re 1 Nm s/rad) and phase (degrees) over frequency (Hz).
        """
        from ..report.plots import plot_impedance_envelope

        return plot_impedance_envelope(self, band_hz=self.band_hz, axes=axes, title=title)


def impedance_envelope(design: DesignLike, uncertainty: ParameterUncertainty | None = None, *,
                       spec: ImpedanceSpec | None = None, samples: int | None = None,
                       seed: int | None = None, frequency_hz: ArrayLike | None = None,
                       sampled: bool = False) -> ImpedanceEnvelope:
    """The rendered impedance over the models of an uncertainty set, and its envelope.

    Parameters
    ----------
    design : ImpedanceDesign
        The design (it carries its actuator, target and weights); its actuator
        is the nominal model.
    uncertainty : ParameterUncertainty, optional
        Default ``spec.uncertainty``.
    spec : ImpedanceSpec, optional
        Loop rate, computation delay, passivity band and uncertainty; default
        ``design.spec`` when the design was made from a specification, else
        ``ImpedanceSpec.for_actuator(design.params)`` (as
        :func:`~sea_impedance.robust_analysis`).
    samples : int, optional
        Random interior models; default the spec's ``verification_samples``.
    seed : int, optional
        Seed of the random models; default the spec's ``seed``.
    frequency_hz : array_like, optional
        Frequencies, Hz; default 400 log-spaced points from 0.01 Hz to 1 kHz
        (continuous) or to 0.9 times the Nyquist frequency (sampled).
    sampled : bool
        Use the sampled-data loop at ``spec.rate_hz`` instead of the
        continuous loop; default False.

    Returns
    -------
    ImpedanceEnvelope
        The rendered impedance (Nm s/rad) of every stable model, the models
        whose loop is unstable, and ``Z_d``.

    Raises
    ------
    InvalidParameterError
        For a ``spec`` or ``uncertainty`` of the wrong type, ``sampled`` not a
        bool or given with a spec without a loop rate, a design that does not
        carry its actuator and target (a bare controller), or frequencies that
        are not positive (or not below the Nyquist frequency of the sampled
        loop).

    References
    ----------
    Yu and Zou (2017), Eq. (4), (7), Fig. 7a.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_passivity_rule
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.paper(p, target),
    ...                    cascade_passivity_rule(p, target))
    >>> env = impedance_envelope(d, si.ParameterUncertainty.uniform(0.1, ("K_s",)), samples=0)
    >>> env.kinds, env.unstable
    (('nominal', 'vertex', 'vertex'), ())
    """
    spec = resolve_spec(spec, uncertainty, design)
    if not isinstance(sampled, bool):
        raise InvalidParameterError(f"sampled must be True or False, got {sampled!r}.")
    if sampled and spec.rate_hz is None:
        raise InvalidParameterError(
            "sampled=True needs the loop rate: give a spec with rate_hz (e.g. "
            "ImpedanceSpec(rate_hz=1000.0)), or use sampled=False for the continuous loop.")
    parts = resolve_design(design)
    physical_loop(design)   # refuses a design that cannot be closed before any model is built
    models = spec.models(parts.params, samples, seed)
    rate = spec.rate_hz if sampled else None
    hi = 0.9 * rate / 2.0 if rate is not None else 1e3
    f = frequency_grid_hz(frequency_hz, (1e-2, hi), _POINTS)
    w = 2.0 * math.pi * f
    dc = discretize(parts.controller, rate) if rate is not None else None
    rows, kinds, unstable = [], [], []
    for p, kind in models:
        if dc is None:
            loop = physical_loop(design, params=p)
            stable = bool(np.all(np.linalg.eigvals(loop.A).real < 0.0))
            Z = rendered_impedance(loop.statespace(), w) if stable else None
        else:
            radius = sampled_spectral_radius(dc, params=p, target=parts.target,
                                             weights=parts.weights,
                                             computation_delay=spec.computation_delay)
            stable = radius < 1.0
            Z = (sampled_frequency_response(dc, f, params=p, target=parts.target,
                                            weights=parts.weights,
                                            computation_delay=spec.computation_delay)[:, 3]
                 / (-1j * w)) if stable else None
        if Z is None:
            unstable.append(p)
        else:
            rows.append(Z)
            kinds.append(kind)
    Z_models = np.array(rows) if rows else np.zeros((0, f.size), complex)
    return ImpedanceEnvelope(frequency_hz=f, Z_models=Z_models, kinds=tuple(kinds),
                             Z_d=desired_impedance(parts.target, w), unstable=tuple(unstable),
                             rate_hz=rate,
                             computation_delay=rate is not None and spec.computation_delay,
                             uncertainty=spec.uncertainty, band_hz=spec.passivity_band_hz)
