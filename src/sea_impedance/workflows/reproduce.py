"""Reproduction of the paper end to end: designs, simulations, analysis, report.

``reproduce_paper(out_dir)`` is the product's main job (``make reproduce``):
it designs the paper's four cases, simulates the paper's hand motion
(phi_L = 2 sin(2 pi 2 t) rad), checks relaxed passivity on [0, 5] Hz, prints a
table beside the paper's figures and writes ``results.json``, PNG figures and
``report.html``.

The general impedance case (K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A,
W_phi = (500/(s+500))^2) is ill posed with the paper's weights exactly: the
desired torque -P_d W_phi phi_L has a direct feedthrough M_d 500^2 = 17.25
Nm/rad that the actuator cannot follow (G1 is strictly proper), and W_e(inf) =
1/M = 1 carries it to the error output, so no controller reaches an
H-infinity norm below 17.25. The fix here multiplies W_e by a second-order
low-pass, which removes the floor; its cutoff is chosen by a sweep that
minimizes the steady-state tracking error of the paper's hand motion.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..design.diagnostics import FloorReport, feedthrough_floor, roll_off_error_weight
from ..design.mixed import ImpedanceDesign, design_impedance_controller
from ..errors import InfeasibleSpecificationError, InvalidParameterError, SeaImpedanceError
from ..model.paper import (
    HAND_MOTION_AMPLITUDE,
    HAND_MOTION_FREQUENCY,
    PAPER_CASES,
    RELAXED_PASSIVITY_BAND_HZ,
    PaperCase,
)
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.weights import Weights

if TYPE_CHECKING:
    from ..analysis.frequency import PassivityReport
    from ..analysis.simulation import SimulationMetrics, SimulationResult

__all__ = ["CaseOutcome", "GeneralCaseDesign", "design_general_case", "reproduce_paper",
           "GENERAL_CASE_GAMMA_U", "GENERAL_CASE_CUTOFFS_HZ"]

#: H2 bound used for the general case; the paper gives none for it, this is
#: the most permissive of its stiffness cases (K_d = 0.3 K_s).
GENERAL_CASE_GAMMA_U = 43.4
#: Candidate cutoffs (Hz) of the W_e roll-off tried by the sweep.
GENERAL_CASE_CUTOFFS_HZ = (2.0, 3.0, 5.0, 8.0)
#: Simulated time for the paper's sinusoid: long enough for the slow closed-loop
#: pole near -0.3 rad/s (inherited from W_e) to decay before the steady-state window.
SIM_DURATION_S = 40.0


@dataclass(frozen=True)
class SweepPoint:
    """One candidate of the general-case weight sweep."""

    cutoff_hz: float
    gamma_e: float | None
    h2_norm: float | None
    max_tracking_error: float | None
    max_velocity: float | None
    message: str = ""


@dataclass(frozen=True)
class GeneralCaseDesign:
    r"""The general impedance case: why the paper's weights fail, and the fix.

    Made by :func:`design_general_case`.

    Parameters
    ----------
    floor_with_paper_weights : FloorReport
        The H-infinity floor of the error channel with the paper's weights
        (:func:`~sea_impedance.design.diagnostics.feedthrough_floor`): 17.25 on the
        paper's platform, the feedthrough :math:`M_d \cdot 500^2` N·m/rad of the
        desired torque.
    paper_weights_error : str
        The message of the design with the paper's weights at ``gamma_e = 1``
        (refused as infeasible), or ``"(unexpectedly feasible)"``.
    sweep : tuple of sea_impedance.workflows.reproduce.SweepPoint
        One entry per candidate cutoff: the cutoff (Hz), the verified H-infinity
        and H2 norms, the steady-state max tracking error (N·m) and velocity
        command (rad/s) of the simulated hand motion, or the failure message.
    cutoff_hz : float
        The cutoff kept for the W_e roll-off, Hz.
    order : int
        The roll-off's order.
    weights : Weights
        The paper's weights with W_e rolled off at ``cutoff_hz``.
    result : ImpedanceDesign
        The design at those weights, H-infinity norm minimized under ``gamma_u``.
    gamma_u : float
        The H2 bound of the design.

    References
    ----------
    Yu & Zou (2017), Section 4 and Table 1 (the general case,
    :math:`W_\varphi = (500/(s+500))^2`), Eq. (20) (W_e).

    Examples
    --------
    The floor the first field reports (the design itself, :func:`design_general_case`,
    takes minutes):

    >>> from sea_impedance.design.diagnostics import feedthrough_floor
    >>> from sea_impedance.model.paper import paper_case
    >>> p = SEAParameters.paper()
    >>> target = paper_case("general").target(p)
    >>> round(feedthrough_floor(p, target, Weights.paper(p, target)).floor, 2)
    17.25
    """

    floor_with_paper_weights: FloorReport
    paper_weights_error: str
    sweep: tuple[SweepPoint, ...]
    cutoff_hz: float
    order: int
    weights: Weights
    result: ImpedanceDesign
    gamma_u: float


@dataclass(frozen=True)
class CaseOutcome:
    r"""Everything computed for one case of :func:`reproduce_paper`.

    Parameters
    ----------
    case : PaperCase
        The paper's case and its published figures.
    target : ImpedanceTarget
        The desired impedance on the actuator.
    weights : Weights
        The weights designed with.
    result : ImpedanceDesign
        The design.
    simulation : SimulationResult
        The simulated hand motion :math:`\varphi_L = 2 \sin(2 \pi \cdot 2 t)` rad,
        40 s (``SIM_DURATION_S``).
    metrics : SimulationMetrics
        Its steady-state figures (max tracking error in N·m, max velocity command
        in rad/s, ...).
    passivity : PassivityReport
        The rendered impedance's passivity, relaxed to the band 0-``band_hz`` Hz.
    gamma_e : float or None
        The H-infinity bound asked (Eq. (15)); None: minimized.
    gamma_u : float or None
        The H2 bound asked (Eq. (16)); None: minimized.
    notes : tuple of str
        Remarks on the case, e.g. how the general case's weights were fixed;
        default empty.

    References
    ----------
    Yu & Zou (2017), Section 4.

    Examples
    --------
    The paper's 0.9 K_s case, as :func:`reproduce_paper` computes it:

    >>> from sea_impedance.analysis.frequency import passivity
    >>> from sea_impedance.analysis.simulation import simulate
    >>> from sea_impedance.loop import closed_loop_physical
    >>> from sea_impedance.model.motion import Sinusoid
    >>> from sea_impedance.model.paper import paper_case
    >>> p, case = SEAParameters.paper(), paper_case("stiffness-0.9")
    >>> target = case.target(p)
    >>> w = Weights.paper(p, target)
    >>> design = design_impedance_controller(p, target, weights=w, gamma_e=case.gamma_e,
    ...                                      gamma_u=case.gamma_u)
    >>> sim = simulate(design, Sinusoid(), params=p, target=target, weights=w,
    ...                duration=SIM_DURATION_S)
    >>> loop = closed_loop_physical(design, params=p, target=target, weights=w)
    >>> outcome = CaseOutcome(case, target, w, design, sim, sim.metrics(),
    ...                       passivity(loop, f_max_hz=5.0), case.gamma_e, case.gamma_u)
    >>> round(outcome.metrics.max_tracking_error, 4), case.sim_max_error   # N·m
    (0.005, 0.006)
    >>> bool(outcome.passivity.relaxed_passive)
    True
    """

    case: PaperCase
    target: ImpedanceTarget
    weights: Weights
    result: ImpedanceDesign
    simulation: SimulationResult
    metrics: SimulationMetrics
    passivity: PassivityReport
    gamma_e: float | None
    gamma_u: float | None
    notes: tuple[str, ...] = field(default=())


def _progress(enabled: bool) -> Callable[[str], None]:
    start = time.perf_counter()

    def say(message: str) -> None:
        if enabled:
            print(f"[{time.perf_counter() - start:6.1f} s] {message}", file=sys.stderr, flush=True)

    return say


def _sinusoid_metrics(params: SEAParameters, target: ImpedanceTarget, weights: Weights,
                      result: ImpedanceDesign, *, duration: float = SIM_DURATION_S):
    from ..analysis.simulation import simulate
    from ..model.motion import Sinusoid

    sim = simulate(result, Sinusoid(), params=params, target=target, weights=weights, duration=duration)
    return sim, sim.metrics()


def design_general_case(params: SEAParameters, *, order: int = 2,
                        cutoffs_hz: tuple[float, ...] = GENERAL_CASE_CUTOFFS_HZ,
                        gamma_u: float = GENERAL_CASE_GAMMA_U,
                        progress: Callable[[str], None] | None = None) -> GeneralCaseDesign:
    r"""Diagnose the paper's general case and design it with well-posed weights.

    With the paper's weights the case is ill posed: the feedthrough of the desired
    torque gives the error channel an H-infinity floor (17.25 on the paper's
    platform), and the design at ``gamma_e = 1`` is refused. For each candidate
    cutoff the W_e roll-off is applied, the H-infinity norm of the error channel is
    minimized under :math:`\|T_{w \tilde u}\|_2 \le` ``gamma_u``, and the paper's
    hand motion is simulated; the cutoff with the smallest steady-state tracking
    error whose velocity command stays within the motor limit is kept. Each
    candidate's design takes minutes.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    order : int
        Order of the W_e roll-off low-pass; default 2.
    cutoffs_hz : tuple of float
        Candidate cutoffs of the roll-off, Hz; default
        :data:`GENERAL_CASE_CUTOFFS_HZ` (2, 3, 5, 8).
    gamma_u : float
        Bound on :math:`\|T_{w \tilde u}\|_2` (Eq. (16)); default
        :data:`GENERAL_CASE_GAMMA_U` (43.4, the paper's bound for 0.3 K_s).
    progress : callable, optional
        Called with a line of text per step; default None.

    Returns
    -------
    GeneralCaseDesign
        The floor, the sweep and the design kept.

    Raises
    ------
    InfeasibleSpecificationError
        If no cutoff gives a design whose velocity command stays within
        ``params.velocity_limit`` (a candidate that fails is recorded in the sweep,
        not raised).

    References
    ----------
    Yu & Zou (2017), Section 4 (the general case, K_d = 0.9 K_s, B_d = 0.5 b_f,
    M_d = 0.1 J_A) and Eq. (15)-(16), (20).

    Examples
    --------
    With no candidate cutoff only the diagnosis runs, and nothing is kept:

    >>> design_general_case(SEAParameters.paper(), cutoffs_hz=())
    Traceback (most recent call last):
    ...
    sea_impedance.errors.InfeasibleSpecificationError: no W_e roll-off ... tried cutoffs [] Hz.
    """
    say = progress or (lambda _m: None)
    case = next(c for c in PAPER_CASES if c.name == "general")
    target = case.target(params)
    paper_weights = Weights.paper(params, target)
    floor = feedthrough_floor(params, target, paper_weights)
    try:
        design_impedance_controller(params, target, weights=paper_weights, gamma_e=1.0,
                                    gamma_u=gamma_u)
        paper_error = "(unexpectedly feasible)"
    except InfeasibleSpecificationError as exc:
        paper_error = str(exc)
    say(f"general case with the paper's weights: H-infinity floor {floor.floor:.4g} (ill posed)")
    points = []
    best: tuple[float, float, Weights, ImpedanceDesign] | None = None
    for cutoff in cutoffs_hz:
        weights = roll_off_error_weight(paper_weights, cutoff_hz=cutoff, order=order)
        try:
            res = design_impedance_controller(params, target, weights=weights, gamma_u=gamma_u)
            _sim, m = _sinusoid_metrics(params, target, weights, res)
        except SeaImpedanceError as exc:
            points.append(SweepPoint(cutoff, None, None, None, None, str(exc)))
            say(f"  W_e roll-off {cutoff:g} Hz: failed ({exc})")
            continue
        points.append(SweepPoint(cutoff, res.hinf_norm, res.h2_norm, m.max_tracking_error,
                                 m.max_velocity_command))
        say(f"  W_e roll-off {cutoff:g} Hz: gamma_e {res.hinf_norm:.4g}, max error "
            f"{m.max_tracking_error:.4g} Nm, max velocity {m.max_velocity_command:.4g} rad/s")
        within = m.max_velocity_command <= params.velocity_limit
        if within and (best is None or m.max_tracking_error < best[0]):
            best = (m.max_tracking_error, cutoff, weights, res)
    if best is None:
        raise InfeasibleSpecificationError(
            "no W_e roll-off of the sweep gave a general-case design within the motor velocity "
            f"limit; tried cutoffs {list(cutoffs_hz)} Hz.")
    _err, cutoff, weights, res = best
    return GeneralCaseDesign(floor_with_paper_weights=floor, paper_weights_error=paper_error,
                             sweep=tuple(points), cutoff_hz=cutoff, order=order, weights=weights,
                             result=res, gamma_u=gamma_u)


def _case_outcome(case: PaperCase, params: SEAParameters, target: ImpedanceTarget,
                  weights: Weights, result: ImpedanceDesign, gamma_e: float | None,
                  gamma_u: float | None, band_hz: float, notes: tuple[str, ...] = ()) -> CaseOutcome:
    from ..analysis.frequency import passivity
    from ..loop import closed_loop_physical

    sim, metrics = _sinusoid_metrics(params, target, weights, result)
    loop = closed_loop_physical(result, params=params, target=target, weights=weights)
    pas = passivity(loop, f_max_hz=band_hz)
    return CaseOutcome(case=case, target=target, weights=weights, result=result, simulation=sim,
                       metrics=metrics, passivity=pas, gamma_e=gamma_e, gamma_u=gamma_u,
                       notes=notes)


def _controller_json(result: ImpedanceDesign) -> dict[str, Any]:
    K = result.controller
    return {"A": np.asarray(K.A).tolist(), "B": np.asarray(K.B).tolist(),
            "C": np.asarray(K.C).tolist(), "D": np.asarray(K.D).tolist(),
            "inputs": list(K.input_labels), "outputs": list(K.output_labels)}


def _paper_source(case: PaperCase) -> str:
    """Where the paper's max error and velocity of a case come from."""
    return "simulation" if case.sim_max_error is not None else "experiment"


def _case_json(o: CaseOutcome, band_hz: float) -> dict[str, Any]:
    r, m, p = o.result, o.metrics, o.passivity
    design_metrics = getattr(r, "metrics", None)
    return {
        "name": o.case.name, "K_d": o.target.K_d, "B_d": o.target.B_d, "M_d": o.target.M_d,
        "gamma_e": o.gamma_e if o.gamma_e is not None else r.hinf_norm,
        "gamma_u": o.gamma_u if o.gamma_u is not None else r.h2_norm,
        "gamma_e_asked": o.gamma_e, "gamma_u_asked": o.gamma_u,
        "hinf_norm": r.hinf_norm, "h2_norm": r.h2_norm,
        "certified_hinf": r.certified_hinf, "certified_h2": r.certified_h2,
        "hinf_floor": r.hinf_floor, "stable": r.stable,
        "max_tracking_error_Nm": m.max_tracking_error,
        "max_ideal_tracking_error_Nm": m.max_ideal_tracking_error,
        "rms_tracking_error_Nm": m.rms_tracking_error,
        "max_motor_velocity_rad_s": m.max_velocity_command,
        "max_actual_motor_velocity_rad_s": m.max_motor_velocity,
        "peak_desired_torque_Nm": m.peak_desired_torque,
        "velocity_limit_reached": m.velocity_limit_reached,
        "relaxed_passivity_band_hz": band_hz, "passive_in_band": bool(p.relaxed_passive),
        "passive_full_band": bool(p.passive),
        "band_worst_phase_margin_deg": p.band_worst_margin_deg,
        "passivity": {
            "stable": bool(p.stable), "f_max_hz": p.f_max_hz,
            "frequency_range_hz": list(p.frequency_range_hz), "tolerance_deg": p.tolerance_deg,
            "band_worst_margin_deg": p.band_worst_margin_deg,
            "band_worst_frequency_hz": p.band_worst_frequency_hz,
            "full_band_worst_margin_deg": p.worst_margin_deg,
            "full_band_worst_frequency_hz": p.worst_frequency_hz,
            "failing_bands_hz": [list(b) for b in p.failing_bands_hz],
        },
        "design_metrics": design_metrics.to_dict() if design_metrics is not None else None,
        "paper": {"gamma_e": o.case.gamma_e, "gamma_u": o.case.gamma_u,
                  "sim_max_error_Nm": o.case.sim_max_error,
                  "sim_max_velocity_rad_s": o.case.sim_max_velocity,
                  "exp_max_torque_Nm": o.case.exp_max_torque,
                  "exp_max_velocity_rad_s": o.case.exp_max_velocity,
                  "exp_max_error_Nm": o.case.exp_max_error,
                  "source": _paper_source(o.case)},
        "notes": list(o.notes),
        "controller": _controller_json(r),
    }


def _fmt(x: float | None, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec)


def format_table(outcomes: list[CaseOutcome], *,
                 band_hz: float = RELAXED_PASSIVITY_BAND_HZ) -> str:
    """The side-by-side table: this project's figures against the paper's.

    Ours are the steady state of the simulated hand motion (2 rad at 2 Hz);
    the paper's are its simulation (stiffness cases, Section 4.1) or, where
    it did not simulate, its experiment (the general case, Section 4.3), as
    the ``paper from`` column says. ``passive 0-f_max`` is the paper's
    relaxed passivity (phase of Z within +-90 deg below ``band_hz``),
    ``full band`` the same at every frequency.
    """
    head = (f"{'case':<15}{'gamma_e asked/verified':>24}{'gamma_u asked/verified':>24}"
            f"{'max err Nm ours/paper':>24}{'max vel rad/s ours/paper':>26}{'paper from':>12}"
            f"{'passive 0-f_max':>17}{'full band':>11}")
    lines = [head, "-" * len(head)]
    for o in outcomes:
        r, m = o.result, o.metrics
        ge = f"{_fmt(o.gamma_e)}/{r.hinf_norm:.4g}"
        gu = f"{_fmt(o.gamma_u)}/{r.h2_norm:.4g}"
        err = f"{m.max_tracking_error:.4g}/{_fmt(o.case.sim_max_error or o.case.exp_max_error)}"
        vel = (f"{m.max_velocity_command:.4g}/"
               f"{_fmt(o.case.sim_max_velocity or o.case.exp_max_velocity)}")
        source = "sim" if _paper_source(o.case) == "simulation" else "exp"
        lines.append(f"{o.case.name:<15}{ge:>24}{gu:>24}{err:>24}{vel:>26}{source:>12}"
                     f"{str(o.passivity.relaxed_passive):>17}{str(o.passivity.passive):>11}")
    lines += [
        "ours: steady state of the simulated hand motion 2 sin(2 pi 2 t) rad. paper from: sim = "
        "the paper's simulation (Section 4.1),",
        "  exp = its experiment (Section 4.3; the general case, which the paper did not "
        "simulate).",
        f"passive 0-f_max: phase of the rendered impedance within +-90 deg for f <= f_max = "
        f"{band_hz:g} Hz (the paper's relaxed",
        "  passivity, Section 4.2); full band: at every frequency (False: not passive somewhere "
        "above f_max).",
    ]
    return "\n".join(lines)


def reproduce_paper(out_dir: str | Path, *, params: SEAParameters | None = None,
                    progress: bool = True, band_hz: float = RELAXED_PASSIVITY_BAND_HZ,
                    figures: bool = True, compare: tuple[str, ...] | bool = False,
                    compare_samples: int = 8) -> dict[str, Any]:
    """Run the paper's four cases and write the results to ``out_dir``.

    The three stiffness cases are designed at the paper's bounds with its weights,
    the general case by :func:`design_general_case`; each is simulated on the
    paper's hand motion and checked for relaxed passivity. The side-by-side table
    (``format_table``) and the general case's diagnosis are printed on stdout, the
    progress on stderr. The whole
    run takes minutes, more with ``compare``.

    Parameters
    ----------
    out_dir : str or Path
        Where ``results.json``, the figures and ``report.html`` go (created if
        needed).
    params : SEAParameters, optional
        The actuator; default the paper's Table 1.
    progress : bool
        Print a line per step on stderr; default True.
    band_hz : float
        Upper end of the relaxed passivity band, Hz; default 5.
    figures : bool
        Write the figures (and embed them in the report); default True.
    compare : bool or tuple of str
        Also compare every controller side by side
        (:func:`~sea_impedance.workflows.compare.compare_controllers`) on the
        targets of :func:`~sea_impedance.workflows.compare.comparison_cases`
        (True: all five; a tuple: those named), writing
        ``compare/<case>/`` and a section of the report; default False.
    compare_samples : int
        Random models beside the vertices for the comparison; default 8.

    Returns
    -------
    dict
        The content of ``results.json``: the actuator, the hand motion, one entry
        per case (bounds asked and verified, simulated errors in N·m and velocities
        in rad/s beside the paper's, passivity, the controller's matrices), the
        general case's diagnosis, the figures' names and captions, and the
        comparison when asked.

    Raises
    ------
    InvalidParameterError
        If ``compare`` names a case that is not one of
        :func:`~sea_impedance.workflows.compare.comparison_cases` (checked before
        anything is designed).
    InfeasibleSpecificationError
        If a case cannot be designed (:func:`design_general_case`).

    References
    ----------
    Yu & Zou (2017), Section 4, Table 1, Eq. (15)-(16); Scherer (1995), "Mixed
    H2/H-infinity control", in Trends in Control: A European Perspective
    (the suboptimal problem of the stiffness cases).

    Examples
    --------
    The case names of ``compare`` are checked first:

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     reproduce_paper(folder, compare=("stiffness-0.5",), progress=False)
    Traceback (most recent call last):
    ...
    sea_impedance.errors.InvalidParameterError: compare names unknown cases ['stiffness-0.5']; choose from ...
    """
    say = _progress(progress)
    params = params if params is not None else SEAParameters.paper()
    to_compare = _comparison_cases(params, compare, compare_samples)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    outcomes: list[CaseOutcome] = []
    general: GeneralCaseDesign | None = None
    for i, case in enumerate(PAPER_CASES, start=1):
        say(f"case {i}/{len(PAPER_CASES)}: {case.name}")
        target = case.target(params)
        if case.is_stiffness:
            weights = Weights.paper(params, target)
            # The paper's suboptimal problem (eq. 15-16): any stabilizing controller
            # meeting both bounds, as in Scherer (1995).
            result = design_impedance_controller(params, target, weights=weights,
                                                 gamma_e=case.gamma_e, gamma_u=case.gamma_u)
            outcome = _case_outcome(case, params, target, weights, result, case.gamma_e,
                                    case.gamma_u, band_hz)
        else:
            general = design_general_case(params, progress=say)
            floor = general.floor_with_paper_weights.floor
            note = (f"paper weights ill posed (H-infinity floor {floor:.4g});"
                    f" W_e rolled off at {general.cutoff_hz:g} Hz (order {general.order}), "
                    f"H-infinity norm minimized under gamma_u = {general.gamma_u:g}")
            outcome = _case_outcome(case, params, target, general.weights, general.result,
                                    None, general.gamma_u, band_hz, notes=(note,))
        say(f"  verified hinf {outcome.result.hinf_norm:.4g}, h2 {outcome.result.h2_norm:.4g}; "
            f"max error {outcome.metrics.max_tracking_error:.4g} Nm, max velocity "
            f"{outcome.metrics.max_velocity_command:.4g} rad/s, relaxed passive "
            f"{outcome.passivity.relaxed_passive}")
        outcomes.append(outcome)

    table = format_table(outcomes, band_hz=band_hz)
    print(table)
    if general is not None:
        print()
        print(general.floor_with_paper_weights.explain())
    payload = _payload(outcomes, general, params, band_hz)
    if to_compare:
        payload["comparison"] = _compare(params, to_compare, out, say)
    if figures:
        say("figures")
        payload["figures"], payload["figure_captions"] = _write_figures(outcomes, general,
                                                                        params, out)
    (out / "results.json").write_text(json.dumps(payload, indent=2), encoding="utf-8")
    say("report")
    from ..report.html import write_report

    write_report(out / "report.html", table=table, payload=payload,
                 figure_files=payload["figures"])
    say(f"wrote {out / 'results.json'}, {out / 'report.html'} and {len(payload['figures'])} "
        "figures")
    return payload


def _comparison_cases(params: SEAParameters, which: tuple[str, ...] | bool,
                      samples: int) -> list[Any]:
    """The comparison targets ``which`` names (all for True, none for False), checked."""
    from .compare import comparison_cases

    if which is False:
        return []
    cases = comparison_cases(params, samples=samples)
    if which is True:
        return cases
    known = [c.name for c in cases]
    unknown = [w for w in which if w not in known]
    if unknown:
        raise InvalidParameterError(
            f"compare names unknown cases {unknown}; choose from {known} or pass True.")
    return [c for c in cases if c.name in which]


def _compare(params: SEAParameters, cases: list[Any], out: Path,
             say: Callable[[str], None]) -> list[dict[str, Any]]:
    """Run the side-by-side comparison of each case; its ``payload["comparison"]`` entries."""
    from .compare import compare_controllers, row_json

    entries = []
    for i, c in enumerate(cases, start=1):
        say(f"comparison {i}/{len(cases)}: {c.name}")
        rows = compare_controllers(params, c.target, c.spec, out_dir=out / "compare" / c.name,
                                   progress=lambda m: say(f"  {m}"))
        box = ", ".join(f"{k} +-{100 * v:g} %" for k, v in c.spec.uncertainty.to_dict().items())
        cap = c.spec.max_velocity_rad_s
        spec = (f"{box}; {c.spec.rate_hz:g} Hz with one sample of delay; "
                + (f"velocity cap {cap:g} rad/s" if cap else "the motor's velocity limit"))
        entries.append({"case": c.name, "target": c.target.to_dict(), "spec": spec,
                        "rows": [row_json(r) for r in rows],
                        "figure": f"compare/{c.name}/impedance.png"})
    return entries


def _payload(outcomes: list[CaseOutcome], general: GeneralCaseDesign | None,
             params: SEAParameters, band_hz: float) -> dict[str, Any]:
    """The content of ``results.json`` before the figures (``figures`` empty)."""
    payload: dict[str, Any] = {
        "paper": "Yu and Zou, Assembly Automation 37(3), 2017",
        "params": params.to_dict(),
        "relaxed_passivity_band_hz": band_hz,
        "hand_motion": {"amplitude_rad": HAND_MOTION_AMPLITUDE,
                        "frequency_hz": HAND_MOTION_FREQUENCY,
                        "simulated_s": SIM_DURATION_S},
        "cases": [_case_json(o, band_hz) for o in outcomes],
        "figures": [], "figure_captions": {},
    }
    if general is not None:
        payload["general_case"] = {
            "floor_with_paper_weights": general.floor_with_paper_weights.floor,
            "explanation": general.floor_with_paper_weights.explain(),
            "paper_weights_error": general.paper_weights_error,
            "we_rolloff_cutoff_hz": general.cutoff_hz, "we_rolloff_order": general.order,
            "sweep": [vars(p) for p in general.sweep],
        }
    return payload


def _write_figures(outcomes: list[CaseOutcome], general: GeneralCaseDesign | None,
                   params: SEAParameters, out: Path) -> tuple[list[str], dict[str, str]]:
    """Write the figures; returns their file names and a caption for each.

    Every figure's titles name its case (K_d, B_d, M_d, gamma_e and gamma_u
    asked and verified); each caption says what the figure shows and how to
    read it.
    """
    from ..report import figures as F

    stiff = [o for o in outcomes if o.case.is_stiffness]
    by_name = {o.case.name: o for o in outcomes}
    mid, stiffest = by_name["stiffness-0.6"], by_name["stiffness-0.9"]
    general_target = by_name["general"].target if "general" in by_name else None
    f_max = stiffest.passivity.f_max_hz
    periods = F.STEADY_STATE_PERIODS
    motion = (f"phi_L = {HAND_MOTION_AMPLITUDE:g} sin(2 pi {HAND_MOTION_FREQUENCY:g} t) rad")

    def title(o: CaseOutcome) -> str:
        return F.case_title(o.result, params, o.target, name=o.case.name)

    cases = [(o.case.name, o.result) for o in outcomes]
    jobs: list[tuple[str, Callable[[], Any], str]] = [
        ("figure5_we_sensitivity.png",
         lambda: F.figure5(mid.result, params, mid.target, mid.weights),
         "Paper Fig. 5 for K_d = 0.6 K_s: the inverse performance weight 1/|W_e| (dashed) and "
         "the sensitivity |S| = |e/e_open| of the torque-matching error to the controller "
         "(solid), in dB over frequency. Below 0 dB the error is smaller than with the "
         "controller switched off (omega_d = 0); |S| staying under the dotted bound "
         "gamma_e/|W_e e_open| is what the H-infinity constraint (eq. 15) guarantees, so the gap "
         "between the two is the margin left in the design."),
        ("figure6_stiffness_simulations.png",
         lambda: F.figure6([(title(o), o.simulation) for o in stiff]),
         f"Paper Fig. 6: the last {periods:g} periods of a {SIM_DURATION_S:g} s simulation of the "
         f"hand motion {motion}, one row per stiffness case (titled with K_d and the bounds). "
         "Left: desired torque tau_d (dashed), actual tau_L and the error tau_d - tau_L, whose "
         "peak is the 'max error' of the table. Right: the velocity command omega_d and the "
         "motor velocity omega_A; the peak of omega_d is the paper's 'max control input', to "
         f"compare with the {params.velocity_limit:g} rad/s motor limit."),
        ("figure7_impedance_bode.png",
         lambda: F.figure7(stiffest.result, params, stiffest.target, stiffest.weights,
                           general_target=general_target),
         "Paper Fig. 7. (a) Bode plot of the desired impedance Z_d = K_d/s (dashed) and the "
         "rendered Z_a = tau_L/(-s phi_L) (eq. 4) for K_d = 0.9 K_s: the closer the magnitudes, "
         "the more accurate the rendering; passivity needs the phase within the dotted +-90 deg "
         f"lines, which the paper asks only in the shaded band 0-f_max = {f_max:g} Hz (relaxed "
         "passivity). (b) Z_1 = Z_d and Z_2 = W_phi Z_d for the general target, without any "
         "controller: the low-pass W_phi changes Z_d little inside the band."),
        ("velocity_channel.png",
         lambda: F.velocity_channel_figure(cases, band_hz=f_max),
         "The velocity channel of every case: |omega_d/phi_L|, the velocity command the "
         "controller asks per rad of hand motion, over frequency (log-log). The dashed line is "
         f"the motor limit {params.velocity_limit:g} rad/s divided by the paper's "
         f"{HAND_MOTION_AMPLITUDE:g} rad amplitude; a curve above it means a "
         f"{HAND_MOTION_AMPLITUDE:g} rad motion at that frequency would saturate the motor. The "
         f"dot marks {HAND_MOTION_FREQUENCY:g} Hz, the paper's motion: read its peak velocity "
         "command in rad/s on the right axis."),
        ("controller_bode.png",
         lambda: F.controller_bode_figure(cases, band_hz=f_max),
         "The controllers' own Bode plots, one panel per case: the gain and phase from each of "
         "K's inputs, the measured torque tau_L and the matching error e = tau_d - tau_L (Nm), "
         "to the velocity command omega_d (rad/s), in dB re 1 (rad/s)/Nm over frequency. A "
         "high gain from e inside the shaded band is what keeps the tracking error small there; "
         "its roll-off at high frequency limits the motor effort (the H2 bound gamma_u) and the "
         "amplification of measurement noise."),
    ]
    if general is not None and "general" in by_name:
        g = by_name["general"]
        jobs += [
            ("general_case_impedance.png",
             lambda: F.impedance_figure(g.result, name="general", band_hz=f_max),
             "The general case (K_d = 0.9 K_s, B_d = 0.5 b_f, M_d = 0.1 J_A, W_e rolled off at "
             f"{general.cutoff_hz:g} Hz): the rendered impedance Z_a beside the desired "
             "Z_d = M_d s + B_d + K_d/s, which the paper shows only as Z_d and W_phi Z_d (Fig. 7b). "
             "Within the shaded band the phase must stay inside +-90 deg (relaxed passivity) and "
             "the magnitudes should agree; above the band, where W_e is rolled off, the rendered "
             "impedance no longer follows the inertia term M_d s and may leave +-90 deg."),
            ("general_case_simulation.png",
             lambda: F.figure6([(title(g), g.simulation)]),
             f"The general case simulated (the paper reports it only from experiment, Fig. 8d): "
             f"the last {periods:g} periods of the {motion} steady state. Left: desired torque "
             "-P_d W_phi phi_L (dashed), actual torque and their error; right: the velocity "
             f"command and the motor velocity against the {params.velocity_limit:g} rad/s "
             "limit."),
        ]
    written, captions = [], {}
    for name, make, caption in jobs:
        make().savefig(out / name, dpi=120)
        written.append(name)
        captions[name] = caption
    return written, captions
