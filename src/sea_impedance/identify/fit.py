"""Fit the SEA's parameters to a rig log, with honest 95 % intervals.

The method is output error in the time domain (Ljung 1999, sec. 7.3): the
sampled model of :mod:`sea_impedance.identify.model`, driven by the logged command (and link
position), is fitted to the logged torque (and motor position) by nonlinear
least squares, each channel weighted by its residual's standard deviation; the
unknowns are searched on a logarithmic scale (b_f, which may be 0, on a linear
one), a constant offset per channel is solved for in closed form.

In three stages:

1. a Sobol screen of a wide box (1/30 to 30 times a reference actuator) and a
   fit of the linear model with a Coulomb friction added by superposition of
   linear responses (fast, by FFT);
2. the command's delay: whole samples, the smallest residual, up to 10 ms
   (a delay at the end of the search is refused);
3. the final fit with the friction in the loop (:func:`.model.simulate_friction`:
   ``-tau_c tanh(omega_A / omega_c)`` with both estimated, integrated with the
   motion; near a reversal the friction holds the motor, which superposition
   does not reproduce and which biased b_f by up to 0.5 % on a heavy
   actuator). It runs on at most ``FRICTION_FIT_S`` of the log.

The 95 % intervals are 1.96 standard errors from the sandwich (heteroscedasticity-
and autocorrelation-consistent) covariance ``H^-1 S H^-1`` with the Newey-West
estimate ``S`` of the score's long-run covariance, never below the classical
``sigma^2 (J^T J)^-1``: a rig's residual is not white. They hold for the model
class (linear SEA, Coulomb friction, delay, offsets); an effect outside it
(Stribeck friction, backlash, a cable's own dynamics) biases the estimates by
what no noise statistic sees, and the held-out fit and residual plot are where
it shows. Their coverage over repeated noisy stand-in logs is measured in
``tests/test_identify.py`` and ``benchmarks/bench_identify_coverage.py``.

Estimates are refused when the columns do not determine them (locally, by the
invariants' rank, or globally: two actuators with the same transfer
functions), when their interval is wider than ``max_half_width``, when the fit
ran more than 1000 times from the reference, or when the model explains less
than 90 % of the held-out part of the log (the last ``validation`` fraction,
kept out of the fit; the fit percentage is ``100 (1 - |y - y_hat| / |y - mean(y)|)``).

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
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from ..errors import InvalidParameterError
from ..model.parameters import SEAParameters
from ..model.spec import ParameterUncertainty
from .frequency import COHERENT, frequency_response
from .model import (
    DYNAMIC,
    FRICTION_OVERSAMPLE,
    STATIC,
    alternatives,
    simulate,
    simulate_friction,
    undetermined,
)
from .problem import FrictionProblem, Problem
from .rig_log import RigLog

__all__ = ["Identification", "identify", "Z95", "MAX_DELAY"]

#: Two-sided 95 % normal quantile.
Z95 = 1.959963984540054
#: Largest command delay searched: this many samples, or MAX_DELAY_S if that is more.
MAX_DELAY = 6
MAX_DELAY_S = 0.01
FRICTION_FIT_S = 10.0
FRICTION_DELAY_S = 4.0
#: An estimate this many times from the reference (either way) means the fit ran away.
RUNAWAY = 1000.0
#: Least fit percentage on the held-out part for the estimates to be returned.
MIN_FIT_PERCENT = 90.0
#: Largest relative half-width written to the uncertainty table (which needs < 1).
MAX_TABLE_HALF_WIDTH = 0.9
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
        ``1.96`` standard errors, on a logarithmic scale (the
        larger side), on a linear one for b_f (which may be 0: then ``inf``).
    bounds : dict of str to tuple of float
        Each 95 % interval, in the field's unit.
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
    friction_velocity : float
        Estimated smoothing velocity of the friction
        ``-coulomb_friction tanh(omega_A / friction_velocity)``, rad/s.
    covariance : numpy.ndarray
        Covariance of the estimates' search variables (logarithms; b_f over its
        scale), in ``estimated`` order, then (with friction) of the logarithms of
        ``tau_c`` and ``omega_c`` over their starting values.

    See Also
    --------
    identify : The fit that returns it.

    Examples
    --------
    A 6 s stand-in log of the paper's actuator, link clamped (see
    :func:`identify`), fitted without friction:

    >>> import tempfile
    >>> from pathlib import Path
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation, identify
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"])
    >>> known = {n: getattr(p, n) for n in ("K_pv", "K_iv", "r", "K_g", "velocity_limit")}
    >>> result = identify(log, known, friction=False)
    >>> {n: f"{h:.2g}" for n, h in result.half_width.items()}
    {'J_A': '0.0015', 'b_f': '0.0072', 'K_s': '0.00037'}
    >>> [f"{v:.4g}" for v in result.interval("K_s")], round(result.fit_percent["tau_L"], 1)
    (['0.04838', '0.04842'], 99.6)
    >>> sorted(result.uncertainty().relative)
    ['J_A', 'K_s', 'b_f']
    >>> result.predict(log)["tau_L"].shape
    (1200,)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = result.to_toml(Path(tmp) / "identified.toml", source="stand-in")
    ...     SEAParameters.from_toml(path) == result.params
    True
    """

    params: SEAParameters
    estimated: tuple[str, ...]
    std: dict[str, float]
    half_width: dict[str, float]
    bounds: dict[str, tuple[float, float]]
    delay_samples: int
    channels: tuple[str, ...]
    residual_std: dict[str, float]
    fit_percent: dict[str, float]
    offsets: dict[str, float]
    split_s: float
    coulomb_friction: float
    friction_velocity: float
    covariance: np.ndarray = field(repr=False)

    def interval(self, name: str) -> tuple[float, float]:
        """The 95 % interval of an estimated field, in its unit (asymmetric but for b_f).

        Parameters
        ----------
        name : str
            One of :attr:`estimated` (a ``KeyError`` for another name).

        Returns
        -------
        tuple of float
            ``(low, high)`` in the field's unit (e.g. N·m/rad for ``K_s``):
            ``value * exp(+-1.96 s)`` with ``s`` the standard error of the
            field's logarithm, and ``value +- 1.96 std`` (low end at least 0)
            for ``b_f``.
        """
        return self.bounds[name]

    def predict(self, log: RigLog) -> dict[str, np.ndarray]:
        """The model's channels for ``log``'s command, with the estimated offsets and friction.

        Parameters
        ----------
        log : RigLog
            A log with the fitted channels' command (``omega_d``, and
            ``phi_L`` unless the link is clamped), at its own ``dt``.

        Returns
        -------
        dict of str to numpy.ndarray
            Each of :attr:`channels` at the log's samples, from rest, plus its
            offset: ``tau_L`` in Nm, ``phi_A`` in rad, ``omega_A`` in rad/s.
            With a ``coulomb_friction`` the friction is in the loop
            (:func:`~sea_impedance.identify.model.simulate_friction`).
        """
        if self.coulomb_friction:
            out = simulate_friction(self.params, log.omega_d, log.phi_L, log.dt,
                                    self.delay_samples, tau_c=self.coulomb_friction,
                                    omega_c=self.friction_velocity, outputs=self.channels)
        else:
            out = simulate(self.params, log.omega_d, log.phi_L, log.dt, self.delay_samples,
                           outputs=self.channels)
        return {c: out[c] + self.offsets[c] for c in self.channels}

    def uncertainty(self) -> ParameterUncertainty:
        """The estimated fields' 95 % intervals as the spec design's uncertainty set.

        Returns
        -------
        ParameterUncertainty
            The relative half-width (dimensionless) of each estimated field,
            capped at ``MAX_TABLE_HALF_WIDTH`` (0.9).
        """
        return ParameterUncertainty({n: min(h, MAX_TABLE_HALF_WIDTH)
                                     for n, h in self.half_width.items()})

    def to_toml(self, path: str | Path, *, source: str = "") -> Path:
        """Write the parameter file: the ``SEAParameters`` keys and an ``[uncertainty]`` table.

        ``design --params FILE`` then designs for every actuator in the 95 %
        box (the table is the spec design's uncertainty set, see
        :class:`~sea_impedance.ParameterUncertainty`).

        Parameters
        ----------
        path : str or pathlib.Path
            The TOML file to write (overwritten; its folders are created).
        source : str, optional
            Where the log came from, quoted in the first comment line.

        Returns
        -------
        pathlib.Path
            ``path``. Comments name the estimated and known fields, the delay,
            the friction, the held-out fit and each interval; the
            ``[uncertainty]`` table holds :meth:`uncertainty`, each half-width
            capped at 0.9 with a comment where it was.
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
            capped = (f"  # capped: the 95 % interval is wider than +-{100 * h:.0f} %"
                      if h < self.half_width[name] else "")
            lines.append(f"{name} = {h!r}{capped}")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path

    def to_dict(self) -> dict[str, Any]:
        """The result as plain data (for JSON), without the covariance.

        Returns
        -------
        dict of str to object
            ``params`` (``SEAParameters.to_dict()``), ``estimated``, ``std``,
            ``half_width_95``, ``interval_95`` (lists), ``delay_samples``,
            ``channels``, ``residual_std``, ``fit_percent``, ``offsets``,
            ``split_s``, ``coulomb_friction`` and ``friction_velocity``, in the
            units of the attributes.
        """
        return {"params": self.params.to_dict(), "estimated": list(self.estimated),
                "std": self.std, "half_width_95": self.half_width,
                "interval_95": {n: list(b) for n, b in self.bounds.items()},
                "delay_samples": self.delay_samples, "channels": list(self.channels),
                "residual_std": self.residual_std, "fit_percent": self.fit_percent,
                "offsets": self.offsets, "split_s": self.split_s,
                "coulomb_friction": self.coulomb_friction,
                "friction_velocity": self.friction_velocity}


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
             friction: bool = True, progress: Callable[[str], None] | None = None
             ) -> Identification:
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
        Fraction of the log held out for validation (0 to 0.5; default 0.2):
        the last part of the log, kept out of the fit.
    max_half_width : float
        Refuse a result whose 95 % interval on any estimate is wider than this
        relative half-width (default 0.5; for ``b_f`` relative to
        ``b_f + K_pv``): the log does not determine it.
    friction : bool
        Also estimate a Coulomb friction torque on the motor side (reported as
        ``coulomb_friction``; the linear model has only ``b_f``). Without it a
        rig's dry friction is read as viscous damping and biases ``b_f``. With
        it the final fit integrates the friction in the loop, the slow part
        (seconds per 10 s of log).
    progress : callable, optional
        Called with a line of text as each stage starts (the fit takes seconds
        to a minute).

    Returns
    -------
    Identification
        The parameters (known fields and estimates), the 95 % intervals, the
        delay, the offsets, the friction and the held-out fit.

    Raises
    ------
    InvalidParameterError
        If ``log`` is not a :class:`RigLog`; ``known`` names a field that is
        not one of ``SEAParameters``, lacks ``r``, ``K_g`` or
        ``velocity_limit``, holds a value ``SEAParameters`` refuses, or leaves
        no dynamic field to estimate; the log's columns cannot determine the
        unknowns (naming which to fix), or fit two actuators equally;
        ``validation`` is not in [0, 0.5]; the delay reaches the end of its
        search; the fit runs away (more than 1000 times from the reference);
        an interval is wider than ``max_half_width`` (naming the interval and
        what to change in the experiment); or the model explains less than
        90 % of a channel on the held-out part.

    References
    ----------
    L. Ljung, *System Identification: Theory for the User*, 2nd ed., Prentice
    Hall, 1999, sec. 7.3 and 9.3. W. K. Newey and K. D. West, "A simple,
    positive semi-definite, heteroskedasticity and autocorrelation consistent
    covariance matrix", Econometrica 55(3), 703-708, 1987.

    Examples
    --------
    Six seconds of a multisine on the stand-in of the paper's actuator
    (:func:`~sea_impedance.deploy.simulate_open_loop`: Coulomb friction,
    a one-sample delay, encoder quantization and noise), link clamped, only
    ``tau_L`` logged, the drive's gains known:

    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation, identify
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"])
    >>> known = {n: getattr(p, n) for n in ("K_pv", "K_iv", "r", "K_g", "velocity_limit")}
    >>> result = identify(log, known, friction=False)
    >>> result.estimated, result.delay_samples
    (('J_A', 'b_f', 'K_s'), 1)
    >>> {n: f"{getattr(result.params, n):.3g}" for n in result.estimated}
    {'J_A': '0.000692', 'b_f': '0.00723', 'K_s': '0.0484'}

    ``J_A`` and ``K_s`` are the stand-in's (0.00069, 0.0484); without
    ``friction=True`` its 0.01 Nm of Coulomb friction is read as damping, and
    ``b_f`` comes out above its 0.0059, outside its own interval:

    >>> [f"{v:.3g}" for v in result.interval("b_f")]
    ['0.00718', '0.00728']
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
    if "b_f" in ref_values and ref_values["b_f"] <= 0:
        ref_values["b_f"] = 0.1 * known.get("K_pv", ref.K_pv)
    n_all = log.t.size
    n_fit = int(round(n_all * (1.0 - validation)))
    fit_log = log if n_fit == n_all else log.segment(0.0, n_fit * log.dt)
    problem = Problem(fit_log, known, unknown, channels, ref_values, friction)
    max_delay = max(MAX_DELAY, int(round(MAX_DELAY_S * log.rate_hz)))

    say = progress if progress is not None else (lambda line: None)
    say(f"screening {_SCREEN + 1} starts for {', '.join(unknown)} on {n_fit} samples")
    # Screen the box at delay 1 and fit its best three starts there.
    sobol = qmc.Sobol(len(unknown), seed=7).random(_SCREEN)
    starts = [problem.start(np.zeros(len(unknown)))] + [
        problem.start(math.log(30.0) * (2 * s - 1)) for s in sobol]
    scores = sorted((problem.cost(x, 1), i) for i, x in enumerate(starts))
    x = min((problem.solve(starts[i], 1) for _, i in scores[:3]), key=lambda sol: sol.cost).x
    # The delay: the best of a scan at the current estimate, refitted there, until the scan
    # agrees; then its neighbours are fitted too.
    say(f"choosing the command delay (0 to {max_delay} samples)")
    delay, fits = 1, {}
    for _ in range(4):
        scan = min(range(max_delay + 1), key=lambda d: problem.cost(x, d))
        fits[scan] = problem.solve(x, scan)
        x = fits[scan].x
        if scan == delay:
            break
        delay = scan
    for d in (delay - 1, delay + 1):
        if 0 <= d <= max_delay and d not in fits:
            fits[d] = problem.solve(x, d)
    delay = min(fits, key=lambda d: fits[d].cost)
    if delay == max_delay:
        raise InvalidParameterError(
            f"the command's delay looks like {max_delay} samples or more "
            f"({1e3 * max_delay / log.rate_hz:.3g} ms at {log.rate_hz:g} Hz), the end of the "
            "search: check that omega_d is the command as sent and t its time, or trim the "
            "log so that both start together.")
    # Re-weight each channel by its residual, then solve again from there.
    problem.reweight(fits[delay].x, delay)
    x = problem.solve(fits[delay].x, delay).x
    tau_c = omega_c = 0.0
    if friction:
        # The final fit with the friction in the loop, from the linear-superposition estimate.
        say(f"delay {delay} sample(s); fitting with the friction in the loop")
        problem.oversample = FRICTION_OVERSAMPLE
        problem.freeze(x, delay)
        assert problem.omega is not None
        tau_c0 = max(float(problem.responses(x, delay)[1][-1]), 1e-6 * float(np.std(log.tau_L)))
        omega_c0 = max(float(np.quantile(np.abs(problem.omega), 0.01)), 1e-9)
        # At about 15 us a sample and 60 evaluations this fit is the slow part: it runs on at
        # most FRICTION_FIT_S of the log (its intervals are those of that part).
        part = fit_log if fit_log.duration <= FRICTION_FIT_S else fit_log.segment(
            0.0, FRICTION_FIT_S)
        # The linear stage's delay can be a sample off (its friction is approximate, and J_A
        # and b_f absorb a sample of delay): the neighbours are fitted again with the
        # friction in the loop, on the first FRICTION_DELAY_S of the log.
        short = part if part.duration <= FRICTION_DELAY_S else part.segment(0.0, FRICTION_DELAY_S)
        probe = FrictionProblem(problem, short, tau_c0, omega_c0)
        tried = {delay: probe.solve(np.append(x, [0.0, 0.0]), delay)}
        for _ in range(max_delay):
            best = min(tried, key=lambda d: tried[d].cost)
            todo = [d for d in (best - 1, best + 1) if 0 <= d <= max_delay and d not in tried]
            if not todo:
                break
            for d in todo:
                tried[d] = probe.solve(tried[best].x, d)
        delay = min(tried, key=lambda d: tried[d].cost)
        if delay == max_delay:
            raise InvalidParameterError(
                f"the command's delay looks like {max_delay} samples or more, the end of the "
                "search: check that omega_d is the command as sent and t its time.")
        problem = FrictionProblem(problem, part, tau_c0, omega_c0)
        z = problem.solve(tried[delay].x, delay).x
        tau_c, omega_c = problem.friction_of(z)
        x = z
    values = problem.values(x)
    far = [n for n, r in zip(unknown, problem.ref, strict=True)
           if n != "b_f" and not RUNAWAY ** -1 < values[n] / r < RUNAWAY]
    if far:
        raise InvalidParameterError(
            "the fit ran away: " + ", ".join(f"{n} = {values[n]:.3g}" for n in far)
            + f", more than {RUNAWAY:g} times from the reference; the log does not hold enough "
            "of the actuator's response (raise the excitation's amplitude, widen its band) or "
            "the reference is far off (give --reference FILE.toml nearer your actuator, or "
            "--excitation FILE.csv for the actuator excite sized the command for).")
    say("intervals (Newey-West covariance)")
    cov = problem.covariance(x, delay)
    sd = np.sqrt(np.diag(cov))
    bounds, half, std = {}, {}, {}
    for i, name in enumerate(unknown):
        v = values[name]
        if problem.linear[i]:
            # b_f on a linear scale (it may be 0): an absolute interval.
            s_abs = problem.scale_b * sd[i]
            h = Z95 * s_abs
            bounds[name] = (max(v - h, 0.0), v + h)
            std[name] = float(s_abs)
            half[name] = float(h / v) if v > 0 else math.inf
        else:
            bounds[name] = (v * math.exp(-Z95 * sd[i]), v * math.exp(Z95 * sd[i]))
            std[name] = float(v * sd[i])
            # The larger side, so that the symmetric box of the uncertainty table holds it.
            half[name] = float(math.expm1(Z95 * sd[i]))
    if "b_f" in values and values["b_f"] < 0:
        values["b_f"] = 0.0  # the interval above still starts at 0
    params = SEAParameters.paper().replace(**known, **values)
    _refuse_loose(log, params, unknown, bounds, half, max_half_width)
    _refuse_ambiguous(params, unknown, motor_side, not log.link_clamped)
    _, beta = problem.responses(x, delay)
    offsets = {c: float(beta[i]) for i, c in enumerate(channels)}
    whole = Identification(params=params, estimated=tuple(unknown), std=std, half_width=half,
                           bounds=bounds, delay_samples=delay, channels=channels,
                           residual_std={}, fit_percent={}, offsets=offsets,
                           split_s=n_fit * log.dt, coulomb_friction=tau_c,
                           friction_velocity=omega_c, covariance=cov)
    sim = whole.predict(log)
    resid_std, fit_pct = {}, {}
    for c in channels:
        y = getattr(log, c)
        r = y - sim[c]
        resid_std[c] = float(np.std(r[:n_fit]))
        held = slice(n_fit, None) if n_fit < n_all else slice(0, None)
        spread = np.linalg.norm(y[held] - np.mean(y[held]))
        fit_pct[c] = float(100.0 * (1.0 - np.linalg.norm(r[held]) / spread)) if spread else 0.0
    poor = {c: v for c, v in fit_pct.items() if v < MIN_FIT_PERCENT}
    if poor:
        c = min(poor, key=lambda k: poor[k])
        raise InvalidParameterError(
            f"the fitted model explains only {poor[c]:.1f} % of {c} on the held-out part of the "
            f"log (at least {MIN_FIT_PERCENT:g} % is needed): the log is dominated by what the "
            "linear model does not hold (noise, friction at low speed, saturation, a moving "
            "link not logged as phi_L); raise the excitation's amplitude or check the columns.")
    return replace(whole, residual_std=resid_std, fit_percent=fit_pct)


def _refuse_loose(log: RigLog, params: SEAParameters, unknown: list[str],
                  bounds: dict[str, tuple[float, float]], half: dict[str, float],
                  max_half_width: float) -> None:
    """Raise when an estimate's interval is wider than ``max_half_width`` of it.

    b_f enters the dynamics only as ``b_f + K_pv``, so its interval is measured
    against that sum: a b_f near 0 known to a small fraction of the total
    damping is determined.
    """
    loose = {}
    for name in unknown:
        lo, hi = bounds[name]
        size = params.b_f + params.K_pv if name == "b_f" else getattr(params, name)
        rel = (hi - lo) / 2 / size if name == "b_f" else half[name]
        if rel > max_half_width:
            loose[name] = rel
    if not loose:
        return

    def width(h: float) -> str:
        return f"+-{100 * h:.0f} %" if h < 10 else "+-1000 % or more"

    worst = max(loose, key=lambda n: loose[n])
    of = " of b_f + K_pv" if worst == "b_f" else ""
    band = frequency_response(log.omega_d, log.tau_L, log.rate_hz).coherent_band()
    seen = (f"tau_L is coherent with omega_d (coherence >= {COHERENT:g}) from "
            f"{band[0]:.3g} to {band[1]:.3g} Hz" if band else
            f"tau_L is nowhere coherent with omega_d (coherence < {COHERENT:g})")
    raise InvalidParameterError(
        f"the log determines {worst} only to {width(loose[worst])}{of} (95 % interval), "
        f"looser than the +-{100 * max_half_width:.0f} % allowed"
        + (f"; also {', '.join(n for n in loose if n != worst)}" if len(loose) > 1 else "")
        + f"; {seen}: excite a wider band (0.1 to 40 Hz), longer, or with more amplitude, "
        "or give it as known.")


def _refuse_ambiguous(params: SEAParameters, unknown: list[str], motor_side: bool,
                      link_moves: bool) -> None:
    """Raise when another physical actuator has the same transfer functions as the estimate."""
    values = {n: getattr(params, n) for n in DYNAMIC}
    others = alternatives(values, unknown, motor_side=motor_side, link_moves=link_moves)
    if others:
        other = others[0]
        shown = ", ".join(f"{n} {values[n]:.4g} or {other[n]:.4g}" for n in unknown
                          if not math.isclose(values[n], other[n], rel_tol=1e-3))
        raise InvalidParameterError(
            f"the log fits two actuators equally ({shown}): these columns with these known "
            "fields determine each parameter only up to that swap; give one more of them as "
            "known (the drive's K_pv and K_iv usually are), or log phi_A or a moving phi_L.")
