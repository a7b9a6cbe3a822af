"""The command-line interface end to end, in temporary folders."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from types import SimpleNamespace

import pytest

from sea_impedance.cli import main
from sea_impedance.errors import InvalidParameterError


def run_cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sea_impedance.cli", *args], capture_output=True,
                          text=True, timeout=timeout,
                          env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin",
                               "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})


# The full reproduction (about 2 minutes): the exhaustive tier. In-process (the exit code
# and the two streams are what a shell would see; the process boundary is tested by the
# bad-input tests below), so that the general case's W_e roll-off sweep is designed once
# per test run for this and the experiment command (conftest.general_case_once).
@pytest.fixture(scope="module")
def reproduced(tmp_path_factory, general_case_once) -> tuple[SimpleNamespace, Path]:
    out = tmp_path_factory.mktemp("results")
    stdout, stderr = io.StringIO(), io.StringIO()
    with pytest.MonkeyPatch.context() as mp, redirect_stdout(stdout), redirect_stderr(stderr):
        mp.setattr("sea_impedance.workflows.reproduce.design_general_case", general_case_once)
        code = main(["reproduce", "--out", str(out), "--compare", "stiffness-0.6",
                     "--compare-samples", "0"])
    return SimpleNamespace(returncode=code, stdout=stdout.getvalue(),
                           stderr=stderr.getvalue()), out


@pytest.mark.slow
def test_reproduce_exit_code_and_files(reproduced):
    proc, out = reproduced
    assert proc.returncode == 0, proc.stderr
    for name in ("results.json", "report.html", "figure5_we_sensitivity.png",
                 "figure6_stiffness_simulations.png", "figure7_impedance_bode.png"):
        assert (out / name).is_file(), name
        assert (out / name).stat().st_size > 1000, name
    # Progress is shown while the cases run, the table on stdout.
    assert "case 4/4: general" in proc.stderr
    assert "stiffness-0.6" in proc.stdout and "paper" in proc.stdout


@pytest.mark.slow
def test_reproduce_json_schema(reproduced):
    _proc, out = reproduced
    data = json.loads((out / "results.json").read_text())
    names = [c["name"] for c in data["cases"]]
    assert names == ["stiffness-0.3", "stiffness-0.6", "stiffness-0.9", "general"]
    schema = {"name": str, "K_d": float, "B_d": float, "M_d": float, "gamma_e": float,
              "gamma_u": float, "hinf_norm": float, "h2_norm": float,
              "max_tracking_error_Nm": float, "max_motor_velocity_rad_s": float,
              "relaxed_passivity_band_hz": float, "passive_in_band": bool}
    for case in data["cases"]:
        for key, kind in schema.items():
            assert isinstance(case[key], kind), (case["name"], key, case[key])
        K = case["controller"]
        assert K["inputs"] == ["tau_L", "e"] and K["outputs"] == ["omega_d"]
        n = len(K["A"])
        assert all(len(row) == n for row in K["A"])
        assert len(K["B"]) == n and all(len(row) == 2 for row in K["B"])
        assert len(K["C"]) == 1 and len(K["C"][0]) == n
        assert K["D"] == [[0.0, 0.0]]


@pytest.mark.slow
def test_reproduce_stiffness_cases_no_worse_than_paper(reproduced):
    """Issue 3: at the paper's bounds, simulated figures no worse than the paper's.

    Paper, Section 4.1 (simulation): 0.3 K_s: 0.0233 Nm, 16.9859 rad/s; 0.6 K_s:
    0.0130 Nm, 9.8110 rad/s; 0.9 K_s: 0.0060 Nm, 2.4232 rad/s.
    """
    _proc, out = reproduced
    data = json.loads((out / "results.json").read_text())
    paper = {"stiffness-0.3": (0.0233, 16.9859), "stiffness-0.6": (0.0130, 9.8110),
             "stiffness-0.9": (0.0060, 2.4232)}
    for case in data["cases"]:
        if case["name"] not in paper:
            continue
        err, vel = paper[case["name"]]
        assert case["hinf_norm"] <= case["gamma_e"]
        assert case["h2_norm"] <= case["gamma_u"]
        assert case["max_tracking_error_Nm"] <= err, case["name"]
        assert case["max_motor_velocity_rad_s"] <= vel, case["name"]
        assert case["passive_in_band"] is True


@pytest.mark.slow
def test_reproduce_general_case_is_diagnosed(reproduced):
    _proc, out = reproduced
    data = json.loads((out / "results.json").read_text())
    general = data["general_case"]
    # M_d * 500^2 = 0.1 * 6.9e-4 * 2.5e5 = 17.25 Nm/rad (analytic), times W_e(inf) = 1.
    assert general["floor_with_paper_weights"] == pytest.approx(17.25, rel=1e-4)
    assert "17.25" in general["paper_weights_error"]
    case = data["cases"][-1]
    assert case["hinf_norm"] < 1.0 and case["passive_in_band"] is True
    assert case["max_motor_velocity_rad_s"] <= data["params"]["velocity_limit"]


@pytest.mark.slow
def test_report_embeds_figures(reproduced):
    _proc, out = reproduced
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 3
    assert "17.25" in html and "stiffness-0.9" in html


@pytest.mark.slow
def test_reproduce_compares_every_controller_in_its_report(reproduced):
    """Issue 10: the side-by-side comparison is part of the report (here one target)."""
    _proc, out = reproduced
    data = json.loads((out / "results.json").read_text())
    (entry,) = data["comparison"]
    assert entry["case"] == "stiffness-0.6" and "velocity cap 9.811 rad/s" in entry["spec"]
    kinds = [r["kind"] for r in entry["rows"]]
    assert kinds == ["paper"] + ["baseline"] * 6 + ["synthesis", "limit"]
    csv_text = (out / "compare" / "stiffness-0.6" / "compare.csv").read_text()
    assert csv_text.count("\n") == len(kinds) + 1
    for r in entry["rows"]:
        if r["kind"] == "limit":
            continue
        # every controller has a rate at which it keeps its continuous figures, and a design
        assert isinstance(r["loop_rate_hz"], float | str), r
        assert (out / "compare" / "stiffness-0.6" / "designs").is_dir()
    ours = next(r for r in entry["rows"] if r["kind"] == "synthesis")
    assert ours["loop_rate_hz"] <= 1000.0 and ours["all_passive"] is True
    html = (out / "report.html").read_text()
    section = html[html.index("<h2>Side by side"):]
    assert section.count("<tr>") >= len(kinds) + 1
    assert "compare/stiffness-0.6/impedance.png" in section and "base64" in section


def test_reproduce_refuses_an_unknown_comparison_case(tmp_path):
    from sea_impedance.workflows.reproduce import reproduce_paper

    with pytest.raises(InvalidParameterError, match=r"unknown cases \['stiff'\]; choose from"):
        reproduce_paper(tmp_path, progress=False, figures=False, compare=("stiff",))


def test_design_writes_controller_json(tmp_path, capsys):
    out = tmp_path / "K.json"
    code = main(["design", "--kd-fraction", "0.6", "--gamma-e", "0.033", "--gamma-u", "29.9",
                 "--out", str(out)])
    assert code == 0
    data = json.loads(out.read_text())
    verified = data["verified"]
    assert verified["hinf"] <= 0.033 and verified["h2"] <= 29.9 and verified["stable"] is True
    assert data["bounds"] == {"gamma_e": 0.033, "gamma_u": 29.9}
    assert "verified" in capsys.readouterr().out


def test_design_with_params_file(tmp_path):
    toml = tmp_path / "sea.toml"
    toml.write_text("J_A = 8e-4\nb_f = 0.006\nK_s = 0.05\nK_pv = 0.05\nK_iv = 1.2\n"
                    "r = 0.007\nK_g = 10\nvelocity_limit = 50\n")
    assert main(["design", "--params", str(toml), "--kd-fraction", "0.6",
                 "--gamma-e", "0.04"]) == 0


@pytest.mark.parametrize("args, message", [
    (["design", "--kd-fraction", "-0.5", "--gamma-e", "0.05"], r"K_d .* must be zero or positive"),
    (["analyze", "--design", "/nonexistent.json"], r"design file ./nonexistent.json. does not exist"),
    (["design", "--kd-fraction", "0.6", "--gamma-e", "0.01"], r"gamma_e=0.01 cannot be met.*0.019955"),
    (["design", "--params", "/nonexistent.toml", "--gamma-e", "0.05"], r"does not exist"),
    (["design", "--gamma-e", "nan"], r"the command line: --gamma-e = nan must be finite"),
    (["design", "--robust", "inf"], r"the command line: --robust = inf must be finite"),
])
def test_bad_input_one_line_no_traceback(args, message):
    proc = run_cli(*args)
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln]
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    import re

    assert re.search(message, lines[0]), lines[0]


def test_bad_toml_key_is_named(tmp_path):
    toml = tmp_path / "sea.toml"
    toml.write_text("J_A = 8e-4\nKs = 0.05\n")
    proc = run_cli("design", "--params", str(toml), "--gamma-e", "0.05")
    assert proc.returncode == 2
    assert "unknown SEA parameter key(s) ['Ks']" in proc.stderr


def test_design_defaults_to_paper_bounds(capsys):
    assert main(["design", "--kd-fraction", "0.9"]) == 0
    out = capsys.readouterr().out
    assert "gamma_e=0.0222  gamma_u=0.685" in out


def test_help_explains_commands():
    proc = run_cli("--help")
    assert proc.returncode == 0
    for word in ("reproduce", "design", "analyze", "--params", "J_A", "velocity_limit"):
        assert word in proc.stdout


def test_analyze_prints_passivity(tmp_path, capsys):
    assert main(["analyze", "--kd-fraction", "0.9", "--gamma-e", "0.0222", "--gamma-u", "0.685",
                 "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "relaxed passive on" in text and "max |tau_d - tau_L|" in text
    assert (tmp_path / "impedance.png").is_file()
