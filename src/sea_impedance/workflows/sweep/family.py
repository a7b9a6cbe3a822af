"""The designs of a sweep as one controller: the gain schedule over K_d.

:func:`schedule_from_sweep` reads the designed points of a sweep over
``kd_fraction`` (or ``kd``) and returns the
:class:`~sea_impedance.deploy.schedule.ScheduledImpedanceController` that
runs them (``sea-impedance export --schedule DIR``).
"""

from __future__ import annotations

from pathlib import Path

from ...deploy.schedule import DEFAULT_HYSTERESIS, ScheduledImpedanceController
from ...errors import InvalidParameterError
from .point import METRIC_COLUMNS
from .runner import read_results

__all__ = ["schedule_from_sweep"]


def schedule_from_sweep(sweep_dir: str | Path, rate_hz: float, *,
                        hysteresis: float = DEFAULT_HYSTERESIS) -> ScheduledImpedanceController:
    """The schedule of the designed points of a sweep over ``kd_fraction`` (or ``kd``).

    Every other option of the sweep must have one value among the designed points (a
    schedule is one-dimensional in K_d).
    """
    from ...design.file import load_design

    root = Path(sweep_dir)
    rows = [r for r in read_results(root) if r["status"] == "ok" and r["design"]]
    if not rows:
        raise InvalidParameterError(
            f"{root} has no designed points (results.csv with status ok); run "
            "sea-impedance sweep over kd_fraction first.")
    others = [k for k in rows[0]
              if k not in (*METRIC_COLUMNS, "point", "kd_fraction", "kd")]
    varying = [k for k in others if len({r[k] for r in rows}) > 1]
    if varying:
        raise InvalidParameterError(
            f"the sweep in {root} also varies {varying}; a schedule is over K_d only. Sweep "
            "kd_fraction alone, or copy the points of one value of the others to a folder.")
    designs = [load_design(root / r["design"]) for r in rows]
    return ScheduledImpedanceController(designs, rate_hz, hysteresis=hysteresis)

