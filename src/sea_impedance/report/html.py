"""A self-contained HTML report: definitions, the tables beside the paper, captioned figures.

The report is written from the ``results.json`` payload of
:func:`~sea_impedance.workflows.reproduce.reproduce_paper`; the PNG figures are
embedded as data URIs, each with a caption saying what it shows and how to
read it.

References
----------
Yu and Zou (2017), Section 4.1 (simulation: max tracking error and max
control input of the stiffness cases), Section 4.2 (relaxed passivity below
5 Hz), Section 4.3 (experiment, the only figures of the general case),
eq. (4) (rendered impedance), eq. (15)-(16) (the bounds gamma_e, gamma_u).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import InvalidParameterError
from ..model.paper import RELAXED_PASSIVITY_BAND_HZ

__all__ = ["write_report", "MIN_CAPTION_CHARS"]

MIN_CAPTION_CHARS = 60
"""Shortest figure caption accepted: a sentence on what the figure shows and how to read it."""

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 4px 8px; text-align: right; }
th { background: #eee; } td:first-child, th:first-child { text-align: left; }
.fail { color: #b00; font-weight: bold; } .ok { color: #070; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
figure { margin: 2em 0; } figcaption { font-size: 0.9em; color: #333; max-width: 60em; }
dt { font-weight: bold; margin-top: 0.6em; } dd { margin-left: 1.5em; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
"""


def _num(x: Any, spec: str = ".4g") -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return f'<span class="{"ok" if x else "fail"}">{x}</span>'
    return format(float(x), spec)


def _row(cells: Sequence[str], tag: str = "td") -> str:
    return "<tr>" + "".join(f"<{tag}>{c}</{tag}>" for c in cells) + "</tr>"


def _paper_values(paper: dict[str, Any]) -> tuple[Any, Any, str]:
    """The paper's max error and max velocity of a case, and whether from simulation."""
    if paper["sim_max_error_Nm"] is not None:
        return paper["sim_max_error_Nm"], paper["sim_max_velocity_rad_s"], \
            "simulation (Sec. 4.1, Fig. 6)"
    return paper["exp_max_error_Nm"], paper["exp_max_velocity_rad_s"], \
        "experiment (Sec. 4.3, Fig. 8)"


