"""C99 export (sea_impedance.deploy.export_c) against the Python runtime.

The generated files are compiled with the system compiler exactly as a user
would (``cc -std=c99 -Wall -Wextra -Werror -pedantic``) into a temporary
folder, with a driver that replays an input sequence through
``sea_controller_step`` and prints every output with ``%.17g``.
"""

from __future__ import annotations

import argparse
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.cli.deploy_commands import add_deploy_commands, deploy_design
from sea_impedance.cli.options import add_design_options
from sea_impedance.deploy import DiscreteImpedanceController, discretize, export_c
from sea_impedance.deploy.export_c import c_number
from sea_impedance.errors import DiscretizationError, InvalidParameterError

CC = shutil.which("cc")
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
needs_cc = pytest.mark.skipif(CC is None, reason="no system C compiler 'cc' on PATH")

DRIVER = r"""
#include <stdio.h>
#include "PREFIX.h"

/* Replays lines "s TAU E" (one step) and "i" (init); prints "OMEGA FAULT" per step. */
int main(void)
{
    PREFIX_state s;
    char op[2];
    double tau_L, e, omega_d;
    PREFIX_init(&s);
    while (scanf("%1s", op) == 1) {
        if (op[0] == 'i') {
            PREFIX_init(&s);
            continue;
        }
        if (scanf("%lf %lf", &tau_L, &e) != 2) {
            return 1;
        }
        omega_d = PREFIX_step(&s, tau_L, e);  /* before reading the fault flag */
        printf("%.17g %d\n", omega_d, PREFIX_fault(&s));
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def design(paper_designs):
    """The paper's K_d = 0.6 K_s design at its bounds."""
    return si.PAPER_PLATFORM, paper_designs["stiffness-0.6"][3]


