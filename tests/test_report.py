"""Tests of the report layer as a control engineer reads it.

``analyze_design``: the files it writes, a hand-motion figure of 2-3 periods of the
steady state (not the whole 40 s run), titles naming the case, the controller's
own Bode plot and the velocity channel. ``write_report``: f_max and "full band"
defined, the passivity margins equal to those of
:func:`~sea_impedance.analysis.passivity` recomputed here, the design metrics,
labelled paper columns with their source (simulation or experiment), and a
caption under every figure. The report is built from the session's paper
designs, without running ``reproduce_paper`` (about 140 s).
"""

from __future__ import annotations

import dataclasses
import re
from html.parser import HTMLParser

import matplotlib.image as mpimg
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.analysis.frequency import passivity
from sea_impedance.analysis.simulation import simulate
from sea_impedance.errors import InvalidParameterError
from sea_impedance.loop import closed_loop_physical
from sea_impedance.model.motion import Sinusoid
from sea_impedance.report.analysis_report import ANALYSIS_FIGURES, analysis_figures, analyze_design
from sea_impedance.report.html import MIN_CAPTION_CHARS, write_report
from sea_impedance.workflows.reproduce import (
    SIM_DURATION_S,
    _case_json,
    _case_outcome,
    _payload,
    _write_figures,
    format_table,
)

P = si.PAPER_PLATFORM
F_MAX = 5.0


# --------------------------------------------------------------------------- analyze


@pytest.fixture(scope="module")
def analyzed(paper_designs, tmp_path_factory):
    """``analyze_design`` of the paper's K_d = 0.6 K_s design, its figures and text."""
    design = paper_designs["stiffness-0.6"][3]
    out = tmp_path_factory.mktemp("analysis")
    text = analyze_design(design, out_dir=out)
    sim = simulate(design, Sinusoid(), duration=40.0)
    return design, out, text, analysis_figures(design, sim)


def _titles(fig) -> str:
    return "\n".join([ax.get_title() for ax in fig.get_axes()]
                     + [sub.get_suptitle() for sub in fig.subfigs] + [fig.get_suptitle()])


def test_analyze_writes_every_figure(analyzed):
    _design, out, text, figures = analyzed
    assert tuple(figures) == ANALYSIS_FIGURES
    assert ANALYSIS_FIGURES == ("impedance.png", "hand_motion.png", "controller_bode.png",
                                "velocity_channel.png")
    for name in ANALYSIS_FIGURES:
        image = mpimg.imread(str(out / name))
        assert image.shape[0] > 400 and float(np.var(image[..., :3])) > 1e-3, name
        assert str(out / name) in text
    assert "f_max = 5 Hz" in text


def test_hand_motion_shows_two_to_three_periods_of_the_steady_state(analyzed):
    _design, _out, _text, figures = analyzed
    ax_tau, ax_vel = figures["hand_motion.png"].get_axes()
    for ax in (ax_tau, ax_vel):
        lo, hi = ax.get_xlim()
        periods = (hi - lo) * 2.0                        # the paper's motion is 2 Hz
        assert 2.0 <= periods <= 3.0, (lo, hi)
        assert hi == pytest.approx(40.0)                 # the end of the 40 s run
        for line in ax.get_lines():
            t = np.asarray(line.get_xdata(), dtype=float)
            if t.size > 2:                               # data, not the limit lines
                assert t.min() >= lo - 1e-9 and t.max() <= hi + 1e-9
    assert "2.5 periods" in ax_tau.get_title() and "steady state" in ax_tau.get_title()


def test_every_analysis_title_names_the_case_and_bounds(analyzed):
    design, _out, _text, figures = analyzed
    for name, fig in figures.items():
        titles = _titles(fig)
        assert f"$K_d$ = {design.target.K_d:.4g} Nm/rad" in titles, name     # 0.02904
        assert "$B_d$ = 0 Nm·s/rad" in titles and "$M_d$ = 0 kg·m²" in titles, name
        assert "asked 0.033" in titles and f"verified {design.hinf_norm:.4g}" in titles, name
        assert "asked 29.9" in titles and f"verified {design.h2_norm:.4g}" in titles, name


def test_analysis_controller_bode_is_the_controllers_response(analyzed):
    design, _out, _text, figures = analyzed
    mag, phase = figures["controller_bode.png"].get_axes()
    assert mag.get_xscale() == "log" and "(rad/s)/Nm" in mag.get_ylabel()
    assert phase.get_xlabel() == "frequency (Hz)"
    K = design.controller
    A, B, C, D = (np.asarray(m, dtype=float) for m in (K.A, K.B, K.C, K.D))
    for column, word in ((0, "tau_L"), (1, "matching error")):
        line = next(ln for ln in mag.get_lines() if word in ln.get_label())
        f = np.asarray(line.get_xdata(), dtype=float)
        k = int(np.flatnonzero(f == 2.0)[0])
        s = 2j * np.pi * 2.0
        K_2Hz = C[0] @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B[:, column]) + D[0, column]
        assert line.get_ydata()[k] == pytest.approx(20 * np.log10(abs(K_2Hz)), rel=1e-9)


