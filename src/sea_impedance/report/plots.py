"""Drawing of result objects: Bode plots and envelopes, the sensitivity plot, time histories.

Nothing here computes: each function draws what a result object holds
(:class:`~sea_impedance.analysis.ImpedanceResponse`,
:class:`~sea_impedance.analysis.SensitivityResponse`,
:class:`~sea_impedance.analysis.envelope.ImpedanceEnvelope`,
:class:`~sea_impedance.analysis.simulation.SimulationResult`) or the frequency
responses it is given (:func:`plot_controller`, :func:`plot_velocity_demand`;
:mod:`sea_impedance.report.figures` computes those). matplotlib is imported
only when a figure is made, and figures are built as
:class:`matplotlib.figure.Figure` objects without pyplot, so no backend is
selected and no global state is touched.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..errors import InvalidParameterError
from ..lti import db, phase_deg
from ..model.paper import RELAXED_PASSIVITY_BAND_HZ

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike


# What the drawings read of a result (the result modules import this one, not the reverse).
class ImpedanceLike(Protocol):
    """What :func:`plot_impedance` draws (see :class:`sea_impedance.analysis.ImpedanceResponse`)."""

    @property
    def frequency_hz(self) -> np.ndarray: ...
    @property
    def Z(self) -> np.ndarray: ...
    @property
    def Z_d(self) -> np.ndarray: ...


class SensitivityLike(Protocol):
    """What :func:`plot_sensitivity` draws (see :class:`sea_impedance.analysis.SensitivityResponse`)."""

    @property
    def frequency_hz(self) -> np.ndarray: ...
    @property
    def S(self) -> np.ndarray: ...
    @property
    def W_e(self) -> np.ndarray: ...

    def design_bound(self, gamma_e: float) -> np.ndarray: ...


class ImpedanceEnvelopeLike(Protocol):
    """What :func:`plot_impedance_envelope` draws (see
    :class:`sea_impedance.analysis.envelope.ImpedanceEnvelope`)."""

    @property
    def frequency_hz(self) -> np.ndarray: ...
    @property
    def Z_nominal(self) -> np.ndarray: ...
    @property
    def Z_d(self) -> np.ndarray: ...
    @property
    def magnitude_db_min(self) -> np.ndarray: ...
    @property
    def magnitude_db_max(self) -> np.ndarray: ...
    @property
    def phase_deg_min(self) -> np.ndarray: ...
    @property
    def phase_deg_max(self) -> np.ndarray: ...
    @property
    def phase_deg_nominal(self) -> np.ndarray: ...
    @property
    def label(self) -> str: ...


class SimulationLike(Protocol):
    """What :func:`plot_simulation` draws (see
    :class:`sea_impedance.analysis.simulation.SimulationResult`)."""

    @property
    def t(self) -> np.ndarray: ...
    @property
    def tau_d(self) -> np.ndarray: ...
    @property
    def tau_L(self) -> np.ndarray: ...
    @property
    def e(self) -> np.ndarray: ...
    @property
    def omega_d(self) -> np.ndarray: ...
    @property
    def omega_command(self) -> np.ndarray: ...
    @property
    def omega_A(self) -> np.ndarray: ...
    @property
    def saturated(self) -> np.ndarray: ...
    @property
    def nonlinear(self) -> bool: ...
    @property
    def velocity_limit(self) -> float: ...
    @property
    def settle(self) -> float: ...

__all__ = ["plot_impedance", "plot_impedance_envelope", "plot_sensitivity", "plot_simulation",
           "plot_controller", "plot_velocity_demand", "bode", "bode_axes", "new_axes", "root_figure", "db",
           "phase_deg"]


def root_figure(ax: Axes) -> Figure:
    """The top-level Figure an Axes belongs to (also through a sub-figure).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes of a :class:`~matplotlib.figure.Figure` or of one of its
        sub-figures.

    Returns
    -------
    matplotlib.figure.Figure
        The root figure.

    Raises
    ------
    InvalidParameterError
        If the axes do not belong to a :class:`~matplotlib.figure.Figure`.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure()
    >>> ax = fig.subfigures(1, 2)[1].subplots()
    >>> root_figure(ax) is fig
    True
    """
    from matplotlib.figure import Figure

    fig = ax.figure
    root = getattr(fig, "figure", fig)      # a SubFigure knows its root Figure
    if not isinstance(root, Figure):
        raise InvalidParameterError("the axes given are not part of a matplotlib Figure.")
    return root


def new_axes(rows: int, cols: int, size: tuple[float, float],
             sharex: bool = True) -> tuple[Figure, np.ndarray]:
    """A new constrained-layout Figure and its grid of axes (always 2-D).

    Parameters
    ----------
    rows, cols : int
        Shape of the grid of axes.
    size : (float, float)
        Figure width and height, inches.
    sharex : bool
        Share the x axis among all axes; default True.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure (not managed by pyplot).
    axes : numpy.ndarray
        Its axes, shape ``(rows, cols)``.

    Examples
    --------
    >>> fig, axes = new_axes(2, 3, (6.0, 4.0))
    >>> axes.shape, len(fig.axes)
    ((2, 3), 6)
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(rows, cols, sharex=sharex, squeeze=False)


