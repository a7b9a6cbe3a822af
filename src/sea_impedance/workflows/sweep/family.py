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
    schedule is one-dimensional in K_d). The points whose status is ``ok`` are
    loaded from their design files; the failed ones are left out.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep's folder (``results.csv`` and ``designs/``, as
        :func:`~sea_impedance.workflows.sweep.runner.run_sweep` writes them).
    rate_hz : float
        The loop rate the schedule runs at, Hz (> 0).
    hysteresis : float
        Fraction of the spacing of two adjacent designs by which the commanded K_d
        must be nearer the new one before the schedule switches, in [0, 0.5);
        default :data:`~sea_impedance.deploy.schedule.DEFAULT_HYSTERESIS` (0.25).

    Returns
    -------
    ScheduledImpedanceController
        The designs, sorted by K_d (N·m/rad), discretized at ``rate_hz``.

    Raises
    ------
    InvalidParameterError
        If the folder has no designed point; if an option other than
        ``kd_fraction`` and ``kd`` varies among them; or if the schedule refuses
        the designs or the values (fewer than two designs, a design with
        :math:`B_d` or :math:`M_d`, two with one K_d, ``rate_hz`` not positive,
        ``hysteresis`` outside [0, 0.5)), or a design file is invalid.

    Examples
    --------
    >>> import tempfile
    >>> from sea_impedance.workflows.sweep import SweepGrid, run_sweep
    >>> grid = SweepGrid.from_dict({"kd_fraction": [0.6, 0.9]})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     _ = run_sweep(grid, folder, workers=0, progress=False)
    ...     schedule = schedule_from_sweep(folder, 1000.0)
    >>> schedule.K_d.round(5).tolist(), schedule.rate_hz
    ([0.02904, 0.04356], 1000.0)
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

