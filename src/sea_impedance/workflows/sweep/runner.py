"""Running a sweep: every point designed on Dask (or here), written as it completes.

:func:`run_sweep` sends each point of a :class:`~sea_impedance.workflows.sweep.grid.SweepGrid`
to a Dask cluster: a ``LocalCluster`` of worker processes on this machine
(listening on 127.0.0.1 only) or an existing scheduler (``tcp://`` or
``tls://``; for TLS the certificates come from the user's Dask configuration,
``distributed.comm.tls``). Each finished point is appended to
``DIR/results.csv`` at once (flushed to disk) with its design JSON in
``DIR/designs/<id>.json``, so an interrupted sweep loses no finished point and
``resume=True`` designs only the points whose id is not yet in the file (also
after the grid grew). When every point is in, the file is rewritten in grid
order, ``results.parquet``, the figures and ``report.html`` are written
(:mod:`~sea_impedance.workflows.sweep.outputs`).

``workers=0`` designs the points one after the other in this process: the
serial run the cluster's results are identical to.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import threading
from collections.abc import Callable, Generator, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import InvalidParameterError
from .grid import SweepGrid, SweepPoint
from .point import METRIC_COLUMNS, design_point, failed_point

if TYPE_CHECKING:  # imported where used: a serial sweep needs no Dask
    from distributed import LocalCluster

__all__ = ["SweepResult", "run_sweep", "read_results", "local_cluster"]

_EXTRA = "pip install 'sea-impedance[sweep]' (dask[distributed], pyarrow, tqdm, threadpoolctl)"
#: The environment of every LocalCluster worker: single-threaded BLAS (the designs are many
#: small matrices, and two threads per worker on a 2-core machine only contend).
WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "MPLBACKEND": "Agg"}


@dataclass(frozen=True)
class SweepResult:
    """A finished sweep, as :func:`run_sweep` returns it.

    Attributes
    ----------
    out_dir : Path
        Its folder.
    rows : list of dict
        One per point of the grid, in grid order (the content of ``results.csv``):
        ``point`` (the id), the options, then the
        :data:`~sea_impedance.workflows.sweep.point.METRIC_COLUMNS` (N·m, rad/s,
        deg, s) and ``design``, the design JSON's path relative to ``out_dir``.
    designed : int
        Points designed by this call (the others were already in the folder).
    files : tuple of Path
        Everything written besides the designs: ``results.csv``, then
        ``results.parquet``, the figures and ``report.html``.

    Examples
    --------
    >>> result = SweepResult(Path("sweep"), rows=[
    ...     {"point": "a1", "status": "ok"},
    ...     {"point": "b2", "status": "InfeasibleSpecificationError"}], designed=2, files=())
    >>> [r["point"] for r in result.failed]
    ['b2']
    """

    out_dir: Path
    rows: list[dict[str, Any]]
    designed: int
    files: tuple[Path, ...]

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows whose ``status`` is not ``"ok"``."""
        return [r for r in self.rows if r["status"] != "ok"]


def _columns(grid: SweepGrid, old: list[dict[str, Any]]) -> list[str]:
    """The grid's options, then those only earlier rows have (a grid that lost an option keeps
    its values in the file), then the figures."""
    names = list(grid.names)
    for r in old:
        names += [k for k in r if k not in names and k != "point" and k not in METRIC_COLUMNS]
    return ["point", *names, *METRIC_COLUMNS]


def _cell(value: Any) -> Any:
    """A grid value as a CSV/Parquet cell (a list, such as a band, as JSON)."""
    return json.dumps(value) if isinstance(value, list) else value


_NUMBERS = ("hinf_norm", "h2_norm", "tracking_error_Nm", "worst_band_error_Nm",
            "peak_velocity_rad_s", "passivity_margin_deg", "seconds")


