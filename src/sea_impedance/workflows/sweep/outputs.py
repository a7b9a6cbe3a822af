"""What a finished sweep writes besides ``results.csv``: Parquet, figures, a report.

* ``results.parquet``: the same rows (numbers as numbers);
* ``pareto.png``: tracking error against peak velocity command over the
  designed points, the non-dominated ones (no other point has both a smaller
  error and a smaller velocity) marked and joined; a second panel with the
  verified H-infinity against H2 norm when ``gamma_e`` and ``gamma_u`` are
  both swept;
* ``zwidth.png`` when the stiffness (``kd_fraction`` or ``kd``) and
  ``bd_fraction`` are both swept: the targets that were designed and are
  passive over the band, those that are not, and the zero-margin contour of
  the passivity margin (the Z-width boundary: Colgate and Brown 1994);
* ``report.html``: both tables and figures in one self-contained page.
"""

from __future__ import annotations

import base64
import html
import importlib
import math
import threading
from pathlib import Path
from typing import Any

import numpy as np

from .grid import SweepGrid

__all__ = ["write_outputs", "pareto_front", "import_in_background"]

#: The libraries :func:`write_outputs` draws and writes with.
LIBRARIES = ("pyarrow.parquet", "matplotlib.figure", "matplotlib.backends.backend_agg")


def import_in_background() -> threading.Thread:
    """Import ``LIBRARIES`` in a daemon thread (about 0.5 s on a first use), so that a sweep
    whose workers are starting has them loaded by the time it writes its outputs. A library
    that is missing or fails to import is left for :func:`write_outputs` to report.

    Returns
    -------
    threading.Thread
        The started daemon thread, named ``"sweep-output-imports"``; join it to wait
        for the imports.

    Examples
    --------
    >>> thread = import_in_background()
    >>> thread.join()
    >>> thread.name, thread.is_alive()
    ('sweep-output-imports', False)
    """
    def load() -> None:
        for name in LIBRARIES:
            try:
                importlib.import_module(name)
            except Exception:  # noqa: BLE001 - write_outputs imports it again, and says why
                pass
    thread = threading.Thread(target=load, name="sweep-output-imports", daemon=True)
    thread.start()
    return thread


def _keys(rows: list[dict[str, Any]]) -> list[str]:
    """Every column of the rows, in first-seen order."""
    return list(dict.fromkeys(k for r in rows for k in r))


def _float(x: Any) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def pareto_front(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats in both ``x`` and ``y`` (both minimized),
    sorted by ``x``.

    A point is dominated when another is no worse in both and better in one; points
    with a non-finite coordinate are never on the front.

    Parameters
    ----------
    x, y : numpy.ndarray
        The two figures of each point, of one length (any units, e.g. rad/s and
        N·m); anything :func:`numpy.asarray` takes as floats.

    Returns
    -------
    numpy.ndarray
        The indices (integers) of the non-dominated points, by increasing ``x``
        (ties by ``y``).

    Examples
    --------
    >>> pareto_front(np.array([1.0, 2.0, 3.0, 2.5]), np.array([3.0, 1.0, 0.5, 2.0])).tolist()
    [0, 1, 2]
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = []
    for i in range(len(x)):
        dominated = np.any((x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i])))
        if not dominated and np.isfinite(x[i]) and np.isfinite(y[i]):
            keep.append(i)
    return np.array(sorted(keep, key=lambda i: (x[i], y[i])), dtype=int)