def bode_axes(axes: Sequence[Axes] | None) -> tuple[Figure, Axes, Axes]:
    """(figure, magnitude axes, phase axes): new ones, or those given.

    Parameters
    ----------
    axes : pair of matplotlib.axes.Axes, optional
        (magnitude, phase) to draw into; None makes a new 7 x 6 inch figure
        with two axes sharing x.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure, or the root figure of the axes given.
    ax_mag, ax_ph : matplotlib.axes.Axes
        The magnitude and phase axes.

    Examples
    --------
    >>> fig, ax_mag, ax_ph = bode_axes(None)
    >>> len(fig.axes)
    2
    """
    if axes is None:
        fig, ax = new_axes(2, 1, (7.0, 6.0))
        return fig, ax[0, 0], ax[1, 0]
    ax_mag, ax_ph = axes
    return root_figure(ax_mag), ax_mag, ax_ph


def bode(ax_mag: Axes, ax_ph: Axes, f: np.ndarray,
          curves: Sequence[tuple[str, np.ndarray, dict[str, Any]]],
          band_hz: tuple[float, float] | None) -> None:
    """Draw impedance curves (label, Z, style) as magnitude and phase over frequency (Hz).

    The passivity limits +-90 degrees are dotted and ``band_hz`` is shaded.

    Parameters
    ----------
    ax_mag, ax_ph : matplotlib.axes.Axes
        Axes of the magnitude (dB re 1 Nm s/rad) and phase (degrees).
    f : numpy.ndarray
        Frequencies, Hz, increasing and > 0 (logarithmic axis).
    curves : sequence of (str, numpy.ndarray, dict)
        Legend label, complex impedance ``Z(j 2 pi f)`` in Nm s/rad (one value
        per frequency) and keyword arguments of
        :meth:`~matplotlib.axes.Axes.semilogx` for each curve.
    band_hz : (float, float) or None
        Band to shade, Hz (clipped below at ``f[0]``); None for none.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.logspace(-1, 2, 50)
    >>> fig, ax_mag, ax_ph = bode_axes(None)
    >>> bode(ax_mag, ax_ph, f, [("spring", 0.03 / (2j * np.pi * f), {"color": "k"})], (0.0, 5.0))
    >>> len(ax_mag.lines), len(ax_ph.lines)  # the curve; the curve and the +-90 deg limits
    (1, 3)
    """
    for label, Z, style in curves:
        ax_mag.semilogx(f, db(Z), label=label, **style)
        ax_ph.semilogx(f, phase_deg(Z), label=label, **style)
    for y in (90, -90):
        ax_ph.axhline(y, color="tab:red", ls=":", lw=1.0,
                      label="passivity limit ±90°" if y == -90 else None)
    if band_hz is not None:
        lo = max(band_hz[0], float(f[0]))
        for ax in (ax_mag, ax_ph):
            ax.axvspan(lo, band_hz[1], color="tab:green", alpha=0.08, zorder=0,
                       label=f"band {band_hz[0]:g}–{band_hz[1]:g} Hz" if ax is ax_mag else None)
    ax_mag.set_ylabel("|Z| (dB re 1 Nm·s/rad)")
    ax_ph.set_ylabel("phase of Z (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    ax_ph.set_yticks([-180, -135, -90, -45, 0, 45, 90])
    ax_ph.set_ylim(-185, 100)
    for ax in (ax_mag, ax_ph):
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(float(f[0]), float(f[-1]))
    ax_mag.legend(fontsize=8, loc="best")


def plot_impedance(response: ImpedanceLike, *,
                   band_hz: tuple[float, float] | None = (0.0, RELAXED_PASSIVITY_BAND_HZ),
                   axes: Sequence[Axes] | None = None, title: str | None = None,
                   labels: tuple[str, str] = ("desired $Z_d$", "actual $Z_a$")) -> Figure:
    """Bode plot of the rendered against the desired impedance (paper Fig. 7a).

    Magnitude in dB re 1 Nm s/rad and phase in degrees over frequency in Hz,
    the relaxed-passivity band shaded and the +-90 degree limits dotted.

    Parameters
    ----------
    response : ImpedanceLike
        ``frequency_hz`` (Hz), ``Z`` and ``Z_d`` (Nm s/rad), e.g. an
        :class:`~sea_impedance.analysis.ImpedanceResponse` from
        :func:`~sea_impedance.impedance_response`.
    band_hz : (float, float) or None
        Band to shade, Hz; default the paper's 0-5 Hz.
    axes : pair of Axes, optional
        (magnitude, phase) to draw into.
    title : str, optional
        Title above the magnitude axes.
    labels : (str, str)
        Legend entries for Z_d and Z_a.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``axes``.

    References
    ----------
    Yu and Zou (2017), eq. (4) and (7), Fig. 7a and Section 4.2.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> response = si.impedance_response(design, frequency_hz=np.logspace(-1, 2, 50))
    >>> fig = plot_impedance(response)
    >>> len(fig.axes)
    2
    """
    fig, ax_mag, ax_ph = bode_axes(axes)
    bode(ax_mag, ax_ph, response.frequency_hz,
          [(labels[0], response.Z_d, {"ls": "--", "lw": 2.0, "color": "tab:blue"}),
           (labels[1], response.Z, {"lw": 1.4, "color": "tab:orange"})], band_hz)
    if title:
        ax_mag.set_title(title)
    return fig


def plot_impedance_envelope(envelope: ImpedanceEnvelopeLike, *,
                            band_hz: tuple[float, float] | None = (0.0,
                                                                   RELAXED_PASSIVITY_BAND_HZ),
                            axes: Sequence[Axes] | None = None,
                            title: str | None = None) -> Figure:
    """Bode plot of the rendered impedance's envelope over the models against Z_d.

    The band between the smallest and largest magnitude (dB re 1 Nm s/rad)
    and phase (degrees, unwrapped over frequency) of the models is shaded,
    the nominal model drawn over it and the desired Z_d dashed; the
    passivity limits +-90 degrees are dotted and ``band_hz`` is shaded.

    Parameters
    ----------
    envelope : ImpedanceEnvelopeLike
        E.g. an :class:`~sea_impedance.analysis.envelope.ImpedanceEnvelope`
        from :func:`~sea_impedance.impedance_envelope`.
    band_hz : (float, float) or None
        Band to shade, Hz; default the paper's 0-5 Hz.
    axes : pair of Axes, optional
        (magnitude, phase) to draw into.
    title : str, optional
        Title above the magnitude axes.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``axes``.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty({"K_s": 0.1}), rate_hz=None)
    >>> env = si.impedance_envelope(design, spec=spec, samples=0,
    ...                             frequency_hz=np.logspace(-1, 2, 50))
    >>> env.models, len(plot_impedance_envelope(env).axes)  # nominal and K_s +-10 %
    (3, 2)
    """
    fig, ax_mag, ax_ph = bode_axes(axes)
    f = envelope.frequency_hz
    ax_mag.fill_between(f, envelope.magnitude_db_min, envelope.magnitude_db_max,
                        color="tab:orange", alpha=0.3, lw=0, label=envelope.label)
    ax_ph.fill_between(f, envelope.phase_deg_min, envelope.phase_deg_max,
                       color="tab:orange", alpha=0.3, lw=0)
    ax_mag.semilogx(f, db(envelope.Z_d), "--", lw=2.0, color="tab:blue", label="desired $Z_d$")
    ax_ph.semilogx(f, phase_deg(envelope.Z_d), "--", lw=2.0, color="tab:blue")
    ax_mag.semilogx(f, db(envelope.Z_nominal), lw=1.4, color="tab:orange",
                    label="nominal $Z_a$")
    ax_ph.semilogx(f, envelope.phase_deg_nominal, lw=1.4, color="tab:orange")
    for y in (90, -90):
        ax_ph.axhline(y, color="tab:red", ls=":", lw=1.0)
    _shade_band((ax_mag, ax_ph), band_hz, f)
    ax_mag.set_ylabel("|Z| (dB re 1 Nm·s/rad)")
    ax_ph.set_ylabel("phase of Z (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    ax_ph.set_yticks([-270, -225, -180, -135, -90, -45, 0, 45, 90])
    lo = float(np.nanmin(envelope.phase_deg_min)) if np.any(np.isfinite(
        envelope.phase_deg_min)) else -180.0
    ax_ph.set_ylim(min(-185.0, lo - 5.0), 100.0)
    for ax in (ax_mag, ax_ph):
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(float(f[0]), float(f[-1]))
    ax_mag.legend(fontsize=8, loc="best")
    if title:
        ax_mag.set_title(title)
    return fig


def plot_sensitivity(response: SensitivityLike, *, gamma_e: float | None = None,
                     ax: Axes | None = None, title: str | None = None) -> Figure:
    """``|S|`` against 1/``|W_e|`` in dB over frequency in Hz (paper Fig. 5).

    Parameters
    ----------
    response : SensitivityLike
        ``frequency_hz`` (Hz), ``S`` and ``W_e`` and ``design_bound``, e.g. a
        :class:`~sea_impedance.analysis.SensitivityResponse` from
        :func:`~sea_impedance.sensitivity_response`.
    gamma_e : float, optional
        Also draw the design bound ``gamma_e / |W_e e_open|`` (valid for
        stiffness targets with W_phi = 1).
    ax : Axes, optional
        Axes to draw into; default a new 7 x 4.2 inch figure.
    title : str, optional
        Title of the axes.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``ax``.

    References
    ----------
    Yu and Zou (2017), eq. (17)-(20) and Fig. 5.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> response = si.sensitivity_response(design, frequency_hz=np.logspace(-1, 2, 50))
    >>> fig = plot_sensitivity(response, gamma_e=0.033)
    >>> len(fig.axes[0].lines)  # 1/|W_e|, |S|, the bound, the 0 dB line
    4
    """
    if ax is None:
        fig, axs = new_axes(1, 1, (7.0, 4.2))
        ax = axs[0, 0]
    else:
        fig = root_figure(ax)
    f = response.frequency_hz
    ax.semilogx(f, db(1.0 / response.W_e), "--", lw=2.0, color="tab:blue",
                label=r"$1/|W_e|$")
    ax.semilogx(f, db(response.S), lw=1.4, color="tab:orange",
                label=r"$|S| = |e/e_{open}|$")
    if gamma_e is not None:
        ax.semilogx(f, db(response.design_bound(gamma_e)), ":", lw=1.4, color="0.3",
                    label=r"bound $\gamma_e/|W_e\,e_{open}|$")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("magnitude (dB)")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_xlim(float(f[0]), float(f[-1]))
    ax.legend(fontsize=8, loc="lower right")
    if title:
        ax.set_title(title)
    return fig


def plot_simulation(result: SimulationLike, *, window_s: tuple[float, float] | None = None,
                    axes: Sequence[Axes] | None = None, title: str | None = None,
                    legend: bool = True) -> Figure:
    """Plot desired vs actual torque (Nm) and the velocities (rad/s) over time (s).

    Parameters
    ----------
    result : SimulationLike
        E.g. a :class:`~sea_impedance.analysis.simulation.SimulationResult`
        from :func:`~sea_impedance.simulate`.
    window_s : (float, float), optional
        Time window to show, s; default the whole run. The transient before
        ``result.settle`` is shaded.
    axes : pair of matplotlib Axes, optional
        Draw into these (torque, velocity) instead of a new figure.
    title : str, optional
        Title above the torque axes.
    legend : bool
        Draw a legend in each axes (headroom is left for it); default True.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``axes``.

    Raises
    ------
    InvalidParameterError
        If ``window_s`` contains no sample of the run.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> sim = si.simulate(design, si.Sinusoid(), duration=2.0)  # 2 rad at 2 Hz
    >>> fig = plot_simulation(sim, window_s=(1.0, 2.0))
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['torque (Nm)', 'velocity (rad/s)']
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 5.5), layout="constrained")
        ax_tau, ax_vel = fig.subplots(2, 1, sharex=True)
    else:
        ax_tau, ax_vel = axes
        fig = root_figure(ax_tau)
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


def _curves(name: str, curves: Sequence[tuple[str, Any]], f: np.ndarray) -> list[tuple[str, Any]]:
    """The (label, response) pairs, each checked to have one value per frequency."""
    out = []
    for item in curves:
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise InvalidParameterError(
                f"{name} takes (label, response) pairs, got {item!r:.80}; e.g. "
                "[('from tau_L', K_tau), ('from e', K_e)].")
        label, values = item
        values = np.asarray(values)
        if values.shape != f.shape:
            raise InvalidParameterError(
                f"{name}: the response {label!r} has shape {values.shape}, the frequency grid "
                f"{f.shape}; give one value per frequency.")
        out.append((label, values))
    if not out:
        raise InvalidParameterError(f"{name} needs at least one (label, response) pair.")
    return out


def _shade_band(axes: Sequence[Axes], band_hz: tuple[float, float] | None, f: np.ndarray) -> None:
    if band_hz is None:
        return
    lo = max(band_hz[0], float(f[0]))
    for k, ax in enumerate(axes):
        ax.axvspan(lo, band_hz[1], color="tab:green", alpha=0.08, zorder=0,
                   label=f"band {band_hz[0]:g}–{band_hz[1]:g} Hz" if k == 0 else None)


def plot_controller(frequency_hz: ArrayLike, curves: Sequence[tuple[str, ArrayLike]], *,
                    band_hz: tuple[float, float] | None = (0.0, RELAXED_PASSIVITY_BAND_HZ),
                    marker_hz: float | None = None, axes: Sequence[Axes] | None = None,
                    title: str | None = None) -> Figure:
    """Bode plot of the controller's own channels, e.g. K from tau_L and from e to omega_d.

    Magnitude in dB re 1 (rad/s)/Nm and unwrapped phase in degrees over
    frequency in Hz. The controller of the paper's Fig. 4 maps the measured
    torque ``tau_L`` and the matching error ``e = tau_d - tau_L`` (both Nm) to
    the velocity command ``omega_d`` (rad/s).

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies, Hz.
    curves : sequence of (str, array_like)
        Legend label and complex response ``K_i(j 2 pi f)``, (rad/s)/Nm, one
        value per frequency.
    band_hz : (float, float) or None
        Band to shade, Hz; default the paper's relaxed-passivity band 0-5 Hz.
    marker_hz : float, optional
        Frequency to mark with a vertical line (the hand motion's, 2 Hz).
    axes : pair of Axes, optional
        (magnitude, phase) to draw into.
    title : str, optional
        Title above the magnitude axes.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``axes``.

    Raises
    ------
    InvalidParameterError
        If ``curves`` is empty, an item is not a ``(label, response)`` pair,
        or a response does not have one value per frequency.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.logspace(-1, 2, 50)
    >>> K_e = 200.0 + 2000.0 / (2j * np.pi * f)  # a PI from e, (rad/s)/Nm
    >>> fig = plot_controller(f, [("from e", K_e)], marker_hz=2.0)
    >>> fig.axes[0].get_ylabel()
    '|K| (dB re 1 (rad/s)/Nm)'
    """
    f = np.asarray(frequency_hz, dtype=float)
    fig, ax_mag, ax_ph = bode_axes(axes)
    styles = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:gray"]
    for k, (label, K) in enumerate(_curves("plot_controller", curves, f)):
        color = styles[k % len(styles)]
        ax_mag.semilogx(f, db(K), color=color, lw=1.4, label=label)
        ax_ph.semilogx(f, np.degrees(np.unwrap(np.angle(K))), color=color, lw=1.4, label=label)
    _shade_band((ax_mag, ax_ph), band_hz, f)
    if marker_hz is not None:
        for k, ax in enumerate((ax_mag, ax_ph)):
            ax.axvline(marker_hz, color="0.3", ls=":", lw=1.0,
                       label=f"hand motion {marker_hz:g} Hz" if k == 0 else None)
    ax_mag.set_ylabel("|K| (dB re 1 (rad/s)/Nm)")
    ax_ph.set_ylabel("phase of K (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    for ax in (ax_mag, ax_ph):
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(float(f[0]), float(f[-1]))
    ax_mag.legend(fontsize=8, loc="best")
    if title:
        ax_mag.set_title(title)
    return fig


def plot_velocity_demand(frequency_hz: ArrayLike, curves: Sequence[tuple[str, ArrayLike]], *,
                         velocity_limit: float, amplitude_rad: float, motion_frequency_hz: float,
                         band_hz: tuple[float, float] | None = (0.0, RELAXED_PASSIVITY_BAND_HZ),
                         ax: Axes | None = None, title: str | None = None) -> Figure:
    """The velocity channel: ``|omega_d / phi_L|`` over frequency against the motor limit.

    Each curve is the steady-state velocity command per rad of hand motion,
    (rad/s)/rad, on logarithmic axes. The motor velocity limit is drawn as
    ``velocity_limit / amplitude_rad``: a curve above that line at a frequency
    means a hand motion of ``amplitude_rad`` there saturates the motor. The
    right axis reads the same curves as peak velocity command (rad/s) for
    that amplitude, and each curve's value at ``motion_frequency_hz`` is
    marked (the paper's 2 rad, 2 Hz motion: its "max control input").

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies, Hz.
    curves : sequence of (str, array_like)
        Legend label and response ``omega_d / phi_L`` (complex or magnitude),
        (rad/s)/rad, one value per frequency.
    velocity_limit : float
        Motor velocity limit, rad/s (``SEAParameters.velocity_limit``).
    amplitude_rad : float
        Hand-motion amplitude, rad (> 0).
    motion_frequency_hz : float
        Hand-motion frequency to mark, Hz, inside the grid.
    band_hz : (float, float) or None
        Band to shade, Hz; default 0-5 Hz.
    ax : Axes, optional
        Axes to draw into; default a new 7.5 x 4.6 inch figure.
    title : str, optional
        Title of the axes.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``ax``.

    Raises
    ------
    InvalidParameterError
        If ``amplitude_rad`` or ``velocity_limit`` is not positive and
        finite, ``motion_frequency_hz`` lies outside the frequency grid, or
        ``curves`` is empty or malformed (see :func:`plot_controller`).

    References
    ----------
    Yu and Zou (2017), Section 4.1 (the max control input of the 2 rad, 2 Hz
    motion against the 44 rad/s motor limit).

    Examples
    --------
    >>> import numpy as np
    >>> f = np.logspace(-1, 2, 50)
    >>> fig = plot_velocity_demand(f, [("pure motion", 2 * np.pi * f)], velocity_limit=44.0,
    ...                            amplitude_rad=2.0, motion_frequency_hz=2.0)
    >>> fig.axes[0].get_legend_handles_labels()[1][1]  # the marked point, rad/s
    '2 rad at 2 Hz: 25.13 rad/s'
    """
    f = np.asarray(frequency_hz, dtype=float)
    if not (np.isfinite(amplitude_rad) and amplitude_rad > 0):
        raise InvalidParameterError(
            f"amplitude_rad (hand-motion amplitude, rad) must be positive, got {amplitude_rad!r}; "
            "e.g. 2 rad as in the paper.")
    if not (np.isfinite(velocity_limit) and velocity_limit > 0):
        raise InvalidParameterError(
            f"velocity_limit (rad/s) must be positive, got {velocity_limit!r}; use "
            "params.velocity_limit (44 rad/s on the paper's platform).")
    if not float(f[0]) <= motion_frequency_hz <= float(f[-1]):
        raise InvalidParameterError(
            f"motion_frequency_hz = {motion_frequency_hz:g} Hz lies outside the frequency grid "
            f"[{f[0]:.3g}, {f[-1]:.3g}] Hz; widen the grid or mark another frequency.")
    if ax is None:
        fig, axs = new_axes(1, 1, (7.5, 4.6))
        ax = axs[0, 0]
    else:
        fig = root_figure(ax)
    styles = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:gray"]
    A = float(amplitude_rad)
    for k, (label, G) in enumerate(_curves("plot_velocity_demand", curves, f)):
        color = styles[k % len(styles)]
        mag = np.abs(G)
        ax.loglog(f, mag, color=color, lw=1.4, label=label)
        at = float(np.exp(np.interp(np.log(motion_frequency_hz), np.log(f), np.log(mag))))
        ax.plot([motion_frequency_hz], [at], "o", color=color, ms=6,
                label=f"{A:g} rad at {motion_frequency_hz:g} Hz: {A * at:.4g} rad/s")
    limit = float(velocity_limit) / A
    ax.axhline(limit, color="tab:red", ls="--", lw=1.2,
               label=f"motor limit {velocity_limit:g} rad/s ÷ {A:g} rad = {limit:.4g} (rad/s)/rad")
    _shade_band((ax,), band_hz, f)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(r"$|\omega_d/\varphi_L|$ ((rad/s)/rad)")
    def to_peak(y: Any) -> Any:
        return np.asarray(y, dtype=float) * A

    def from_peak(y: Any) -> Any:
        return np.asarray(y, dtype=float) / A

    right = ax.secondary_yaxis("right", functions=(to_peak, from_peak))
    right.set_ylabel(f"peak $|\\omega_d|$ for {A:g} rad of hand motion (rad/s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_xlim(float(f[0]), float(f[-1]))
    ax.legend(fontsize=8, loc="lower center")
    if title:
        ax.set_title(title)
    return fig
