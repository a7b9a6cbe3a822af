"""Data against model for an identification: figures and a self-contained HTML page.

``write_report(log, result, out)`` writes

* ``bode.png``: the Welch estimate of each logged channel over ``omega_d``
  (:func:`~sea_impedance.identify.frequency_response`) against the fitted
  model's response (computed the same way from the model's simulated channel,
  so both carry the same windowing), with the coherence below;
* ``residuals.png``: the residual of each channel over time and its
  histogram against the normal density of its standard deviation;
* ``validation.png``: the held-out part of the log against the model's
  prediction, with the fit percentage;
* ``report.html``: the estimates with their 95 % intervals and the three figures.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np

from .fit import Identification
from .frequency import COHERENT, frequency_response
from .rig_log import RigLog

__all__ = ["write_report"]

_UNITS = {"tau_L": "Nm", "phi_A": "rad", "omega_A": "rad/s"}


def _figure(rows: int, cols: int, size: tuple[float, float]) -> tuple[object, np.ndarray]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = np.array(fig.subplots(rows, cols, squeeze=False))
    return fig, axes


def _bode(log: RigLog, result: Identification, model: dict[str, np.ndarray], path: Path) -> Path:
    channels = result.channels
    fig, axes = _figure(3, len(channels), (5.2 * len(channels), 7.5))
    for j, c in enumerate(channels):
        data = frequency_response(log.omega_d, getattr(log, c), log.rate_hz)
        fit = frequency_response(log.omega_d, model[c], log.rate_hz)
        unit = f"{_UNITS[c]}/(rad/s)"
        axes[0, j].loglog(data.f, np.abs(data.H), ".", ms=2, color="0.5", label="log (Welch)")
        axes[0, j].loglog(fit.f, np.abs(fit.H), "-", lw=1.2, color="C0", label="fitted model")
        axes[0, j].set_ylabel(f"|{c} / omega_d| ({unit})")
        axes[0, j].set_title(f"{c} over omega_d", fontsize=10)
        axes[0, j].legend(fontsize=8)
        axes[1, j].semilogx(data.f, np.degrees(np.unwrap(np.angle(data.H))), ".", ms=2,
                            color="0.5")
        axes[1, j].semilogx(fit.f, np.degrees(np.unwrap(np.angle(fit.H))), "-", lw=1.2,
                            color="C0")
        axes[1, j].set_ylabel("phase (deg)")
        axes[2, j].semilogx(data.f, data.coherence, "-", lw=1, color="C2")
        axes[2, j].axhline(COHERENT, color="0.6", lw=0.8, ls="--")
        axes[2, j].set_ylim(0, 1.05)
        axes[2, j].set_ylabel("coherence")
        axes[2, j].set_xlabel("frequency (Hz)")
        for ax in axes[:, j]:
            ax.grid(True, which="both", lw=0.3)
    fig.savefig(path, dpi=110)  # type: ignore[attr-defined]
    return path


def _residuals(log: RigLog, result: Identification, model: dict[str, np.ndarray],
               path: Path) -> Path:
    channels = result.channels
    fig, axes = _figure(len(channels), 2, (10.0, 2.8 * len(channels)))
    for i, c in enumerate(channels):
        r = getattr(log, c) - model[c]
        axes[i, 0].plot(log.t, r, lw=0.4, color="C3")
        axes[i, 0].axvline(result.split_s, color="0.3", lw=0.8, ls="--")
        axes[i, 0].set_ylabel(f"{c} residual ({_UNITS[c]})")
        axes[i, 0].set_xlabel("t (s); dashed: start of the held-out part")
        s = float(np.std(r)) or 1.0
        axes[i, 1].hist(r, bins=80, density=True, color="C3", alpha=0.6)
        grid = np.linspace(-4 * s, 4 * s, 200)
        axes[i, 1].plot(grid, np.exp(-0.5 * (grid / s) ** 2) / (s * np.sqrt(2 * np.pi)),
                        color="k", lw=1, label=f"normal, std {s:.3g}")
        axes[i, 1].legend(fontsize=8)
        axes[i, 1].set_xlabel(f"{c} residual ({_UNITS[c]})")
    fig.savefig(path, dpi=110)  # type: ignore[attr-defined]
    return path


def _validation(log: RigLog, result: Identification, model: dict[str, np.ndarray],
                path: Path) -> Path:
    channels = result.channels
    fig, axes = _figure(len(channels), 1, (10.0, 2.8 * len(channels)))
    held = log.t >= result.split_s if result.split_s < log.t[-1] else np.ones(log.t.size, bool)
    # At most five seconds, so that the signals can be told apart.
    held &= log.t < log.t[held][0] + 5.0
    for i, c in enumerate(channels):
        ax = axes[i, 0]
        ax.plot(log.t[held], getattr(log, c)[held], lw=0.8, color="0.4", label="log")
        ax.plot(log.t[held], model[c][held], lw=0.8, color="C0", ls="--", label="model")
        ax.set_ylabel(f"{c} ({_UNITS[c]})")
        ax.set_title(f"held-out data: fit {result.fit_percent[c]:.2f} %", fontsize=10)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.savefig(path, dpi=110)  # type: ignore[attr-defined]
    return path


def write_report(log: RigLog, result: Identification, out: str | Path) -> list[Path]:
    """Write ``bode.png``, ``residuals.png``, ``validation.png`` and ``report.html`` in ``out``.

    The figures are those of the module docstring, drawn without a display
    (``matplotlib.figure.Figure``, 110 dpi); the HTML page embeds them and
    lists each parameter with its 95 % interval.

    Parameters
    ----------
    log : RigLog
        The whole log that was identified (fitted and held-out parts).
    result : Identification
        The result of :func:`~sea_impedance.identify.identify` on ``log``.
    out : str or pathlib.Path
        The folder to write into (created if needed; files of the same names
        are overwritten).

    Returns
    -------
    list of pathlib.Path
        The files written: the three figures, then ``report.html``.

    Examples
    --------
    >>> import tempfile
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation, identify
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"])
    >>> known = {n: getattr(p, n) for n in ("K_pv", "K_iv", "r", "K_g", "velocity_limit")}
    >>> result = identify(log, known, friction=False)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     [f.name for f in write_report(log, result, tmp)]
    ['bode.png', 'residuals.png', 'validation.png', 'report.html']
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    model = result.predict(log)
    figures = [_bode(log, result, model, out / "bode.png"),
               _residuals(log, result, model, out / "residuals.png"),
               _validation(log, result, model, out / "validation.png")]
    rows = []
    for name in result.params.to_dict():
        value = getattr(result.params, name)
        if name in result.estimated:
            lo, hi = result.interval(name)
            rows.append(f"<tr><td>{name}</td><td>{value:.6g}</td><td>[{lo:.6g}, {hi:.6g}]</td>"
                        f"<td>±{100 * result.half_width[name]:.3g} %</td></tr>")
        else:
            rows.append(f"<tr><td>{name}</td><td>{value:.6g}</td><td>known</td><td></td></tr>")
    imgs = "".join(
        f"<figure><img alt='{p.name}' src='data:image/png;base64,"
        f"{base64.b64encode(p.read_bytes()).decode('ascii')}'><figcaption>{p.name}"
        "</figcaption></figure>" for p in figures)
    fits = ", ".join(f"{c} {v:.2f} %" for c, v in result.fit_percent.items())
    page = ("<!doctype html><html lang='en'><head><meta charset='utf-8'>"
            "<title>sea-impedance identification</title><style>body{font-family:sans-serif;"
            "margin:2em}td,th{padding:2px 8px;border-bottom:1px solid #ddd}img{max-width:100%}"
            "</style></head><body>"
            f"<h1>Identification of {html.escape(log.source)}</h1>"
            f"<p>{log.t.size} samples at {log.rate_hz:g} Hz; columns "
            f"{html.escape(', '.join(log.columns))}; command delay {result.delay_samples} "
            f"sample(s); Coulomb friction {result.coulomb_friction:.4g} Nm; fit on the held-out "
            f"part (from {result.split_s:g} s): {html.escape(fits)}.</p>"
            "<table><tr><th>parameter</th><th>value</th><th>95 % interval</th>"
            f"<th>half-width</th></tr>{''.join(rows)}</table>{imgs}</body></html>\n")
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return figures + [path]
