"""The README's reproduction table is what the package computes, to 1 %.

Each row of the table under "What `make reproduce` gives" is parsed from README.md and
recomputed here the way ``reproduce`` does it: the paper's three stiffness cases designed at
the paper's bounds (eq. 15-16, Table 1) and the general case with W_e rolled off at the cutoff
the README names; the maxima are the steady state of a simulation of the paper's hand motion
2 sin(2 pi 2 t) rad (Section 4.1). The paper's own figures in the table are checked against
``PAPER_CASES`` (its Section 4.1 simulations and Section 4.3 experiments).

A change that moves a headline figure by more than 1 % (say the tracking error of a case)
fails here until the README says what the code now gives.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import sea_impedance as si
from sea_impedance.design.diagnostics import roll_off_error_weight
from sea_impedance.workflows.reproduce import GENERAL_CASE_GAMMA_U, SIM_DURATION_S

README = Path(__file__).resolve().parents[1] / "README.md"
ROWS = {"K_d = 0.3 K_s": "stiffness-0.3", "K_d = 0.6 K_s": "stiffness-0.6",
        "K_d = 0.9 K_s": "stiffness-0.9", "general (0.9 K_s, 0.5 b_f, 0.1 J_A)": "general"}
REL = 0.01


def _number(text: str) -> float | None:
    text = text.strip().rstrip("*")
    return None if text in ("–", "-") else float(text)


def readme_table() -> dict[str, dict[str, float | None | bool]]:
    """The reproduction table of README.md, by case name."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## What `make reproduce` gives", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 6 or cells[0] not in ROWS:
            continue
        (ge_ask, ge), (gu_ask, gu), (err, err_paper), (vel, vel_paper) = (
            tuple(_number(x) for x in cell.split("/")) for cell in cells[1:5])
        rows[ROWS[cells[0]]] = dict(gamma_e_asked=ge_ask, gamma_e=ge, gamma_u_asked=gu_ask,
                                    gamma_u=gu, error=err, error_paper=err_paper,
                                    velocity=vel, velocity_paper=vel_paper,
                                    passive=cells[5] == "yes")
    return rows


@pytest.fixture(scope="module")
def table():
    rows = readme_table()
    assert sorted(rows) == sorted(ROWS.values()), f"README table rows: {sorted(rows)}"
    return rows


def _check_row(row, case, design, sim, passive):
    assert design.hinf_norm == pytest.approx(row["gamma_e"], rel=REL)
    assert design.h2_norm == pytest.approx(row["gamma_u"], rel=REL)
    assert sim.max_tracking_error == pytest.approx(row["error"], rel=REL)
    assert sim.max_velocity_command == pytest.approx(row["velocity"], rel=REL)
    assert passive is row["passive"]
    paper_error = case.sim_max_error if case.sim_max_error is not None else case.exp_max_error
    paper_velocity = (case.sim_max_velocity if case.sim_max_velocity is not None
                      else case.exp_max_velocity)
    assert row["error_paper"] == pytest.approx(paper_error, rel=1e-3)
    assert row["velocity_paper"] == pytest.approx(paper_velocity, rel=1e-3)


@pytest.mark.parametrize("name", ["stiffness-0.3", "stiffness-0.6", "stiffness-0.9"])
def test_stiffness_rows(table, paper_designs, name):
    case, _target, _weights, design = paper_designs[name]
    row = table[name]
    assert (row["gamma_e_asked"], row["gamma_u_asked"]) == (case.gamma_e, case.gamma_u)
    sim = si.simulate(design, si.Sinusoid(), duration=SIM_DURATION_S).metrics()
    passive = si.passivity(si.closed_loop_physical(design), f_max_hz=5.0).relaxed_passive
    _check_row(row, case, design, sim, passive)


@pytest.mark.slow
def test_general_row(table, paper_params):
    """The general case at the cutoff the README names (the sweep's choice, 2 Hz)."""
    text = README.read_text(encoding="utf-8")
    cutoff = float(re.search(r"velocity limit \(([\d.]+) Hz here\)", text).group(1))
    case = si.paper_case("general")
    target = case.target(paper_params)
    weights = roll_off_error_weight(si.Weights.paper(paper_params, target), cutoff_hz=cutoff,
                                    order=2)
    row = table["general"]
    assert row["gamma_e_asked"] is None and row["gamma_u_asked"] == GENERAL_CASE_GAMMA_U
    design = si.design_impedance_controller(paper_params, target, weights=weights,
                                            gamma_u=GENERAL_CASE_GAMMA_U)
    sim = si.simulate(design, si.Sinusoid(), duration=SIM_DURATION_S).metrics()
    passive = si.passivity(si.closed_loop_physical(design), f_max_hz=5.0).relaxed_passive
    _check_row(row, case, design, sim, passive)