def _typed(row: dict[str, str], point: SweepPoint | None) -> dict[str, Any]:
    """A row read back from ``results.csv`` with the types a fresh row has."""
    out: dict[str, Any] = {}
    for k, v in row.items():
        if k in _NUMBERS:
            out[k] = float(v) if v not in ("", None) else None
        elif k == "design":
            out[k] = v or None
        else:
            out[k] = v
    if point is not None:
        out.update({k: _cell(v) for k, v in point.options})
    return out


def read_results(out_dir: str | Path) -> list[dict[str, str]]:
    """The rows of ``DIR/results.csv`` (strings), one per point (the last written, after an
    interrupted retry of failed points); empty when there is none.

    Parameters
    ----------
    out_dir : str or Path
        The sweep's folder.

    Returns
    -------
    list of dict of str to str
        One row per point id, in the order the ids first appear, each the last
        row written for it; every value a string (empty for None). Empty when the
        folder has no ``results.csv``.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     _ = (Path(folder) / "results.csv").write_text(
    ...         "point,kd_fraction,status\\n"
    ...         "a1,0.3,InfeasibleSpecificationError\\nb2,0.6,ok\\na1,0.3,ok\\n")
    ...     rows = read_results(folder)
    >>> [(r["point"], r["status"]) for r in rows]
    [('a1', 'ok'), ('b2', 'ok')]
    """
    path = Path(out_dir) / "results.csv"
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        rows = {r["point"]: r for r in csv.DictReader(fh)}
    return list(rows.values())


class _Writer:
    """``results.csv`` appended row by row, each flushed to disk."""

    def __init__(self, path: Path, columns: list[str], old: list[dict[str, Any]]):
        self.path, self.columns = path, columns
        existing = None
        if path.is_file():
            with open(path, newline="", encoding="utf-8") as fh:
                existing = next(csv.reader(fh), None)
        if existing != columns:          # new sweep, or a grid that grew new options
            self._rewrite(old)
        self.fh = open(path, "a", newline="", encoding="utf-8")  # noqa: SIM115
        self.csv = csv.DictWriter(self.fh, fieldnames=columns, extrasaction="ignore")

    def _rewrite(self, rows: list[dict[str, Any]]) -> None:
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in self.columns})
        os.replace(tmp, self.path)

    def add(self, row: dict[str, Any]) -> None:
        self.csv.writerow({k: ("" if row.get(k) is None else row[k]) for k in self.columns})
        self.fh.flush()
        os.fsync(self.fh.fileno())

    def close(self, rows: list[dict[str, Any]]) -> None:
        self.fh.close()
        self._rewrite(rows)


def _serial(jobs: list[tuple[SweepPoint, dict[str, Any]]], params_text: str | None
            ) -> Generator[tuple[SweepPoint, dict[str, Any]], None, None]:
    for point, options in jobs:
        yield point, design_point(options, params_text)


#: What the forkserver imports once, so that every worker forked from it starts with the
#: design stack loaded (python-control, scipy, cvxpy: about 1.3 s per new interpreter).
PRELOAD = ("distributed", "sea_impedance.workflows.sweep.point", "sea_impedance.design")


_FORKSERVER_LOCK = threading.Lock()


def _forkserver_env() -> dict[str, str]:
    """The forkserver's environment: ``WORKER_ENV``, and the two variables of Dask's default
    ``pre-spawn-environ`` that only count when a process starts (a forked worker would miss
    them): ``MALLOC_TRIM_THRESHOLD_`` and ``PYTHONHASHSEED`` 6640, which Dask's Nanny gives
    every worker it spawns, so that a string hashes alike on every worker, also on one Dask
    respawns after a crash."""
    return {"PYTHONHASHSEED": "6640", "MALLOC_TRIM_THRESHOLD_": "65536", **WORKER_ENV}


