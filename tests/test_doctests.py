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

# Modules whose examples take tens of seconds run in the exhaustive tier.
SLOW = {"sea_impedance.design.spec": "one specification design, about 20 s of CPU"}


def _has_examples(name: str) -> bool:
    module = importlib.import_module(name)
    return any(test.examples for test in doctest.DocTestFinder().find(module))


# A module without examples (a package's __init__ that only re-exports) has nothing to
# run; test_docstrings.py fails when a public name it defines lacks its example.
MODULES = [name for name in public_modules() if _has_examples(name)]


@pytest.mark.parametrize("name", [
    pytest.param(name, marks=pytest.mark.slow) if name in SLOW else name for name in MODULES])
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS)
    assert result.attempted > 0 and result.failed == 0
