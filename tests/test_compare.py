"""compare_controllers and `sea-impedance compare`: every controller judged the same way."""

from __future__ import annotations

import csv
import math
import re

import control
import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.cli import main
from sea_impedance.workflows.compare import CSV_COLUMNS, compare_controllers

P = si.PAPER_PLATFORM


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    code = main(["compare", "--kd-fraction", "0.6", "--robust", "0.1", "--max-velocity", "9.811",
                 "--verify-samples", "0", "--out", str(out)])
    with open(out / "compare.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return code, out, rows


def test_the_csv_has_one_row_per_controller_of_every_kind(compared):
    code, out, rows = compared
    assert code == 0
    assert tuple(rows[0]) == CSV_COLUMNS
    kinds = [r["kind"] for r in rows]
    assert kinds.count("paper") == 1 and kinds.count("synthesis") == 1
    assert kinds.count("limit") == 1 and kinds.count("baseline") == 6
    assert (out / "impedance.png").stat().st_size > 10_000
    page = (out / "compare.html").read_text(encoding="utf-8")
    assert page.count("<tr>") == len(rows) + 1


def test_each_saved_design_reloads_to_the_figures_of_its_row(compared):
    _, _, rows = compared
    for r in rows:
        if r["kind"] == "limit":
            assert r["design"] == "" and float(r["worst_model_error_Nm"]) > 0.0
            continue
        d = si.load_design(r["design"])
        assert math.isclose(d.metrics.tracking_error_Nm, float(r["tracking_error_Nm"]),
                            rel_tol=1e-9)
        assert d.controller.nstates == int(r["order"])
        # one type for every kind of controller; its provenance says how it was made
        want = {"paper": "mixed", "synthesis": "spec"}.get(r["kind"]) or (
            "tuned" if "tuned" in r["controller"] else "baseline")
        assert type(d) is si.ImpedanceDesign and d.kind == want, (r["controller"], d.kind)


def test_the_specification_design_beats_the_paper_and_the_baselines_on_every_model(compared):
    _, _, rows = compared
    worst = {r["kind"] + ":" + r["controller"]: float(r["worst_model_error_Nm"]) for r in rows}
    ours = next(v for k, v in worst.items() if k.startswith("synthesis"))
    limit = next(v for k, v in worst.items() if k.startswith("limit"))
    assert limit <= ours        # a lower bound for the design's feedback
    for k, v in worst.items():
        if k.startswith(("paper", "baseline")):
            assert ours < v, k
    synthesis = next(r for r in rows if r["kind"] == "synthesis")
    assert synthesis["all_passive"] == "True" and synthesis["all_stable"] == "True"


def test_bad_input_is_refused():
    t = si.ImpedanceTarget.stiffness(0.6, P)
    with pytest.raises(si.InvalidParameterError, match=r"params must be SEAParameters"):
        compare_controllers("paper", t)  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"target must be an ImpedanceTarget"):
        compare_controllers(P, 0.6)  # type: ignore[arg-type]
    with pytest.raises(si.InvalidParameterError, match=r"spec must be an ImpedanceSpec"):
        compare_controllers(P, t, {"rate_hz": 1000})  # type: ignore[arg-type]


def test_a_controller_too_fast_for_the_loop_rate_is_judged_in_continuous_time():
    from sea_impedance.workflows import compare

    t = si.ImpedanceTarget.stiffness(0.6, P)
    fast = control.ss(control.tf([0.0, 10.0], [1.0 / 20000.0, 1.0]))   # 10 e, pole at 3.2 kHz
    K = control.ss(fast.A, np.hstack([np.zeros((1, 1)), fast.B]), fast.C,
                   np.zeros((1, 2)), inputs=["tau_L", "e"], outputs=["omega_d"])
    design = si.make_design(P, t, si.Weights.paper(P, t), K)
    spec = si.ImpedanceSpec(uncertainty=si.ParameterUncertainty.uniform(0.1, ("K_s",)),
                            verification_samples=0)
    row = compare._row("fast", "baseline", design, spec, 0.0, None)
    assert row.note.startswith("judged in continuous time only: loop rate 1000 Hz is too low")
    assert row.all_stable is True and math.isfinite(row.worst_model_error_Nm)