def _definitions(f_max: float, payload: dict[str, Any]) -> str:
    motion = payload.get("hand_motion", {})
    seconds = motion.get("simulated_s")
    run = f"a {seconds:g} s" if isinstance(seconds, int | float) else "a"
    return f"""<dl>
<dt>f<sub>max</sub> = {f_max:g} Hz</dt>
<dd>The upper edge of the relaxed-passivity band. The paper (Section 4.2) argues that human
arm motion stays below about {RELAXED_PASSIVITY_BAND_HZ:g} Hz and therefore asks the rendered
impedance Z<sub>a</sub>(j&omega;) = &tau;<sub>L</sub> / (&minus;j&omega; &phi;<sub>L</sub>)
(eq. 4) to be passive &mdash; closed loop stable and phase of Z<sub>a</sub> within
&plusmn;90&deg;, i.e. Re Z<sub>a</sub> &ge; 0 &mdash; only for 0 &le; f &le; f<sub>max</sub>.
It does not check passivity above f<sub>max</sub>.</dd>
<dt>passive 0&ndash;f<sub>max</sub></dt>
<dd>The paper's relaxed passivity: True when the closed loop is stable and the phase of
Z<sub>a</sub> stays within &plusmn;90&deg; at every frequency up to f<sub>max</sub>
(within 10<sup>&minus;6</sup>&deg; of round-off).</dd>
<dt>full band</dt>
<dd>Passivity in Colgate's full sense: the same condition at every frequency of the grid (from
10<sup>&minus;4</sup> Hz to two decades beyond the fastest closed-loop pole). <b>full band:
False</b> means the rendered impedance is <em>not</em> passive at every frequency: somewhere
above f<sub>max</sub> its phase leaves &plusmn;90&deg; (the failing bands are listed under
"Passivity margins"), so there the actuator can return energy to an environment that excites
it. The paper claims only relaxed passivity (0&ndash;f<sub>max</sub>), so False here is
expected; a False in the 0&ndash;f<sub>max</sub> column would contradict the paper.</dd>
<dt>passivity margin</dt>
<dd>90&deg; &minus; |phase Z<sub>a</sub>(j&omega;)|: the degrees of phase left before
&plusmn;90&deg;, the worst over a band. Positive: passive with room to spare; about 0: on the
boundary (a pure spring K<sub>d</sub>/s sits at exactly &minus;90&deg;, so a rendered
stiffness has a margin near 0 towards 0 Hz); negative: not passive there.</dd>
<dt>&gamma;<sub>e</sub>, &gamma;<sub>u</sub>: asked and verified</dt>
<dd>The bounds given to the synthesis on the H&infin; norm of the weighted error channel
(eq. 15) and the H2 norm of the weighted motor-effort channel (eq. 16), beside the norms
recomputed on the closed loop independently of the LMI solver (Hamiltonian H&infin;, Gramian
H2). "-" as asked: no bound was given (the general case minimizes its H&infin; norm).</dd>
<dt>max error, max velocity (ours)</dt>
<dd>Worst |&tau;<sub>d</sub> &minus; &tau;<sub>L</sub>| (Nm) and worst velocity command
|&omega;<sub>d</sub>| (rad/s, the paper's "control input") over the steady state of
{run} simulation of the hand motion &phi;<sub>L</sub> = 2 sin(2&pi;&middot;2 t) rad.
The design metrics below are the same quantities computed exactly from the frequency
response of the linear loop.</dd>
<dt>paper max error (Nm), paper max velocity (rad/s)</dt>
<dd>The paper's figures for the case: from its simulation (Section 4.1) for the stiffness
cases, from its experiment (Section 4.3) for the general case, which it did not simulate; the
"paper source" column says which.</dd>
</dl>"""


def _table(cases: list[dict[str, Any]]) -> str:
    cols = ["case", "K<sub>d</sub> (Nm/rad)", "B<sub>d</sub> (Nm&middot;s/rad)",
            "M<sub>d</sub> (kg&middot;m&sup2;)", "&gamma;<sub>e</sub> asked", "H&infin; verified",
            "&gamma;<sub>u</sub> asked", "H2 verified", "max error (Nm)",
            "paper max error (Nm)", "max velocity (rad/s)", "paper max velocity (rad/s)",
            "paper source", "passive 0&ndash;f<sub>max</sub>", "full band"]
    rows = [_row(cols, "th")]
    for c in cases:
        p_err, p_vel, source = _paper_values(c["paper"])
        rows.append(_row([html.escape(c["name"]), _num(c["K_d"]), _num(c["B_d"]), _num(c["M_d"]),
                          _num(c["gamma_e_asked"]), _num(c["hinf_norm"]),
                          _num(c["gamma_u_asked"]), _num(c["h2_norm"]),
                          _num(c["max_tracking_error_Nm"]), _num(p_err),
                          _num(c["max_motor_velocity_rad_s"]), _num(p_vel), source,
                          _num(c["passive_in_band"]), _num(c["passive_full_band"])]))
    return "<table>" + "\n".join(rows) + "</table>"


def _bands(bands: list[list[float]]) -> str:
    return ", ".join(f"{lo:.4g}&ndash;{hi:.4g} Hz" for lo, hi in bands) or "none"


