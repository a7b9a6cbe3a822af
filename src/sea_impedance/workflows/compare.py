"""The controllers side by side: the paper's, the baselines, the specification design, the limit.

:func:`compare_controllers` designs, for one actuator and target, the
controllers a user would weigh against each other and judges each the same
way: the nominal figures of :class:`~sea_impedance.analysis.metrics.DesignMetrics`
(2 Hz error, worst 0-5 Hz error, peak velocity, passivity margin) and the
worst 2 Hz error and passivity over the models of the uncertainty,
continuous and sampled at the loop rate (:func:`~sea_impedance.robust_analysis`).
It writes one CSV row per controller, each design's JSON (loadable by
:func:`~sea_impedance.load_design`), a Bode plot of every rendered impedance
against Z_d and an HTML page.

The rows, by ``kind``:

* ``paper``: the mixed H2/H-infinity design (:func:`design_impedance_controller`
  with the bounds it derives for this actuator and target);
* ``baseline``: the PI torque cascade with its kinematic feedforward, the PI
  cascade with the passivity rule's gains (stiffness targets), the DOB
  (:mod:`~sea_impedance.design.baselines`), each twice: with the gains a
  practitioner would pick (a torque bandwidth of half the velocity loop's,
  ``ki = 10 kp``, a Q filter at 10 Hz), and with gains tuned for the same
  specification (:func:`~sea_impedance.design.tuning.tune_baseline`);
* ``synthesis``: :func:`~sea_impedance.design_for_spec`;
* ``limit``: the best feedforward for the specification design's feedback
  (:func:`~sea_impedance.tracking_error_bound`): a lower bound on the worst
  2 Hz error of every controller with that feedback.
"""

from __future__ import annotations

import csv
import html
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DiscretizationError, InvalidParameterError, SeaImpedanceError
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.spec import ImpedanceSpec

if TYPE_CHECKING:
    from ..design.value import ImpedanceDesign

__all__ = ["ComparisonCase", "ComparisonRow", "comparison_cases", "compare_controllers",
           "row_json", "CSV_COLUMNS"]

CSV_COLUMNS = ("controller", "kind", "tracking_error_Nm", "worst_band_error_Nm",
               "peak_velocity_rad_s", "passivity_margin_deg", "worst_model_error_Nm",
               "worst_model_band_error_Nm", "worst_passivity_margin_deg",
               "worst_model_velocity_rad_s", "worst_motion_error_Nm",
               "worst_motion_error_percent", "all_stable",
               "all_passive", "order", "loop_rate_hz", "design_time_s", "design", "note")


@dataclass(frozen=True)
class ComparisonRow:
    """One controller of the comparison (NaN where a figure does not apply).

    The first figures are the nominal actuator's (:class:`~sea_impedance.analysis.metrics.DesignMetrics`);
    ``worst_model_*``, ``worst_passivity_margin_deg``, ``all_stable`` and ``all_passive`` are
    over the models of the spec's uncertainty (:func:`~sea_impedance.robust_analysis`; the 2 Hz
    error and the margin also sampled at the loop rate, the band error in continuous time);
    ``loop_rate_hz`` is :func:`~sea_impedance.loop_rate_needed` (``inf`` above 20 kHz).
    A controller that could not be made keeps its row, its figures NaN and the reason in
    ``note``. The columns of ``compare.csv`` are :data:`CSV_COLUMNS`, these fields.

    Parameters
    ----------
    controller : str
        The controller's name, e.g. ``"DOB torque control"``.
    kind : str
        ``"paper"``, ``"baseline"``, ``"synthesis"`` or ``"limit"``.
    tracking_error_Nm : float
        Nominal steady-state peak tracking error on the spec's sinusoid (2 rad at
        2 Hz by default), N·m.
    worst_band_error_Nm : float
        Nominal worst peak error over the tracking band (0-5 Hz by default), N·m.
    peak_velocity_rad_s : float
        Nominal steady-state peak velocity command, rad/s.
    passivity_margin_deg : float
        Nominal worst ``90 - |phase Z|`` over the passivity band, deg (negative:
        not passive).
    worst_model_error_Nm : float
        Worst 2 Hz peak error over the models, continuous and sampled, N·m (for
        the ``"limit"`` row, the lower bound).
    worst_model_band_error_Nm : float
        Worst band error over the models (continuous), N·m.
    worst_passivity_margin_deg : float
        Worst passivity margin over the models, continuous and sampled, deg.
    worst_model_velocity_rad_s : float
        Worst peak velocity command over the models, rad/s: on the spec's
        broadband motion when it has one, else on the sinusoid.
    worst_motion_error_Nm : float
        Worst steady-state RMS error on the spec's hand motion over the models, N·m.
    worst_motion_error_percent : float
        That error in % of the RMS desired torque on the motion (NaN when that
        torque is zero).
    all_stable, all_passive : bool or None
        Every model's loop stable, passive over the band; None where not judged.
    order : int or None
        The controller's number of states.
    loop_rate_hz : float
        The lowest loop rate that keeps the continuous-time figures, Hz (``inf``:
        none of the candidates up to 20 kHz).
    design_time_s : float
        Time to make the controller (or the bound), s.
    design : str
        The path of its saved design JSON, empty when none was written.
    note : str
        Remarks: the tuned gains and whether their constraints held, a judgment
        made in continuous time only, or why the controller was not made.

    Examples
    --------
    >>> row = ComparisonRow("DOB torque control", "baseline", tracking_error_Nm=0.0302)
    >>> row.peak_velocity_rad_s, row.all_stable
    (nan, None)
    """

    controller: str
    kind: str
    tracking_error_Nm: float
    worst_band_error_Nm: float = math.nan
    peak_velocity_rad_s: float = math.nan
    passivity_margin_deg: float = math.nan
    worst_model_error_Nm: float = math.nan
    worst_model_band_error_Nm: float = math.nan
    worst_passivity_margin_deg: float = math.nan
    worst_model_velocity_rad_s: float = math.nan
    worst_motion_error_Nm: float = math.nan
    worst_motion_error_percent: float = math.nan
    all_stable: bool | None = None
    all_passive: bool | None = None
    order: int | None = None
    loop_rate_hz: float = math.nan
    design_time_s: float = math.nan
    design: str = ""
    note: str = ""


