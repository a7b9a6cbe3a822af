"""Design sweeps: many designs from one grid file, on Dask, with Pareto and Z-width maps.

:func:`load_grid` reads the grid (``design`` options, each a value or a list),
:func:`run_sweep` designs every point (a LocalCluster here, an existing
scheduler, or serially) and writes ``results.csv``, ``results.parquet``, each
design's JSON, ``pareto.png``, ``zwidth.png`` and ``report.html``;
:func:`schedule_from_sweep` turns a sweep over K_d into a gain-scheduled controller.
"""

from .family import schedule_from_sweep
from .grid import SweepGrid, SweepPoint, load_grid
from .point import METRIC_COLUMNS, design_point
from .runner import SweepResult, read_results, run_sweep

__all__ = ["SweepGrid", "SweepPoint", "SweepResult", "load_grid", "run_sweep", "read_results",
           "design_point", "schedule_from_sweep", "METRIC_COLUMNS"]