def _passivity_table(cases: list[dict[str, Any]], f_max: float) -> str:
    cols = ["case", "stable", f"worst margin 0&ndash;{f_max:g} Hz (deg)", "at (Hz)",
            "worst margin, full band (deg)", "at (Hz)", "not passive in (margin &lt; 0)",
            "passive 0&ndash;f<sub>max</sub>", "full band"]
    rows = [_row(cols, "th")]
    for c in cases:
        p = c["passivity"]
        rows.append(_row([html.escape(c["name"]), _num(p["stable"]),
                          _num(p["band_worst_margin_deg"]), _num(p["band_worst_frequency_hz"]),
                          _num(p["full_band_worst_margin_deg"]),
                          _num(p["full_band_worst_frequency_hz"]),
                          _bands(p["failing_bands_hz"]), _num(c["passive_in_band"]),
                          _num(c["passive_full_band"])]))
    return "<table>" + "\n".join(rows) + "</table>"


def _metrics_table(cases: list[dict[str, Any]]) -> str:
    bands = {c["design_metrics"]["band_hz"] for c in cases if c.get("design_metrics")}
    band = f"0&ndash;{bands.pop():g} Hz" if len(bands) == 1 else "0&ndash;band"
    cols = ["case", "tracking error (Nm)", "of desired torque (%)", "desired torque (Nm)",
            f"worst error {band} (Nm)", "at (Hz)", "peak velocity command (rad/s)",
            "velocity limit (rad/s)", "passivity margin (deg)", "at (Hz)", "warnings"]
    rows = [_row(cols, "th")]
    for c in cases:
        m = c.get("design_metrics")
        if m is None:
            rows.append(_row([html.escape(c["name"])] + ["-"] * (len(cols) - 1)))
            continue
        warnings = "; ".join(html.escape(w) for w in m["warnings"]) or "none"
        rows.append(_row([html.escape(c["name"]), _num(m["tracking_error_Nm"]),
                          _num(m["tracking_error_percent"], ".3g"), _num(m["desired_torque_Nm"]),
                          _num(m["worst_band_error_Nm"]), _num(m["worst_band_error_frequency_hz"]),
                          _num(m["peak_velocity_rad_s"]), _num(m["velocity_limit_rad_s"]),
                          _num(m["passivity_margin_deg"]),
                          _num(m["passivity_worst_frequency_hz"]), warnings]))
    return "<table>" + "\n".join(rows) + "</table>"


def _robust_section(cases: list[dict[str, Any]]) -> str:
    """The robust check and the coupled stability with human limbs, for the cases that carry
    them (``design_metrics["robust"]``, ``coupled_stability``); empty when none does."""
    robust: list[tuple[str, dict[str, Any]]] = [
        (c["name"], c["design_metrics"]["robust"]) for c in cases
        if (c.get("design_metrics") or {}).get("robust")]
    coupled = [(c["name"], c["coupled_stability"]) for c in cases if c.get("coupled_stability")]
    if not robust and not coupled:
        return ""
    parts = ["<h2>Robustness and coupled stability</h2>"]
    if robust:
        parts.append("<p>The design checked on every model of the actuator's uncertainty (the "
                     "nominal actuator, the box vertices and random interior points), in "
                     "continuous time and at the loop rate: worst case over the models.</p>")
        cols = ["case", "models", "all stable", "all passive", "worst tracking error (Nm)",
                "worst velocity command (rad/s)", "worst passivity margin (deg)"]
        rows = [_row(cols, "th")] + [_row([
            html.escape(name), str(r["models"]), _num(r["all_stable"]), _num(r["all_passive"]),
            _num(r["worst_tracking_error_Nm"]), _num(r["worst_peak_velocity_rad_s"]),
            _num(r["worst_passivity_margin_deg"])]) for name, r in robust]
        parts.append("<table>" + "\n".join(rows) + "</table>")
    if coupled:
        parts.append("<p>The rendered impedance held by a human limb M<sub>h</sub>s&sup2; + "
                     "B<sub>h</sub>s + K<sub>h</sub> at the actuator's joint, over a grid of limb "
                     "parameters and the models: the largest real part of the coupled loop's "
                     "poles (negative: stable) and the smallest damping ratio, with the limb "
                     "where each occurs.</p>")
        cols = ["case", "cases checked", "all stable", "worst max real part (1/s)", "at limb",
                "worst damping ratio", "at limb", "limb ranges"]

        def limb(d: dict[str, float]) -> str:
            return (f"M<sub>h</sub>={d['M_h']:.3g}, B<sub>h</sub>={d['B_h']:.3g}, "
                    f"K<sub>h</sub>={d['K_h']:.3g}")

        rows = [_row(cols, "th")]
        for name, c in coupled:
            ranges = c.get("limbs") or {}
            rows.append(_row([
                html.escape(name), str(c["cases"]), _num(c["all_stable"]),
                _num(c["worst_max_real_part"]), limb(c["worst_max_real_part_limb"]),
                _num(c["worst_min_damping_ratio"]), limb(c["worst_min_damping_ratio_limb"]),
                html.escape(ranges.get("source", "given"))]))
        parts.append("<table>" + "\n".join(rows) + "</table>")
    return "\n".join(parts)


