"""The paper's Figures 5, 6 and 7, and the design figures a control engineer reads beside them.

Every figure names its case in its titles: the target K_d, B_d, M_d in
Nm/rad, Nm s/rad and kg m^2 (with their fractions of K_s, b_f and J_A) and
the bounds gamma_e, gamma_u asked of the synthesis beside the norms verified
on its closed loop (:func:`case_title`). Time histories show the steady
state only, a few periods of the hand motion (:func:`steady_state_window`).

The frequency responses drawn here are computed from the physical closed
loop (:func:`~sea_impedance.loop.closed_loop_physical`) and the controller's
matrices with :func:`~sea_impedance.analysis.frequency_response`; the
drawing is :mod:`sea_impedance.report.plots`.

References
----------
Yu and Zou (2017): Fig. 4 (the controller K from tau_L and e to omega_d),
Fig. 5 (W_e and the sensitivity S), Fig. 6 (simulated desired and actual
torque and the motor velocity for K_d = 0.3, 0.6 and 0.9 K_s), Fig. 7 (a:
Bode plots of Z_d and Z_a for K_d = 0.9 K_s; b: the influence of W_phi on Z_d
for K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A), eq. (4) (rendered
impedance), eq. (7) (desired impedance), eq. (15)-(16) (the bounds
gamma_e, gamma_u), Section 4.2 (relaxed passivity below 5 Hz).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import control
import numpy as np

from ..analysis.frequency import (
    desired_impedance,
    frequency_grid_hz,
    frequency_response,
    impedance_response,
    sensitivity_response,
)
from ..analysis.simulation import SimulationResult
from ..design.value import ImpedanceDesign
from ..errors import InvalidParameterError
from ..loop import DesignLike, as_controller, closed_loop_physical, resolve_design
from ..model.motion import Sinusoid
from ..model.paper import (
    HAND_MOTION_AMPLITUDE,
    HAND_MOTION_FREQUENCY,
    RELAXED_PASSIVITY_BAND_HZ,
    paper_case,
)
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights
from ..synthesis import SynthesisResult
from .plots import (
    bode,
    bode_axes,
    plot_controller,
    plot_impedance,
    plot_sensitivity,
    plot_simulation,
    plot_velocity_demand,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

__all__ = ["figure5", "figure6", "figure7", "plot_weight_influence", "save_figure",
           "target_text", "bounds_text", "case_title", "steady_state_window",
           "hand_motion_figure", "impedance_figure", "controller_bode_figure",
           "velocity_channel_figure", "STEADY_STATE_PERIODS"]

DPI = 120
STEADY_STATE_PERIODS = 2.5
"""Periods of the hand motion shown by the time-history figures (the last ones of the run)."""

_TITLE_SIZE = 9.5


def save_figure(fig: Figure, path: str | Path, *, dpi: int = DPI) -> Path:
    """Save ``fig`` as an image (format from the suffix, e.g. ``.png``), creating folders.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or pathlib.Path
        The file to write; missing parent folders are created, an existing
        file is replaced.
    dpi : int
        Resolution, dots per inch; default 120.

    Returns
    -------
    pathlib.Path
        The path written.

    Examples
    --------
    >>> import tempfile
    >>> from matplotlib.figure import Figure
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = save_figure(Figure(figsize=(1.0, 1.0)), f"{tmp}/figs/blank.png", dpi=50)
    ...     print(out.parent.name, out.name, out.exists())
    figs blank.png True
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


# --------------------------------------------------------------------------- titles