def _compile(folder: Path, prefix: str) -> Path:
    (folder / "driver.c").write_text(DRIVER.replace("PREFIX", prefix), encoding="utf-8")
    exe = folder / "driver"
    proc = subprocess.run([CC, *CFLAGS, "-o", str(exe), str(folder / "driver.c"),
                           str(folder / f"{prefix}.c"), "-lm"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return exe


def _script() -> list[tuple[str, float, float]]:
    """Inputs exercising the linear range, saturation, a NaN fault, re-init and inf."""
    rng = np.random.default_rng(7)
    ops: list[tuple[str, float, float]] = []
    for k in range(3000):
        scale = 0.3 if 1000 <= k < 1600 else 0.01  # a burst that saturates
        ops.append(("s", float(rng.normal() * scale), float(rng.normal() * scale)))
    ops.append(("s", math.nan, 0.0))
    ops.extend(("s", 0.01, 0.01) for _ in range(5))  # latched
    ops.append(("i", 0.0, 0.0))
    ops.extend(("s", float(rng.normal() * 0.01), float(rng.normal() * 0.01)) for _ in range(500))
    ops.append(("s", 0.0, -math.inf))
    return ops


def _run_python(ctrl: DiscreteImpedanceController, ops) -> tuple[np.ndarray, np.ndarray]:
    ctrl.reset()
    out, faults = [], []
    for op, tau, e in ops:
        if op == "i":
            ctrl.reset()
            continue
        out.append(ctrl.step(tau, e))
        faults.append(int(ctrl.fault))
    return np.array(out), np.array(faults)


def _run_c(exe: Path, ops) -> tuple[np.ndarray, np.ndarray]:
    text = "\n".join("i" if op == "i" else f"s {tau!r} {e!r}" for op, tau, e in ops) + "\n"
    proc = subprocess.run([str(exe)], input=text, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    rows = [line.split() for line in proc.stdout.splitlines()]
    return np.array([float(r[0]) for r in rows]), np.array([int(r[1]) for r in rows])


@needs_cc
@pytest.mark.parametrize("method", ["tustin", "zoh"])
def test_compiled_c_matches_python(design, tmp_path, method):
    params, result = design
    dc = discretize(result, 1000.0, method=method, velocity_limit=params.velocity_limit)
    ctrl = DiscreteImpedanceController(dc)
    export_c(dc, tmp_path)
    exe = _compile(tmp_path, "sea_controller")
    ops = _script()
    py_out, py_fault = _run_python(ctrl, ops)
    c_out, c_fault = _run_c(exe, ops)
    assert c_out.shape == py_out.shape
    assert np.sum(np.abs(py_out) == params.velocity_limit) > 100  # saturation was exercised
    assert py_fault.sum() == 7 and py_fault[-1] == 1  # NaN (+5 latched) and the final inf
    np.testing.assert_array_equal(c_fault, py_fault)
    np.testing.assert_allclose(c_out, py_out, rtol=0, atol=1e-9)


@needs_cc
def test_custom_prefix_and_runtime_input(design, tmp_path):
    params, result = design
    dc = discretize(result, 2000.0, velocity_limit=params.velocity_limit)
    ctrl = DiscreteImpedanceController(dc, velocity_limit=5.0, antiwindup_bandwidth=20.0)
    files = export_c(ctrl, tmp_path, prefix="joint2_ctrl")
    assert files.header.name == "joint2_ctrl.h" and files.source.name == "joint2_ctrl.c"
    exe = _compile(tmp_path, "joint2_ctrl")
    ops = _script()[:2000]
    py_out, _ = _run_python(ctrl, ops)
    c_out, _ = _run_c(exe, ops)
    assert np.max(np.abs(py_out)) == 5.0
    np.testing.assert_allclose(c_out, py_out, rtol=0, atol=1e-9)


def test_header_interface_and_documentation(design, tmp_path):
    params, result = design
    dc = discretize(result, 1000.0, velocity_limit=params.velocity_limit)
    files = export_c(dc, tmp_path, description="K_d = 0.6 K_s, gamma_e = 0.033")
    header = files.header.read_text()
    source = files.source.read_text()
    assert "typedef struct sea_controller_state sea_controller_state;" in header
    assert "void sea_controller_init(sea_controller_state *s);" in header
    assert "double sea_controller_step(sea_controller_state *s, double tau_L, double e);" in header
    assert "int sea_controller_fault(const sea_controller_state *s);" in header
    assert "Loop rate:          1000 Hz" in header
    assert "+-44 rad/s" in header and "#define SEA_CONTROLLER_VELOCITY_LIMIT 44.0" in header
    assert "K_d = 0.6 K_s, gamma_e = 0.033" in header
    assert "malloc" not in source and "static" not in source
    # every coefficient of the runtime appears exactly as %.17g
    co = DiscreteImpedanceController(dc).coefficients
    for value in co.A[co.A != 0.0]:
        assert c_number(float(value)) in source


def test_c_number_round_trips():
    for value in (0.1, -1e-300, 44.0, 1.0 / 3.0, 2.0**-1074, 1.7976931348623157e308):
        text = c_number(value)
        assert float(text) == value
        assert any(ch in text for ch in ".e")
    with pytest.raises(InvalidParameterError, match=r"non-finite coefficient nan"):
        c_number(float("nan"))


def test_export_errors(design, tmp_path):
    params, result = design
    dc = discretize(result, 1000.0)
    with pytest.raises(InvalidParameterError, match=r"prefix must be a C identifier"):
        export_c(dc, tmp_path, prefix="2bad-name", velocity_limit=44.0)
    with pytest.raises(InvalidParameterError, match=r"no velocity limit"):
        export_c(dc, tmp_path)
    with pytest.raises(InvalidParameterError, match=r"needs a DiscreteController"):
        export_c(result, tmp_path)  # type: ignore[arg-type]
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidParameterError, match=r"exists and is not a directory"):
        export_c(dc, tmp_path / "file", velocity_limit=44.0)


# -- the export subcommand ------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sea-impedance")
    add_deploy_commands(parser.add_subparsers(dest="command"), add_design_options)
    return parser


def test_export_command_defaults_to_the_paper_case(tmp_path, capsys):
    args = _parser().parse_args(["export", "--format", "c", "--rate", "1000", "--out",
                                 str(tmp_path)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "sampled-data check at 1000 Hz" in out and "stable" in out
    header = (tmp_path / "sea_controller.h").read_text()
    assert "gamma_e=0.033" in header and "gamma_u=29.9" in header
    assert (tmp_path / "sea_controller.c").is_file()


def test_export_command_errors(tmp_path):
    parser = _parser()
    args = parser.parse_args(["export", "--rate", "100", "--out", str(tmp_path)])
    with pytest.raises(DiscretizationError, match=r"loop rate 100 Hz is too low"):
        args.func(args)
    args = parser.parse_args(["export", "--kd-fraction", "0.5", "--design", "K.json",
                              "--out", str(tmp_path)])
    with pytest.raises(InvalidParameterError, match=r"--design K\.json already fixes the "
                                                    r"actuator, .*drop --kd-fraction"):
        args.func(args)
    with pytest.raises(SystemExit):
        parser.parse_args(["export", "--format", "verilog", "--out", str(tmp_path)])


def test_deploy_design_with_explicit_bounds():
    args = _parser().parse_args(["export", "--kd-fraction", "0.9", "--gamma-e", "0.0222",
                                 "--gamma-u", "0.685", "--out", "unused"])
    design = deploy_design(args)
    assert design.target.K_d == pytest.approx(0.9 * si.PAPER_PLATFORM.K_s)
    assert design.result.stable and design.result.hinf_norm <= 0.0222 * (1 + 1e-6)


def test_main_cli_export(tmp_path):
    from sea_impedance.cli import main

    assert main(["export", "--format", "c", "--rate", "1000", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "sea_controller.h").is_file()
    assert main(["export", "--rate", "50", "--out", str(tmp_path)]) == 2


@pytest.mark.parametrize("kp, message", [
    # the controller negated (positive feedback): unstable in continuous time too; a faster
    # rate cannot help
    (-400.0, r"and so is the continuous loop: the controller does not stabilize this actuator "
             r"at any rate .* rather than raising --rate"),
    # a gain the continuous loop takes but 1 kHz with one sample of delay does not
    (40000.0, r"while the continuous loop is stable: the rate and the delay destabilize it\. "
              r"Raise --rate"),
])
def test_an_unstable_loop_is_not_exported_and_the_message_says_why(tmp_path, kp, message):
    from sea_impedance.design.baselines import cascade_pi
    from sea_impedance.design.value import make_design

    P = si.PAPER_PLATFORM
    target = si.ImpedanceTarget.stiffness(0.6, P)
    K = cascade_pi(P, target, kp=abs(kp), ki=10 * abs(kp), feedforward=False)
    K = -K if kp < 0 else K
    design = make_design(P, target, si.Weights.paper(P, target), K)
    path = design.save(tmp_path / "K.json")
    args = _parser().parse_args(["export", "--design", str(path), "--rate", "1000", "--out",
                                 str(tmp_path / "c")])
    with pytest.raises(DiscretizationError, match=message):
        args.func(args)
