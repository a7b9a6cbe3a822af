"""The examples in the public docstrings run and give what they say."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "sea_impedance.synthesis.norms",
    "sea_impedance.synthesis.api",
    "sea_impedance.loop.physical",
    "sea_impedance.lti.frequency",
    "sea_impedance.motion",
    "sea_impedance.reference",
    "sea_impedance.deploy.discretize",
    "sea_impedance.metrics",
    "sea_impedance.robust_envelope",
    "sea_impedance.human_coupling",
    "sea_impedance.baselines",
    "sea_impedance.reduction",
    "sea_impedance.baseline_tuning",
    "sea_impedance.robust",
    "sea_impedance.report.compare",
    "sea_impedance.sweep.outputs",
    "sea_impedance.identify.excitation",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples to run"
    assert result.failed == 0
