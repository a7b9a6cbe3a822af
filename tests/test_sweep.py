"""Design sweeps: grid files, Dask (a LocalCluster and a scheduler on 127.0.0.1), resume,
outputs. Every point is a real design; the reference is the serial run in this process."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import sea_impedance as si
from sea_impedance.cli import main
from sea_impedance.errors import InvalidParameterError
from sea_impedance.workflows.sweep import load_grid, read_results, run_sweep
from sea_impedance.workflows.sweep.grid import SweepGrid
from sea_impedance.workflows.sweep.outputs import pareto_front, write_outputs

# 0.6 K_s at gamma_e = 0.01 is infeasible: the z_inf feedthrough alone gives 0.019955
# (tests/test_cli.py pins that message); the other three points design.
GRID = "kd_fraction = [0.6, 0.9]\ngamma_e = [0.033, 0.01]\n"


def _grid(tmp_path, text=GRID, name="grid.toml"):
    path = tmp_path / name
    path.write_text(text)
    return load_grid(path)


def _figures(rows):
    """Every column but the time taken (which differs from run to run)."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "grid.toml").write_text(GRID)
    result = run_sweep(load_grid(d / "grid.toml"), d / "serial", workers=0, progress=False)
    return d, result


def test_the_grid_is_the_product_in_file_order(tmp_path):
    grid = _grid(tmp_path, "kd_fraction = [0.3, 0.6]\nrobust = 0.1\ngamma_e = [1, 2, 3]\n")
    points = grid.points()
    assert len(points) == 6 and grid.swept == ("kd_fraction", "gamma_e")
    assert points[0].argv() == ["design", "--kd-fraction=0.3", "--robust=0.1",
                                "--gamma-e=1.0"]
    assert [dict(p.options)["gamma_e"] for p in points[:3]] == [1.0, 2.0, 3.0]
    # the id names the options, not the position: a grown grid keeps the old ids
    grown = _grid(tmp_path, "kd_fraction = [0.3, 0.45, 0.6]\nrobust = 0.1\n"
                            "gamma_e = [1, 2, 3]\n", "grown.toml")
    assert {p.id for p in points} <= {p.id for p in grown.points()}
    assert len({p.id for p in grown.points()}) == 9


@pytest.mark.parametrize("text, message", [
    ("kd_fractoin = [0.3]\n", r"'kd_fractoin' is not an option of sea-impedance design; did "
                              r"you mean 'kd_fraction'\?"),
    ("gamma_e = 'big'\n", r"gamma_e = 'big' is not a number"),
    ("gamma_e = [0.1, nan]\n", r"gamma_e = nan must be finite"),
    ("kd_fraction = []\n", r"kd_fraction = \[\] has no value"),
    ("verify_samples = 2.5\n", r"verify_samples = 2.5 must be an integer"),
    ("passivity_band = [0.1, 5, 7]\n", r"passivity_band takes 2 numbers"),
    ("params = 'missing.toml'\nkd_fraction = 0.3\n", r"params file .*missing.toml.* does not "
                                                     r"exist \(paths are relative"),
    ("params = 'sea.toml'\n", r"sets only params"),
    ("kd_fraction = [0.3\n", r"is not valid TOML"),
])
def test_a_bad_grid_is_named(tmp_path, text, message):
    (tmp_path / "sea.toml").write_text("J_A = 7e-4\n")
    with pytest.raises(InvalidParameterError, match=message):
        _grid(tmp_path, text)


def test_grid_values_the_command_line_could_misread(tmp_path):
    # a list of lists sweeps a two-number option; one list is one value
    swept = _grid(tmp_path, "passivity_band = [[0.1, 5], [0.2, 10]]\nrobust = 0.1\n")
    assert [dict(p.options)["passivity_band"] for p in swept.points()] == [[0.1, 5.0],
                                                                           [0.2, 10.0]]
    assert swept.points()[1].argv()[1:4] == ["--passivity-band", "0.2", "10.0"]
    fixed = _grid(tmp_path, "passivity_band = [0.1, 5]\nkd_fraction = [0.3, 0.6]\n", "f.toml")
    assert fixed.swept == ("kd_fraction",)
    # a small negative value is not read as a flag; 1 and 1.0 are one point
    neg = _grid(tmp_path, "passivity_margin = -0.00001\n", "n.toml").points()[0]
    assert neg.argv() == ["design", "--passivity-margin=-1e-05"]
    one = _grid(tmp_path, "kd_fraction = 1\n", "i.toml").points()[0]
    assert one.id == _grid(tmp_path, "kd_fraction = 1.0\n", "j.toml").points()[0].id
    with pytest.raises(InvalidParameterError, match=r"kd_fraction = \[0.3, 0.3, 0.6\] repeats"):
        _grid(tmp_path, "kd_fraction = [0.3, 0.3, 0.6]\n", "d.toml")


