"""The ``sweep`` command: every point of a grid file designed on Dask."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_sweep_commands"]

_GRID_HELP = """\
The grid file is TOML: any option of `sea-impedance design` by its long name with
underscores, as a value or a list (the points are the Cartesian product), and
params = "my_sea.toml" for the actuator (relative to the grid file):

    kd_fraction = [0.3, 0.45, 0.6, 0.75, 0.9]
    bd_fraction = [0.0, 0.5, 1.0]
    robust = 0.1

examples:
  sea-impedance sweep grid.toml --out sweep/                 # LocalCluster, one worker per core
  sea-impedance sweep grid.toml --out sweep/ --workers 0     # serially, in this process
  sea-impedance sweep grid.toml --out sweep/ --resume        # only the points not yet done
  sea-impedance sweep grid.toml --out sweep/ --scheduler tcp://10.0.0.5:8786
"""


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..workflows.sweep import load_grid, run_sweep

    grid = load_grid(args.grid)
    result = run_sweep(grid, Path(args.out), workers=args.workers, scheduler=args.scheduler,
                       resume=args.resume or args.retry_failed,
                       retry_failed=args.retry_failed, progress=not args.quiet)
    ok = len(result.rows) - len(result.failed)
    print(f"sweep {args.grid}: {len(result.rows)} points ({result.designed} designed now), "
          f"{ok} ok, {len(result.failed)} failed")
    for r in result.failed:
        print(f"  {r['point']}: {r['status']}: {str(r['error'])[:160]}")
    print("wrote " + ", ".join(str(p) for p in result.files) + f" and {Path(args.out)}/designs/")
    return 0


def add_sweep_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``sweep`` on the main parser's subparsers.

    ``sweep GRID.toml --out DIR`` loads the grid
    (:func:`~sea_impedance.workflows.sweep.grid.load_grid`) and runs it
    (:func:`~sea_impedance.workflows.sweep.runner.run_sweep`) with ``--workers``,
    ``--scheduler``, ``--resume``, ``--retry-failed`` (which implies ``--resume``)
    and ``--quiet``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        What ``ArgumentParser.add_subparsers`` returned.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="sea-impedance")
    >>> add_sweep_commands(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["sweep", "grid.toml", "--out", "sweep/", "--workers", "0"])
    >>> str(args.grid), args.out, args.workers, args.resume
    ('grid.toml', 'sweep/', 0, False)
    """
    p = sub.add_parser("sweep", help="design every point of a grid file, on Dask",
                       description="Design, verify and measure every point of a grid of "
                                   "design options exactly as `design` does, on a Dask "
                                   "LocalCluster (127.0.0.1) or an existing scheduler; write "
                                   "results.csv and .parquet, each design's JSON, pareto.png, "
                                   "zwidth.png and report.html.",
                       formatter_class=argparse.RawDescriptionHelpFormatter, epilog=_GRID_HELP)
    p.add_argument("grid", metavar="GRID.toml", type=Path, help="the grid file")
    p.add_argument("--out", metavar="DIR", required=True, help="the sweep's folder")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="worker processes of the LocalCluster (default: the number of "
                            "cores; 0: serially in this process)")
    where.add_argument("--scheduler", metavar="ADDR", default=None,
                       help="an existing Dask scheduler, tcp://host:port or tls://host:port "
                            "(TLS certificates from the Dask configuration, "
                            "distributed.comm.tls)")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in --out: design only the points not yet in its "
                        "results.csv (also after the grid grew)")
    p.add_argument("--retry-failed", action="store_true",
                   help="resume, and design again the points that failed")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_sweep)
