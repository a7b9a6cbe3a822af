"""The examples in the public docstrings run and give what they say.

Every public module (see ``docstring_rules.public_modules``) whose public names have
examples runs them; ``test_docstrings.py`` requires the examples.
"""

from __future__ import annotations

import doctest
import importlib

import pytest
from docstring_rules import public_modules

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE

# Modules whose examples need minutes of CPU between them run in the exhaustive tier.
SLOW = {"sea_impedance.design.spec": "one specification design, about 20 s of CPU"}


def _has_examples(name: str) -> bool:
    module = importlib.import_module(name)
    return bool(doctest.DocTestFinder().find(module)) and any(
        test.examples for test in doctest.DocTestFinder().find(module))


@pytest.mark.parametrize("name", [
    pytest.param(name, marks=pytest.mark.slow) if name in SLOW else name
    for name in public_modules()])
def test_docstring_examples(name):
    module = importlib.import_module(name)
    if not _has_examples(name):
        pytest.skip(f"{name} has no examples (test_docstrings.py says which names need them)")
    result = doctest.testmod(module, optionflags=FLAGS)
    assert result.failed == 0