def target_text(target: ImpedanceTarget, params: SEAParameters, *,
                width: int | None = None) -> str:
    """The target in units and as fractions of the actuator's, e.g. for a title.

    ``"$K_d$ = 0.02904 Nm/rad (0.6 $K_s$), $B_d$ = 0 Nm·s/rad, $M_d$ = 0 kg·m²"``
    (matplotlib mathtext); every term of ``P_d = M_d s^2 + B_d s + K_d`` is
    named, zero or not. With ``width``, the terms are packed into lines of
    about that many characters (never breaking inside a term).

    Parameters
    ----------
    target : ImpedanceTarget
        K_d (Nm/rad), B_d (Nm s/rad), M_d (kg m^2).
    params : SEAParameters
        The actuator whose K_s, b_f and J_A the fractions refer to.
    width : int, optional
        Line length, characters; default None: one line.

    Returns
    -------
    str
        The text, lines separated by ``"\\n"``.

    References
    ----------
    Yu and Zou (2017), eq. (6) (``P_d``).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> print(target_text(si.ImpedanceTarget.stiffness(0.6, p), p, width=40))
    $K_d$ = 0.02904 Nm/rad (0.6 $K_s$),
    $B_d$ = 0 Nm·s/rad, $M_d$ = 0 kg·m²
    """
    def term(symbol: str, value: float, unit: str, ref: float, ref_symbol: str) -> str:
        if value == 0.0:
            return f"${symbol}$ = 0 {unit}"
        return f"${symbol}$ = {value:.4g} {unit} ({value / ref:.3g} ${ref_symbol}$)"

    terms = [term("K_d", target.K_d, "Nm/rad", params.K_s, "K_s"),
             term("B_d", target.B_d, "Nm·s/rad", params.b_f, "b_f"),
             term("M_d", target.M_d, "kg·m²", params.J_A, "J_A")]
    if width is None:
        return ", ".join(terms)
    lines = [terms[0]]
    for t in terms[1:]:
        if len(lines[-1]) + 2 + len(t) > width:
            lines[-1] += ","
            lines.append(t)
        else:
            lines[-1] += ", " + t
    return "\n".join(lines)


def bounds_text(result: SynthesisResult | ImpedanceDesign) -> str:
    """The bounds asked of the synthesis beside the norms verified on its closed loop.

    ``"$\\gamma_e$ asked 0.033, verified 0.03211; $\\gamma_u$ asked 29.9,
    verified 9.986"``; a bound not asked (e.g. the norm was minimized, or the
    controller was given) reads ``"not asked, verified ..."``. gamma_e bounds
    the H-infinity norm of the weighted error channel (paper eq. 15), gamma_u
    the H2 norm of the weighted motor-effort channel (eq. 16).

    Parameters
    ----------
    result : SynthesisResult or ImpedanceDesign
        Its ``gamma_inf``, ``gamma_2`` (asked) and ``hinf_norm``, ``h2_norm``
        (verified) are shown.

    Returns
    -------
    str
        One line of matplotlib mathtext.

    References
    ----------
    Yu and Zou (2017), eq. (15)-(16).

    Examples
    --------
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> design = si.design_impedance_controller(p, si.ImpedanceTarget.stiffness(0.6, p))
    >>> print(bounds_text(design))
    $\\gamma_e$ asked 0.033, verified 0.03...; $\\gamma_u$ asked 29.9, verified ...
    """
    def one(symbol: str, asked: float | None, verified: float) -> str:
        head = f"${symbol}$ asked {asked:.4g}" if asked is not None else f"${symbol}$ not asked"
        return f"{head}, verified {verified:.4g}"

    return "; ".join([one(r"\gamma_e", result.gamma_inf, result.hinf_norm),
                      one(r"\gamma_u", result.gamma_2, result.h2_norm)])


def case_title(result: SynthesisResult | ImpedanceDesign, params: SEAParameters, target: ImpedanceTarget, *,
               name: str = "", width: int | None = None) -> str:
    """Title lines naming a case: ``name`` and the target, then the bounds.

    See :func:`target_text` (``width`` wraps the target's terms) and
    :func:`bounds_text`.

    Parameters
    ----------
    result : SynthesisResult or ImpedanceDesign
        The design whose bounds and verified norms are shown.
    params : SEAParameters
        The actuator (for the target's fractions of K_s, b_f, J_A).
    target : ImpedanceTarget
        The desired impedance.
    name : str
        Case name put before the target; default none.
    width : int, optional
        Line length of the target's terms, characters; default one line.

    Returns
    -------
    str
        ``"<name>: <target>\\n<bounds>"`` (matplotlib mathtext).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> print(case_title(design, p, target, name="stiffness-0.6"))
    stiffness-0.6: $K_d$ = 0.02904 Nm/rad (0.6 $K_s$), $B_d$ = 0 Nm·s/rad, $M_d$ = 0 kg·m²
    $\\gamma_e$ not asked, verified 0.03839; $\\gamma_u$ not asked, verified inf
    """
    head = f"{name}: " if name else ""
    return f"{head}{target_text(target, params, width=width)}\n{bounds_text(result)}"


