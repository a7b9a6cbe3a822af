"""The text report of one design, and its figures: what ``sea-impedance analyze`` prints and writes."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.paper import RELAXED_PASSIVITY_BAND_HZ

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.figure import Figure

    from ..analysis.coupling import HumanLimb, LimbImpedanceRange
    from ..analysis.simulation import SimulationResult
    from ..design.value import ImpedanceDesign
    from ..model.motion import Scenario
    from ..model.spec import ImpedanceSpec

__all__ = ["analyze_design", "analysis_figures", "ANALYSIS_FIGURES", "ROBUST_FIGURES",
           "envelope_figure", "robust_text"]

ANALYSIS_FIGURES = ("impedance.png", "hand_motion.png", "controller_bode.png",
                    "velocity_channel.png")
"""The files ``analyze_design(..., out_dir=...)`` writes, in this order."""

ROBUST_FIGURES = ("impedance_envelope.png",)
"""Written as well when the design's spec has an uncertainty (:func:`envelope_figure`)."""


def analysis_figures(design: ImpedanceDesign, simulation: SimulationResult, *,
                     band_hz: float = RELAXED_PASSIVITY_BAND_HZ) -> dict[str, Figure]:
    """The figures of one design, by file name (see :data:`ANALYSIS_FIGURES`).

    * ``impedance.png``: rendered Z_a beside the desired Z_d (paper Fig. 7a,
      eq. 4 and 7), the band 0-``band_hz`` shaded;
    * ``hand_motion.png``: desired and actual torque, velocity command and
      motor velocity over the last 2.5 periods of ``simulation`` (the steady
      state, as in the paper's Fig. 6);
    * ``controller_bode.png``: the controller K from tau_L and from e to
      omega_d (paper Fig. 4), magnitude and phase over Hz;
    * ``velocity_channel.png``: ``|omega_d / phi_L|`` against the motor velocity
      limit per rad of hand motion, the paper's 2 rad, 2 Hz point marked.

    Every title names the case: K_d, B_d, M_d and gamma_e, gamma_u asked
    and verified.

    Parameters
    ----------
    design : ImpedanceDesign
        The design drawn.
    simulation : SimulationResult
        A run of the design under a sinusoidal hand motion.
    band_hz : float
        f_max, the upper edge of the relaxed-passivity band, Hz; default 5 Hz.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The four figures, keyed by the file names of :data:`ANALYSIS_FIGURES`
        in that order.

    Raises
    ------
    InvalidParameterError
        If ``design`` is not an ``ImpedanceDesign`` or the run's hand motion
        has no single frequency.

    References
    ----------
    Yu and Zou (2017), Fig. 4, 6 and 7a, eq. (4), (7) and Section 4.2.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> sim = si.simulate(design, si.Sinusoid(), duration=3.0)
    >>> list(analysis_figures(design, sim)) == list(ANALYSIS_FIGURES)
    True
    """
    from . import figures as F

    case = [("", design)]
    return {
        "impedance.png": F.impedance_figure(design, band_hz=band_hz),
        "hand_motion.png": F.hand_motion_figure(simulation, design),
        "controller_bode.png": F.controller_bode_figure(case, band_hz=band_hz),
        "velocity_channel.png": F.velocity_channel_figure(case, band_hz=band_hz),
    }


def envelope_figure(design: ImpedanceDesign, spec: ImpedanceSpec) -> Figure:
    """The rendered impedance's envelope over the spec's models against Z_d.

    Left the continuous loop, right (when the spec has a loop rate) the
    sampled-data loop at that rate; see
    :func:`~sea_impedance.analysis.envelope.impedance_envelope`.

    Parameters
    ----------
    design : ImpedanceDesign
        The design; its actuator is the nominal model.
    spec : ImpedanceSpec
        Its ``uncertainty`` (the models), ``verification_samples`` and
        ``seed`` (random interior models), ``rate_hz`` (None: continuous
        column only) and ``passivity_band_hz`` (shaded, Hz).

    Returns
    -------
    matplotlib.figure.Figure
        Magnitude and phase axes per column, titled with the target.

    Raises
    ------
    InvalidParameterError
        As :func:`~sea_impedance.analysis.envelope.impedance_envelope`.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty({"K_s": 0.1}),
    ...                         verification_samples=0, rate_hz=None)
    >>> len(envelope_figure(design, spec).axes)  # continuous only: one column
    2
    """
    from ..analysis.envelope import impedance_envelope
    from .figures import target_text
    from .plots import new_axes, plot_impedance_envelope

    kinds = (False, True) if spec.rate_hz is not None else (False,)
    fig, axes = new_axes(2, len(kinds), (7.0 * len(kinds), 6.0), sharex=False)
    for col, sampled in enumerate(kinds):
        env = impedance_envelope(design, spec=spec, sampled=sampled)
        where = f"sampled at {spec.rate_hz:g} Hz" if sampled else "continuous"
        plot_impedance_envelope(env, band_hz=spec.passivity_band_hz,
                                axes=(axes[0, col], axes[1, col]),
                                title=f"rendered $Z_a$ over {env.models} models ({where})")
    fig.suptitle(target_text(design.target, design.params), fontsize=9.5)
    return fig