def _start_forkserver() -> bool:
    """Start Python's forkserver with ``PRELOAD`` and ``_forkserver_env()``, if this platform
    has one (Linux, macOS); ``False`` where it has not. A forkserver of an earlier sweep that
    is still running is kept (a check, no start); one that died is started again. It
    imports in the background: this process goes on at once. One that another part of this
    session started is kept too, with its own preload and environment; the worker preload
    still caps BLAS at one thread (``sweep.worker``)."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    import multiprocessing.forkserver

    with _FORKSERVER_LOCK, _environment(_forkserver_env()):
        # set each time: Dask's first use of the forkserver context replaces the list
        multiprocessing.get_context("forkserver").set_forkserver_preload(list(PRELOAD))
        multiprocessing.forkserver.ensure_running()
    return True


def local_cluster(n_workers: int) -> LocalCluster:
    """The LocalCluster a sweep runs on: ``n_workers`` processes of one thread, on 127.0.0.1.

    No dashboard. Where the platform has it (Linux, macOS), the workers are forked
    from Python's forkserver, a clean single-threaded process that the first
    sweep of a session starts (and a later one again if it died), with
    ``_forkserver_env()`` as its environment, and that imports ``PRELOAD``: the
    first cluster of a session waits for those imports (about as long as a
    spawned worker's), a later one starts in about 0.2 s. The
    forkserver keeps the code and environment it started with for the whole
    session: after reinstalling or editing sea-impedance, start a new session.
    Elsewhere each worker is a new interpreter (``spawn``), started with
    ``WORKER_ENV`` in its environment from the first instruction (BLAS reads its
    thread count when it is loaded, before Dask's ``env`` would apply; a value
    the user exported, such as ``OPENBLAS_NUM_THREADS=8``, would otherwise win).

    Every worker, also one Dask restarts after a crash (spawned, so it imports
    the design stack itself), runs the preload ``sea_impedance.workflows.sweep.worker``,
    which caps BLAS at one thread. The variables Dask writes into this
    process's environment while it starts the workers (its ``pre-spawn-environ``)
    are set back once they are up (a worker restarted later writes them
    again). Close the cluster (or use it as a context manager) when done.

    Parameters
    ----------
    n_workers : int
        Worker processes, each of one thread.

    Returns
    -------
    distributed.LocalCluster
        The running cluster, without dashboards, its workers' environment
        :data:`WORKER_ENV`.

    Examples
    --------
    A cluster starts processes, so it is not started here; a sweep on two workers
    is ``run_sweep(grid, "sweep/", workers=2)``, and a cluster of one's own::

        with local_cluster(2) as cluster, distributed.Client(cluster) as client:
            ...

    Every worker runs with single-threaded BLAS:

    >>> WORKER_ENV["OPENBLAS_NUM_THREADS"], WORKER_ENV["MPLBACKEND"]
    ('1', 'Agg')
    """
    return _local_cluster(n_workers, _start_forkserver())


def _local_cluster(n_workers: int, forkserver: bool) -> Any:
    """:func:`local_cluster`, its forkserver (if any) already started."""
    import dask
    from distributed import LocalCluster

    # forked workers inherit the forkserver's environment; spawned ones this process's
    spawn_env = {} if forkserver else WORKER_ENV
    with _dask_environment_restored(), _environment(spawn_env), \
            dask.config.set({"distributed.worker.multiprocessing-method":
                             "forkserver" if forkserver else "spawn"}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                            host="127.0.0.1", dashboard_address=None,
                            worker_dashboard_address=None, env=dict(WORKER_ENV),
                            preload=["sea_impedance.workflows.sweep.worker"])


@contextmanager
def _kept(keys: Iterable[str]) -> Iterator[None]:
    """The variables ``keys`` of ``os.environ`` as they were before (or unset), afterwards;
    no other variable is touched."""
    before = {k: os.environ.get(k) for k in keys}
    try:
        yield
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    """``values`` in ``os.environ`` for the duration, then the previous values (or none)."""
    with _kept(values):
        os.environ.update(values)
        yield


def _dask_environment_restored() -> Any:
    """:func:`_kept` for the variables Dask's Nanny writes into this process's environment
    when it starts a worker (``distributed.nanny.pre-spawn-environ``, ``PYTHONHASHSEED``,
    ``__DASK_PARENT_PID``)."""
    import dask
    import distributed  # noqa: F401  - its configuration holds the pre-spawn variables

    return _kept({*dask.config.get("distributed.nanny.pre-spawn-environ"), "PYTHONHASHSEED",
                  "__DASK_PARENT_PID"})


def _on_dask(jobs: list[tuple[SweepPoint, dict[str, Any]]], params_text: str | None,
             workers: int | None, scheduler: str | None
             ) -> Generator[tuple[SweepPoint, dict[str, Any]], None, None]:
    from .outputs import import_in_background

    # the forkserver first, so that its imports overlap this process's from here on; the
    # outputs' libraries meanwhile, once the forkserver's variables are out of this
    # process's environment again (matplotlib reads MPLBACKEND when it is imported), so
    # not while spawned workers start (the BLAS and malloc variables Dask's Nanny writes
    # meanwhile are read by none of those imports). One sweep at a time per process: two
    # from two threads could see each other's environment changes.
    forkserver = scheduler is None and _start_forkserver()
    if scheduler is not None or forkserver:
        import_in_background()
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - the test extra installs it
        raise InvalidParameterError(f"running a sweep on Dask needs distributed: {_EXTRA}.") \
            from exc
    cluster = None
    if scheduler is None:
        cluster = _local_cluster(workers if workers is not None else (os.cpu_count() or 1),
                                 forkserver)
        client = Client(cluster)
    else:
        client = Client(scheduler)       # TLS settings from the Dask configuration
    try:
        futures = {client.submit(design_point, options, params_text, pure=False,
                                 key=f"sea-sweep-{point.id}"): point for point, options in jobs}
        for future in as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker fails its point only
                outcome = failed_point(exc)
            yield futures[future], outcome
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(grid: SweepGrid, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, retry_failed: bool = False,
              progress: bool = True, on_point: Callable[[dict[str, Any]], None] | None = None) -> SweepResult:
    """Design every point of ``grid`` and write the sweep to ``out_dir``.

    Each point is designed as ``sea-impedance design`` does
    (:func:`~sea_impedance.workflows.sweep.point.design_point`); a point that
    fails keeps its row with the error, and the sweep goes on. Every finished
    point is appended to ``results.csv`` at once, its design to
    ``designs/<id>.json``; at the end the file is rewritten in grid order and the
    outputs are written (:func:`~sea_impedance.workflows.sweep.outputs.write_outputs`).

    Parameters
    ----------
    grid : SweepGrid
        The points (:func:`~sea_impedance.workflows.sweep.grid.load_grid`).
    out_dir : str or Path
        The sweep's folder (created if needed).
    workers : int, optional
        Worker processes of the LocalCluster (default the number of cores);
        0 designs in this process, one point after the other.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:port``,
        ``tls://host:port``) instead of a LocalCluster.
    resume : bool
        Continue the sweep in ``out_dir``: design only the points not yet in
        its ``results.csv``. Without it, a folder that holds a sweep is refused.
    retry_failed : bool
        With ``resume``, also design again the points that failed (after a fix, or
        with more time).
    progress : bool
        A progress bar with the ETA on stderr (with tqdm installed); default True.
    on_point : callable, optional
        Called with each finished row (after it is on disk); default None.

    Returns
    -------
    SweepResult
        The rows of every point of the grid, in grid order, and the files written.

    Raises
    ------
    InvalidParameterError
        If ``grid`` is not a :class:`~sea_impedance.workflows.sweep.grid.SweepGrid`;
        ``workers`` is not an integer >= 0; both ``workers`` and ``scheduler`` are
        given; ``retry_failed`` is given without ``resume``; ``out_dir`` holds a
        sweep and ``resume`` is False; or a Dask run lacks ``distributed``.

    Examples
    --------
    Serially, in this process (``workers=0``); run again with ``resume=True``, the
    same folder would design nothing more (``designed`` 0):

    >>> import tempfile
    >>> from sea_impedance.workflows.sweep.grid import SweepGrid
    >>> grid = SweepGrid.from_dict({"kd_fraction": 0.9})
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     result = run_sweep(grid, folder, workers=0, progress=False)
    >>> result.designed, result.rows[0]["status"], round(result.rows[0]["hinf_norm"], 4)
    (1, 'ok', 0.0217)
    >>> [path.name for path in result.files]
    ['results.csv', 'results.parquet', 'pareto.png', 'report.html']
    """
    if not isinstance(grid, SweepGrid):
        raise InvalidParameterError(f"grid must be a SweepGrid (load_grid), got "
                                    f"{type(grid).__name__}.")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):
        raise InvalidParameterError(f"workers must be an integer >= 0, got {workers!r}.")
    if workers is not None and scheduler is not None:
        raise InvalidParameterError("give workers (a LocalCluster here) or scheduler (an "
                                    "existing cluster), not both.")
    if retry_failed and not resume:
        raise InvalidParameterError("retry_failed continues a sweep; give resume=True too "
                                    "(--resume --retry-failed).")
    out = Path(out_dir)
    old = read_results(out)
    if old and not resume:
        raise InvalidParameterError(
            f"{out} already holds a sweep ({len(old)} points in results.csv); resume it "
            "(--resume) or choose another folder.")
    out.mkdir(parents=True, exist_ok=True)
    (out / "designs").mkdir(exist_ok=True)
    points = grid.points()
    done = {r["point"] for r in old if not (retry_failed and r["status"] != "ok")}
    todo = [p for p in points if p.id not in done]
    params_text = grid.params_file.read_text(encoding="utf-8") if grid.params_file else None
    known = {p.id: p for p in points}
    by_id: dict[str, dict[str, Any]] = {r["point"]: _typed(r, known.get(r["point"]))
                                        for r in old}
    writer = _Writer(out / "results.csv", _columns(grid, old), list(by_id.values()))
    jobs = [(p, dict(p.options)) for p in todo]
    source = (_serial(jobs, params_text) if workers == 0 else
              _on_dask(jobs, params_text, workers, scheduler))
    bar = _bar(len(points), len(points) - len(todo), progress)
    try:
        for point, outcome in source:
            row = {"point": point.id, **{k: _cell(v) for k, v in point.options},
                   **outcome["row"]}
            if outcome["json"] is not None:
                rel = f"designs/{point.id}.json"
                (out / rel).write_text(outcome["json"], encoding="utf-8")
                row["design"] = rel
            writer.add(row)
            by_id[point.id] = row
            bar.update(1)
            if on_point is not None:
                on_point(row)
    finally:
        bar.close()
        source.close()        # shuts a LocalCluster down at once, also when interrupted
        writer.fh.close()
    # grid order; points of an earlier grid that this one no longer has stay in the file, at
    # the end, but the figures, the report and the result are this grid's
    ordered = [by_id[p.id] for p in points if p.id in by_id]
    writer.close(ordered + [r for i, r in by_id.items() if i not in known])
    from .outputs import write_outputs

    files = write_outputs(out, grid, ordered)
    return SweepResult(out_dir=out, rows=ordered, designed=len(todo),
                       files=(out / "results.csv", *files))


def _bar(total: int, initial: int, enabled: bool) -> Any:
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - the test extra installs it
        enabled = False
    if not enabled:
        class _Quiet:
            def update(self, n: int) -> None:
                pass

            def close(self) -> None:
                pass
        return _Quiet()
    return tqdm(total=total, initial=initial, desc="sweep", unit="design", file=sys.stderr,
                dynamic_ncols=True)