def _design_title(design: DesignLike, name: str = "") -> str:
    if not isinstance(design, SynthesisResult | ImpedanceDesign):
        raise InvalidParameterError(
            f"a case title needs the design's bounds and verified norms: pass the ImpedanceDesign "
            f"(from design_impedance_controller or load_design), got {type(design).__name__}.")
    parts = resolve_design(design)
    return case_title(design, parts.params, parts.target, name=name, width=90)


def _new_figure(size: tuple[float, float]) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def _motion(runs: Sequence[tuple[str, SimulationResult]]) -> str:
    scenarios = {repr(res.scenario) for _, res in runs}
    sc = runs[0][1].scenario
    if len(scenarios) == 1 and isinstance(sc, Sinusoid):
        return (rf"$\varphi_L$ = {sc.amplitude_rad:g} sin(2$\pi$·{sc.frequency_hz:g} t) rad")
    if len(scenarios) == 1:
        return type(sc).__name__
    return "per case"


def steady_state_window(result: SimulationResult, *,
                        periods: float = STEADY_STATE_PERIODS) -> tuple[float, float]:
    """The last ``periods`` periods of a sinusoidal run, s: ``(t_end - periods / f, t_end)``.

    The window starts no earlier than the run's ``settle`` time, so it shows
    the steady state only (the paper's Fig. 6 shows a few periods of the
    2 Hz motion, not the whole run).

    Parameters
    ----------
    result : SimulationResult
        A run of a periodic hand motion with one ``frequency_hz`` (e.g.
        :class:`~sea_impedance.Sinusoid`).
    periods : float
        Periods of the hand motion to show, > 0; default
        :data:`STEADY_STATE_PERIODS` (2.5).

    Returns
    -------
    (float, float)
        The window ``(t0, t1)``, s.

    Raises
    ------
    InvalidParameterError
        For a scenario without a single frequency (pass ``window_s`` to the
        plot instead) or ``periods`` that is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> sim = si.simulate(design, si.Sinusoid(), duration=3.0)  # 2 rad at 2 Hz
    >>> steady_state_window(sim)  # 2.5 periods of 0.5 s before t = 3 s
    (1.75, 3.0)
    """
    if not (isinstance(periods, int | float) and math.isfinite(periods) and periods > 0):
        raise InvalidParameterError(
            f"periods must be a positive number of hand-motion periods, got {periods!r}; e.g. 2.5.")
    frequency = getattr(result.scenario, "frequency_hz", None)
    if not isinstance(frequency, int | float) or not frequency > 0:
        raise InvalidParameterError(
            f"the steady-state window needs a periodic hand motion with one frequency_hz; the "
            f"scenario is {type(result.scenario).__name__}. Pass window_s=(t0, t1) in s instead.")
    end = float(result.t[-1])
    return max(end - periods / float(frequency), float(result.settle), float(result.t[0])), end


# --------------------------------------------------------------------------- paper figures


def figure5(result: SynthesisResult | ImpedanceDesign, params: SEAParameters, target: ImpedanceTarget,
            weights: Weights | None = None, *, frequency_hz: ArrayLike | None = None,
            path: str | Path | None = None) -> Figure:
    """Paper Fig. 5: the performance weight 1/``|W_e|`` and the sensitivity ``|S|``.

    ``S = e / e_open`` on the hand-motion channel (see
    :class:`~sea_impedance.analysis.SensitivityResponse`). For a stiffness
    target the bound ``gamma_e / |W_e e_open|`` that the H-infinity
    constraint implies is drawn as well.

    Parameters
    ----------
    result : SynthesisResult or ImpedanceDesign
        The designed controller (its ``gamma_inf`` is the paper's gamma_e).
    params, target : SEAParameters, ImpedanceTarget
        The actuator and the desired impedance the sensitivity is computed for.
    weights : Weights, optional
        ``W_e`` and ``W_phi``; default the design's (required with a
        ``SynthesisResult``, which carries none).
    frequency_hz : array_like, optional
        Frequencies, Hz, > 0; default 1000 points from 0.01 Hz to 1 kHz.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        One axes: ``1/|W_e|``, ``|S|`` and, for a stiffness target with a
        ``gamma_inf``, the bound, in dB.

    Raises
    ------
    InvalidParameterError
        If no weights are given or carried by the design, or the frequencies
        are not positive (:func:`~sea_impedance.sensitivity_response`).

    References
    ----------
    Yu and Zou (2017), Fig. 5 and eq. (17)-(20).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> f = np.logspace(-1, 2, 50)  # Hz; the default grid has 1000 points
    >>> fig = figure5(design, p, target, frequency_hz=f)
    >>> len(fig.axes)
    1
    """
    response = sensitivity_response(result, params=params, target=target, weights=weights,
                                    frequency_hz=frequency_hz)
    gamma = result.gamma_inf if (target.is_stiffness and result.gamma_inf) else None
    fig = _new_figure((7.5, 4.8))
    ax = fig.add_subplot(1, 1, 1)
    plot_sensitivity(response, gamma_e=gamma, ax=ax,
                     title="Fig. 5: weight $W_e$ and sensitivity $S$\n"
                           + case_title(result, params, target))
    ax.title.set_fontsize(_TITLE_SIZE)
    if path is not None:
        save_figure(fig, path)
    return fig