def robust_text(robust: dict[str, Any]) -> str:
    """The ``metrics.robust`` block of a design (recorded by design_for_spec), as text.

    Parameters
    ----------
    robust : dict
        The block, as :meth:`RobustReport.to_dict <sea_impedance.RobustReport.to_dict>`
        writes it: ``models``, ``all_stable``, ``all_passive``,
        ``worst_tracking_error_Nm``, ``worst_peak_velocity_rad_s``,
        ``worst_passivity_margin_deg`` (required) and ``uncertainty`` (field
        to relative half-width), ``rate_hz`` (Hz), ``computation_delay``,
        ``passivity_band_hz`` (Hz, Hz) (optional).

    Returns
    -------
    str
        Five lines.

    Examples
    --------
    >>> robust = {"models": 3, "uncertainty": {"K_s": 0.1}, "rate_hz": 1000.0,
    ...           "computation_delay": False, "passivity_band_hz": [0.1, 5.0],
    ...           "all_stable": True, "all_passive": True, "worst_tracking_error_Nm": 0.0123,
    ...           "worst_peak_velocity_rad_s": 12.3, "worst_passivity_margin_deg": 4.56}
    >>> print(robust_text(robust))
    robust check recorded with the design (3 models, +-10 % on K_s; continuous and at 1000 Hz):
      all stable True, all passive over 0.1-5 Hz True
      worst tracking error   0.0123 Nm
      worst velocity command 12.3 rad/s
      worst passivity margin 4.56 deg
    """
    groups: dict[float, list[str]] = {}
    for name, rel in (robust.get("uncertainty") or {}).items():
        groups.setdefault(rel, []).append(name)
    spread = "; ".join(f"+-{100 * rel:g} % on {', '.join(names)}"
                       for rel, names in groups.items()) or "no uncertainty"
    rate = robust.get("rate_hz")
    where = (f"continuous and at {rate:g} Hz"
             + (" with one sample of delay" if robust.get("computation_delay") else "")
             if rate else "continuous")
    lo, hi = robust.get("passivity_band_hz") or (float("nan"), float("nan"))
    return "\n".join([
        f"robust check recorded with the design ({robust['models']} models, {spread}; "
        f"{where}):",
        f"  all stable {robust['all_stable']}, all passive over {lo:g}-{hi:g} Hz "
        f"{robust['all_passive']}",
        f"  worst tracking error   {robust['worst_tracking_error_Nm']:.4g} Nm",
        f"  worst velocity command {robust['worst_peak_velocity_rad_s']:.4g} rad/s",
        f"  worst passivity margin {robust['worst_passivity_margin_deg']:.4g} deg"])


