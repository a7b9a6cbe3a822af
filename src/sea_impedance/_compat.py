"""The module paths of the flat layout, kept importable for one release.

The package's modules moved into layer folders (``model/``, ``lti/``, ``loop/``,
``analysis/``, ``design/``, ``workflows/`` (with the sweeps), ``report/``). Importing one by its old
path (``sea_impedance.spec_design``) gives the module at its new path
(``sea_impedance.design.spec``), the same object, with a DeprecationWarning that
names the new path. ``sea_impedance.design`` and ``sea_impedance.analysis`` are
packages now and re-export the names their old modules had.
``sea_impedance.deploy.discretize`` is a module of its own (``deploy/discretize.py``):
an alias there would replace the package's function of that name.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType
from typing import Any

MOVED = {
    "parameters": "model.parameters", "plant": "model.plant", "weights": "model.weights",
    "reference": "model.reference", "motion": "model.motion", "spec": "model.spec",
    "paper": "model.paper", "reduction": "lti.reduction",
    "deploy.sampled_data": "loop.sampled",
    "generalized": "design.impedance_plant", "impedance_design": "design.file",
    "spec_design": "design.spec", "baselines": "design.baselines",
    "baseline_tuning": "design.tuning", "diagnostics": "design.diagnostics",
    "metrics": "analysis.metrics", "simulation": "analysis.simulation",
    "robust": "analysis.robust", "robust_envelope": "analysis.envelope",
    "human_coupling": "analysis.coupling", "limits": "analysis.limits",
    "sensitivity_floor": "analysis.sensitivity_floor", "plots": "report.plots",
    "report.compare": "workflows.compare", "reproduce": "workflows.reproduce",
    "design_options": "cli.options",
    "sweep": "workflows.sweep", **{f"sweep.{m}": f"workflows.sweep.{m}" for m in (
        "family", "grid", "outputs", "point", "runner", "worker")},
}
"""Old module path -> new, both under ``sea_impedance``."""

_PREFIX = __name__.rsplit(".", 1)[0] + "."


class _Alias(importlib.abc.Loader):
    def __init__(self, new: str):
        self.new = new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        return importlib.import_module(self.new)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module was imported at its new path."""


class MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Finds the old module paths of :data:`MOVED` and hands out the moved modules."""

    def find_spec(self, fullname: str, path: Any = None,
                  target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if not fullname.startswith(_PREFIX):
            return None
        new = MOVED.get(fullname[len(_PREFIX):])
        if new is None:
            return None
        warnings.warn(f"{fullname} moved to {_PREFIX}{new}; import it from there (the old "
                      "path goes in the next release).", DeprecationWarning, stacklevel=3)
        return importlib.machinery.ModuleSpec(fullname, _Alias(_PREFIX + new))


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once): an old path inside a moved package
    (``sea_impedance.sweep.grid``) would otherwise be found by the path finder in the moved
    package's folder and run a second time under the old name."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedModuleFinder())