def _readme_rows() -> dict[str, list[str]]:
    """The README's every-figure table for K_d = 0.6 K_s, by controller."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    section = text.split("Every figure for K_d = 0.6 K_s", 1)[1].split("\n\n", 2)[1]
    rows = {}
    for line in section.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return rows


def test_the_readme_table_is_what_compare_computes(compared):
    """The README's nominal figures for 0.6 K_s (from benchmarks/bench_compare.py) to 2 %:
    the paper's design and the baselines, practitioner's and tuned, do not depend on the
    number of random verification models, so this run (with none) must give them."""
    _, _, rows = compared
    readme = _readme_rows()
    names = {"mixed H2/Hinf (paper's method)": "mixed H2/H∞ (paper's method)",
             "PI cascade + feedforward": "PI cascade + feedforward",
             "PI cascade, passivity-rule gains": "PI cascade, passivity-rule gains",
             "DOB torque control": "DOB torque control",
             "PI cascade + feedforward, tuned for the spec": "PI cascade + feedforward, tuned",
             "PI cascade, passivity-rule gains, tuned for the spec":
                 "PI cascade, passivity rule, tuned",
             "DOB torque control, tuned for the spec": "DOB torque control, tuned"}
    checked = 0
    for r in rows:
        if r["controller"] not in names:
            continue
        cells = readme[names[r["controller"]]]
        assert float(cells[0]) == pytest.approx(float(r["tracking_error_Nm"]), rel=0.02), r
        assert float(cells[2]) == pytest.approx(float(r["worst_band_error_Nm"]), rel=0.02), r
        assert float(cells[4]) == pytest.approx(float(r["peak_velocity_rad_s"]), rel=0.02), r
        # A controller on the edge of the loop-rate criterion has the rates the machines
        # give listed ("200–250"): the one computed here must be one of them.
        rates = [float(x) for x in cells[7].split("–")]
        assert int(cells[6]) == int(r["order"]) and float(r["loop_rate_hz"]) in rates
        checked += 1
    assert checked == len(names)


def test_the_text_table_is_aligned_marks_and_keeps_the_reasons():
    from sea_impedance.cli.design_commands import comparison_table
    from sea_impedance.workflows.compare import ComparisonRow

    rows = [ComparisonRow("paper", "paper", 0.0109, worst_model_error_Nm=0.012,
                          worst_band_error_Nm=0.02, peak_velocity_rad_s=8.85,
                          passivity_margin_deg=-1.7, all_passive=False,
                          worst_model_velocity_rad_s=9.0),
            ComparisonRow("a much longer controller name than the others", "baseline", 0.002,
                          worst_model_error_Nm=0.003, peak_velocity_rad_s=43.0,
                          passivity_margin_deg=0.1, all_passive=True,
                          worst_model_velocity_rad_s=45.0),
            ComparisonRow("passivity rule", "baseline", math.nan,
                          note="not designed: no PI torque gains render K_d passively")]
    text = comparison_table(rows, si.ImpedanceSpec(), 44.0, "K_d=0.6K_s").splitlines()
    assert "2 rad at 2 Hz" in text[0] and "limit 44" in text[0]
    header, rule, *body = text[1:]
    # the rule's dash runs are the columns: names start at a run's start, numbers end at its end
    runs = [(m.start(), m.end()) for m in re.finditer("-+", rule)]
    assert len(runs) == 9
    for row in (header, *body[:3]):
        assert all(row[a] != " " for a, _ in runs[:2]), row
        assert all(row[b - 1] != " " for _, b in runs[2:8]), row
    assert body[0].endswith("✗") and body[1].endswith("↑") and not body[2].endswith(("✗", "↑"))
    assert len(body[0]) <= len(rule) and body[2].split()[-1] == "-"
    assert body[3] == "  passivity rule: not designed: no PI torque gains render K_d passively"