def figure6(runs: Sequence[tuple[str, SimulationResult]], *,
            window_s: tuple[float, float] | None = None,
            path: str | Path | None = None) -> Figure:
    """Paper Fig. 6: desired vs actual torque and motor velocity, one row per case.

    Each row is a sub-figure titled by its case name (pass :func:`case_title`
    text to name K_d, B_d, M_d and the bounds); its axes' titles give the
    steady-state worst tracking error and peak velocity command.

    Parameters
    ----------
    runs : sequence of (str, SimulationResult)
        Case name (e.g. :func:`case_title` of its design) and its simulation.
    window_s : (float, float), optional
        Time window, s; default the last :data:`STEADY_STATE_PERIODS` periods
        of each run's hand motion (:func:`steady_state_window`), or its last
        2 s when the motion has no single frequency.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        One sub-figure per run, each with torque and velocity axes.

    Raises
    ------
    InvalidParameterError
        If ``runs`` is empty or an item is not a ``(str, SimulationResult)``
        pair, or if a window holds no sample of its run.

    References
    ----------
    Yu and Zou (2017), Fig. 6 and Section 4.1.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> sim = si.simulate(design, si.Sinusoid(), duration=3.0)  # 2 rad at 2 Hz
    >>> fig = figure6([("0.6 K_s", sim)])
    >>> len(fig.axes)
    2
    """
    runs = list(runs)
    if not runs:
        raise InvalidParameterError("figure6 needs at least one (name, SimulationResult) pair.")
    for item in runs:
        if not (isinstance(item, tuple) and len(item) == 2
                and isinstance(item[1], SimulationResult)):
            raise InvalidParameterError(
                f"figure6 takes (case name, SimulationResult) pairs, got {item!r:.80}."
            )
    fig = _new_figure((11.0, 3.3 * len(runs) + 0.9))
    rows = fig.subfigures(len(runs), 1, squeeze=False)[:, 0]
    axes = []
    for sub, (name, res) in zip(rows, runs, strict=True):
        ax = sub.subplots(1, 2)
        axes.append(ax)
        if window_s is not None:
            window = window_s
        elif isinstance(getattr(res.scenario, "frequency_hz", None), int | float):
            window = steady_state_window(res)
        else:
            window = (max(0.0, res.t[-1] - 2.0), res.t[-1])
        plot_simulation(res, window_s=window, axes=(ax[0], ax[1]), legend=False)
        m = res.metrics()
        ax[0].set_title(f"max $|\\tau_d-\\tau_L|$ = {m.max_tracking_error:.4f} Nm "
                        "(steady state)", fontsize=9)
        ax[1].set_title(f"max $|\\omega_d|$ = {m.max_velocity_command:.3f} rad/s (limit "
                        f"{res.velocity_limit:g} rad/s)", fontsize=9)
        ax[0].set_xlabel("time (s)")
        sub.suptitle(name, fontsize=_TITLE_SIZE)
    handles, labels = [], []
    for a in axes[0]:
        h, lab = a.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=9)
    fig.suptitle(f"Fig. 6: simulated impedance rendering, hand motion {_motion(runs)}, "
                 "steady state")
    if path is not None:
        save_figure(fig, path)
    return fig


