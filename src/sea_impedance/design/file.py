"""The design file: a design as plain JSON, read back exactly (schema ``sea-impedance/design``,
version 1).

Nothing in a design file is executed or unpickled: it holds numbers, strings
and lists only. Floats are written by Python's shortest round-trip ``repr``,
so the controller matrices and the realized weights are read back bit for
bit. On loading, the file is checked for consistency (schema and version,
ports, matrix shapes, finite entries, the physical parameters' own checks)
and the controller is verified again on the plant rebuilt from the file:
closed-loop stability, norms and metrics are recomputed, so a controller
edited by hand changes every result downstream, and the certificate of the
original design is dropped when the controller is no longer the one designed.

The ``provenance`` table (the design's kind and time) is optional: files written
before it existed load as designs of the kind their solver name tells.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, get_args

import numpy as np

from ..errors import InvalidParameterError
from ..model.parameters import ImpedanceTarget, SEAParameters
from ..model.spec import ImpedanceSpec
from ..model.weights import Weights
from ..synthesis import SolverInfo, StageInfo
from ..version import __version__
from .provenance import DesignKind
from .value import (
    _PORTS,
    _WEIGHTS,
    SCHEMA,
    SCHEMA_VERSION,
    ImpedanceDesign,
    design_json,
    design_to_dict,
    make_design,
    save_design,
)

if TYPE_CHECKING:
    import control

__all__ = ["SCHEMA", "SCHEMA_VERSION", "ImpedanceDesign", "make_design", "design_to_dict",
           "design_json", "save_design", "load_design", "design_from_dict"]



def load_design(path: str | Path) -> ImpedanceDesign:
    """Read a design file written by :func:`save_design` (or ``sea-impedance design --out``).

    The file is checked (see :func:`design_from_dict`) and the controller
    verified again on the plant rebuilt from it.

    Parameters
    ----------
    path : str or pathlib.Path
        The design file (UTF-8 JSON, schema ``sea-impedance/design`` version 1).

    Returns
    -------
    ImpedanceDesign
        The design, its verification and metrics recomputed; its certificate is
        dropped (and ``controller_changed`` set) when the recomputed norms differ
        from those stored.

    Raises
    ------
    InvalidParameterError
        When the file does not exist, is not UTF-8 or valid JSON (or holds
        NaN or Infinity), is not a design file of this schema version, or is
        inconsistent: missing fields, ports that are not ``[tau_L, e] ->
        omega_d``, matrices of the wrong shape, non-finite entries, or
        parameters that fail their own checks. The message names the field.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.for_actuator(p, target),
    ...                    cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     back = load_design(save_design(d, Path(tmp) / "cascade.json"))
    >>> bool((back.controller.A == d.controller.A).all()), back.controller_changed
    (True, False)
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidParameterError(f"design file {str(p)!r} does not exist.") from None
    except UnicodeDecodeError:
        raise InvalidParameterError(f"design file {str(p)!r} is not UTF-8 text.") from None
    try:
        data = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise InvalidParameterError(f"design file {str(p)!r} is not valid JSON ({exc}).") from None
    return design_from_dict(data, source=str(p))


def _no_constant(name: str) -> None:
    raise InvalidParameterError(f"the design file holds {name}; every number must be finite.")


def _field(data: Any, key: str, where: str) -> Any:
    if not isinstance(data, dict) or key not in data:
        raise InvalidParameterError(f"{where}: the field {key!r} is missing.")
    return data[key]


def _matrix(value: Any, shape: tuple[int | None, int | None], where: str) -> np.ndarray:
    """A finite real matrix of the given shape (None: any size along that axis)."""
    try:
        M = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{where} is not a matrix of numbers.") from None
    if M.ndim == 1 and M.size == 0:
        M = M.reshape(0, 0)
    if M.ndim != 2:
        raise InvalidParameterError(f"{where} must be a matrix (a list of rows), got "
                                    f"{M.ndim} dimension(s).")
    for axis, want in enumerate(shape):
        if want is not None and M.shape[axis] != want:
            raise InvalidParameterError(
                f"{where} has shape {M.shape[0]}x{M.shape[1]}; expected "
                f"{'x'.join('n' if s is None else str(s) for s in shape)} "
                f"({'rows' if axis == 0 else 'columns'} do not match).")
    if not np.all(np.isfinite(M)):
        raise InvalidParameterError(f"{where} has non-finite entries; every entry must be finite.")
    return M


