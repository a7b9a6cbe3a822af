"""Design sweeps: many designs from one grid file, on Dask, with Pareto and Z-width maps.

:func:`load_grid` reads the grid (``design`` options, each a value or a list),
:func:`run_sweep` designs every point (a LocalCluster here, an existing
scheduler, or serially) and writes ``results.csv``, ``results.parquet``, each
design's JSON, ``pareto.png``, ``zwidth.png`` and ``report.html``;
:func:`schedule_from_sweep` turns a sweep over K_d into a gain-scheduled controller.

Running a sweep on workers loads no design code in this process (the workers
design): :func:`schedule_from_sweep`, which needs the runtime controllers, is
imported on first use (PEP 562).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .grid import SweepGrid, SweepPoint, load_grid
from .point import METRIC_COLUMNS, design_point
from .runner import SweepResult, read_results, run_sweep

if TYPE_CHECKING:
    from .family import schedule_from_sweep

__all__ = ["SweepGrid", "SweepPoint", "SweepResult", "load_grid", "run_sweep", "read_results",
           "design_point", "schedule_from_sweep", "METRIC_COLUMNS"]


def __getattr__(name: str) -> Any:
    """``schedule_from_sweep`` from :mod:`.family` on first access (PEP 562)."""
    if name != "schedule_from_sweep":
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .family import schedule_from_sweep

    globals()[name] = schedule_from_sweep
    return schedule_from_sweep


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
