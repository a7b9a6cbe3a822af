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
    """One target of the standard comparison: its name, the target and the spec it is judged on."""

    name: str
    target: ImpedanceTarget
    spec: ImpedanceSpec


def comparison_cases(params: SEAParameters, *, robust: float = 0.1,
                     samples: int = 8) -> list[ComparisonCase]:
    """The paper's three stiffness cases and two damping targets, each with its spec.

    The stiffness cases (K_d = 0.3, 0.6, 0.9 K_s) cap the velocity command at the
    paper's simulated peak for that case (Table 2 of Yu and Zou 2017); the damping
    targets are B_d = b_f at 0.6 K_s and the paper's general case (0.9 K_s,
    0.5 b_f, 0.1 J_A), with the motor's own limit. Every spec has
    ``+-robust`` on J_A, b_f, K_s, K_pv, K_iv, 1 kHz with one sample of delay and
    ``samples`` random models beside the vertices.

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
    ``"> 20000"``."""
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
            "motion_velocity_rad_s" if spec.motion_band_hz is not None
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

    Parameters
    ----------
    params, target : SEAParameters, ImpedanceTarget
        The actuator and the desired impedance.
    spec : ImpedanceSpec, optional
        What the specification design must meet and what every controller
        is judged on (hand motion, bands, loop rate, uncertainty); default
        :class:`ImpedanceSpec`.
    out_dir : path, optional
        Writes ``compare.csv``, ``designs/<controller>.json``,
        ``impedance.png`` and ``compare.html`` there.
    progress : callable, optional
        Called with a line of text per controller.

    Returns
    -------
    list of ComparisonRow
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
