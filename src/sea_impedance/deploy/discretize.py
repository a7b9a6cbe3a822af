"""The old path of :mod:`sea_impedance.lti.discretize`, kept for one release.

Not an alias of the import system like the other moved modules
(:mod:`sea_impedance._compat`): ``sea_impedance.deploy.discretize`` is also the
function :func:`~sea_impedance.lti.discretize.discretize`, re-exported by the
package, and importing an alias module there would replace that function with
the module. This module is imported by ``deploy/__init__`` before the function,
so the package's name stays the function; its names are handed out on access,
with a DeprecationWarning.
"""

from __future__ import annotations

import warnings
from typing import Any


def __getattr__(name: str) -> Any:
    from ..lti import discretize as moved

    if name.startswith("__"):
        raise AttributeError(name)
    value = getattr(moved, name)
    warnings.warn(f"sea_impedance.deploy.discretize moved to sea_impedance.lti.discretize; import "
                  f"{name} from there (the old path goes in the next release).",
                  DeprecationWarning, stacklevel=2)
    return value