def test_the_actuator_is_part_of_a_points_id(tmp_path):
    (tmp_path / "a.toml").write_text("J_A = 7e-4\n")
    a = _grid(tmp_path, "params = 'a.toml'\nkd_fraction = 0.3\n", "ga.toml").points()[0]
    (tmp_path / "a.toml").write_text("J_A = 8e-4\n")
    b = _grid(tmp_path, "params = 'a.toml'\nkd_fraction = 0.3\n", "gb.toml").points()[0]
    paper = _grid(tmp_path, "kd_fraction = 0.3\n", "gc.toml").points()[0]
    assert len({a.id, b.id, paper.id}) == 3


def test_an_empty_grid_and_a_missing_file_are_refused(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"is empty; give at least one"):
        SweepGrid.from_dict({})
    with pytest.raises(InvalidParameterError, match=r"grid file .*nope.toml' does not exist"):
        load_grid(tmp_path / "nope.toml")


def test_the_serial_sweep_designs_each_point_as_design_does(serial):
    _d, result = serial
    rows = result.rows
    assert [r["status"] for r in rows] == ["ok", "InfeasibleSpecificationError", "ok", "ok"]
    assert "0.019955" in rows[1]["error"] and rows[1]["design"] is None
    target = si.ImpedanceTarget.stiffness(0.9, si.PAPER_PLATFORM)
    direct = si.design_impedance_controller(si.PAPER_PLATFORM, target, gamma_e=0.01)
    assert rows[3]["hinf_norm"] == pytest.approx(direct.hinf_norm, rel=1e-9)
    assert rows[3]["h2_norm"] == pytest.approx(direct.h2_norm, rel=1e-9)
    assert rows[3]["tracking_error_Nm"] == pytest.approx(direct.metrics.tracking_error_Nm,
                                                         rel=1e-9)
    for r in rows:
        if r["status"] == "ok":
            d = si.load_design(result.out_dir / r["design"])
            assert d.hinf_norm == pytest.approx(r["hinf_norm"], rel=1e-12)
            assert d.hinf_norm <= r["gamma_e"] * (1 + 1e-9)


def test_a_local_cluster_gives_the_serial_results(serial):
    d, result = serial
    on_dask = run_sweep(load_grid(d / "grid.toml"), d / "dask", workers=2, progress=False)
    assert _figures(on_dask.rows) == _figures(result.rows)
    assert _figures(read_results(d / "dask")) == _figures(read_results(d / "serial"))


def _users_environment() -> dict[str, str]:
    """This session's environment without the variables a sweep sets for its workers (as a
    user's shell would have it), for the fresh interpreters of the tests below."""
    import os
    return {k: v for k, v in os.environ.items()
            if k not in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "MPLBACKEND", "PYTHONHASHSEED",
                         "MALLOC_TRIM_THRESHOLD_")}


_WORKER_THREADS = """
import json, multiprocessing, os, sys
from threadpoolctl import threadpool_info


def report():
    import numpy, scipy.linalg  # the BLAS libraries a design loads
    try:   # the environment the process started with (Linux)
        with open("/proc/self/environ", "rb") as fh:
            start = dict(e.decode().split("=", 1) for e in fh.read().split(b"\\0") if b"=" in e)
    except OSError:
        start = None
    return {"threads": sorted({p["num_threads"] for p in threadpool_info()}),
            "mpl": os.environ.get("MPLBACKEND"), "hash": hash("sea-impedance"),
            "start": None if start is None else [start.get("OPENBLAS_NUM_THREADS"),
                                                 start.get("PYTHONHASHSEED")]}


if __name__ == "__main__":
    if sys.argv[1] == "foreign":
        # a forkserver this session started before the sweep, with the user's environment
        import multiprocessing.forkserver
        multiprocessing.get_context("forkserver").set_forkserver_preload(["numpy"])
        multiprocessing.forkserver.ensure_running()
    from distributed import Client
    from sea_impedance.workflows.sweep.runner import local_cluster
    before = dict(os.environ)
    with local_cluster(2) as cluster, Client(cluster) as client:
        address = cluster.scheduler_address
        changed = sorted(k for k in set(before) | set(os.environ)
                         if before.get(k) != os.environ.get(k))
        if sys.argv[1] == "respawned":   # a worker dies; Dask starts a new one (spawned)
            import signal, time
            first, pid = sorted(client.run(os.getpid).items())[0]
            os.kill(pid, signal.SIGKILL)
            deadline = time.time() + 120
            while first in client.scheduler_info()["workers"] and time.time() < deadline:
                time.sleep(0.1)
            client.wait_for_workers(2, timeout=120)
        else:
            first = None
        reports = client.run(report)
        workers = list(reports.values())
    print(json.dumps({"workers": workers, "address": address, "changed": changed,
                      "killed_is_gone": first not in reports,
                      "parent": os.environ.get("OPENBLAS_NUM_THREADS")}))
"""


