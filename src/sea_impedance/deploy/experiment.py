"""The paper's experiments, rerun on the hardware stand-in.

For each case a controller is designed with
:func:`~sea_impedance.design_impedance_controller` at the paper's bounds,
discretized at the loop rate, wrapped in the runtime controller (saturation,
anti-windup) and run against the nonlinear SEA stand-in
(:func:`~sea_impedance.deploy.hardware.simulate_hardware`) while a
"human hand" moves the handle. The paper's hand was a person sliding the
handle along its guide; here it is a band-limited random multisine
(0.2-5 Hz, the paper's relaxed-passivity band, amplitudes falling as 1/f,
peak 2 rad like the paper's simulated 2 sin(2 pi 2 t)). The figures reported
are those of the paper's Section 4.3: maximal interaction torque, maximal
velocity (command) and worst tracking error.

The paper's hand moved further than 2 rad: its maximal torques divided by
K_d imply a hand excursion of about 3.1-3.9 rad, so expect the stand-in's
torques to be proportionally lower with the default ``hand_peak``.

References
----------
Yu and Zou (2017), Section 4.3 and Fig. 8 (experiment figures), Section 4.2
(5 Hz band).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import finite_float
from ..design.value import ImpedanceDesign
from ..errors import InvalidParameterError
from ..lti.discretize import discretize
from ..model.motion import Multisine, Scenario
from ..model.motion_lines import describe_motion
from ..model.paper import PAPER_CASES, PaperCase, paper_case
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights
from .hardware import HardwareConfig, HardwareRun, simulate_hardware
from .runtime import DEFAULT_ANTIWINDUP_BANDWIDTH, DiscreteImpedanceController

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["ExperimentRun", "ExperimentReport", "run_experiments", "plot_experiments",
           "STIFFNESS_CASES"]

STIFFNESS_CASES = ("stiffness-0.3", "stiffness-0.6", "stiffness-0.9")


@dataclass(frozen=True, eq=False)
class ExperimentRun:
    """One case on the stand-in, with the paper's figures beside it.

    Attributes
    ----------
    name : str
        The case name, e.g. ``"stiffness-0.6"``.
    target : ImpedanceTarget
        The desired impedance (K_d in Nm/rad, B_d in Nm s/rad, M_d in kg m^2).
    result : ImpedanceDesign
        The continuous design.
    run : HardwareRun
        The signals.
    paper : PaperCase or None
        The paper's case of the same name (None for a case the paper does not have).
    velocity_limit : float
        The runtime controller's output limit, rad/s.

    Examples
    --------
    >>> report = run_experiments(cases=("stiffness-0.6",), duration=0.2)  # one synthesis, 0.2 s run
    >>> run = report.runs[0]
    >>> run.name, run.velocity_limit, run.paper.exp_max_torque  # the paper's figure, Nm
    ('stiffness-0.6', 44.0, 0.0915)
    >>> round(run.metrics()["max_interaction_torque"], 3)  # the stand-in's, Nm
    0.065
    """

    name: str
    target: ImpedanceTarget
    result: ImpedanceDesign = field(repr=False)
    run: HardwareRun = field(repr=False)
    paper: PaperCase | None
    velocity_limit: float

    def metrics(self) -> dict[str, float]:
        """Maximal interaction torque (Nm), velocity command (rad/s), tracking error (Nm).

        Returns
        -------
        dict of str to float
            ``"max_interaction_torque"`` (measured, Nm), ``"max_velocity"``
            (command, rad/s), ``"max_tracking_error"`` (measured, Nm),
            ``"max_motor_velocity"`` (rad/s) and ``"max_tracking_error_true"``
            (from the true signals, Nm), each the maximum of the absolute
            value over the run.
        """
        return {"max_interaction_torque": self.run.max_interaction_torque,
                "max_velocity": self.run.max_velocity_command,
                "max_tracking_error": self.run.max_tracking_error,
                "max_motor_velocity": self.run.max_motor_velocity,
                "max_tracking_error_true": float(np.max(np.abs(self.run.error_true)))}

    def paper_metrics(self) -> dict[str, float] | None:
        """The paper's experiment figures for this case (Nm, rad/s, Nm), if it has them.

        Returns
        -------
        dict of str to float or None
            ``"max_interaction_torque"`` (Nm), ``"max_velocity"`` (rad/s) and
            ``"max_tracking_error"`` (Nm) of the paper's Section 4.3, keyed as
            :meth:`metrics`; None for a case the paper does not have.

        References
        ----------
        Yu and Zou (2017), Section 4.3 and Fig. 8.
        """
        if self.paper is None:
            return None
        return {"max_interaction_torque": self.paper.exp_max_torque,
                "max_velocity": self.paper.exp_max_velocity,
                "max_tracking_error": self.paper.exp_max_error}


@dataclass(frozen=True, eq=False)
class ExperimentReport:
    """All runs of :func:`run_experiments` and the settings they used.

    Attributes
    ----------
    runs : tuple of ExperimentRun
        One per case, the paper's cases first, then the extra ones.
    params : SEAParameters
        The actuator.
    rate_hz : float
        Loop rate, Hz.
    duration : float
        Length of each run, s.
    seed : int
        Seed of the hand motion (noise seeds derive from it).
    hand_motion : Scenario
        The hand motion every run used (``phi_L(t)``, rad).
    config : HardwareConfig
        The stand-in's non-idealities.
    method : str
        Discretization method, ``"tustin"`` or ``"zoh"``.

    Examples
    --------
    >>> report = run_experiments(cases=("stiffness-0.6",), duration=0.2)  # one synthesis, 0.2 s run
    >>> print(report.table().splitlines()[0])
    case                    max |tau_L| Nm     max |omega_d| rad/s            max |e| Nm
    >>> report.rate_hz, report.duration, report.method
    (1000.0, 0.2, 'tustin')
    """

    runs: tuple[ExperimentRun, ...]
    params: SEAParameters
    rate_hz: float
    duration: float
    seed: int
    hand_motion: Scenario
    config: HardwareConfig
    method: str

    def table(self) -> str:
        """Fixed-width table: stand-in figures beside the paper's experiment figures.

        Returns
        -------
        str
            One row per run (max ``|tau_L|`` in Nm, max ``|omega_d|`` in
            rad/s, max ``|e|`` in Nm, each as ``stand-in / paper``, ``-``
            where the paper has no figure) and a line with the settings.
        """
        head = (f"{'case':<16}{'max |tau_L| Nm':>22}{'max |omega_d| rad/s':>24}"
                f"{'max |e| Nm':>22}")
        sub = f"{'':<16}{'stand-in / paper':>22}{'stand-in / paper':>24}{'stand-in / paper':>22}"
        lines = [head, sub, "-" * len(head)]
        for r in self.runs:
            m = r.metrics()
            p = r.paper_metrics()

            def pair(key: str, fmt: str, m: dict[str, float] = m,
                     p: dict[str, float] | None = p) -> str:
                ours = format(m[key], fmt)
                theirs = format(p[key], fmt) if p is not None else "-"
                return f"{ours} / {theirs}"

            lines.append(f"{r.name:<16}{pair('max_interaction_torque', '.4f'):>22}"
                         f"{pair('max_velocity', '.4f'):>24}{pair('max_tracking_error', '.4f'):>22}")
        peak = float(np.max(np.abs(self.runs[0].run.phi_L))) if self.runs else 0.0
        lines.append(
            f"(loop {self.rate_hz:g} Hz {self.method}, {self.duration:g} s per run, hand motion "
            f"{describe_motion(self.hand_motion)}, peak {peak:.3g} rad, seed {self.seed}; "
            "paper: Section 4.3 experiments)"
        )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (settings, metrics, the paper's figures).

        Returns
        -------
        dict
            ``rate_hz`` (Hz), ``duration_s`` (s), ``seed``, ``method``,
            ``params``, ``hardware`` (the configuration, ``inf`` as the string
            ``"inf"``), ``hand_motion`` and ``runs`` (per run: name, target,
            bounds, verified norms, whether it faulted, :meth:`ExperimentRun.metrics`
            and :meth:`ExperimentRun.paper_metrics`).
        """
        cfg = {k: getattr(self.config, k) for k in self.config.__dataclass_fields__}
        return {
            "rate_hz": self.rate_hz, "duration_s": self.duration, "seed": self.seed,
            "method": self.method, "params": self.params.to_dict(),
            "hardware": {k: (None if v is None else (str(v) if v == float("inf") else v))
                         for k, v in cfg.items()},
            "hand_motion": _motion_dict(self.hand_motion),
            "runs": [{"name": r.name, "target": r.target.to_dict(),
                      "gamma_e": r.result.gamma_inf, "gamma_u": r.result.gamma_2,
                      "hinf_norm": r.result.hinf_norm, "h2_norm": r.result.h2_norm,
                      "fault": bool(np.any(r.run.fault)),
                      "metrics": r.metrics(), "paper": r.paper_metrics()}
                     for r in self.runs],
        }

    def plot(self, **kwargs: tuple[float, float] | None) -> Figure:
        """Shorthand for :func:`plot_experiments`.

        Parameters
        ----------
        **kwargs : (float, float) or None
            Passed on: ``time_window``, the time span to show, s.

        Returns
        -------
        matplotlib.figure.Figure
            One column per run.
        """
        return plot_experiments(self, **kwargs)