@dataclass(frozen=True)
class ComparisonCase:
    """One target of the standard comparison: its name, the target and the spec it is judged on.

    Parameters
    ----------
    name : str
        The case's name, e.g. ``"stiffness-0.3"``.
    target : ImpedanceTarget
        The desired impedance (N·m/rad, N·m·s/rad, kg·m²).
    spec : ImpedanceSpec
        What the specification design must meet and what every controller is judged
        on.

    Examples
    --------
    >>> case = comparison_cases(SEAParameters.paper())[0]
    >>> case.name, round(case.target.K_d, 5), case.spec.max_velocity_rad_s
    ('stiffness-0.3', 0.01452, 16.9859)
    """

    name: str
    target: ImpedanceTarget
    spec: ImpedanceSpec


def comparison_cases(params: SEAParameters, *, robust: float = 0.1,
                     samples: int = 8) -> list[ComparisonCase]:
    """The paper's three stiffness cases and two damping targets, each with its spec.

    The stiffness cases (K_d = 0.3, 0.6, 0.9 K_s) cap the velocity command at the
    paper's simulated peak for that case (16.99, 9.81 and 2.42 rad/s, Section 4
    "Simulation and results"); the damping targets are B_d = b_f at 0.6 K_s and the
    paper's general case (0.9 K_s, 0.5 b_f, 0.1 J_A), with the motor's own limit.
    Every spec is :meth:`ImpedanceSpec.for_actuator
    <sea_impedance.model.spec.ImpedanceSpec.for_actuator>` with ``+-robust`` on J_A,
    b_f, K_s, K_pv, K_iv, 1 kHz with one sample of delay and ``samples`` random
    models beside the vertices.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    robust : float
        Relative half-width of the uncertainty on each dynamic parameter
        (dimensionless, 0.1 = +-10 %); default 0.1.
    samples : int
        Random models checked beside the vertices; default 8.

    Returns
    -------
    list of ComparisonCase
        ``stiffness-0.3``, ``stiffness-0.6``, ``stiffness-0.9``, ``damping-1.0bf``
        and ``general``, in that order.

    Raises
    ------
    InvalidParameterError
        If ``robust`` or ``samples`` is refused by the specification's checks.

    References
    ----------
    Yu & Zou (2017), Section 4 (the cases and their simulated peaks).

    Examples
    --------
    >>> [c.name for c in comparison_cases(SEAParameters.paper())]
    ['stiffness-0.3', 'stiffness-0.6', 'stiffness-0.9', 'damping-1.0bf', 'general']
    """
    from ..model.paper import PAPER_CASES, paper_case
    from ..model.spec import ParameterUncertainty

    uncertainty = ParameterUncertainty.uniform(robust)

    def spec(cap: float | None) -> ImpedanceSpec:
        return ImpedanceSpec.for_actuator(params, uncertainty=uncertainty,
                                          max_velocity_rad_s=cap, verification_samples=samples)
    cases = [ComparisonCase(c.name, c.target(params), spec(c.sim_max_velocity))
             for c in PAPER_CASES if c.is_stiffness]
    cases.append(ComparisonCase(
        "damping-1.0bf", ImpedanceTarget(K_d=0.6 * params.K_s, B_d=params.b_f), spec(None)))
    cases.append(ComparisonCase("general", paper_case("general").target(params), spec(None)))
    return cases


