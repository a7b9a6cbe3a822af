"""Small input checks shared by the value types (private)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .errors import InvalidParameterError


def finite_float(name: str, value: Any, *, positive: bool = False, nonnegative: bool = False,
                 hint: str = "", range_hint: str = "") -> float:
    """Return ``value`` as a float, or raise naming ``name`` and the value.

    Each message ends with the fix for its own case: a number rather than a
    string or a boolean, a finite number rather than NaN or infinity, a value
    of the right sign. For a finite number of the wrong sign (or zero) the fix
    is ``range_hint`` (a clause, e.g. "give K_d >= 0, since a negative virtual
    stiffness is not passive"), else ``hint``, else a generic one. ``hint`` (a
    sentence) is added to every message about a number out of range.
    """
    if isinstance(value, bool):
        raise InvalidParameterError(
            f"{name} must be a number, got the boolean {value!r}; give a number, not True or False."
        )
    if isinstance(value, str | bytes):
        try:
            parsed = float(value)
        except ValueError:
            raise InvalidParameterError(
                f"{name} must be a real number, got the string {value!r}, which is not a number; "
                "give a number such as 0.5 or 5e-3."
            ) from None
        fix = "write it without quotes" if math.isfinite(parsed) else "give a finite number"
        raise InvalidParameterError(f"{name} must be a real number, got the string {value!r}; {fix}.")
    if value is None:
        raise InvalidParameterError(f"{name} must be a real number, got None; give a number.")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"{name} must be a real number, got {value!r} of type {type(value).__name__}; give a "
            "single real number."
        ) from None
    suffix = f" {hint}" if hint else ""
    if not math.isfinite(number):
        raise InvalidParameterError(f"{name} must be finite, got {number!r}; give a finite number.{suffix}")
    if positive and number <= 0.0:
        requirement, generic = "positive", "give a value greater than zero"
    elif nonnegative and number < 0.0:
        requirement, generic = "zero or positive", "give zero or a positive value"
    else:
        return number
    if range_hint:
        fix = f"; {range_hint}.{suffix}"
    elif hint:
        fix = f".{suffix}"
    else:
        fix = f"; {generic}."
    raise InvalidParameterError(f"{name} must be {requirement}, got {number!r}{fix}")


def reject_unknown(kind: str, given: Mapping[str, Any], allowed: list[str]) -> None:
    """Raise if ``given`` has keys outside ``allowed``."""
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise InvalidParameterError(
            f"unknown {kind} key(s) {unknown}; the accepted keys are {sorted(allowed)}."
        )


def read_toml(path: Any, what: str) -> dict[str, Any]:
    """The TOML file's table; ``what`` names the file in the errors ("parameter file",
    "grid file", ...), which say what is wrong with it and how to fix it."""
    import tomllib
    from pathlib import Path

    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidParameterError(f"{what} {str(path)!r} does not exist.") from None
    except IsADirectoryError:
        raise InvalidParameterError(
            f"{what} {str(path)!r} is a directory; give the TOML file.") from None
    except UnicodeDecodeError:
        raise InvalidParameterError(
            f"{what} {str(path)!r} is not UTF-8 text; save it as a UTF-8 TOML file.") from None
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameterError(f"{what} {str(path)!r} is not valid TOML: {exc}.") from None
    except OSError as exc:
        raise InvalidParameterError(f"{what} {str(path)!r} cannot be read: {exc}.") from None