def figure7(result: SynthesisResult | ImpedanceDesign, params: SEAParameters, target: ImpedanceTarget,
            weights: Weights | None = None, *, general_target: ImpedanceTarget | None = None,
            W_phi: float | control.TransferFunction | control.StateSpace | None = None,
            frequency_hz: ArrayLike | None = None, path: str | Path | None = None) -> Figure:
    """Paper Fig. 7: (a) Bode plots of Z_d and Z_a; (b) the influence of W_phi on Z_d.

    Parameters
    ----------
    result : SynthesisResult or ImpedanceDesign
        Controller for ``target`` (the paper: K_d = 0.9 K_s).
    params, target : SEAParameters, ImpedanceTarget
        The actuator and the desired impedance of panel (a).
    weights : Weights, optional
        Only ``W_phi`` is used (panel (a)'s desired torque); default the
        design's, or ``W_phi = 1`` for a stiffness target without weights.
    general_target : ImpedanceTarget, optional
        Target of panel (b); default the paper's K_d = 0.9 K_s, B_d = 0.5 b_f,
        M_d = 0.1 J_A.
    W_phi : number, TransferFunction or StateSpace, optional
        Filter of panel (b); default the paper's (500/(s+500))^2.
    frequency_hz : array_like, optional
        Frequencies, Hz, > 0; default 1000 points from 0.01 Hz to 1 kHz.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: magnitude and phase of panels (a) and (b).

    Raises
    ------
    InvalidParameterError
        As :func:`~sea_impedance.impedance_response` (frequencies not
        positive, a damping or inertia target without weights).

    References
    ----------
    Yu and Zou (2017), Fig. 7, eq. (4), (7) and Section 4.2.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> f = np.logspace(-1, 2, 50)  # Hz; the default grid has 1000 points
    >>> fig = figure7(design, p, target, frequency_hz=f)
    >>> len(fig.axes)
    4
    """
    if general_target is None:
        general_target = paper_case("general").target(params)
    if W_phi is None:
        W_phi = Weights.paper(params, general_target).W_phi
    response = impedance_response(result, target, params=params, weights=weights,
                                  frequency_hz=frequency_hz)
    fig = _new_figure((13.0, 7.0))
    ax = fig.subplots(2, 2, sharex="col")
    band = (0.0, RELAXED_PASSIVITY_BAND_HZ)
    plot_impedance(response, band_hz=band, axes=(ax[0, 0], ax[1, 0]),
                   title="(a) desired $Z_d$ and actual $Z_a$\n"
                         + case_title(result, params, target, width=90))
    plot_weight_influence(general_target, W_phi, frequency_hz=frequency_hz, band_hz=band,
                          axes=(ax[0, 1], ax[1, 1]),
                          title="(b) influence of $W_\\varphi$ on $Z_d$ (no controller)\n"
                                f"{target_text(general_target, params, width=90)}")
    for a in ax[0]:
        a.title.set_fontsize(_TITLE_SIZE)
    fig.suptitle("Fig. 7: rendered impedance and passivity "
                 f"(phase within ±90° required below $f_{{max}}$ = {RELAXED_PASSIVITY_BAND_HZ:g} Hz)")
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_weight_influence(target: ImpedanceTarget,
                          W_phi: float | control.TransferFunction | control.StateSpace, *,
                          frequency_hz: ArrayLike | None = None,
                          band_hz: tuple[float, float] | None = (0.0, RELAXED_PASSIVITY_BAND_HZ),
                          axes: Sequence[Axes] | None = None, title: str | None = None) -> Figure:
    """Bode plot of ``Z_1 = Z_d`` and ``Z_2 = W_phi Z_d`` (paper Fig. 7b).

    Parameters
    ----------
    target : ImpedanceTarget
        The paper uses K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A.
    W_phi : number, TransferFunction or StateSpace
        The paper's low-pass (500/(s+500))^2.
    frequency_hz : array_like, optional
        Frequencies, Hz, > 0; default 1000 points from 0.01 Hz to 1 kHz.
    band_hz : (float, float) or None
        Band to shade, Hz; default the paper's 0-5 Hz.
    axes : pair of Axes, optional
        (magnitude, phase) to draw into; default a new figure.
    title : str, optional
        Title above the magnitude axes.

    Returns
    -------
    matplotlib.figure.Figure
        The new figure, or the root figure of ``axes``.

    Raises
    ------
    InvalidParameterError
        If the frequencies are not positive.
    WeightError
        If ``W_phi`` is not a usable weight (proper, stable, SISO).

    References
    ----------
    Yu and Zou (2017), Fig. 7b and eq. (7).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> p = si.PAPER_PLATFORM
    >>> general = si.paper_case("general").target(p)
    >>> fig = plot_weight_influence(general, si.lowpass(500.0), frequency_hz=np.logspace(-1, 2, 50))
    >>> print(fig.axes[0].get_legend_handles_labels()[1][1])
    $Z_2 = W_\\varphi Z_d$
    """
    f = frequency_grid_hz(frequency_hz)
    w = 2 * np.pi * f
    fig, ax_mag, ax_ph = bode_axes(axes)
    bode(ax_mag, ax_ph, f,
          [(r"$Z_1 = Z_d$", desired_impedance(target, w),
            {"ls": "--", "lw": 2.0, "color": "tab:blue"}),
           (r"$Z_2 = W_\varphi Z_d$", desired_impedance(target, w, W_phi=W_phi),
            {"lw": 1.4, "color": "tab:orange"})], band_hz)
    if title:
        ax_mag.set_title(title)
    return fig