def row_json(row: ComparisonRow) -> dict[str, Any]:
    """A row as JSON-ready values: NaN as None, a loop rate above every candidate as
    ``"> 20000"``.

    Parameters
    ----------
    row : ComparisonRow
        The row.

    Returns
    -------
    dict of str to value
        Every field by name (the :data:`CSV_COLUMNS`), in the fields' units; a
        non-finite float as None, an infinite ``loop_rate_hz`` as the string
        ``"> 20000"`` (the largest candidate rate, Hz).

    Examples
    --------
    >>> import math
    >>> row = ComparisonRow("limit", "limit", math.nan, worst_model_error_Nm=0.0012,
    ...                     loop_rate_hz=math.inf)
    >>> out = row_json(row)
    >>> out["tracking_error_Nm"], out["worst_model_error_Nm"], out["loop_rate_hz"]
    (None, 0.0012, '> 20000')
    """
    from ..analysis.robust import LOOP_RATES_HZ

    out: dict[str, Any] = {}
    for k, v in asdict(row).items():
        if k == "loop_rate_hz" and v == math.inf:
            v = f"> {max(LOOP_RATES_HZ):g}"
        elif isinstance(v, float) and not math.isfinite(v):
            v = None
        out[k] = v
    return out


def _baselines(params: SEAParameters, target: ImpedanceTarget
               ) -> list[tuple[str, Callable[[], Any]]]:
    from ..design import baselines as bl

    kp = 2 * math.pi * 0.5 * params.K_pv / (2 * math.pi * params.J_A) / params.K_s
    stiffness = target.B_d == 0.0 and target.M_d == 0.0
    out: list[tuple[str, Callable[[], Any]]] = [
        ("PI cascade + feedforward",
         lambda: bl.cascade_pi(params, target, kp=kp, ki=10 * kp, feedforward=True))]
    if stiffness:
        out.append(("PI cascade, passivity-rule gains",
                    lambda: bl.cascade_passivity_rule(params, target)))
    out.append(("DOB torque control",
                lambda: bl.dob_torque(params, target, q_bandwidth_hz=10.0, kp=kp)))
    return out


def _row(name: str, kind: str, design: ImpedanceDesign, spec: ImpedanceSpec, seconds: float,
         path: Path | None) -> ComparisonRow:
    from ..analysis.robust import loop_rate_needed, robust_analysis

    m = design.metrics
    note = ""
    try:
        report = robust_analysis(design, spec=spec)
    except DiscretizationError as exc:
        # a controller too fast for the loop rate is judged in continuous time, and says so
        report = robust_analysis(design, spec=replace(spec, rate_hz=None))
        note = f"judged in continuous time only: {exc}"
    worst, _ = report.worst("tracking_error_Nm")
    motion_error, _ = report.worst("motion_error_Nm")
    return ComparisonRow(
        note=note, controller=name, kind=kind, tracking_error_Nm=m.tracking_error_Nm,
        worst_band_error_Nm=m.worst_band_error_Nm, peak_velocity_rad_s=m.peak_velocity_rad_s,
        passivity_margin_deg=m.passivity_margin_deg, worst_model_error_Nm=worst,
        worst_model_band_error_Nm=report.worst("band_error_Nm")[0],
        worst_passivity_margin_deg=report.worst("passivity_margin_deg")[0],
        worst_model_velocity_rad_s=report.worst(
            "motion_velocity_rad_s" if spec.broadband
            else "peak_velocity_rad_s")[0],
        worst_motion_error_Nm=motion_error,
        worst_motion_error_percent=100.0 * motion_error / report.motion_torque_Nm
        if report.motion_torque_Nm > 0 else math.nan,
        all_stable=report.all_stable, all_passive=report.all_passive,
        order=int(design.controller.nstates), loop_rate_hz=loop_rate_needed(design, spec),
        design_time_s=seconds,
        design=str(path) if path is not None else "")


