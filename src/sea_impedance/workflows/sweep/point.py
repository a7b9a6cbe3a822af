"""One point of a sweep, designed where it runs (a Dask worker or this process).

:func:`design_point` takes the ``design`` options of a point and the
actuator file's text (so that a worker on another machine needs no shared
folder), designs it exactly as ``sea-impedance design`` does
(:func:`~sea_impedance.workflows.request.design_from_request`), and returns its row of
``results.csv`` and its design JSON. A point that cannot be designed (an
unreachable bound, an infeasible specification, bad values, or any other
exception of the design) returns its error class and message instead; nothing
is raised, so one point never stops a sweep.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from collections.abc import Mapping
from typing import Any

__all__ = ["design_point", "failed_point", "METRIC_COLUMNS"]

#: The figures of each point, after the grid's own columns.
METRIC_COLUMNS = ("status", "error", "hinf_norm", "h2_norm", "tracking_error_Nm",
                  "worst_band_error_Nm", "peak_velocity_rad_s", "passivity_margin_deg",
                  "seconds", "design")


def _number(x: Any) -> float | None:
    return float(x) if x is not None and math.isfinite(float(x)) else None


def failed_point(exc: BaseException, seconds: float = 0.0) -> dict[str, Any]:
    """The outcome of a point that could not be designed (its row says why).

    Parameters
    ----------
    exc : BaseException
        What stopped the design.
    seconds : float
        Time spent on the point, s; default 0.

    Returns
    -------
    dict
        ``{"row": row, "json": None}``: ``row`` has every :data:`METRIC_COLUMNS`
        key, ``status`` the exception's class name, ``error`` its message,
        ``seconds`` as given and the figures None.

    Examples
    --------
    >>> from sea_impedance.errors import InfeasibleSpecificationError
    >>> out = failed_point(InfeasibleSpecificationError("gamma_e too small"), 1.5)
    >>> out["row"]["status"], out["row"]["error"], out["row"]["hinf_norm"], out["json"]
    ('InfeasibleSpecificationError', 'gamma_e too small', None, None)
    """
    row: dict[str, Any] = {k: None for k in METRIC_COLUMNS}
    row.update(status=type(exc).__name__, error=str(exc), seconds=seconds)
    return {"row": row, "json": None}


def design_point(options: Mapping[str, Any], params_text: str | None = None
                 ) -> dict[str, Any]:
    """Design one point; returns ``{"row": {...}, "json": text or None}``.

    The actuator text is written to a temporary file for the design and removed
    after. Nothing is raised: any exception of the design makes the point's row
    (:func:`failed_point`).

    Parameters
    ----------
    options : mapping of str to value
        The ``design`` options of the point by their underscored names
        (:attr:`~sea_impedance.workflows.sweep.grid.SweepPoint.options`), without
        ``params``: what :meth:`~sea_impedance.workflows.request.DesignRequest.from_options`
        takes.
    params_text : str, optional
        The actuator TOML file's content; default the paper's platform.

    Returns
    -------
    dict
        ``"row"``: the :data:`METRIC_COLUMNS` of the point (``status`` ``"ok"`` or
        the error's class name, ``error``, the verified ``hinf_norm`` and
        ``h2_norm``, ``tracking_error_Nm`` and ``worst_band_error_Nm`` in N·m,
        ``peak_velocity_rad_s`` in rad/s, ``passivity_margin_deg`` in deg, a
        non-finite figure as None, ``seconds`` in s; ``design`` None, set by the
        sweep); ``"json"``: the design file's text
        (:func:`~sea_impedance.design.file.design_json`), None for a failed point.

    Examples
    --------
    >>> out = design_point({"kd_fraction": 0.9})
    >>> out["row"]["status"], round(out["row"]["hinf_norm"], 4), out["json"] is not None
    ('ok', 0.0217, True)
    >>> design_point({"kd_fraction": "high"})["row"]["error"]
    "the point: kd_fraction = 'high' is not a number."
    """
    from ...design.file import design_json
    from ..request import DesignRequest, design_from_request

    t0 = time.perf_counter()
    row: dict[str, Any] = {k: None for k in METRIC_COLUMNS}
    path = None
    try:
        values = dict(options)
        if params_text is not None:
            fd, path = tempfile.mkstemp(suffix=".toml", prefix="sea-params-")
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(params_text)
            values["params"] = path
        _, design = design_from_request(DesignRequest.from_options(values, source="the point"))
        m = design.metrics
        row.update(status="ok", error="", hinf_norm=_number(design.hinf_norm),
                   h2_norm=_number(design.h2_norm),
                   tracking_error_Nm=_number(m.tracking_error_Nm),
                   worst_band_error_Nm=_number(m.worst_band_error_Nm),
                   peak_velocity_rad_s=_number(m.peak_velocity_rad_s),
                   passivity_margin_deg=_number(m.passivity_margin_deg))
        text = design_json(design)
    except Exception as exc:  # noqa: BLE001 - recorded in the point's row, the sweep goes on
        return failed_point(exc, time.perf_counter() - t0)
    finally:
        if path is not None:
            os.unlink(path)
    row["seconds"] = time.perf_counter() - t0
    return {"row": row, "json": text}