def analyze_design(design: ImpedanceDesign, *, band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                   out_dir: Path | None = None, duration: float | None = None,
                   limbs: LimbImpedanceRange | HumanLimb | Sequence[HumanLimb] | None = None,
                   motion: Scenario | None = None) -> str:
    """Impedance, passivity, poles and hand-motion figures of an :class:`ImpedanceDesign`.

    Everything comes from the design itself (its actuator, target, weights,
    controller and, for a design made from a specification, its spec). The
    hand-motion figures are the steady state of a ``duration``-second
    simulation of ``motion``: by default the one the design was made for (its
    spec's :meth:`~sea_impedance.ImpedanceSpec.motion`), or for a design without
    a spec the default of its actuator
    (:meth:`~sea_impedance.ImpedanceSpec.for_actuator`: the paper's 2 rad at 2 Hz
    on the paper's platform, a broadband 0.1-5 Hz motion elsewhere); with ``out_dir`` the
    figures of :func:`analysis_figures` are written there, and the envelope
    of :data:`ROBUST_FIGURES` when the spec has an uncertainty. The text
    ends with the robust check recorded with the design (when it has one)
    and the coupled stability with human limbs
    (:func:`~sea_impedance.analysis.coupling.coupled_stability`, on the spec's
    models and at its loop rate; the default spec for a gamma design).

    Parameters
    ----------
    design : ImpedanceDesign
        The design analyzed.
    band_hz : float
        f_max, the upper edge of the relaxed-passivity band, Hz; default
        5 Hz as in the paper (Section 4.2).
    out_dir : Path, optional
        Folder for the PNG figures (created if missing), written at 120 dpi.
    duration : float, optional
        Simulated time, s; default the recording's length for a
        :class:`~sea_impedance.RecordedMotion`, else 40 s.
    limbs : LimbImpedanceRange, HumanLimb or sequence of HumanLimb, optional
        Limbs of the coupled-stability check; default the hand range
        reflected by the actuator's ``r`` (:func:`~sea_impedance.human_limb_range`).
    motion : Scenario, optional
        The hand motion simulated (a :class:`~sea_impedance.Sinusoid`,
        :class:`~sea_impedance.Multisine`, :class:`~sea_impedance.Chirp`,
        :class:`~sea_impedance.RecordedMotion`, ...); default as above.

    Returns
    -------
    str
        The report text (passivity, hand-motion metrics, closed-loop poles,
        the recorded robust check, coupled stability, the files written).

    Raises
    ------
    InvalidParameterError
        As the analyses it runs: a design they cannot take (e.g. a bare
        controller), a ``band_hz`` or ``duration`` that is not positive, or
        ``limbs`` of the wrong kind.

    References
    ----------
    Yu and Zou (2017), eq. (4) and Section 4.2 (relaxed passivity), Section
    4.1 (the 2 rad, 2 Hz hand motion). J. E. Colgate and N. Hogan, "Robust
    control of dynamically interacting systems", Int. J. Control 48(1),
    65-88, 1988 (coupled stability).

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> design = si.make_design(p, target, si.Weights.paper(p, target),
    ...                         cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> text = analyze_design(design, duration=3.0)
    >>> print(text.splitlines()[0])
    passivity (relaxed: phase of Z within +-90 deg below f_max = 5 Hz):
    """
    from ..analysis.coupling import coupled_stability
    from ..analysis.frequency import closed_loop_poles, passivity
    from ..analysis.simulation import simulate
    from ..loop import closed_loop_physical
    from ..model.motion import RecordedMotion
    from ..model.motion_lines import describe_motion
    from ..model.spec import ImpedanceSpec

    spec = getattr(design, "spec", None)
    if motion is None:
        motion = (spec if spec is not None else ImpedanceSpec.for_actuator(design.params)
                  ).motion()
    if duration is None:
        duration = motion.duration if isinstance(motion, RecordedMotion) else 40.0
    loop = closed_loop_physical(design)
    pas = passivity(loop, f_max_hz=band_hz)
    sim = simulate(design, motion, duration=duration)
    poles = closed_loop_poles(loop)
    lines = [f"passivity (relaxed: phase of Z within +-90 deg below f_max = {band_hz:g} Hz):",
             pas.summary(), f"hand motion {describe_motion(motion)} (simulated, {duration:g} s):",
             sim.metrics().summary(),
             f"closed-loop poles (rad/s): slowest {np.min(np.abs(poles)):.4g}, fastest "
             f"{np.max(np.abs(poles)):.4g}, max real part {np.max(poles.real):.4g}"]
    robust = design.metrics.robust if design.metrics is not None else None
    if robust:
        lines.append(robust_text(robust))
    lines.append(coupled_stability(design, limbs, spec=spec).summary())
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        figures = analysis_figures(design, sim, band_hz=band_hz)
        if spec is not None and not spec.uncertainty.is_empty:
            figures[ROBUST_FIGURES[0]] = envelope_figure(design, spec)
        for name, fig in figures.items():
            fig.savefig(out_dir / name, dpi=120)
            written.append(str(out_dir / name))
        lines.append("wrote " + ", ".join(written))
    return "\n".join(lines)