def _comparison_section(path: Path, comparisons: list[dict[str, Any]]) -> str:
    """Every controller side by side per target (``payload["comparison"]``, written by
    :func:`~sea_impedance.workflows.reproduce.reproduce_paper` from
    :func:`~sea_impedance.workflows.compare.compare_controllers`); empty without it."""
    if not comparisons:
        return ""
    parts = [
        "<h2>Side by side: the paper's design, today's baselines, the specification design</h2>",
        "<p>For each target, every controller judged the same way: the 2 Hz error of the 2 rad "
        "hand motion on the nominal actuator and on the worst model of the uncertainty "
        "(continuous and sampled at the loop rate with its delay), the worst error over the "
        "tracking band (nominal, and worst model in continuous time), the peak velocity command, "
        "the smallest passivity margin over the models, the controller's order, the lowest loop "
        "rate at which it keeps its continuous figures (stable, passive, error and velocity "
        "within 20 %) and the time to design it. The limit row is the best feedforward for the "
        "specification design's feedback: no controller with that feedback does better on the "
        "worst model.</p>"]
    cols = ["controller", "kind", "2 Hz error (Nm)", "worst model (Nm)", "0-5 Hz error (Nm)",
            "0-5 Hz, worst model (Nm)", "peak velocity (rad/s)", "worst passivity margin (deg)",
            "passive on every model", "order", "loop rate needed (Hz)", "design time (s)"]
    keys = ["tracking_error_Nm", "worst_model_error_Nm", "worst_band_error_Nm",
            "worst_model_band_error_Nm", "peak_velocity_rad_s", "worst_passivity_margin_deg",
            "all_passive", "order", "loop_rate_hz", "design_time_s"]
    for c in comparisons:
        t = c["target"]
        parts.append(f"<h3>{html.escape(c['case'])}: K<sub>d</sub> = {t['K_d']:.4g} Nm/rad, "
                     f"B<sub>d</sub> = {t['B_d']:.4g} Nm s/rad, M<sub>d</sub> = {t['M_d']:.4g} "
                     f"kg m&sup2;; {html.escape(c['spec'])}</h3>")
        rows = [_row(cols, "th")]
        for r in c["rows"]:
            rows.append(_row([html.escape(r["controller"]), html.escape(r["kind"])]
                             + [html.escape(r[k]) if isinstance(r[k], str) else _num(r[k])
                                for k in keys]))
        parts.append("<table>" + "\n".join(rows) + "</table>")
        notes = [f"{html.escape(r['controller'])}: {html.escape(r['note'])}"
                 for r in c["rows"] if r.get("note")]
        if notes:
            parts.append("<ul>" + "".join(f"<li>{n}</li>" for n in notes) + "</ul>")
        data = base64.b64encode((path.parent / c["figure"]).read_bytes()).decode("ascii")
        parts.append(
            f"<figure><img alt='{html.escape(c['figure'])}' src='data:image/png;base64,{data}'>"
            f"<figcaption><b>{html.escape(c['figure'])}.</b> The impedance every controller "
            f"renders for {html.escape(c['case'])} on the nominal actuator (solid) against the "
            "desired Z<sub>d</sub> (dashed): magnitude and phase over frequency; the shaded band "
            "is the passivity band, where the phase must stay within &plusmn;90&deg;. The "
            f"controllers' designs are in <code>{html.escape(str(Path(c['figure']).parent))}"
            "/designs/</code>.</figcaption></figure>")
    return "\n".join(parts)