# --------------------------------------------------------------------------- design figures


def hand_motion_figure(result: SimulationResult, design: DesignLike, *, name: str = "",
                       periods: float = STEADY_STATE_PERIODS,
                       path: str | Path | None = None) -> Figure:
    """Torque tracking and velocities of a design over the last ``periods`` periods of a run.

    The title names the motion, the window and the case (:func:`case_title`).

    Parameters
    ----------
    result : SimulationResult
        A run of a sinusoidal hand motion (e.g. the paper's 2 rad at 2 Hz).
    design : ImpedanceDesign
        The design simulated (for the title).
    name : str
        Case name put before the target in the title.
    periods : float
        Periods shown, the last ones of the run (see :func:`steady_state_window`);
        default :data:`STEADY_STATE_PERIODS`.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        Torque (Nm) and velocity (rad/s) axes over time (s).

    Raises
    ------
    InvalidParameterError
        If the run's hand motion has no single frequency, ``periods`` is not
        positive, or ``design`` is not an ``ImpedanceDesign``.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> sim = si.simulate(design, si.Sinusoid(), duration=3.0)  # 2 rad at 2 Hz
    >>> fig = hand_motion_figure(sim, design, name="0.6 K_s")
    >>> print(fig.axes[0].get_title().splitlines()[0])
    hand motion $\\varphi_L$ = 2 sin(2$\\pi$·2 t) rad: last 2.5 periods of a 3 s run (steady state)
    """
    window = steady_state_window(result, periods=periods)
    sc: Any = result.scenario  # a Scenario with a frequency_hz: steady_state_window checked it
    shown = (window[1] - window[0]) * float(sc.frequency_hz)
    motion = (rf"$\varphi_L$ = {sc.amplitude_rad:g} sin(2$\pi$·{sc.frequency_hz:g} t) rad"
              if isinstance(sc, Sinusoid) else type(sc).__name__)
    fig = plot_simulation(
        result, window_s=window,
        title=f"hand motion {motion}: last {shown:.3g} periods of a {result.t[-1]:g} s run "
              f"(steady state)\n{_design_title(design, name)}")
    fig.get_axes()[0].title.set_fontsize(_TITLE_SIZE)
    if path is not None:
        save_figure(fig, path)
    return fig


def impedance_figure(design: DesignLike, *, name: str = "", frequency_hz: ArrayLike | None = None,
                     band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                     path: str | Path | None = None) -> Figure:
    """The rendered impedance Z_a of a design beside its desired Z_d (as paper Fig. 7a).

    Z_a = tau_L / (-s phi_L) of the physical closed loop (paper eq. 4),
    Z_d = M_d s + B_d + K_d / s (eq. 7); the relaxed-passivity band
    0-``band_hz`` is shaded. For the general case this is the figure the
    paper does not draw: the impedance rendered with damping and inertia.

    Parameters
    ----------
    design : ImpedanceDesign
        The design (its actuator, target and weights close the loop).
    name : str
        Case name put before the target in the title.
    frequency_hz : array_like, optional
        Frequencies, Hz, > 0; default 1000 points from 0.01 Hz to 1 kHz.
    band_hz : float
        f_max of the shaded band, Hz; default 5 Hz.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        Magnitude (dB re 1 Nm s/rad) and phase (degrees) axes.

    Raises
    ------
    InvalidParameterError
        If ``design`` is not an ``ImpedanceDesign`` (the title needs its
        bounds and verified norms) or the frequencies are not positive.

    References
    ----------
    Yu and Zou (2017), eq. (4), (7), Fig. 7a and Section 4.2.

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> f = np.logspace(-1, 2, 50)  # Hz; the default grid has 1000 points
    >>> fig = impedance_figure(design, frequency_hz=f)
    >>> len(fig.axes)
    2
    """
    fig = plot_impedance(impedance_response(design, frequency_hz=frequency_hz),
                         band_hz=(0.0, band_hz),
                         title="rendered $Z_a$ and desired $Z_d$ impedance\n"
                               + _design_title(design, name))
    fig.get_axes()[0].title.set_fontsize(_TITLE_SIZE)
    if path is not None:
        save_figure(fig, path)
    return fig