def test_analysis_velocity_channel_against_the_limit(analyzed):
    design, _out, _text, figures = analyzed
    (ax,) = figures["velocity_channel.png"].get_axes()
    marker = next(ln for ln in ax.get_lines() if ln.get_marker() == "o")
    limit = next(ln for ln in ax.get_lines() if ln.get_linestyle() == "--")
    # 2 rad at 2 Hz: the point's height times 2 rad is the peak velocity command,
    # 8.85 rad/s for this design (DesignMetrics, checked against simulation in test_metrics).
    assert 2.0 * marker.get_ydata()[0] == pytest.approx(design.metrics.peak_velocity_rad_s,
                                                        rel=1e-9)
    assert limit.get_ydata()[0] == pytest.approx(design.params.velocity_limit / 2.0)
    assert "44 rad/s" in limit.get_label() and "2 rad at 2 Hz" in marker.get_label()


# --------------------------------------------------------------------------- HTML report


class _Doc(HTMLParser):
    """The tables (rows of cell texts) and figures (image, caption text) of a page."""

    def __init__(self):
        super().__init__()
        self.tables: list[list[list[str]]] = []
        self.figures: list[dict[str, str]] = []
        self._cell: list[str] | None = None
        self._caption: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "figure":
            self.figures.append({"img": "", "caption": ""})
        elif tag == "img" and self.figures:
            self.figures[-1]["img"] = dict(attrs).get("alt", "")
        elif tag == "figcaption":
            self._caption = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "figcaption" and self._caption is not None:
            self.figures[-1]["caption"] = "".join(self._caption).strip()
            self._caption = None

    def handle_data(self, data):
        for sink in (self._cell, self._caption):
            if sink is not None:
                sink.append(data)


@pytest.fixture(scope="module")
def report(paper_designs, tmp_path_factory):
    """The HTML report of the three stiffness cases, built as ``reproduce_paper`` builds it."""
    out = tmp_path_factory.mktemp("report")
    outcomes = [_case_outcome(case, P, target, weights, result, case.gamma_e, case.gamma_u,
                              F_MAX)
                for case, target, weights, result in paper_designs.values()]
    payload = _payload(outcomes, None, P, F_MAX)
    payload["figures"], payload["figure_captions"] = _write_figures(outcomes, None, P, out)
    table = format_table(outcomes, band_hz=F_MAX)
    path = write_report(out / "report.html", table=table, payload=payload,
                        figure_files=payload["figures"])
    doc = _Doc()
    text = path.read_text(encoding="utf-8")
    doc.feed(text)
    return outcomes, payload, table, text, doc, out


def _table_with(doc: _Doc, header: str) -> list[list[str]]:
    return next(t for t in doc.tables if any(header in cell for cell in t[0]))


def _row(table: list[list[str]], name: str) -> dict[str, str]:
    """The row of a case as {header: cell}; repeated headers ("at (Hz)") get a suffix."""
    header, seen = [], {}
    for h in table[0]:
        seen[h] = seen.get(h, 0) + 1
        header.append(h if seen[h] == 1 else f"{h} #{seen[h]}")
    return dict(zip(header, next(r for r in table[1:] if r[0] == name), strict=True))


def test_report_defines_f_max_and_full_band(report):
    _outcomes, _payload_, _table, text, _doc, _out = report
    assert "<dt>f<sub>max</sub> = 5 Hz</dt>" in text
    assert "upper edge of the relaxed-passivity band" in text
    assert "Section 4.2" in text and "only for 0 &le; f &le; f<sub>max</sub>" in text
    assert "<b>full band: False</b>" in text
    assert "<em>not</em> passive at every frequency" in text
    # The stiffness-0.3 and -0.6 designs are not passive above 5 Hz, so the note names them.
    note = re.search(r"<p><b>full band: False</b> \(([^)]*)\)", text)
    assert note is not None and "stiffness-0.3" in note.group(1)


def test_report_passivity_margins_equal_passivity(report):
    outcomes, _payload_, _table, _text, doc, _out = report
    table = _table_with(doc, "worst margin, full band (deg)")
    for o in outcomes:
        pas = passivity(closed_loop_physical(o.result), f_max_hz=F_MAX)
        row = _row(table, o.case.name)
        assert row["worst margin 0–5 Hz (deg)"] == f"{pas.band_worst_margin_deg:.4g}"
        assert row["at (Hz)"] == f"{pas.band_worst_frequency_hz:.4g}"
        assert row["worst margin, full band (deg)"] == f"{pas.worst_margin_deg:.4g}"
        assert row["at (Hz) #2"] == f"{pas.worst_frequency_hz:.4g}"
        bands = ", ".join(f"{a:.4g}–{b:.4g} Hz" for a, b in pas.failing_bands_hz) or "none"
        assert row["not passive in (margin < 0)"] == bands
        assert row["full band"] == str(pas.passive)
        assert row["passive 0–fmax"] == str(pas.relaxed_passive) == "True"


