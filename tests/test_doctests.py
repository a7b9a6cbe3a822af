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
    "sea_impedance.model.motion",
    "sea_impedance.model.reference",
    "sea_impedance.lti.discretize",
    "sea_impedance.analysis.metrics",
    "sea_impedance.analysis.envelope",
    "sea_impedance.analysis.coupling",
    "sea_impedance.design.baselines",
    "sea_impedance.lti.reduction",
    "sea_impedance.design.tuning",
    "sea_impedance.analysis.robust",
    "sea_impedance.workflows.compare",
    "sea_impedance.workflows.sweep.outputs",
    "sea_impedance.identify.excitation",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples to run"
    assert result.failed == 0