def _motion_dict(motion: Scenario) -> dict[str, Any]:
    if isinstance(motion, Multisine):
        return {"kind": "Multisine", "amplitudes_rad": motion.amplitudes_rad.tolist(),
                "frequencies_hz": motion.frequencies_hz.tolist(),
                "phases_rad": motion.phases_rad.tolist(), "fade_in_s": motion.fade_in_s}
    return {"kind": type(motion).__name__, "repr": repr(motion)}


#: The default hand motion of the experiments: a 1/f multisine over 0.2-5 Hz (the paper's
#: interaction band), faded in over 0.5 s, scaled to the peak asked for.
HAND_MOTION_OPTIONS: dict[str, Any] = {"band_hz": (0.2, 5.0), "n_components": 25,
                                       "spectrum": "1/f", "fade_in_s": 0.5}


def _paper_for(name: str) -> PaperCase | None:
    for case in PAPER_CASES:
        if case.name == name:
            return case
    return None


def run_experiments(params: SEAParameters | None = None, *, rate_hz: float = 1000.0,
                    duration: float = 10.0, seed: int = 0,
                    cases: Sequence[str] = STIFFNESS_CASES,
                    extra_cases: Sequence[tuple[str, ImpedanceDesign]] = (),
                    hand_motion: Scenario | None = None, hand_peak: float = 2.0,
                    config: HardwareConfig | None = None, method: str = "tustin",
                    antiwindup_bandwidth: float = DEFAULT_ANTIWINDUP_BANDWIDTH
                    ) -> ExperimentReport:
    """Run the paper's experiment protocol on the hardware stand-in.

    Parameters
    ----------
    params : SEAParameters, optional
        The actuator; default the paper's Table 1.
    rate_hz : float
        Loop rate, Hz.
    duration : float
        Length of each run, s.
    seed : int
        Seed of the hand motion; the sensor noise of run ``i`` uses ``seed + 1 + i``.
    cases : sequence of str
        Paper stiffness cases to design (at the paper's gamma_e, gamma_u) and run.
    extra_cases : sequence of (name, ImpedanceDesign)
        Further designs made elsewhere (or loaded with
        :func:`~sea_impedance.load_design`), e.g. the general impedance case
        (K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A) whose weights need
        adjusting; each runs on ``params`` with its own target and weights.
        Named ``"general"``, its row shows the paper's figures.
    hand_motion : Scenario, optional
        Default ``Multisine.with_peak(hand_peak, duration, seed=seed,
        **HAND_MOTION_OPTIONS)``.
    hand_peak : float
        Peak hand excursion of the default motion, rad.
    config : HardwareConfig, optional
        Non-idealities of the stand-in; default :class:`HardwareConfig`.
    method : {"tustin", "zoh"}
        Controller discretization.
    antiwindup_bandwidth : float
        rad/s, for the runtime controller.

    Returns
    -------
    ExperimentReport
        The runs and the settings they used.

    Raises
    ------
    InvalidParameterError
        If ``params`` is not ``SEAParameters``, ``rate_hz`` or ``duration``
        is not positive, ``seed`` is not an integer, a case is unknown or not
        a stiffness case, an extra case is not a ``(name, ImpedanceDesign)``
        pair, ``method`` is unknown, or a setting of the hand motion, the
        stand-in or the runtime controller is out of range.
    DiscretizationError
        If ``rate_hz`` is too low for a design's controller.

    Notes
    -----
    Each case of ``cases`` is designed here with
    :func:`~sea_impedance.design_impedance_controller` (one synthesis per
    case); its errors (e.g. :class:`~sea_impedance.errors.SolverError`) pass
    through.

    References
    ----------
    Yu and Zou (2017), Section 4.3 and Fig. 8 (the experiments), Section 4.2
    (the 5 Hz band of the hand motion).

    Examples
    --------
    >>> report = run_experiments(cases=("stiffness-0.6",), duration=0.2)  # one synthesis, 0.2 s run
    >>> [run.name for run in report.runs]
    ['stiffness-0.6']
    >>> round(report.runs[0].metrics()["max_velocity"], 1)  # rad/s
    7.1
    """
    from ..design.mixed import design_impedance_controller

    p = params if params is not None else SEAParameters.paper()
    if not isinstance(p, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(p).__name__}.")
    rate = finite_float("rate_hz (Hz)", rate_hz, positive=True)
    T = finite_float("duration (s)", duration, positive=True)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InvalidParameterError(f"seed must be an integer, got {seed!r}.")
    motion = hand_motion if hand_motion is not None else Multisine.with_peak(
        hand_peak, T, seed=int(seed), **HAND_MOTION_OPTIONS)
    cfg = config if config is not None else HardwareConfig()

    designs: list[tuple[str, ImpedanceTarget, ImpedanceDesign, Weights | None]] = []
    for name in cases:
        case = paper_case(name)
        if not case.is_stiffness:
            raise InvalidParameterError(
                f"case {name!r} is not a stiffness case; its weights need adjusting, so design "
                "it yourself and pass it in extra_cases=[(name, design)]."
            )
        target = case.target(p)
        # The paper's bounds on its platform, bounds derived from the actuator elsewhere.
        design = design_impedance_controller(p, target)
        designs.append((name, target, design, design.weights))
    for item in extra_cases:
        try:
            name, design = item
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"each extra case must be a pair (name, ImpedanceDesign); got {item!r}."
            ) from None
        if not isinstance(design, ImpedanceDesign):
            raise InvalidParameterError(
                f"extra case {name!r} needs an ImpedanceDesign (from design_impedance_controller "
                f"or load_design), got {type(design).__name__}.")
        designs.append((str(name), design.target, design, design.weights))

    runs = []
    for i, (name, target, result, weights) in enumerate(designs):
        dc = discretize(result, rate, method=method, velocity_limit=p.velocity_limit)
        ctrl = DiscreteImpedanceController(dc, antiwindup_bandwidth=antiwindup_bandwidth)
        hw = simulate_hardware(ctrl, p, target, motion, T, config=cfg, weights=weights,
                               seed=int(seed) + 1 + i)
        runs.append(ExperimentRun(name=name, target=target, result=result, run=hw,
                                  paper=_paper_for(name), velocity_limit=ctrl.velocity_limit))
    return ExperimentReport(runs=tuple(runs), params=p, rate_hz=rate, duration=T, seed=int(seed),
                            hand_motion=motion, config=cfg, method=method)


