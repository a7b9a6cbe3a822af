"""Every public name is documented in numpydoc style (the rules: ``docstring_rules.py``).

One test per subpackage, so that a failure names the layer and every name in it that
misses a section.
"""

from __future__ import annotations

import pytest
from docstring_rules import PACKAGE_ERRORS, check_name, public_names

_RESULTS = public_names()
_LAYERS = sorted({r.path.split(".")[1] for r in _RESULTS})


@pytest.mark.parametrize("layer", _LAYERS)
def test_every_public_name_has_its_numpydoc_sections(layer):
    missing = [f"{r.path}: {'; '.join(r.missing)}" for r in _RESULTS
               if r.path.split(".")[1] == layer and r.missing]
    assert not missing, f"{len(missing)} public names miss a section:\n" + "\n".join(missing)


def test_the_rules_find_what_is_missing():
    """The checker itself: a function missing each section is caught, a complete one not."""
    from sea_impedance.errors import InvalidParameterError

    def bare(x: float, *, y: int = 1) -> float:
        """Add."""
        if x < 0:
            raise InvalidParameterError("x < 0")
        return x + y

    def complete(x: float, *, y: int = 1) -> float:
        """Add.

        Parameters
        ----------
        x : float
            A value.
        y : int
            Another.

        Returns
        -------
        float
            The sum.

        Raises
        ------
        InvalidParameterError
            If ``x`` is negative.

        Examples
        --------
        >>> complete(1.0)
        2.0
        """
        if x < 0:
            raise InvalidParameterError("x < 0")
        return x + y

    found = check_name("bare", bare, "function").missing
    assert found == ("Parameters: x, y", "Returns", "Raises: InvalidParameterError", "Examples")
    assert check_name("complete", complete, "function").missing == ()
    assert "InvalidParameterError" in PACKAGE_ERRORS