def _cases(kind: str, cases: Any) -> list[tuple[str, Any]]:
    out = list(cases)
    if not out or not all(isinstance(c, tuple) and len(c) == 2 and isinstance(c[0], str)
                          and isinstance(c[1], SynthesisResult | ImpedanceDesign) for c in out):
        raise InvalidParameterError(
            f"{kind} takes a non-empty list of (case name, ImpedanceDesign) pairs, got "
            f"{out!r:.80}; e.g. [('stiffness-0.6', design)].")
    return out


def _grid_hz(frequency_hz: Any, marker_hz: float) -> np.ndarray:
    """The frequency grid (Hz) with ``marker_hz`` on it, so its values are exact there."""
    return np.union1d(frequency_grid_hz(frequency_hz), [marker_hz])


def controller_response(design: DesignLike, frequency_hz: Any) -> dict[str, np.ndarray]:
    """K(j 2 pi f) of a design from each input, ``{"tau_L": ..., "e": ...}``, (rad/s)/Nm."""
    K = as_controller(design)
    K = control.ss(K.A, K.B, K.C, K.D, inputs=["tau_L", "e"], outputs=["omega_d"])
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    return {name: frequency_response(K, w, output="omega_d", input=name)
            for name in ("tau_L", "e")}


def velocity_response(design: DesignLike, frequency_hz: Any) -> np.ndarray:
    """``omega_d / phi_L`` of a design's physical closed loop at ``frequency_hz``, (rad/s)/rad."""
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    return frequency_response(closed_loop_physical(design), w, output="omega_d", input="phi_L")


def _panels(n: int, height: float) -> tuple[Figure, int, int]:
    """A figure for ``n`` panels, two per row, each 7.5 in wide and ``height`` in tall."""
    cols = min(2, n)
    rows = math.ceil(n / cols)
    return _new_figure((7.5 * cols, height * rows)), rows, cols


def controller_bode_figure(cases: Sequence[tuple[str, ImpedanceDesign]], *,
                           frequency_hz: ArrayLike | None = None,
                           band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                           marker_hz: float = HAND_MOTION_FREQUENCY,
                           path: str | Path | None = None) -> Figure:
    """The controller's own Bode plot, K from tau_L and from e to omega_d, one panel per case.

    The controller of the paper's Fig. 4 is a two-input filter: the measured
    torque ``tau_L`` and the matching error ``e = tau_d - tau_L`` (Nm) to
    the velocity command ``omega_d`` (rad/s). Magnitude in dB re 1
    (rad/s)/Nm, unwrapped phase in degrees, over frequency in Hz; the
    relaxed-passivity band is shaded and the hand-motion frequency marked.

    Parameters
    ----------
    cases : sequence of (str, ImpedanceDesign)
        Case name (may be empty) and design; each panel is titled with
        :func:`case_title`.
    frequency_hz : array_like, optional
        Default 1000 points from 0.01 Hz to 1 kHz.
    band_hz : float
        f_max of the shaded band, Hz.
    marker_hz : float
        Frequency marked, Hz (the hand motion's, 2 Hz); it is added to the grid.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        One sub-figure per case, two per row, each with magnitude and phase axes.

    Raises
    ------
    InvalidParameterError
        If ``cases`` is empty or not ``(str, ImpedanceDesign)`` pairs, or the
        frequencies are not positive.

    References
    ----------
    Yu and Zou (2017), Fig. 4 (the controller K).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> f = np.logspace(-1, 2, 50)  # Hz; the default grid has 1000 points
    >>> fig = controller_bode_figure([("PI cascade", design)], frequency_hz=f)
    >>> len(fig.axes)
    2
    """
    cases = _cases("controller_bode_figure", cases)
    f = _grid_hz(frequency_hz, marker_hz)
    fig, rows, cols = _panels(len(cases), 6.0)
    subs = fig.subfigures(rows, cols, squeeze=False).ravel()
    for sub, (name, design) in zip(subs, cases, strict=False):
        K = controller_response(design, f)
        ax = sub.subplots(2, 1, sharex=True)
        plot_controller(f, [(r"from $\tau_L$ (measured torque)", K["tau_L"]),
                            (r"from $e = \tau_d-\tau_L$ (matching error)", K["e"])],
                        band_hz=(0.0, band_hz), marker_hz=marker_hz, axes=(ax[0], ax[1]))
        sub.suptitle(f"controller K to $\\omega_d$, order {as_controller(design).nstates}\n"
                     + _design_title(design, name), fontsize=_TITLE_SIZE)
    for sub in subs[len(cases):]:
        sub.set_visible(False)
    if path is not None:
        save_figure(fig, path)
    return fig