@pytest.mark.parametrize("case", ["ours", "foreign", "respawned"])
def test_the_local_cluster_workers_run_one_blas_thread(tmp_path, case):
    """Every worker of the sweep's LocalCluster runs one BLAS thread, also when the user
    exported OPENBLAS_NUM_THREADS=2 (BLAS reads it when loaded, before Dask's own ``env``
    applies), when a forkserver with that environment was already running, and after a
    worker died and Dask started another (the workers' preload caps the threads). The
    forkserver this session starts has one thread and Dask's hash seed in its starting
    environment, so a respawned worker hashes as its forked sibling does (also when the user
    exported another seed, which Dask's Nanny does not pass on); the user's
    environment is as it was once the workers are up (Dask writes its pre-spawn variables
    into it). Run in a fresh interpreter, since this session's environment already says one
    thread."""
    import json
    import subprocess
    import sys

    script = tmp_path / "threads.py"
    script.write_text(_WORKER_THREADS)
    env = _users_environment()
    env["OPENBLAS_NUM_THREADS"] = "2"
    if case == "respawned":
        env["PYTHONHASHSEED"] = "123"    # Dask's Nanny gives a spawned worker 6640 all the same
    proc = subprocess.run([sys.executable, str(script), case], capture_output=True,
                          text=True, env=env, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["address"].startswith("tcp://127.0.0.1:")
    workers = out["workers"]
    assert [(w["threads"], w["mpl"]) for w in workers] == [([1], "Agg")] * 2, out
    assert out["parent"] == "2" and out["changed"] == [], out
    assert out["killed_is_gone"], out
    if case == "respawned":      # one forked, one spawned: the same hash seed
        assert len({w["hash"] for w in workers}) == 1, out
    if case == "ours" and workers[0]["start"] is not None:
        assert [w["start"] for w in workers] == [["1", "6640"]] * 2, out


_TWO_THREADS = """
import json, os, threading
from sea_impedance.workflows.sweep import runner

before = dict(os.environ)
barrier = threading.Barrier(2)


def start():
    barrier.wait()
    runner._start_forkserver()


threads = [threading.Thread(target=start) for _ in range(2)]
for t in threads:
    t.start()
for t in threads:
    t.join()
print(json.dumps(sorted(k for k in set(before) | set(os.environ)
                        if before.get(k) != os.environ.get(k))))
"""


def test_two_threads_starting_the_forkserver_leave_the_environment_as_it_was(tmp_path):
    """Two sweeps started at once from two threads: each sets the forkserver's variables
    only while it holds the lock, so the user's OPENBLAS_NUM_THREADS=8 survives and no
    variable of the workers' is left behind. Fresh interpreter: no forkserver yet."""
    import json
    import subprocess
    import sys

    env = _users_environment()
    env["OPENBLAS_NUM_THREADS"] = "8"
    for _ in range(3):
        proc = subprocess.run([sys.executable, "-c", _TWO_THREADS], capture_output=True,
                              text=True, env=env, timeout=120, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert json.loads(proc.stdout.strip().splitlines()[-1]) == []


def _stack_loaded():
    import sys
    return all(m in sys.modules for m in ("control", "cvxpy", "sea_impedance.design"))


@pytest.mark.skipif("forkserver" not in __import__("multiprocessing").get_all_start_methods(),
                    reason="this platform has no forkserver (the workers are spawned)")
def test_the_workers_start_with_the_design_stack_loaded():
    """The LocalCluster's workers are forked from a forkserver that imported the design
    stack once: before any task, python-control, cvxpy and the design module are there
    (a spawned worker would have imported none of them)."""
    from distributed import Client

    from sea_impedance.workflows.sweep.runner import local_cluster
    with local_cluster(2) as cluster, Client(cluster) as client:
        loaded = client.run(_stack_loaded)
    assert list(loaded.values()) == [True, True]


def test_the_figures_leave_the_users_matplotlib_backend(serial, tmp_path):
    """Writing the figures does not switch matplotlib's backend (a notebook's inline
    backend, say): they are drawn on Figure objects, without pyplot."""
    import matplotlib

    d, result = serial
    before = matplotlib.get_backend()
    matplotlib.use("svg")
    try:
        files = write_outputs(tmp_path, load_grid(d / "grid.toml"), result.rows)
        assert matplotlib.get_backend() == "svg"
    finally:
        matplotlib.use(before)
    assert (tmp_path / "pareto.png").stat().st_size > 10_000 and len(files) == 3


def test_a_scheduler_started_here_gives_the_serial_results(serial):
    from distributed import LocalCluster

    d, result = serial
    with LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        remote = run_sweep(load_grid(d / "grid.toml"), d / "remote",
                           scheduler=cluster.scheduler_address, progress=False)
    assert _figures(remote.rows) == _figures(result.rows)


def test_an_interrupted_sweep_resumes_without_redesigning(serial, tmp_path):
    d, result = serial
    grid = load_grid(d / "grid.toml")
    seen = []

    def stop_after_two(row):
        seen.append(row["point"])
        if len(seen) == 2:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_sweep(grid, tmp_path / "s", workers=0, progress=False, on_point=stop_after_two)
    assert [r["point"] for r in read_results(tmp_path / "s")] == seen     # both on disk
    with pytest.raises(InvalidParameterError, match=r"already holds a sweep \(2 points"):
        run_sweep(grid, tmp_path / "s", workers=0, progress=False)
    resumed = run_sweep(grid, tmp_path / "s", workers=0, progress=False, resume=True)
    assert resumed.designed == 2
    assert _figures(read_results(tmp_path / "s")) == _figures(read_results(d / "serial"))
    grown = _grid(tmp_path, "kd_fraction = [0.6, 0.9, 0.3]\ngamma_e = [0.033, 0.01]\n",
                  "grown.toml")
    again = run_sweep(grown, tmp_path / "s", workers=0, progress=False, resume=True)
    assert again.designed == 2 and len(again.rows) == 6
    assert [r["kd_fraction"] for r in again.rows] == [0.6, 0.6, 0.9, 0.9, 0.3, 0.3]
    failed = {r["point"] for r in again.rows if r["status"] != "ok"}
    retried = run_sweep(grown, tmp_path / "s", workers=0, progress=False, resume=True,
                        retry_failed=True)
    assert retried.designed == len(failed) >= 1
    assert len(read_results(tmp_path / "s")) == 6           # each point once
    with pytest.raises(InvalidParameterError, match=r"give resume=True too"):
        run_sweep(grown, tmp_path / "s", workers=0, progress=False, retry_failed=True)
    # a grid that loses an option keeps its values in the file; the result is the new grid's
    fewer = _grid(tmp_path, "kd_fraction = [0.6, 0.9]\ngamma_e = 0.033\n", "fewer.toml")
    last = run_sweep(fewer, tmp_path / "s", workers=0, progress=False, resume=True)
    assert last.designed == 0 and len(last.rows) == 2
    kept = read_results(tmp_path / "s")
    assert len(kept) == 6 and {r["gamma_e"] for r in kept} == {"0.033", "0.01"}
    # and one that gains an axis designs its new points; figures and report are its own
    more = _grid(tmp_path, "kd_fraction = [0.6, 0.9]\ngamma_e = 0.033\ngamma_u = [30.0]\n",
                 "more.toml")
    gained = run_sweep(more, tmp_path / "s", workers=0, progress=False, resume=True)
    assert gained.designed == 2 and len(gained.rows) == 2
    assert "2 points, 2 designed" in (tmp_path / "s" / "report.html").read_text()


def test_the_outputs_hold_the_same_rows(serial):
    import pyarrow.parquet as pq

    d, result = serial
    table = pq.read_table(d / "serial" / "results.parquet").to_pylist()
    for a, b in zip(table, result.rows, strict=True):
        for k, v in b.items():
            if isinstance(v, float):
                assert a[k] == pytest.approx(v, rel=1e-15)
            else:
                assert a[k] == v or (a[k] is None and v in (None, ""))
    assert (d / "serial" / "pareto.png").stat().st_size > 10_000
    assert not (d / "serial" / "zwidth.png").exists()        # B_d was not swept
    page = (d / "serial" / "report.html").read_text()
    assert "4 points, 3 designed" in page and "InfeasibleSpecificationError" in page
    assert page.count("data:image/png;base64,") == 1


def test_the_pareto_front_by_brute_force():
    rng = np.random.default_rng(7)
    x, y = rng.random(60), rng.random(60)
    front = set(pareto_front(x, y).tolist())
    for i in range(60):
        beaten = any(x[j] <= x[i] and y[j] <= y[i] and (x[j], y[j]) != (x[i], y[i])
                     for j in range(60))
        assert (i in front) is (not beaten)


def test_a_zwidth_map_when_stiffness_and_damping_are_swept(tmp_path):
    """The figure from rows (the design is tested above): the region and its boundary."""
    grid = _grid(tmp_path, "kd_fraction = [0.2, 0.5, 0.8]\nbd_fraction = [0.0, 0.5, 1.0]\n")
    rows = []
    for p in grid.points():
        o = dict(p.options)
        margin = 5.0 - 10.0 * o["kd_fraction"] + 4.0 * o["bd_fraction"]
        rows.append({"point": p.id, **o, "status": "ok", "error": "", "hinf_norm": 1.0,
                     "h2_norm": 1.0, "tracking_error_Nm": 1e-3 * (1 + o["kd_fraction"]),
                     "worst_band_error_Nm": 1e-2, "peak_velocity_rad_s": 10 * o["bd_fraction"],
                     "passivity_margin_deg": margin, "seconds": 1.0, "design": None})
    files = write_outputs(tmp_path, grid, rows)
    assert tmp_path / "zwidth.png" in files and (tmp_path / "zwidth.png").stat().st_size > 10_000


def test_the_command_line(serial, tmp_path, capsys):
    d, _ = serial
    out = tmp_path / "cli"
    assert main(["sweep", str(d / "grid.toml"), "--out", str(out), "--workers", "0",
                 "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "4 points (4 designed now), 3 ok, 1 failed" in text
    with open(out / "results.csv", newline="") as fh:
        header = next(csv.reader(fh))
    assert header == ["point", "kd_fraction", "gamma_e", "status", "error", "hinf_norm",
                      "h2_norm", "tracking_error_Nm", "worst_band_error_Nm",
                      "peak_velocity_rad_s", "passivity_margin_deg", "seconds", "design"]
    assert main(["sweep", str(d / "grid.toml"), "--out", str(out), "--workers", "0"]) == 2
    assert "already holds a sweep" in capsys.readouterr().err
    assert main(["sweep", str(d / "grid.toml"), "--out", str(out), "--resume",
                 "--workers", "0", "--quiet"]) == 0
    assert "(0 designed now)" in capsys.readouterr().out
    assert math.isfinite(float(read_results(out)[0]["hinf_norm"]))


@pytest.mark.parametrize("name", ["zwidth.toml", "pareto.toml"])
def test_the_example_grids_are_valid(name):
    from pathlib import Path

    grid = load_grid(Path(__file__).resolve().parents[1] / "examples" / name)
    assert len(grid.points()) >= 10 and grid.swept


def test_a_point_that_cannot_be_designed_returns_its_error():
    from sea_impedance.workflows.sweep.point import design_point, failed_point

    bad = design_point({"kd_fraction": "abc"})
    assert bad["json"] is None and bad["row"]["status"] == "InvalidParameterError"
    assert "kd_fraction = 'abc' is not a number" in bad["row"]["error"]
    both = design_point({"kd_fraction": 0.6, "kd": 0.03})
    assert "give either --kd or --kd-fraction" in both["row"]["error"]
    toml = design_point({"kd_fraction": 0.6, "gamma_e": 0.05}, params_text="J_A = -1.0\n")
    assert toml["row"]["status"] == "InvalidParameterError" and "J_A" in toml["row"]["error"]
    lost = failed_point(OSError("worker lost"), 1.5)["row"]
    assert (lost["status"], lost["error"], lost["seconds"]) == ("OSError", "worker lost", 1.5)
