"""The gallery of worked examples (``examples/gallery/plot_*.py``), end to end.

Each script runs as the documentation build runs it: start to finish, in a fresh
interpreter (a subprocess of this one, ``MPLBACKEND=Agg``, single-threaded BLAS, in a
temporary folder), through a small runner that executes it with :func:`runpy.run_path`
and reports how many figures it drew. Every script ends with the asserts of what must
hold, so a run that exits with 0 has checked them. A script takes up to about a minute
(designs, an identification, a Dask sweep): the exhaustive tier. The fast test reads the
scripts only: each is a gallery page (a title docstring and text cells), from the public
API, and the six workflows are all there.
"""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

GALLERY = Path(__file__).resolve().parents[1] / "examples" / "gallery"
SCRIPTS = sorted(GALLERY.glob("plot_*.py"))

#: The six workflows of the gallery, by script.
WORKFLOWS = {
    "plot_reproduce_paper.py": "the paper's platform, stiffness cases and mixed design",
    "plot_design_from_spec.py": "a design from a specification, and its checks",
    "plot_rig_to_c_code.py": "rig logs, identification, robust design, C export",
    "plot_compare_baselines.py": "the specification design against the baselines",
    "plot_sweep_pareto_schedule.py": "Dask sweeps, Pareto front, Z-width, gain schedule",
    "plot_general_case.py": "the paper's general case, ill posed, and the fix",
}

#: Runs one script as ``__main__`` (as sphinx-gallery does) and prints the figures left.
RUNNER = """
import runpy
import sys

import matplotlib.pyplot as plt

runpy.run_path(sys.argv[1], run_name="__main__")
print(f"gallery-figures: {len(plt.get_fignums())}")
"""

# A title line, then a line of = at least as long (reStructuredText's page title).
TITLE = re.compile(r"^\s*(?P<title>\S[^\n]*)\n(?P<rule>=+)\s*$", re.MULTILINE)


def _text_cells(source: str) -> list[str]:
    """The text of each ``# %%`` cell: the comment lines that follow the marker."""
    cells = []
    lines = source.splitlines()
    for i, line in enumerate(lines):
        if line.strip() != "# %%":
            continue
        text = []
        for following in lines[i + 1:]:
            if not following.startswith("#"):
                break
            text.append(following.lstrip("#").strip())
        cells.append(" ".join(t for t in text if t))
    return cells


def _private_names(tree: ast.Module) -> list[str]:
    """Imports of a private module or name of the package, and private attributes read."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sea_impedance"):
            parts = node.module.split(".") + [alias.name for alias in node.names]
            found += [node.module] if any(p.startswith("_") for p in parts) else []
        elif isinstance(node, ast.Import):
            found += [a.name for a in node.names
                      if a.name.startswith("sea_impedance")
                      and any(p.startswith("_") for p in a.name.split("."))]
        elif (isinstance(node, ast.Attribute) and node.attr.startswith("_")
              and not node.attr.startswith("__")):
            found.append(node.attr)
    return found


def test_every_script_is_a_gallery_page_of_one_of_the_six_workflows():
    assert {p.name for p in SCRIPTS} == set(WORKFLOWS), "the gallery's six workflows"
    readme = (GALLERY / "GALLERY_HEADER.rst").read_text(encoding="utf-8")
    assert TITLE.search(readme), "examples/gallery/GALLERY_HEADER.rst needs the gallery's title"
    for path in SCRIPTS:
        source = path.read_text(encoding="utf-8")
        tree = ast.parse(source, filename=str(path))
        docstring = ast.get_docstring(tree, clean=False)
        assert docstring, f"{path.name}: no module docstring (the page's title and intro)"
        title = TITLE.search(docstring)
        assert title and len(title["rule"]) >= len(title["title"]), (
            f"{path.name}: the docstring must open with a title underlined by '=' "
            "at least as long")
        assert docstring.split(title["rule"], 1)[1].strip(), f"{path.name}: no introduction"
        cells = _text_cells(source)
        assert cells and all(cells), f"{path.name}: every '# %%' cell needs its text"
        assert not _private_names(tree), f"{path.name}: private names {_private_names(tree)}"


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_the_script_runs_to_its_end_and_draws(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    runner = tmp_path / "run_gallery_script.py"
    runner.write_text(RUNNER, encoding="utf-8")
    proc = subprocess.run([sys.executable, str(runner), str(script)], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
    drawn = re.findall(r"^gallery-figures: (\d+)$", proc.stdout, re.MULTILINE)
    assert drawn and int(drawn[-1]) >= 1, f"{script.name} drew no figure"
    left = sorted(p.name for p in tmp_path.iterdir() if p != runner)
    assert not left, f"{script.name} wrote into its working folder: {left}"