def velocity_channel_figure(cases: Sequence[tuple[str, ImpedanceDesign]], *,
                            frequency_hz: ArrayLike | None = None,
                            amplitude_rad: float = HAND_MOTION_AMPLITUDE,
                            motion_frequency_hz: float = HAND_MOTION_FREQUENCY,
                            band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                            path: str | Path | None = None) -> Figure:
    """The velocity channel ``|omega_d / phi_L|`` against the motor velocity limit, one panel per case.

    The steady-state velocity command per rad of hand motion, (rad/s)/rad,
    from the physical closed loop; the motor limit ``params.velocity_limit``
    is drawn per ``amplitude_rad`` of motion, and the paper's motion (2 rad
    at 2 Hz) is marked: its height times 2 rad is the "max control input" of
    the paper's Section 4.1 (``DesignMetrics.peak_velocity_rad_s``).

    Parameters
    ----------
    cases : sequence of (str, ImpedanceDesign)
        Case name (may be empty) and design; each panel is titled with
        :func:`case_title`.
    frequency_hz : array_like, optional
        Default 1000 points from 0.01 Hz to 1 kHz.
    amplitude_rad, motion_frequency_hz : float
        The hand motion marked, rad and Hz; default the paper's 2 rad at 2 Hz
        (the frequency is added to the grid).
    band_hz : float
        f_max of the shaded band, Hz.
    path : str or Path, optional
        Save the figure there at 120 dpi.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per case, two per row, sharing y.

    Raises
    ------
    InvalidParameterError
        If ``cases`` is empty or not ``(str, ImpedanceDesign)`` pairs, the
        frequencies are not positive, or ``amplitude_rad`` is not positive.

    References
    ----------
    Yu and Zou (2017), Section 4.1 (the max control input).

    Examples
    --------
    >>> import numpy as np
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> f = np.logspace(-1, 2, 50)  # Hz; the default grid has 1000 points
    >>> fig = velocity_channel_figure([("PI cascade", design)], frequency_hz=f)
    >>> len(fig.axes)
    1
    """
    cases = _cases("velocity_channel_figure", cases)
    f = _grid_hz(frequency_hz, motion_frequency_hz)
    fig, rows, cols = _panels(len(cases), 4.9)
    axes = fig.subplots(rows, cols, squeeze=False, sharey=True).ravel()
    for ax, (name, design) in zip(axes, cases, strict=False):
        limit = resolve_design(design).params.velocity_limit
        plot_velocity_demand(f, [(r"$|\omega_d/\varphi_L|$", velocity_response(design, f))],
                             velocity_limit=limit, amplitude_rad=amplitude_rad,
                             motion_frequency_hz=motion_frequency_hz, band_hz=(0.0, band_hz),
                             ax=ax, title="velocity demand per rad of hand motion\n"
                                          + _design_title(design, name))
        ax.title.set_fontsize(_TITLE_SIZE)
    for ax in axes[len(cases):]:
        ax.set_visible(False)
    if path is not None:
        save_figure(fig, path)
    return fig


def _png_variance(path: str | Path) -> float:
    """Pixel variance of a saved PNG (a blank image has 0); used by the tests."""
    import matplotlib.image as mpimg

    return float(np.var(mpimg.imread(str(path))))