def compare_controllers(params: SEAParameters, target: ImpedanceTarget,
                        spec: ImpedanceSpec | None = None, *, out_dir: str | Path | None = None,
                        progress: Callable[[str], None] | None = None) -> list[ComparisonRow]:
    """Design and judge the paper's, the baseline and the specification controllers.

    The rows, in order: the mixed H2/H-infinity design at the bounds it derives; the
    PI cascade with feedforward, the PI cascade with the passivity rule's gains
    (stiffness targets only) and the DOB with a practitioner's gains; the same three
    tuned for ``spec``; the specification design; and, when that was made, the limit
    of the best feedforward for its feedback. A controller that cannot be made (a package error)
    keeps its row with the reason in ``note``, and the comparison goes on. It takes a
    minute or more (the tuning and the specification design dominate).

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance.
    spec : ImpedanceSpec, optional
        What the specification design must meet and what every controller
        is judged on (hand motion, bands, loop rate, uncertainty); default
        :meth:`ImpedanceSpec.for_actuator(params)
        <sea_impedance.model.spec.ImpedanceSpec.for_actuator>`.
    out_dir : str or Path, optional
        Writes ``compare.csv``, ``designs/<controller>.json``,
        ``impedance.png`` and ``compare.html`` there (created if needed); default
        None: nothing written.
    progress : callable, optional
        Called with a line of text per step (designing, judging) of each
        controller; default None.

    Returns
    -------
    list of ComparisonRow
        One per controller, in the order above.

    Raises
    ------
    InvalidParameterError
        If ``params`` is not an :class:`~sea_impedance.SEAParameters`, ``target`` not
        an :class:`~sea_impedance.ImpedanceTarget` or ``spec`` not an
        :class:`~sea_impedance.model.spec.ImpedanceSpec`.

    See Also
    --------
    comparison_cases : The standard targets and their specs.

    References
    ----------
    Yu & Zou (2017), Section 3 (the mixed design) and Section 4 (the hand motion,
    relaxed passivity).

    Examples
    --------
    The arguments are checked before anything is designed; a full comparison is
    ``compare_controllers(params, target, spec, out_dir="compare/")``.

    >>> compare_controllers(SEAParameters.paper(), 0.6 * 0.0484)
    Traceback (most recent call last):
    ...
    sea_impedance.errors.InvalidParameterError: target must be an ImpedanceTarget, got float.
    """
    from ..analysis.limits import tracking_error_bound
    from ..design.mixed import design_impedance_controller
    from ..design.spec import design_for_spec
    from ..design.tuning import tune_baseline
    from ..design.value import make_design
    from ..model.weights import Weights

    if not isinstance(params, SEAParameters):
        raise InvalidParameterError(f"params must be SEAParameters, got {type(params).__name__}.")
    if not isinstance(target, ImpedanceTarget):
        raise InvalidParameterError(
            f"target must be an ImpedanceTarget, got {type(target).__name__}.")
    spec = spec if spec is not None else ImpedanceSpec.for_actuator(params)
    if not isinstance(spec, ImpedanceSpec):
        raise InvalidParameterError(f"spec must be an ImpedanceSpec, got {type(spec).__name__}.")
    say = progress or (lambda _m: None)
    out = Path(out_dir) if out_dir is not None else None
    weights = Weights.for_actuator(params, target)
    designs: list[tuple[str, Any]] = []
    rows: list[ComparisonRow] = []

    def saved(name: str, design: ImpedanceDesign) -> Path | None:
        if out is None:
            return None
        slug = "".join(c if c.isalnum() else "-" for c in name.lower()).strip("-")
        return design.save(out / "designs" / f"{slug}.json")

    def add(name: str, kind: str, make: Callable[[], Any]) -> Any:
        """Design and judge one contestant; one that cannot be made keeps its row, with
        the reason, and the comparison goes on."""
        say(f"{name}: designing")
        t0 = time.perf_counter()
        try:
            design = make()
        except SeaImpedanceError as exc:
            say(f"{name}: not designed ({type(exc).__name__})")
            rows.append(ComparisonRow(controller=name, kind=kind, tracking_error_Nm=math.nan,
                                      design_time_s=time.perf_counter() - t0,
                                      note=f"not designed: {exc}"))
            return None
        seconds = time.perf_counter() - t0
        say(f"{name}: judging on {len(spec.uncertainty.vertices(params)) + 1} + "
            f"{spec.verification_samples} models")
        rows.append(_row(name, kind, design, spec, seconds, saved(name, design)))
        designs.append((name, design))
        return design

    add("mixed H2/Hinf (paper's method)", "paper",
        lambda: design_impedance_controller(params, target))
    def baseline(make_controller: Callable[[], Any]) -> Callable[[], Any]:
        return lambda: make_design(params, target, weights, make_controller(), kind="baseline",
                                   solver_name="baseline", solver_status="given")
    for name, controller in _baselines(params, target):
        add(name, "baseline", baseline(controller))
    stiffness = target.B_d == 0.0 and target.M_d == 0.0
    for kind, label in (("cascade", "PI cascade + feedforward"),
                        ("passivity-rule", "PI cascade, passivity-rule gains"),
                        ("dob", "DOB torque control")):
        if kind == "passivity-rule" and not stiffness:
            continue
        tuned: list[Any] = []

        def make(kind: str = kind, tuned: list[Any] = tuned) -> Any:
            t = tune_baseline(kind, params, target, spec, weights=weights)
            tuned.append(t)
            return make_design(params, target, weights, t.controller, kind="tuned",
                               solver_name="baseline", solver_status="tuned")
        if add(f"{label}, tuned for the spec", "baseline", make) is None:
            continue
        gains = ", ".join(f"{k} {v:.4g}" for k, v in tuned[0].gains.items())
        note = f"tuned ({gains}); its constraints " + (
            "held" if tuned[0].feasible else f"missed by {tuned[0].violation:.3g}")
        rows[-1] = replace(rows[-1], note="; ".join(n for n in (note, rows[-1].note) if n))
    spec_design = add("specification design", "synthesis",
                      lambda: design_for_spec(params, target, spec, weights=weights))
    if spec_design is not None:
        say("limit: best feedforward for the specification design's feedback")
        bound = tracking_error_bound(params, target, spec, feedback=spec_design)
        rows.append(ComparisonRow(
            controller="limit: best feedforward for that feedback", kind="limit",
            tracking_error_Nm=math.nan, worst_model_error_Nm=bound.bound_Nm,
            design_time_s=bound.time_s,
            note="lower bound on the worst 2 Hz error over the design models"))
    if out is not None:
        _write(out, rows, designs, target)
    return rows


