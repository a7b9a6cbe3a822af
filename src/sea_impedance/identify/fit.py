"""Fit the SEA's parameters to a rig log, with honest 95 % intervals.

The method is output error in the time domain (Ljung 1999, sec. 7.3): the
sampled linear model of :mod:`.model`, driven by the logged command (and link
position), is fitted to the logged torque (and motor position) by nonlinear
least squares over the logarithms of the unknown parameters, each channel
weighted by its residual's standard deviation. A constant offset per channel
and a Coulomb friction ``-tau_c sign(omega_A)`` on the motor enter linearly and
are solved for at every step (variable projection); without the friction term a
rig's dry friction is read as viscous damping (``b_f`` 13 % high on the
stand-in). The search starts from a Sobol screen of a wide box (1/30 to 30 times
a reference actuator), and the command's delay is the whole number of samples
with the smallest residual.

Each 95 % half-width is ``1.96`` standard errors plus a model-error term:

* the standard errors come from the sandwich (heteroscedasticity- and
  autocorrelation-consistent) covariance ``H^-1 S H^-1`` with the Newey-West
  estimate ``S`` of the score's long-run covariance, never below the classical
  ``sigma^2 (J^T J)^-1``: a rig's residual is not white;
* noise averages out over a long log but a model error does not: it is the
  same in every run, and with tens of thousands of samples a residual model
  error of a few per cent of the noise biases the estimate by more than its
  standard error. The friction is the model's approximate part, so the fit is
  made twice, with the friction's direction resolved at the samples and on a
  grid ten times finer; how far that refinement moves each estimate is added
  to its half-width (the finer model's error is taken to be at most the
  refinement's step, as in Richardson's error estimate).

The coverage of these intervals over repeated noisy stand-in logs is measured
in ``tests/test_identify.py``. The last ``validation`` fraction of the log is
kept out of the fit and used to report the fit percentage
``100 (1 - |y - y_hat| / |y - mean(y)|)`` on data the fit has not seen.

References
----------
L. Ljung, *System Identification: Theory for the User*, 2nd ed., Prentice Hall
1999, sec. 7.3 and 9.3 (asymptotic covariance). W. K. Newey and K. D. West,
"A simple, positive semi-definite, heteroskedasticity and autocorrelation
consistent covariance matrix", Econometrica 55(3), 703-708, 1987.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from ..errors import InvalidParameterError
from ..parameters import SEAParameters
from ..spec import ParameterUncertainty
from .frequency import COHERENT, frequency_response
from .model import (
    DYNAMIC,
    FRICTION_OVERSAMPLE,
    STATIC,
    Inputs,
    friction_response,
    friction_shape,
    motor_velocity,
    simulate,
    undetermined,
)
from .rig_log import RigLog

__all__ = ["Identification", "identify", "Z95", "MAX_DELAY"]

#: Two-sided 95 % normal quantile.
Z95 = 1.959963984540054
#: Largest command delay searched, samples.
MAX_DELAY = 6
#: Largest relative half-width written to the uncertainty table (which needs < 1).
MAX_TABLE_HALF_WIDTH = 0.9
#: Passes of the friction direction through the motor's response to the friction.
FRICTION_ITERATIONS = 3
_SCREEN = 32


@dataclass(frozen=True, eq=False)
class Identification:
    """Result of :func:`identify`.

    Attributes
    ----------
    params : SEAParameters
        The known fields and the estimates.
    estimated : tuple of str
        The fields estimated from the log.
    std : dict of str to float
        Standard error of each estimate, in its unit.
    half_width : dict of str to float
        Relative half-width of each 95 % interval (``0.05`` is +-5 %):
        ``1.96`` standard errors plus ``model_error``.
    delay_samples : int
        Estimated delay from logging a command to its reaching the servo.
    channels : tuple of str
        The fitted output columns.
    residual_std : dict of str to float
        Standard deviation of each channel's residual on the fitted part.
    fit_percent : dict of str to float
        Fit percentage of each channel on the held-out part.
    offsets : dict of str to float
        The estimated constant offset of each channel.
    split_s : float
        Time (from the log's start) where the held-out part begins.
    coulomb_friction : float
        Estimated Coulomb friction on the motor side, Nm (0 when not estimated).
    model_error : dict of str to float
        The part of each half-width that is not statistical: the relative change
        of the estimate when the friction is resolved on the model's fine grid
        instead of at the samples (see the module docstring).
    covariance : numpy.ndarray
        Covariance of the logarithms of the estimates, in ``estimated`` order.
    """

    params: SEAParameters
    estimated: tuple[str, ...]
    std: dict[str, float]
    half_width: dict[str, float]
    delay_samples: int
    channels: tuple[str, ...]
    residual_std: dict[str, float]
    fit_percent: dict[str, float]
    offsets: dict[str, float]
    split_s: float
    coulomb_friction: float
    model_error: dict[str, float]
    covariance: np.ndarray = field(repr=False)

    def interval(self, name: str) -> tuple[float, float]:
        """The 95 % interval of an estimated field, in its unit."""
        value = getattr(self.params, name)
        return value * (1 - self.half_width[name]), value * (1 + self.half_width[name])

    def predict(self, log: RigLog) -> dict[str, np.ndarray]:
        """The model's channels for ``log``'s command, with the estimated offsets and friction."""
        out = simulate(self.params, log.omega_d, log.phi_L, log.dt, self.delay_samples,
                       outputs=self.channels)
        if self.coulomb_friction:
            omega = motor_velocity(self.params, log.omega_d, log.phi_L, log.dt,
                                   self.delay_samples, tau_c=self.coulomb_friction)
            fr = friction_response(self.params, friction_shape(omega, 0.0), log.dt,
                                   self.channels)
            out = {c: out[c] + self.coulomb_friction * fr[c] for c in self.channels}
        return {c: out[c] + self.offsets[c] for c in self.channels}

    def uncertainty(self) -> ParameterUncertainty:
        """The estimated fields' 95 % intervals as the spec design's uncertainty set."""
        return ParameterUncertainty({n: min(h, MAX_TABLE_HALF_WIDTH)
                                     for n, h in self.half_width.items()})

    def to_toml(self, path: str | Path, *, source: str = "") -> Path:
        """Write the parameter file: the ``SEAParameters`` keys and an ``[uncertainty]`` table.

        ``design --params FILE`` then designs for every actuator in the 95 %
        box (the table is the spec design's uncertainty set, see
        :class:`~sea_impedance.ParameterUncertainty`).
        """
        path = Path(path)
        units = {f.name: f.metadata["unit"] for f in dataclasses.fields(SEAParameters)}
        lines = [f"# Identified by sea-impedance identify{' from ' + source if source else ''}.",
                 f"# Estimated: {', '.join(self.estimated)}; known: "
                 f"{', '.join(n for n in units if n not in self.estimated)}.",
                 f"# Command delay {self.delay_samples} sample(s); Coulomb friction "
                 f"{self.coulomb_friction:.4g} Nm (not a model parameter); held-out fit "
                 + ", ".join(f"{c} {v:.2f} %" for c, v in self.fit_percent.items()) + "."]
        for name, unit in units.items():
            value = getattr(self.params, name)
            note = f"  # {unit}"
            if name in self.half_width:
                lo, hi = self.interval(name)
                note += f", estimated, 95 % interval [{lo:.6g}, {hi:.6g}]"
            lines.append(f"{name} = {value!r}{note}")
        lines += ["", "[uncertainty]",
                  "# Relative half-widths of the 95 % intervals of the estimated fields."]
        for name, h in self.uncertainty().relative.items():
            capped = "  # capped: the interval reaches zero" if h < self.half_width[name] else ""
            lines.append(f"{name} = {h!r}{capped}")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path

    def to_dict(self) -> dict[str, Any]:
        return {"params": self.params.to_dict(), "estimated": list(self.estimated),
                "std": self.std, "half_width_95": self.half_width,
                "delay_samples": self.delay_samples, "channels": list(self.channels),
                "residual_std": self.residual_std, "fit_percent": self.fit_percent,
                "offsets": self.offsets, "split_s": self.split_s,
                "coulomb_friction": self.coulomb_friction, "model_error": self.model_error}


def _channels(log: RigLog) -> tuple[str, ...]:
    return ("tau_L",) + tuple(c for c in ("phi_A", "omega_A") if getattr(log, c) is not None)


def _check_known(known: Mapping[str, float]) -> dict[str, float]:
    names = DYNAMIC + STATIC
    bad = [k for k in known if k not in names]
    if bad:
        raise InvalidParameterError(
            f"unknown parameter(s) {bad} in known; the SEAParameters fields are {list(names)}.")
    missing = [s for s in STATIC if s not in known]
    if missing:
        raise InvalidParameterError(
            f"a log of omega_d, tau_L, phi_L, phi_A cannot determine {missing} (they do not "
            f"enter the dynamics); give them as known, e.g. --known "
            + " ".join(f"{s}=..." for s in missing) + ".")
    # SEAParameters validates the values (positive, finite) when it is built.
    SEAParameters.paper().replace(**{k: v for k, v in known.items()})
    return {k: float(v) for k, v in known.items()}


def identify(log: RigLog, known: Mapping[str, float], *, reference: SEAParameters | None = None,
             validation: float = 0.2, max_half_width: float = 0.5,
             friction: bool = True) -> Identification:
    """Estimate the actuator's unknown parameters from a rig log.

    Parameters
    ----------
    log : RigLog
        The checked log (:func:`~sea_impedance.identify.read_log`).
    known : mapping of str to float
        Fields the user knows: at least ``r``, ``K_g`` and ``velocity_limit``
        (no log determines them), usually also the drive's ``K_pv`` and
        ``K_iv``. The other dynamic fields are estimated.
    reference : SEAParameters, optional
        Centre of the search box (default: the paper's Table 1); the box spans
        1/30 to 30 times it.
    validation : float
        Fraction of the log held out for validation (0 to 0.5).
    friction : bool
        Also estimate a Coulomb friction torque on the motor side (reported as
        ``coulomb_friction``; the linear model has only ``b_f``). Without it a
        rig's dry friction is read as viscous damping and biases ``b_f``.
    max_half_width : float
        Refuse a result whose 95 % interval on any estimate is wider than this
        relative half-width (the log does not determine it).

    Returns
    -------
    Identification

    Raises
    ------
    InvalidParameterError
        When the log's columns cannot determine the unknowns (naming which to
        fix), or it determines them too loosely (naming the interval and what
        to change in the experiment).
    """
    if not isinstance(log, RigLog):
        raise InvalidParameterError(f"log must be a RigLog (read_log(path)), got "
                                    f"{type(log).__name__}.")
    known = _check_known(known)
    unknown = [n for n in DYNAMIC if n not in known]
    if not unknown:
        raise InvalidParameterError(
            "every dynamic parameter is given as known; leave at least one of "
            f"{list(DYNAMIC)} to estimate.")
    channels = _channels(log)
    motor_side = len(channels) > 1
    options = undetermined(unknown, motor_side=motor_side, link_moves=not log.link_clamped)
    if options is not None:
        cols = ", ".join(log.columns)
        what = ("with the link clamped (no phi_L) and no phi_A or omega_A"
                if log.link_clamped and not motor_side else f"from the columns {cols}")
        raise InvalidParameterError(
            f"{what}, the log determines only some combinations of {unknown}, not each one; "
            "fix " + " or ".join("+".join(o) for o in options[:6])
            + " with --known (the drive's K_pv and K_iv are usually known), or log phi_A "
            "or a moving phi_L.")
    if not 0.0 <= validation <= 0.5:
        raise InvalidParameterError(f"validation must be a fraction from 0 to 0.5, got "
                                    f"{validation!r}.")
    ref = reference if reference is not None else SEAParameters.paper()
    ref_values = {n: getattr(ref, n) for n in unknown}
    ref_values = {n: (v if v > 0 else 1e-3) for n, v in ref_values.items()}
    n_all = log.t.size
    n_fit = int(round(n_all * (1.0 - validation)))
    fit_log = log if n_fit == n_all else log.segment(0.0, n_fit * log.dt)
    problem = _Problem(fit_log, known, unknown, channels, ref_values, friction)

    # Screen the box at delay 1 and fit its best three starts there; from the best, fit at
    # every delay up to MAX_DELAY.
    sobol = qmc.Sobol(len(unknown), seed=7).random(_SCREEN)
    starts = [np.zeros(len(unknown))] + [math.log(30.0) * (2 * s - 1) for s in sobol]
    scores = sorted((problem.cost(x, 1), i) for i, x in enumerate(starts))
    first = min((problem.solve(starts[i], 1) for _, i in scores[:3]), key=lambda sol: sol.cost)
    sols = {d: first if d == 1 else problem.solve(first.x, d) for d in range(MAX_DELAY + 1)}
    delay = min(sols, key=lambda d: sols[d].cost)
    # Re-weight each channel by its residual, then solve again from there.
    problem.reweight(sols[delay].x, delay)
    x = coarse = problem.solve(sols[delay].x, delay).x
    if friction:
        problem.oversample = FRICTION_OVERSAMPLE
        x = problem.solve(coarse, delay).x
    # The friction model's own error, gauged by how far its refinement moved the estimate.
    shift = np.abs(x - coarse)
    cov_log = problem.covariance(x, delay)
    values = problem.values(x)
    std_rel = np.sqrt(np.diag(cov_log))
    params = SEAParameters.paper().replace(**known, **values)
    std = {n: float(values[n] * s) for n, s in zip(unknown, std_rel, strict=True)}
    # The interval on the logarithm mapped back is asymmetric; the half-width reported is
    # the larger side, so the symmetric box of the uncertainty table contains it.
    half = {n: float(math.expm1(Z95 * s + d))
            for n, s, d in zip(unknown, std_rel, shift, strict=True)}
    model_error = {n: float(math.expm1(d)) for n, d in zip(unknown, shift, strict=True)}
    loose = {n: h for n, h in half.items() if h > max_half_width}
    if loose:
        def width(h: float) -> str:
            return f"+-{100 * h:.0f} %" if h < 10 else "+-1000 % or more"

        worst = max(loose, key=lambda n: loose[n])
        band = frequency_response(log.omega_d, log.tau_L, log.rate_hz).coherent_band()
        seen = (f"tau_L is coherent with omega_d (coherence >= {COHERENT:g}) only from "
                f"{band[0]:.3g} to {band[1]:.3g} Hz" if band else
                f"tau_L is nowhere coherent with omega_d (coherence < {COHERENT:g})")
        raise InvalidParameterError(
            f"the log determines {worst} only to {width(loose[worst])} (95 % interval), looser "
            f"than the +-{100 * max_half_width:.0f} % allowed"
            + (f"; also {', '.join(n for n in loose if n != worst)}" if len(loose) > 1 else "")
            + f"; {seen}: excite a wider band (0.1 to 40 Hz), longer, or with more amplitude, "
            "or give it as known.")
    _, beta = problem.responses(x, delay)
    offsets = {c: float(beta[i]) for i, c in enumerate(channels)}
    tau_c = float(beta[-1]) if friction else 0.0
    whole = Identification(params=params, estimated=tuple(unknown), std=std, half_width=half,
                           delay_samples=delay, channels=channels, residual_std={},
                           fit_percent={}, offsets=offsets, split_s=n_fit * log.dt,
                           coulomb_friction=tau_c, model_error=model_error,
                           covariance=cov_log)
    sim = whole.predict(log)
    resid_std, fit_pct = {}, {}
    for c in channels:
        y = getattr(log, c)
        r = y - sim[c]
        resid_std[c] = float(np.std(r[:n_fit]))
        held = slice(n_fit, None) if n_fit < n_all else slice(0, None)
        spread = np.linalg.norm(y[held] - np.mean(y[held]))
        fit_pct[c] = float(100.0 * (1.0 - np.linalg.norm(r[held]) / spread)) if spread else 0.0
    return replace(whole, residual_std=resid_std, fit_percent=fit_pct)


class _Problem:
    """Weighted output-error residuals over ``x``: the logarithms of the unknowns.

    """

    def __init__(self, log: RigLog, known: dict[str, float], unknown: list[str],
                 channels: tuple[str, ...], ref: dict[str, float], friction: bool):
        self.log, self.known, self.unknown, self.channels = log, known, unknown, channels
        self.friction = friction
        # The motor velocity the friction acts on, frozen at a point (``freeze``): it would
        # otherwise be simulated anew at each evaluation, on the fine grid.
        self.omega: np.ndarray | None = None
        self.inputs: dict[int, Inputs] = {}
        # The friction is resolved at the samples while searching, and on the finer grid
        # of the model for the final fit.
        self.oversample = 1
        self.ref = np.array([ref[n] for n in unknown])
        self.y = {c: getattr(log, c) for c in channels}
        self.scale = {c: 1.0 / max(float(np.std(self.y[c])), 1e-300) for c in channels}
        self.fixed = {n: v for n, v in known.items() if n in DYNAMIC}

    def values(self, x: np.ndarray) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.unknown, self.ref * np.exp(x), strict=True)}

    def params(self, x: np.ndarray) -> SEAParameters:
        return SEAParameters.paper().replace(**self.fixed, **self.values(x))

    def responses(self, x: np.ndarray, delay: int) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """The model's channels for ``x`` and the linear terms' least-squares coefficients.

        The linear terms are a constant offset per channel and, with
        ``friction``, one Coulomb torque ``tau_c`` acting as
        ``-tau_c sign(omega_A)`` on the motor (variable projection: they are
        solved for at every ``x``).
        """
        p = self.params(x)
        log = self.log
        if delay not in self.inputs:
            self.inputs[delay] = Inputs(log.dt, log.omega_d, log.phi_L, delay)
        sim = self.inputs[delay].response(p, self.channels)
        n, nc = log.t.size, len(self.channels)
        columns = np.zeros((nc * n, nc + (1 if self.friction else 0)))
        for i in range(nc):
            columns[i * n:(i + 1) * n, i] = 1.0
        if self.friction:
            omega = self.omega if self.omega is not None else motor_velocity(
                p, log.omega_d, log.phi_L, log.dt, delay, oversample=self.oversample)
            fr = friction_response(p, friction_shape(omega, 0.0), log.dt, self.channels,
                                   oversample=self.oversample)
            columns[:, nc] = np.concatenate([fr[c] for c in self.channels])
        w = np.concatenate([np.full(n, self.scale[c]) for c in self.channels])
        target = np.concatenate([self.y[c] - sim[c] for c in self.channels])
        beta = np.linalg.lstsq(columns * w[:, None], target * w, rcond=None)[0]
        fitted = columns @ beta
        return {c: sim[c] + fitted[i * n:(i + 1) * n]
                for i, c in enumerate(self.channels)}, beta

    def residuals(self, x: np.ndarray, delay: int) -> np.ndarray:
        if np.any(np.abs(x) > 30):
            return np.full(len(self.channels) * self.log.t.size, 1e6)
        sim, _ = self.responses(x, delay)
        out = np.concatenate([self.scale[c] * (self.y[c] - sim[c]) for c in self.channels])
        return out if np.all(np.isfinite(out)) else np.full(out.size, 1e6)

    def cost(self, x: np.ndarray, delay: int) -> float:
        return float(np.sum(self.residuals(x, delay) ** 2))

    def freeze(self, x: np.ndarray | None, delay: int) -> None:
        """Fix the motor velocity the friction acts on to the model's at ``x`` (None: free).

        It includes the friction of the last estimate of ``tau_c``
        (:func:`.model.motor_velocity`), passed through ``FRICTION_ITERATIONS``
        times.
        """
        self.omega = None
        if x is None or not self.friction:
            return
        p = self.params(x)
        log = self.log
        tau_c = 0.0
        for _ in range(FRICTION_ITERATIONS):
            self.omega = motor_velocity(p, log.omega_d, log.phi_L, log.dt, delay, tau_c=tau_c,
                                        oversample=self.oversample)
            tau_c = float(self.responses(x, delay)[1][-1])

    def solve(self, x0: np.ndarray, delay: int) -> Any:
        """Least squares from ``x0``, the motor velocity re-frozen after each pass."""
        x = x0
        for _ in range(2 if self.friction else 1):
            self.freeze(x, delay)
            sol = least_squares(self.residuals, x, args=(delay,), method="lm", x_scale=1.0,
                                diff_step=1e-6, max_nfev=400 * (len(x0) + 1))
            x = sol.x
        self.freeze(x, delay)
        return sol

    def reweight(self, x: np.ndarray, delay: int) -> None:
        r = self.residuals(x, delay)
        n = self.log.t.size
        for i, c in enumerate(self.channels):
            s = float(np.std(r[i * n:(i + 1) * n])) / self.scale[c]
            self.scale[c] = 1.0 / max(s, 1e-300)

    def covariance(self, x: np.ndarray, delay: int) -> np.ndarray:
        """Covariance of ``x`` (the logarithms): Newey-West sandwich, at least the classical.

        Each variance is the larger of the sandwich's and the classical
        ``sigma^2 (J^T J)^-1``'s; the correlations are the sandwich's.
        """
        n, k = self.log.t.size, x.size
        r0 = self.residuals(x, delay)
        step = 1e-6
        jac = np.empty((r0.size, k))
        for j in range(k):
            dx = np.zeros(k)
            dx[j] = step
            jac[:, j] = (self.residuals(x + dx, delay) - self.residuals(x - dx, delay)) / (2 * step)
        # Score per sample, summed over the channels of that sample.
        g = (jac * r0[:, None]).reshape(len(self.channels), n, k).sum(axis=0)
        hess = jac.T @ jac
        lags = int(math.ceil(4.0 * (n / 100.0) ** (2.0 / 9.0)))
        # The residual of a sampled loop decorrelates over its slowest time constant, often
        # hundreds of samples at 1 kHz: use a bandwidth of at least a second's worth.
        lags = max(lags, int(round(1.0 / self.log.dt)))
        lags = min(lags, n // 4)
        spectrum = np.fft.rfft(g, n=2 * n, axis=0)
        auto = np.fft.irfft(spectrum[:, :, None] * np.conj(spectrum[:, None, :]), axis=0)[:lags + 1]
        S = auto[0].copy()
        for lag in range(1, lags + 1):
            w = 1.0 - lag / (lags + 1.0)
            S += w * (auto[lag] + auto[lag].T)
        inv = np.linalg.pinv(hess)
        sandwich = inv @ S @ inv
        # With a white residual the Newey-West estimate is noisy and on average a little low
        # (it is built from estimated residuals); never report less than the classical one.
        classical = float(np.mean(r0 ** 2)) * inv
        dc, ds = np.diag(classical), np.diag(sandwich)
        ratio = np.divide(dc, ds, out=np.ones_like(dc), where=ds > 0)
        scale = np.sqrt(np.maximum(ratio, 1.0))
        return sandwich * np.outer(scale, scale)