def _parquet(out: Path, grid: SweepGrid, rows: list[dict[str, Any]]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    numeric = {"hinf_norm", "h2_norm", "tracking_error_Nm", "worst_band_error_Nm",
               "peak_velocity_rad_s", "passivity_margin_deg", "seconds"}
    swept_numbers = {name for name, values in grid.axes
                     if all(isinstance(v, int | float) and not isinstance(v, bool)
                            for v in values)}
    table: dict[str, list[Any]] = {}
    for k in _keys(rows):
        col = [r.get(k) for r in rows]
        if k in numeric or k in swept_numbers:
            col = [None if v in (None, "") else float(v) for v in col]
        else:
            col = [None if v is None else str(v) for v in col]
        table[k] = col
    path = out / "results.parquet"
    pq.write_table(pa.table(table), path)
    return path


def _pareto_figure(out: Path, grid: SweepGrid, rows: list[dict[str, Any]]) -> Path | None:
    from matplotlib.figure import Figure

    ok = [r for r in rows if r["status"] == "ok"]
    if not ok:
        return None
    both = "gamma_e" in grid.swept and "gamma_u" in grid.swept
    fig = Figure(figsize=(11 if both else 6, 4.5))   # no pyplot: the user's backend stays
    axes = fig.subplots(1, 2 if both else 1, squeeze=False)
    panels = [("peak_velocity_rad_s", "tracking_error_Nm", "peak velocity command (rad/s)",
               "2 Hz tracking error (Nm)")]
    if both:
        panels.append(("h2_norm", "hinf_norm", "verified H2 norm", "verified H-infinity norm"))
    for ax, (kx, ky, lx, ly) in zip(axes[0], panels, strict=True):
        x = np.array([_float(r.get(kx)) for r in ok])
        y = np.array([_float(r.get(ky)) for r in ok])
        front = pareto_front(x, y)
        ax.scatter(x, y, s=18, color="0.6", label="designed points")
        ax.plot(x[front], y[front], "o-", color="C3", ms=6, label="non-dominated")
        ax.set_xlabel(lx)
        ax.set_ylabel(ly)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    failed = len(rows) - len(ok)
    fig.suptitle(f"sweep over {', '.join(grid.swept) or 'one point'}: {len(ok)} designed"
                 + (f", {failed} failed" if failed else ""), fontsize=10)
    fig.tight_layout()
    path = out / "pareto.png"
    fig.savefig(path, dpi=110)
    return path


_REASONS = (("velocity", "velocity limit"), ("gain", "controller gain"),
            ("pole", "controller too fast"), ("passivity", "passivity"),
            ("sensitivity", "sensitivity |S|"), ("stability", "stability"),
            ("band error", "band error"))


def _reason(error: str) -> str:
    """Two words on why a point failed: its binding constraint when the message names one."""
    key = "the binding constraint is the "
    text = error.split(key, 1)[1].split(":", 1)[0] if key in error else error
    return next((short for word, short in _REASONS if word in text), "error")


def _zwidth_figure(out: Path, grid: SweepGrid, rows: list[dict[str, Any]]) -> Path | None:
    kd = next((k for k in ("kd_fraction", "kd") if k in grid.swept), None)
    if kd is None or "bd_fraction" not in grid.swept:
        return None
    from matplotlib.figure import Figure

    x = np.array([_float(r.get(kd)) for r in rows])
    y = np.array([_float(r.get("bd_fraction")) for r in rows])
    margin = np.array([_float(r["passivity_margin_deg"]) for r in rows])
    ok = np.array([r["status"] == "ok" for r in rows])
    meets = ok & (margin >= 0.0)
    fig = Figure(figsize=(8.5, 5))
    ax = fig.subplots()
    ax.scatter(x[meets], y[meets], marker="o", color="C2", s=40, label="designed, passive")
    ax.scatter(x[ok & ~meets], y[ok & ~meets], marker="s", color="C1", s=40,
               label="designed, not passive over the band")
    ax.scatter(x[~ok], y[~ok], marker="x", color="C3", s=50, label="not designed (error)")
    finite = ok & np.isfinite(margin)
    if finite.sum() >= 3 and len(set(x[finite])) > 1 and len(set(y[finite])) > 1:
        try:
            cs = ax.tricontour(x[finite], y[finite], margin[finite], levels=[0.0],
                               colors="k", linestyles="--")
            ax.clabel(cs, fmt="margin 0 deg", fontsize=7)
        except (ValueError, RuntimeError):     # a degenerate triangulation: no contour
            pass
    if meets.any() and not meets.all() and len(set(x)) > 1 and len(set(y)) > 1:
        try:   # the edge of the region that meets the spec, between its grid points
            edge = ax.tricontour(x, y, meets.astype(float), levels=[0.5], colors="C2")
            ax.clabel(edge, fmt="edge", fontsize=7)
        except (ValueError, RuntimeError):
            pass
    for xi, yi, r in zip(x, y, rows, strict=True):
        label = (f"{1e3 * _float(r['tracking_error_Nm']):.2g} mNm" if r["status"] == "ok"
                 else _reason(str(r["error"])))
        ax.annotate(label, (xi, yi), textcoords="offset points", xytext=(0, 7), fontsize=6,
                    ha="center", color="C3" if r["status"] != "ok" else "0.25")
    for axis, v in ((ax.set_xlim, x), (ax.set_ylim, y)):
        span = float(np.nanmax(v) - np.nanmin(v)) or 1.0
        axis(float(np.nanmin(v)) - 0.1 * span, float(np.nanmax(v)) + 0.12 * span)
    ax.set_xlabel("K_d / K_s" if kd == "kd_fraction" else "K_d (Nm/rad)")
    ax.set_ylabel("B_d / b_f")
    ax.set_title("Z-width: the targets designed for the spec (labels: 2 Hz error, or why not;\n"
                 "green line: edge of the region; dashed: zero passivity margin)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path = out / "zwidth.png"
    fig.savefig(path, dpi=110)
    return path


def _report(out: Path, grid: SweepGrid, rows: list[dict[str, Any]],
            figures: list[Path]) -> Path:
    cols = [c for c in _keys(rows) if c != "error"]

    def cell(v: Any) -> str:
        f = _float(v)
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(f):
            return f"{f:.4g}"
        return html.escape("–" if v in (None, "") else str(v))
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "\n".join("<tr>" + "".join(f"<td>{cell(r.get(c))}</td>" for c in cols) + "</tr>"
                     for r in rows)
    errors = "".join(f"<li><code>{html.escape(r['point'])}</code> {html.escape(r['status'])}: "
                     f"{html.escape(str(r['error']))}</li>" for r in rows if r["status"] != "ok")
    imgs = "".join(
        f"<figure><img alt='{p.name}' src='data:image/png;base64,"
        f"{base64.b64encode(p.read_bytes()).decode('ascii')}'><figcaption>{p.name}"
        "</figcaption></figure>" for p in figures)
    axes = "".join(f"<li>{html.escape(k)}: {html.escape(', '.join(map(str, v)))}</li>"
                   for k, v in grid.axes)
    ok = sum(r["status"] == "ok" for r in rows)
    page = ("<!doctype html><html lang='en'><head><meta charset='utf-8'>"
            "<title>sea-impedance sweep</title><style>body{font-family:sans-serif;margin:2em}"
            "td,th{padding:2px 6px;border-bottom:1px solid #ddd;font-size:12px}"
            "img{max-width:100%}</style></head><body>"
            f"<h1>Design sweep: {len(rows)} points, {ok} designed</h1>"
            f"<p>Actuator: {html.escape(str(grid.params_file or 'the paper platform'))}.</p>"
            f"<ul>{axes}</ul>{imgs}"
            + (f"<h2>Points that failed</h2><ul>{errors}</ul>" if errors else "")
            + f"<h2>Every point</h2><table><tr>{head}</tr>{body}</table></body></html>\n")
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path


def write_outputs(out: Path, grid: SweepGrid, rows: list[dict[str, Any]]) -> list[Path]:
    """Write the Parquet file, the figures and the report; returns their paths.

    ``pareto.png`` needs a designed point, ``zwidth.png`` a grid that sweeps
    ``kd_fraction`` (or ``kd``) and ``bd_fraction`` (see the module docstring).

    Parameters
    ----------
    out : Path
        The sweep's folder.
    grid : SweepGrid
        The grid the rows are of.
    rows : list of dict
        The rows of ``results.csv`` in grid order, as
        :attr:`~sea_impedance.workflows.sweep.runner.SweepResult.rows` holds them.

    Returns
    -------
    list of Path
        ``results.parquet``, the figures written, ``report.html``; empty (nothing
        written) when ``rows`` is empty.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> grid = SweepGrid.from_dict({"kd_fraction": [0.6, 0.9]})
    >>> rows = [{"point": "a1", "kd_fraction": 0.6, "status": "ok", "error": "",
    ...          "tracking_error_Nm": 0.0109, "peak_velocity_rad_s": 8.85},
    ...         {"point": "b2", "kd_fraction": 0.9, "status": "ok", "error": "",
    ...          "tracking_error_Nm": 0.0050, "peak_velocity_rad_s": 1.69}]
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     files = write_outputs(Path(folder), grid, rows)
    >>> [path.name for path in files]
    ['results.parquet', 'pareto.png', 'report.html']
    """
    if not rows:
        return []
    files = [_parquet(out, grid, rows)]
    figures = [p for p in (_pareto_figure(out, grid, rows), _zwidth_figure(out, grid, rows))
               if p is not None]
    files += figures
    files.append(_report(out, grid, rows, figures))
    return files