def _write(out: Path, rows: list[ComparisonRow], designs: list[tuple[str, Any]],
           target: ImpedanceTarget) -> None:
    from ..analysis.frequency import impedance_response
    from ..report.figures import save_figure
    from ..report.plots import bode, bode_axes

    out.mkdir(parents=True, exist_ok=True)
    with open(out / "compare.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})
    f = np.logspace(-1, 2, 400)
    fig, ax_mag, ax_ph = bode_axes(None)
    curves = []
    for i, (name, design) in enumerate(designs):
        resp = impedance_response(design, frequency_hz=f)
        if i == 0:
            curves.append(("desired $Z_d$", resp.Z_d, {"ls": "--", "lw": 2.0, "color": "k"}))
        curves.append((name, resp.Z, {"lw": 1.3}))
    bode(ax_mag, ax_ph, f, curves, (0.0, 5.0))
    ax_mag.set_title(f"rendered impedance; K_d {target.K_d:.3g} Nm/rad, B_d {target.B_d:.3g} "
                     f"Nm s/rad, M_d {target.M_d:.3g} kg m^2", fontsize=9)
    save_figure(fig, out / "impedance.png")

    def cell(v: Any) -> str:
        if isinstance(v, float):
            return "–" if math.isnan(v) else f"{v:.4g}"
        return html.escape("–" if v is None or v == "" else str(v))
    head = "".join(f"<th>{html.escape(c)}</th>" for c in CSV_COLUMNS if c != "design")
    body = "".join("<tr>" + "".join(f"<td>{cell(getattr(r, c))}</td>" for c in CSV_COLUMNS
                                    if c != "design") + "</tr>" for r in rows)
    (out / "compare.html").write_text(
        "<!doctype html><html><head><meta charset='utf-8'><title>sea-impedance compare</title>"
        "<style>td,th{padding:2px 8px;border-bottom:1px solid #ccc}</style></head><body>"
        "<h1>Controllers side by side</h1><p>2 Hz errors for 2 rad of hand motion (Nm); "
        "worst over 0-5 Hz on the nominal actuator; worst model over the uncertainty, "
        "continuous and sampled at the loop rate.</p>"
        f"<table><tr>{head}</tr>{body}</table>"
        "<p><img src='impedance.png' alt='rendered impedance of every controller'></p>"
        "</body></html>\n", encoding="utf-8")