def _statespace(value: Any, n_in: int, n_out: int, where: str) -> control.StateSpace:
    import control

    A = _matrix(_field(value, "A", where), (None, None), f"{where}.A")
    n = A.shape[0]
    if A.shape[1] != n:
        raise InvalidParameterError(f"{where}.A must be square, got {A.shape[0]}x{A.shape[1]}.")
    B = _matrix(_field(value, "B", where), (n, n_in), f"{where}.B") if n else np.zeros((0, n_in))
    C = _matrix(_field(value, "C", where), (n_out, n), f"{where}.C") if n else np.zeros((n_out, 0))
    D = _matrix(_field(value, "D", where), (n_out, n_in), f"{where}.D")
    return control.ss(A, B, C, D)


def design_from_dict(data: dict[str, Any], *, source: str = "the design") -> ImpedanceDesign:
    """The design held by the content of a design file (see :func:`load_design`).

    The inverse of :func:`design_to_dict`: the content is checked (schema and
    version, ports, matrix shapes, finite entries, the parameters' own checks)
    and the controller verified again by :func:`make_design`. The recorded
    robust figures of a specification design are kept only while the
    controller is the one they were computed for.

    Parameters
    ----------
    data : dict
        The parsed JSON of a design file; anything else is rejected.
    source : str, optional
        What to call the content in messages (the file's name); default
        ``"the design"``.

    Returns
    -------
    ImpedanceDesign
        The design; ``controller_changed`` when its verified norms differ from
        the stored ones (the certificate is then dropped and a note says so).

    Raises
    ------
    InvalidParameterError
        When the content is not a design of this schema version or is
        inconsistent; the message names ``source`` and the field.

    Examples
    --------
    >>> import sea_impedance as si
    >>> from sea_impedance.design.baselines import cascade_pi
    >>> p = si.PAPER_PLATFORM
    >>> target = si.ImpedanceTarget.stiffness(0.6, p)
    >>> d = si.make_design(p, target, si.Weights.for_actuator(p, target),
    ...                    cascade_pi(p, target, kp=200.0, ki=2000.0))
    >>> data = design_to_dict(d)
    >>> data["controller"]["D"][0][1] *= 1.5          # edit the controller by hand
    >>> design_from_dict(data).controller_changed
    True
    >>> design_from_dict({"schema": "other"}, source="mine.json")
    Traceback (most recent call last):
        ...
    sea_impedance.errors.InvalidParameterError: mine.json is not a sea-impedance design file ...
    """
    schema = _field(data, "schema", source)
    if schema != SCHEMA:
        raise InvalidParameterError(f"{source} is not a sea-impedance design file (schema "
                                    f"{schema!r}, expected {SCHEMA!r}).")
    version = _field(data, "schema_version", source)
    if version != SCHEMA_VERSION:
        raise InvalidParameterError(
            f"{source} has design schema version {version!r}; this sea-impedance "
            f"({__version__}) reads version {SCHEMA_VERSION}. Design it again with this version.")
    try:
        params = SEAParameters(**_field(data, "params", source))
        target = ImpedanceTarget(**_field(data, "target", source))
    except TypeError as exc:
        raise InvalidParameterError(f"{source}: params or target has unknown fields ({exc}).") \
            from None
    weights_data = _field(data, "weights", source)
    weights = Weights(**{name: _statespace(_field(weights_data, name, f"{source}: weights"),
                                           1, 1, f"{source}: weights.{name}")
                         for name in _WEIGHTS})
    ctrl = _field(data, "controller", source)
    for key, want in _PORTS.items():
        if _field(ctrl, key, f"{source}: controller") != want:
            raise InvalidParameterError(
                f"{source}: the controller's {key} are {ctrl[key]!r}; an impedance controller "
                f"maps {_PORTS['inputs']} to {_PORTS['outputs']}.")
    K = _statespace(ctrl, 2, 1, f"{source}: controller")
    bounds = _field(data, "bounds", source)
    certified = _field(data, "certified", source)
    solver = _field(data, "solver", source)
    stored = _field(data, "verified", source)
    notes = tuple(str(n) for n in _field(data, "notes", source))
    spec = _spec(data, source)
    record = SolverInfo(name=str(_field(solver, "name", source)),
                        status=str(_field(solver, "status", source)),
                        iterations=int(solver.get("iterations") or 0),
                        time=float(solver.get("time_s") or 0.0),
                        stages=_stages(solver.get("stages") or [], source))
    kind, time_s, h2_minimized = _provenance(data, record, source)
    design = make_design(params, target, weights, K, kind=kind,
                         gamma_e=_optional(bounds, "gamma_e", source),
                         gamma_u=_optional(bounds, "gamma_u", source),
                         certified_hinf=_optional(certified, "hinf", source),
                         certified_h2=_optional(certified, "h2", source),
                         solver=record, time_s=time_s, notes=notes,
                         stored_norms=(_optional(stored, "hinf", source),
                                       _optional(stored, "h2", source)),
                         version=str(_field(data, "package_version", source)))
    if not h2_minimized:
        design = dataclasses.replace(design, provenance=dataclasses.replace(
            design.provenance, h2_minimized=False))
    if spec is None:
        return design
    # The robust figures are recorded, not recomputed (seconds per model): kept only while the
    # controller is the one they were computed for.
    robust = (_field(data, "metrics", source) or {}).get("robust")
    unchanged = not design.controller_changed
    metrics = design.metrics
    if robust is not None and unchanged and metrics is not None:
        metrics = dataclasses.replace(metrics, robust=dict(robust))
    elif robust is not None:
        design = dataclasses.replace(design, notes=design.notes + (
            "the recorded robust check no longer applies (the controller changed); run "
            "robust_analysis again",))
    return dataclasses.replace(design, spec=spec, metrics=metrics)


