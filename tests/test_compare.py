"""compare_controllers and `sea-impedance compare`: every controller judged the same way."""

from __future__ import annotations

import csv
import math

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