def plot_experiments(report: ExperimentReport | Sequence[ExperimentRun], *,
                     time_window: tuple[float, float] | None = None) -> Figure:
    """Plot each run: torques, velocity command, hand motion.

    One column per run; rows: desired and actual interaction torque (Nm),
    velocity command and motor velocity with the limit (rad/s), hand position
    (rad), all over time (s). Uses :class:`matplotlib.figure.Figure`
    directly, so it needs no GUI backend and leaves pyplot's state alone.

    Parameters
    ----------
    report : ExperimentReport or sequence of ExperimentRun
        The runs to draw.
    time_window : (float, float), optional
        Time span to show, s; default the whole run.

    Returns
    -------
    matplotlib.figure.Figure
        Three rows of axes, one column per run.

    Raises
    ------
    InvalidParameterError
        If there is no run to plot.

    Examples
    --------
    >>> report = run_experiments(cases=("stiffness-0.6",), duration=0.2)  # one synthesis, 0.2 s run
    >>> fig = plot_experiments(report, time_window=(0.0, 0.1))
    >>> len(fig.axes)
    3
    """
    from matplotlib.figure import Figure

    runs = tuple(report.runs) if isinstance(report, ExperimentReport) else tuple(report)
    if not runs:
        raise InvalidParameterError("nothing to plot: the report has no runs.")
    fig = Figure(figsize=(4.2 * len(runs), 7.5), layout="constrained")
    axes = fig.subplots(3, len(runs), sharex="col", squeeze=False)
    for j, r in enumerate(runs):
        hw = r.run
        sel = np.ones(hw.t.size, dtype=bool)
        if time_window is not None:
            sel = (hw.t >= time_window[0]) & (hw.t <= time_window[1])
        t = hw.t[sel]
        ax = axes[0, j]
        ax.plot(t, hw.tau_d[sel], label="desired torque tau_d", lw=1.2)
        ax.plot(t, hw.tau_L_measured[sel], label="interaction torque tau_L", lw=0.9)
        ax.set_title(r.name)
        ax.set_ylabel("torque (Nm)")
        ax.legend(loc="upper right", fontsize="small")
        ax = axes[1, j]
        ax.plot(t, hw.omega_d[sel], label="command omega_d", lw=1.0)
        ax.plot(t, hw.omega_A[sel], label="motor omega_A", lw=0.8, alpha=0.8)
        peak = float(np.max(np.abs(hw.omega_d[sel]))) if t.size else 0.0
        if peak > 0.5 * r.velocity_limit:
            ax.axhline(r.velocity_limit, color="k", lw=0.6, ls="--", label="velocity limit")
            ax.axhline(-r.velocity_limit, color="k", lw=0.6, ls="--")
        else:
            ax.text(0.01, 0.02, f"limit +-{r.velocity_limit:g} rad/s off scale",
                    transform=ax.transAxes, fontsize="small", color="0.4")
        ax.set_ylabel("velocity (rad/s)")
        ax.legend(loc="upper right", fontsize="small")
        ax = axes[2, j]
        ax.plot(t, hw.phi_L[sel], color="tab:green", lw=1.0)
        ax.set_ylabel("hand position phi_L (rad)")
        ax.set_xlabel("time (s)")
    return fig