def _full_band_note(cases: list[dict[str, Any]], f_max: float) -> str:
    failing = [c for c in cases if not c["passive_full_band"]]
    if not failing:
        return "<p>Every case is passive over the full band as well.</p>"
    names = ", ".join(html.escape(c["name"]) for c in failing)
    return (f"<p><b>full band: False</b> ({names}) means the rendered impedance is not passive "
            "at every frequency: its phase leaves &plusmn;90&deg; somewhere above "
            f"f<sub>max</sub> = {f_max:g} Hz (see the failing bands under Passivity margins). The "
            "paper asks passivity only in 0&ndash;f<sub>max</sub> (relaxed passivity, Section "
            "4.2), which the column passive 0&ndash;f<sub>max</sub> checks.</p>")


def _figures(path: Path, figure_files: list[str], captions: dict[str, str]) -> list[str]:
    parts = []
    for name in figure_files:
        caption = captions.get(name, "")
        if len(caption.strip()) < MIN_CAPTION_CHARS:
            raise InvalidParameterError(
                f"figure {name!r} has no caption (got {caption!r:.60}); give payload"
                f"['figure_captions'][{name!r}] a sentence of at least {MIN_CAPTION_CHARS} "
                "characters on what it shows and how to read it.")
        data = base64.b64encode((path.parent / name).read_bytes()).decode("ascii")
        parts.append(f"<figure><img alt='{html.escape(name)}' src='data:image/png;base64,{data}'>"
                     f"<figcaption><b>{html.escape(name)}.</b> {html.escape(caption)}"
                     "</figcaption></figure>")
    return parts