def test_report_shows_the_design_metrics(report):
    outcomes, _payload_, _table, _text, doc, _out = report
    table = _table_with(doc, "peak velocity command (rad/s)")
    for o in outcomes:
        m = o.result.metrics
        row = _row(table, o.case.name)
        assert row["tracking error (Nm)"] == f"{m.tracking_error_Nm:.4g}"
        assert row["of desired torque (%)"] == f"{m.tracking_error_percent:.3g}"
        assert row["worst error 0–5 Hz (Nm)"] == f"{m.worst_band_error_Nm:.4g}"
        assert row["peak velocity command (rad/s)"] == f"{m.peak_velocity_rad_s:.4g}"
        assert row["velocity limit (rad/s)"] == "44"
        assert row["passivity margin (deg)"] == f"{m.passivity_margin_deg:.4g}"


def test_report_labels_the_paper_columns_and_their_source(report):
    outcomes, _payload_, _table, _text, doc, _out = report
    table = _table_with(doc, "paper max error (Nm)")
    assert {"paper max error (Nm)", "paper max velocity (rad/s)", "paper source",
            "max error (Nm)", "max velocity (rad/s)"} <= set(table[0])
    for o in outcomes:
        row = _row(table, o.case.name)
        # Section 4.1 (simulation), e.g. 0.0130 Nm and 9.8110 rad/s for K_d = 0.6 K_s.
        assert row["paper max error (Nm)"] == f"{o.case.sim_max_error:.4g}"
        assert row["paper max velocity (rad/s)"] == f"{o.case.sim_max_velocity:.4g}"
        assert row["paper source"].startswith("simulation")
        assert row["Kd (Nm/rad)"] == f"{o.target.K_d:.4g}"
        assert row["max error (Nm)"] == f"{o.metrics.max_tracking_error:.4g}"


def test_report_general_case_is_labelled_experiment(report, tmp_path):
    """The paper did not simulate the general case: its figures are the experiment's (Sec. 4.3)."""
    outcomes, payload, _table, _text, _doc, _out = report
    general = dataclasses.replace(outcomes[-1], case=si.paper_case("general"))
    case = _case_json(general, F_MAX)
    assert case["paper"]["source"] == "experiment"
    page = write_report(tmp_path / "r.html", table="", payload={"cases": [case]},
                        figure_files=[])
    doc = _Doc()
    doc.feed(page.read_text(encoding="utf-8"))
    row = _row(_table_with(doc, "paper source"), "general")
    assert row["paper source"].startswith("experiment")
    assert row["paper max error (Nm)"] == "0.0727" and row["paper max velocity (rad/s)"] == "13.03"
    lines = format_table([general]).splitlines()
    assert "paper from" in lines[0] and lines[2].split()[5] == "exp"


def test_every_figure_has_a_caption(report):
    _outcomes, payload, _table, text, doc, out = report
    assert len(doc.figures) == len(payload["figures"]) == text.count("data:image/png;base64,")
    assert {"velocity_channel.png", "controller_bode.png"} <= set(payload["figures"])
    for fig in doc.figures:
        caption = fig["caption"]
        assert caption.startswith(fig["img"] + "."), caption
        body = caption[len(fig["img"]) + 1:].strip()
        assert len(body) >= MIN_CAPTION_CHARS and body.endswith("."), fig["img"]
        assert body == payload["figure_captions"][fig["img"]]
    captions = payload["figure_captions"]
    assert f"last 2.5 periods of a {SIM_DURATION_S:g} s simulation" in \
        captions["figure6_stiffness_simulations.png"]
    assert "44 rad/s divided by the paper's 2 rad" in captions["velocity_channel.png"]


def test_report_refuses_a_figure_without_caption(report, tmp_path):
    _outcomes, payload, _table, _text, _doc, out = report
    bare = dict(payload, figure_captions={})
    with pytest.raises(InvalidParameterError, match="'figure5_we_sensitivity.png' has no caption"):
        write_report(out / "bare.html", table="", payload=bare, figure_files=payload["figures"])


def test_console_table_labels_columns(report):
    _outcomes, _payload_, table, _text, _doc, _out = report
    header = table.splitlines()[0]
    for label in ("gamma_e asked/verified", "max err Nm ours/paper", "max vel rad/s ours/paper",
                  "paper from", "passive 0-f_max", "full band"):
        assert label in header
    row = next(line for line in table.splitlines() if line.startswith("stiffness-0.6"))
    assert row.split()[1:4] == [f"0.033/{_outcomes[1].result.hinf_norm:.4g}",
                                f"29.9/{_outcomes[1].result.h2_norm:.4g}",
                                f"{_outcomes[1].metrics.max_tracking_error:.4g}/0.013"]
    assert "f_max = 5 Hz" in table
