"""The command line starts without the numerical stack; the package's names load on first use.

``sea-impedance --help``, ``--version`` and a command's ``--help`` must not import python-control,
cvxpy, scipy or matplotlib (together about 1.2 s on the reference machine).
The checks run in fresh interpreters, since this test session has imported
them all already; they look at ``sys.modules``, not at a clock.
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys

import pytest

import sea_impedance

HEAVY = ("control", "cvxpy", "scipy", "matplotlib")

_CLI_SCRIPT = """
import contextlib, io, json, sys
from sea_impedance.cli import build_parser, main
build_parser()
codes = []
for argv in (["--help"], ["--version"], ["design", "--help"], ["export", "--help"]):
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            main(argv)
        except SystemExit as exc:
            codes.append(exc.code)
print(json.dumps({"codes": codes, "loaded": [m for m in sys.argv[1:] if m in sys.modules]}))
"""


def _run(code: str) -> dict:
    # The heavy module names are passed as arguments, read back from sys.argv[1:].
    proc = subprocess.run([sys.executable, "-c", code, *HEAVY], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_help_and_version_do_not_import_the_numerical_stack():
    out = _run(_CLI_SCRIPT)
    assert out["codes"] == [0, 0, 0, 0]
    assert out["loaded"] == []


def test_import_package_is_light():
    out = _run("import json, sys, sea_impedance; "
               "print(json.dumps({'loaded': [m for m in sys.argv[1:] if m in sys.modules]}))")
    assert out["loaded"] == []


@pytest.mark.parametrize("name", sea_impedance.__all__)
def test_every_public_name_resolves(name):
    value = getattr(sea_impedance, name)
    namespace: dict = {}
    exec(f"from sea_impedance import {name}", namespace)
    assert namespace[name] is value
    assert name in dir(sea_impedance)


def test_public_names_resolve_in_a_fresh_interpreter():
    # From an unloaded package, every name in __all__ (e.g. design_impedance_controller) is found.
    out = _run("import json, sea_impedance as s; "
               "print(json.dumps({'missing': [n for n in s.__all__ if getattr(s, n, None) is None]}))")
    assert out["missing"] == []


def test_unknown_name_raises_attribute_error():
    with pytest.raises(AttributeError, match="module 'sea_impedance' has no attribute 'no_such_name'"):
        sea_impedance.no_such_name  # noqa: B018


def test_version_is_the_installed_distribution_version():
    assert sea_impedance.__version__ == importlib.metadata.version("sea-impedance")


def test_the_sweep_runner_loads_no_design_code():
    """A sweep on workers designs there: this process imports the grid, the runner and the
    outputs, not python-control or cvxpy (about 1.3 s); ``schedule_from_sweep`` still
    resolves, on first use."""
    out = _run("import json, sys; import sea_impedance.workflows.sweep as s; "
               "from sea_impedance.workflows.sweep import load_grid, run_sweep, read_results; "
               "before = [m for m in sys.argv[1:3] if m in sys.modules]; "
               "f = s.schedule_from_sweep; "
               "print(json.dumps({'loaded': before, 'schedule': f.__module__, "
               "'listed': 'schedule_from_sweep' in dir(s)}))")
    assert out == {"loaded": [], "schedule": "sea_impedance.workflows.sweep.family", "listed": True}