def _stages(value: Any, source: str) -> tuple[StageInfo, ...]:
    """The LMI solves of the solver record (absent from older files; a solve without its kind,
    written before the kinds, is read as an optimization)."""
    if not isinstance(value, list):
        raise InvalidParameterError(f"{source}: solver.stages must be a list of solves.")
    try:
        return tuple(StageInfo(purpose=str(v["purpose"]), status=str(v["status"]),
                               iterations=int(v["iterations"]),
                               setup_time=float(v["setup_time"]),
                               solve_time=float(v["solve_time"]),
                               kind=str(v.get("kind", "optimize")),
                               value=None if v.get("value") is None else float(v["value"]))
                     for v in value)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidParameterError(f"{source}: solver.stages holds a solve without its "
                                    f"purpose, status, iterations, setup_time and solve_time "
                                    f"({exc!r}).") from None


def _provenance(data: dict[str, Any], solver: SolverInfo,
                source: str) -> tuple[DesignKind, float, bool]:
    """The design's kind, time and whether H2 was minimized; inferred for older files."""
    value = data.get("provenance")
    if value is None:
        # Written before the provenance table: the solver's name and status tell the kind.
        kind: DesignKind = ("spec" if solver.name == "SLSQP" else
                            "tuned" if (solver.name, solver.status) == ("baseline", "tuned") else
                            "baseline" if solver.name == "baseline" else
                            "given" if solver.name == "none" else "mixed")
        return kind, float("nan"), True
    kind = _field(value, "kind", f"{source}: provenance")
    if kind not in get_args(DesignKind):
        raise InvalidParameterError(f"{source}: provenance.kind is {kind!r}; expected one of "
                                    f"{', '.join(get_args(DesignKind))}.")
    time_s = _optional(value, "time_s", f"{source}: provenance")
    return kind, math.nan if time_s is None else time_s, bool(value.get("h2_minimized", True))


def _spec(data: Any, source: str) -> ImpedanceSpec | None:
    value = data.get("spec") if isinstance(data, dict) else None
    if value is None:
        return None
    if not isinstance(value, dict):
        raise InvalidParameterError(f"{source}: spec must be a table of ImpedanceSpec fields.")
    try:
        return ImpedanceSpec.from_dict(value)
    except TypeError as exc:
        raise InvalidParameterError(f"{source}: spec is not an ImpedanceSpec ({exc}).") from None


def _optional(data: Any, key: str, where: str) -> float | None:
    value = _field(data, key, where)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidParameterError(f"{where}: {key} must be a finite number or null, got "
                                    f"{value!r}.")
    return float(value)