def write_report(path: Path, *, table: str, payload: dict[str, Any],
                 figure_files: list[str]) -> Path:
    """Write ``report.html`` next to the figures it embeds (as data URIs).

    Parameters
    ----------
    path : Path
        The HTML file to write; the figures are read from its folder.
    table : str
        The console table (:func:`~sea_impedance.workflows.reproduce.format_table`), shown verbatim.
    payload : dict
        The ``results.json`` content: ``cases`` (each with ``passivity`` and
        ``design_metrics``, whose ``robust`` block and an optional
        ``coupled_stability`` (:meth:`CoupledStabilityReport.to_dict`) add a
        section on robustness), optionally ``general_case``,
        ``relaxed_passivity_band_hz``, ``figure_captions`` (file name to
        caption) and ``comparison`` (per target: ``case``, ``target``, ``spec``,
        ``rows`` of :class:`~sea_impedance.workflows.compare.ComparisonRow` as dicts
        and ``figure``, the path of its impedance plot relative to ``path``'s
        folder), which adds the side-by-side section.
    figure_files : list of str
        PNG files in ``path``'s folder, embedded in this order.

    Returns
    -------
    pathlib.Path
        ``path``, written (UTF-8).

    Raises
    ------
    InvalidParameterError
        When a figure has no caption of at least :data:`MIN_CAPTION_CHARS`
        characters in ``payload["figure_captions"]``.

    References
    ----------
    Yu and Zou (2017), Sections 4.1-4.3, eq. (4) and (15)-(16).

    Examples
    --------
    An empty payload still gives the definitions and the (empty) tables:

    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_report(Path(tmp) / "report.html", table="(no cases)",
    ...                        payload={"cases": []}, figure_files=[])
    ...     page = out.read_text(encoding="utf-8")
    >>> out.name, "<h2>Definitions</h2>" in page, page.count("<table>")
    ('report.html', True, 3)
    """
    path = Path(path)
    cases = payload["cases"]
    f_max = float(payload.get("relaxed_passivity_band_hz", RELAXED_PASSIVITY_BAND_HZ))
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<title>sea-impedance: reproduction of Yu &amp; Zou (2017)</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>Impedance control of a cable-driven SEA with mixed H2/H&infin; synthesis "
        "&mdash; reproduction</h1>",
        f"<p>{html.escape(payload.get('paper', ''))}. Hand motion &phi;<sub>L</sub> = "
        "2 sin(2&pi;&middot;2 t) rad; time histories show the steady state. Norms are recomputed "
        "independently of the LMI solver (Hamiltonian H&infin;, Gramian H2). Paper figures: "
        "simulation for the stiffness cases, experiment for the general case (not simulated in "
        "the paper).</p>",
        "<h2>Definitions</h2>",
        _definitions(f_max, payload),
        "<h2>Results beside the paper</h2>",
        _table(cases),
        _full_band_note(cases, f_max),
        "<h2>Passivity margins</h2>",
        "<p>Degrees of phase left before &plusmn;90&deg; (90&deg; &minus; |phase Z<sub>a</sub>|), "
        f"the worst inside the relaxed band 0&ndash;{f_max:g} Hz and over the full band, and the "
        "frequencies where the rendered impedance is not passive. A margin near 0&deg; at the "
        "lowest frequency of the grid is the spring itself: K<sub>d</sub>/s has a phase of "
        "exactly &minus;90&deg;, and a rendered stiffness tends to it as f &rarr; 0.</p>",
        _passivity_table(cases, f_max),
        "<h2>Design metrics</h2>",
        "<p>Steady state of the hand motion 2 rad at 2 Hz computed exactly from the frequency "
        "response of the linear closed loop (no simulation): the tracking error, absolute and "
        "relative to the desired torque; the worst error of a 2 rad motion at any frequency of "
        "the band; the peak velocity command against the motor limit; the passivity margin over "
        "the relaxed band.</p>",
        _metrics_table(cases),
        _robust_section(cases),
        _comparison_section(path, list(payload.get("comparison", []))),
    ]
    general = payload.get("general_case")
    if general:
        parts += [
            "<h2>The general impedance case</h2>",
            f"<p>{html.escape(general['explanation'])}</p>",
            f"<p>With the paper's weights: <code>{html.escape(general['paper_weights_error'])}"
            "</code></p>",
            f"<p>Adjustment: W<sub>e</sub> multiplied by a low-pass of order "
            f"{general['we_rolloff_order']} at {general['we_rolloff_cutoff_hz']:g} Hz, chosen "
            "by the sweep below (smallest steady-state error within the velocity limit).</p>",
            "<table><tr><th>cutoff (Hz)</th><th>H&infin; reached</th><th>H2</th>"
            "<th>max error (Nm)</th><th>max velocity (rad/s)</th></tr>",
        ]
        for s in general["sweep"]:
            parts.append(f"<tr><td>{s['cutoff_hz']:g}</td><td>{_num(s['gamma_e'])}</td>"
                         f"<td>{_num(s['h2_norm'])}</td><td>{_num(s['max_tracking_error'])}</td>"
                         f"<td>{_num(s['max_velocity'])}</td></tr>")
        parts.append("</table>")
    parts.append("<h2>Figures</h2>")
    parts += _figures(path, list(figure_files), dict(payload.get("figure_captions", {})))
    parts += ["<h2>Console table</h2>", f"<pre>{html.escape(table)}</pre>", "</body></html>"]
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
