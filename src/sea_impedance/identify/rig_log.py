"""Reading and checking the rig log used to identify a series elastic actuator.

Log format
----------
A comma-separated file: one header row, then one row per control-loop sample.
Column order is free and whitespace around header names is ignored; names are
case-sensitive.

* ``t`` (s, required): sample time, strictly increasing at a fixed loop rate.
* ``omega_d`` (rad/s, required): velocity command sent to the motor's velocity servo.
* ``tau_L`` (Nm, required): measured interaction (spring) torque.
* ``phi_L`` (rad, optional): handle / link position; absent means the output link is clamped.
* ``phi_A`` (rad, optional): motor-side position, on the joint side.
* ``omega_A`` (rad/s, optional): motor velocity, on the joint side.

Signs follow Yu and Zou (2017), Fig. 3: ``tau_L = K_s (phi_A - phi_L)``, so the
torque is positive when the motor side leads the handle; ``omega_d`` and
``omega_A`` are positive in the direction of increasing ``phi_A``.

Checks
------
Identification fits a linear model at a fixed rate, so a log that would fit
badly or silently wrong is refused with an :class:`InvalidParameterError`
naming the file, the column, the rows and the fix; it is never repaired:

* the file exists and has a header and numeric, rectangular rows; the columns
  are the known ones (an unknown column is refused, so a misnamed one is never
  ignored, unless it is listed in ``ignore_columns``);
* no NaN, empty or infinite cells (drop or interpolate them yourself);
* ``t`` strictly increasing, in seconds, with every step within
  :data:`MAX_STEP_SPREAD` of the median step;
* at least :data:`MIN_SAMPLES` samples and :data:`MIN_DURATION` seconds;
* peaks within the plausibility bounds of a human-interaction SEA
  (:data:`OMEGA_MAX`, :data:`TAU_MAX`, :data:`PHI_MAX`), which catch rpm,
  deg/s, mNm, degrees and encoder counts;
* with a ``velocity_limit``: velocities below :data:`VELOCITY_LIMIT_FACTOR`
  times it, a velocity command within it (:data:`VELOCITY_COMMAND_MARGIN`: a log in
  rpm or deg/s), and a command not saturated (:data:`SATURATION_SHARE`);
* a command and a torque that are not constant.

Row numbers in messages are 1-based data rows (the header is not counted);
for a file the CSV line numbers are given as well.
"""

from __future__ import annotations

import csv
import difflib
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validation import finite_float
from ..errors import InvalidParameterError

__all__ = ["REQUIRED", "OPTIONAL", "RigLog", "read_log", "check_log"]

REQUIRED = ("t", "omega_d", "tau_L")
OPTIONAL = ("phi_L", "phi_A", "omega_A")
UNITS = {"t": "s", "omega_d": "rad/s", "tau_L": "Nm", "phi_L": "rad", "phi_A": "rad", "omega_A": "rad/s"}

#: Fewest samples and shortest log (s) accepted: identification down to 0.1 Hz needs tens of seconds.
MIN_SAMPLES = 1000
MIN_DURATION = 5.0
#: Largest accepted max_k |dt_k - median(dt)| / median(dt): identification assumes a fixed loop rate.
MAX_STEP_SPREAD = 0.01
#: A median step of at least this (s) means t is almost surely in milliseconds.
MS_STEP = 0.5
#: Plausibility bounds on the peaks, for a human-interaction SEA: above them the unit is wrong.
OMEGA_MAX = 2000.0  # rad/s (about 19 000 rpm), for omega_d and omega_A
TAU_MAX = 1000.0  # Nm, for tau_L
PHI_MAX = 100.0  # rad (about 16 turns), for phi_L and phi_A
#: With a velocity limit, a velocity peak above this many times the limit is a unit error.
VELOCITY_LIMIT_FACTOR = 5.0
#: With a velocity limit, a velocity command above this many times the limit is a unit error
#: (the command is limited to it; the margin allows the limiter's rounding).
VELOCITY_COMMAND_MARGIN = 1.01
#: ``|omega_d|`` >= SATURATION_LEVEL * limit is saturated; refused in more than SATURATION_SHARE of samples.
SATURATION_LEVEL = 0.999
SATURATION_SHARE = 0.01

_RPM = "looks like rpm or deg/s; convert to rad/s: rpm * 2*pi/60 or deg/s * pi/180"
_ANGLE = "degrees or encoder counts? give rad"
_PLAUSIBLE = {"omega_d": (OMEGA_MAX, _RPM), "tau_L": (TAU_MAX, "mNm or Nmm? give Nm (mNm / 1000)"),
              "phi_L": (PHI_MAX, _ANGLE), "phi_A": (PHI_MAX, _ANGLE), "omega_A": (OMEGA_MAX, _RPM)}
_SHOW = 5  # row numbers quoted in a message
_ArrayLike = Sequence[float] | np.ndarray


@dataclass(frozen=True, eq=False)
class RigLog:
    """One identification run of the rig; the columns are described in the module docstring.

    The arrays are stored as read-only float64 copies. The bare constructor does
    not check; build a checked log with :func:`read_log` or :meth:`from_arrays`.

    Attributes
    ----------
    t, omega_d, tau_L : numpy.ndarray
        Time (s), velocity command (rad/s), interaction torque (Nm).
    phi_L, phi_A, omega_A : numpy.ndarray or None
        Link position (rad; None: link clamped), motor position (rad), motor velocity (rad/s).
    source : str
        Where the data came from, quoted in error messages.

    Raises
    ------
    InvalidParameterError
        If ``t``, ``omega_d`` or ``tau_L`` is None, or a column is not an
        array of numbers.

    Examples
    --------
    Six seconds of the stand-in of the paper's actuator driven by a
    multisine, link clamped (:func:`~sea_impedance.deploy.simulate_open_loop`):

    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"], phi_A=m["phi_A"])
    >>> log.columns, log.link_clamped, round(log.rate_hz, 6), round(log.duration, 6)
    (('t', 'omega_d', 'tau_L', 'phi_A'), True, 200.0, 6.0)
    >>> part = log.segment(1.0, 3.0)
    >>> part.t.size, part.source, float(part.t[0])
    (400, '<memory>[1:3 s]', 0.0)
    """

    t: np.ndarray
    omega_d: np.ndarray
    tau_L: np.ndarray
    phi_L: np.ndarray | None = None
    phi_A: np.ndarray | None = None
    omega_A: np.ndarray | None = None
    source: str = "<memory>"

    def __post_init__(self) -> None:
        for name in REQUIRED + OPTIONAL:
            value = getattr(self, name)
            if value is None and name in OPTIONAL:
                continue
            if value is None:
                raise InvalidParameterError(f"rig log {self.source!r}: {name} ({UNITS[name]}) is required, "
                                            "got None; give a 1-D array of floats.")
            try:
                array = np.array(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise InvalidParameterError(
                    f"rig log {self.source!r}: {name} must be an array of numbers in {UNITS[name]}, got "
                    f"{type(value).__name__}; give a 1-D array of floats.") from None
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def dt(self) -> float:
        """Sample step, s: the median step of ``t``."""
        if self.t.ndim != 1 or self.t.size < 2:
            raise InvalidParameterError(
                f"rig log {self.source!r}: the sample step needs t as a 1-D array of at least 2 samples, "
                f"got shape {self.t.shape}; give a longer log.")
        return float(np.median(np.diff(self.t)))

    @property
    def rate_hz(self) -> float:
        """Sample rate, Hz: ``1 / dt``."""
        return 1.0 / self.dt

    @property
    def duration(self) -> float:
        """Length of the log, s: the number of samples times ``dt``."""
        return self.t.size * self.dt

    @property
    def link_clamped(self) -> bool:
        """True when no link position was logged (the output link is clamped)."""
        return self.phi_L is None

    @property
    def columns(self) -> tuple[str, ...]:
        """Names of the columns present, in ``REQUIRED + OPTIONAL`` order."""
        return tuple(n for n in REQUIRED + OPTIONAL if getattr(self, n) is not None)

    def segment(self, start: float, stop: float) -> RigLog:
        """The samples with ``start <= t - t[0] < stop`` (s), with ``t`` re-based to start at 0.

        The segment is not checked again; pass it to :func:`check_log` to apply
        the length checks to it.

        Parameters
        ----------
        start : float
            Start, s from the log's first sample (zero or positive).
        stop : float
            End (excluded), s from the log's first sample.

        Returns
        -------
        RigLog
            The same columns on those samples, ``source`` suffixed with
            ``[start:stop s]``.

        Raises
        ------
        InvalidParameterError
            If ``start`` is negative or not finite, ``stop`` is not finite, or
            no sample lies in ``[start, stop)``.
        """
        start = finite_float("segment start (s)", start, nonnegative=True)
        stop = finite_float("segment stop (s)", stop)
        rel = self.t - self.t[0]
        keep = (rel >= start) & (rel < stop)
        if not keep.any():
            raise InvalidParameterError(
                f"rig log {self.source!r}: segment [{start:g}, {stop:g}) s holds no samples; the log "
                f"spans 0 to {rel[-1]:g} s, give 0 <= start < stop within it.")
        data = {n: getattr(self, n)[keep] for n in self.columns}
        data["t"] = data["t"] - data["t"][0]
        return RigLog(**data, source=f"{self.source}[{start:g}:{stop:g} s]")

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the present columns to ``path`` with repr-exact floats (``%.17g``); return the path.

        Parameters
        ----------
        path : str or path-like
            The CSV file to write (overwritten); its folder must exist.

        Returns
        -------
        pathlib.Path
            ``path``: a header row of :attr:`columns`, then one row per
            sample, which :func:`read_log` reads back exactly.
        """
        path = Path(path)
        table = np.column_stack([getattr(self, n) for n in self.columns])
        np.savetxt(path, table, fmt="%.17g", delimiter=",", header=",".join(self.columns), comments="")
        return path

    @classmethod
    def from_arrays(cls, t: _ArrayLike, omega_d: _ArrayLike, tau_L: _ArrayLike, *,
                    phi_L: _ArrayLike | None = None, phi_A: _ArrayLike | None = None,
                    omega_A: _ArrayLike | None = None, source: str = "<memory>",
                    velocity_limit: float | None = None) -> RigLog:
        """Build a log from arrays (units as in the module docstring) and run :func:`check_log` on it.

        Parameters
        ----------
        t : array_like
            Sample times, s, strictly increasing at a fixed rate.
        omega_d : array_like
            Velocity command, rad/s.
        tau_L : array_like
            Interaction (spring) torque, Nm.
        phi_L : array_like, optional
            Link position, rad; None (default) for a clamped link.
        phi_A : array_like, optional
            Motor-side position, rad.
        omega_A : array_like, optional
            Motor velocity, rad/s.
        source : str
            Where the data came from, quoted in error messages.
        velocity_limit : float, optional
            Motor velocity limit, rad/s; enables the saturation check (see
            :func:`check_log`).

        Returns
        -------
        RigLog
            The checked log.

        Raises
        ------
        InvalidParameterError
            If a required column is None or a column is not numeric, or at the
            first failed check of :func:`check_log`.
        """
        log = cls(t=t, omega_d=omega_d, tau_L=tau_L, phi_L=phi_L, phi_A=phi_A,  # type: ignore[arg-type]
                  omega_A=omega_A, source=str(source))  # type: ignore[arg-type]
        return check_log(log, velocity_limit=velocity_limit)


def check_log(log: RigLog, *, velocity_limit: float | None = None) -> RigLog:
    """Check that ``log`` is fit for identification; return it unchanged or raise.

    Parameters
    ----------
    log : RigLog
        The log to check.
    velocity_limit : float, optional
        Motor velocity limit, rad/s (e.g. ``SEAParameters.velocity_limit``); enables the
        saturation check and a tighter unit check of the velocities.

    Returns
    -------
    RigLog
        ``log`` itself.

    Raises
    ------
    InvalidParameterError
        At the first failed check of the module docstring, naming the column, rows and fix;
        also if ``log`` is not a :class:`RigLog` or ``velocity_limit`` is not a positive
        finite number.

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"], phi_A=m["phi_A"])
    >>> check_log(log, velocity_limit=p.velocity_limit) is log
    True

    The same command logged in rpm:

    >>> import math
    >>> rpm = RigLog(t=log.t, omega_d=log.omega_d * 60 / (2 * math.pi), tau_L=log.tau_L)
    >>> try:
    ...     check_log(rpm, velocity_limit=p.velocity_limit)
    ... except ValueError as err:
    ...     print(err)
    rig log '<memory>': omega_d (the velocity command) peaks at 105.042 rad/s, above the velocity
    limit 44 rad/s that the command is limited to (in rpm it would peak at 11 rad/s, within the
    limit; ...
    """
    return _check(log, velocity_limit, None)


def _rows(index: np.ndarray, lines: np.ndarray | None) -> str:
    """'rows 17, 18 (CSV lines 18, 19)' for 0-based sample indices; ``lines`` maps them to CSV lines."""
    def listed(values: Iterable[int]) -> str:
        return ", ".join(str(v) for v in values) + (", ..." if index.size > _SHOW else "")
    plural = "s" if index.size > 1 else ""
    text = f"row{plural} {listed(index[:_SHOW] + 1)}"
    return text if lines is None else f"{text} (CSV line{plural} {listed(lines[index[:_SHOW]])})"


def _check(log: RigLog, velocity_limit: float | None, lines: np.ndarray | None) -> RigLog:
    if not isinstance(log, RigLog):
        raise InvalidParameterError(
            f"check_log needs a RigLog, got {type(log).__name__}; use read_log or RigLog.from_arrays.")
    if velocity_limit is not None:
        velocity_limit = finite_float("velocity_limit (rad/s)", velocity_limit, positive=True)
    src, cols, n = f"rig log {log.source!r}", log.columns, log.t.size
    for name in cols:
        if getattr(log, name).ndim != 1 or getattr(log, name).size != n:
            raise InvalidParameterError(
                f"{src}: every column must be 1-D with the length of t ({n}); {name} has shape "
                f"{getattr(log, name).shape}; give one value per sample.")
    for kind, test, fix in (
            ("NaN", np.isnan, "drop or interpolate those samples before identifying (empty cells read "
                              "as NaN); the log is never thinned silently"),
            ("infinite", np.isinf, "drop or interpolate those samples (a logger overflow?) before "
                                   "identifying")):
        bad = [(c, i) for c in cols if (i := np.flatnonzero(test(getattr(log, c)))).size]
        if bad:
            what = "; ".join(f"{c} has {i.size} {kind} row{'s' if i.size > 1 else ''} ({_rows(i, lines)})"
                             for c, i in bad)
            raise InvalidParameterError(f"{src}: {what}; {fix}.")
    if n < 2:
        raise InvalidParameterError(
            f"{src}: too short, {n} sample(s); identification needs at least {MIN_SAMPLES} samples and "
            f"{MIN_DURATION:g} s; log a longer run.")
    steps = np.diff(log.t)
    if (back := np.flatnonzero(steps <= 0)).size:
        k = int(back[0])
        raise InvalidParameterError(
            f"{src}: t must be strictly increasing, but {_rows(np.array([k + 1]), lines)} has t = "
            f"{float(log.t[k + 1])!r} s after t = {float(log.t[k])!r} s; sort the samples and remove "
            "duplicates.")
    dt = float(np.median(steps))
    if dt >= MS_STEP:
        raise InvalidParameterError(
            f"{src}: t steps by {dt:g} s (a {1 / dt:g} Hz log) — is t in milliseconds? give t in "
            "seconds (t_ms / 1000).")
    dev = np.abs(steps - dt)
    if (spread := float(dev[k := int(np.argmax(dev))]) / dt) > MAX_STEP_SPREAD:
        raise InvalidParameterError(
            f"{src}: t is not evenly sampled: the step into {_rows(np.array([k + 1]), lines)} is "
            f"{steps[k]:.6g} s against a median of {dt:.6g} s ({100 * spread:.3g} % off, allowed "
            f"{100 * MAX_STEP_SPREAD:g} %); identification assumes a fixed loop rate, so resample onto "
            "a uniform grid or log at the loop rate.")
    if n < MIN_SAMPLES or n * dt < MIN_DURATION * (1 - 1e-9):  # tolerate the rounding of exactly 5 s
        raise InvalidParameterError(
            f"{src}: too short, {n} samples over {n * dt:.4g} s; identification needs at least "
            f"{MIN_SAMPLES} samples and {MIN_DURATION:g} s (down to 0.1 Hz it needs tens of seconds); "
            "log a longer run.")
    for name in cols[1:]:
        peak, (bound, fix), unit = float(np.max(np.abs(getattr(log, name)))), _PLAUSIBLE[name], UNITS[name]
        if peak > bound:
            raise InvalidParameterError(
                f"{src}: {name} peaks at {peak:g} {unit}, above the plausibility bound {bound:g} {unit} of "
                f"a human-interaction SEA; {fix}.")
        if velocity_limit is not None and unit == "rad/s" and peak > VELOCITY_LIMIT_FACTOR * velocity_limit:
            raise InvalidParameterError(
                f"{src}: {name} peaks at {peak:g} rad/s, more than {VELOCITY_LIMIT_FACTOR:g} x the "
                f"velocity limit {velocity_limit:g} rad/s; {fix}.")
    if velocity_limit is not None:
        peak = float(np.max(np.abs(log.omega_d)))
        if peak > VELOCITY_COMMAND_MARGIN * velocity_limit:
            # The command never exceeds the limit it is clipped to: the unit is wrong (or the
            # limit). rpm is 9.5 x, deg/s 57 x the value in rad/s.
            guess = "; ".join(f"in {unit} it would peak at {peak * k:.4g} rad/s, within the limit"
                              for unit, k in (("rpm", 2 * math.pi / 60), ("deg/s", math.pi / 180))
                              if peak * k <= velocity_limit)
            raise InvalidParameterError(
                f"{src}: omega_d (the velocity command) peaks at {peak:g} rad/s, above the "
                f"velocity limit {velocity_limit:g} rad/s that the command is limited to"
                f"{' (' + guess + ')' if guess else ''}; {_RPM}, or give the actuator's "
                "velocity_limit.")
        hit = np.abs(log.omega_d) >= SATURATION_LEVEL * velocity_limit
        if hit.mean() > SATURATION_SHARE:
            raise InvalidParameterError(
                f"{src}: omega_d is at the velocity limit ({velocity_limit:g} rad/s) in "
                f"{100 * hit.mean():.1f} % of the samples (first at "
                f"{_rows(np.flatnonzero(hit)[:1], lines)}); the servo saturated, which the linear model "
                "cannot fit; lower the excitation amplitude.")
    for name, fix in (("omega_d", "the command has no excitation; log a run with an excitation signal "
                                  "(chirp, multisine or PRBS)"),
                      ("tau_L", "the torque sensor was not logged or is disconnected; check the tau_L "
                                "channel of the logger")):
        if np.ptp(getattr(log, name)) == 0:
            raise InvalidParameterError(
                f"{src}: {name} is constant ({getattr(log, name)[0]:g} {UNITS[name]} in every row); {fix}.")
    return log


def _header(src: str, header: list[str], line: int, ignore: set[str]) -> tuple[list[str], list[int]]:
    """The known columns of ``header`` that are read, and their cell indices; raise on a bad header."""
    names = [c.strip() for c in header]
    try:
        [float(c) for c in names]
    except ValueError:
        pass
    else:
        raise InvalidParameterError(f"{src} has no header row (line {line} is numbers); add a first "
                                    f"line naming the columns, such as {','.join(REQUIRED)}.")
    if len(names) == 1 and (";" in names[0] or "\t" in names[0]):
        raise InvalidParameterError(f"{src} is not comma-separated (header {header[0]!r}); save it with "
                                    "',' between columns and '.' as the decimal point.")
    if "" in names:
        raise InvalidParameterError(f"{src}: header column {names.index('') + 1} has no name (a trailing "
                                    "comma?); name it or remove the empty column.")
    if dup := sorted({c for c in names if names.count(c) > 1}):
        raise InvalidParameterError(f"{src}: the header repeats column(s) {dup}; keep one of each.")
    known = REQUIRED + OPTIONAL
    unknown = [c for c in names if c not in known and c not in ignore]
    hints = ""
    for c in unknown:
        match = [k for k in known if k.lower() == c.lower()] or difflib.get_close_matches(c, known, 1)
        hints += f"; column {c!r} is not known, did you mean {match[0]!r}?" if match else ""
    if missing := [c for c in REQUIRED if c not in names or c in ignore]:
        raise InvalidParameterError(
            f"{src} is missing the required column(s) {missing} (found {names}){hints}; the header must "
            f"name {list(REQUIRED)} (case-sensitive).")
    if unknown:
        raise InvalidParameterError(
            f"{src} has unknown column(s) {unknown}{hints}; the accepted columns are {list(known)}; drop "
            f"the others or pass ignore_columns=({unknown[0]!r},) to skip them.")
    used = [c for c in known if c in names and c not in ignore]
    return used, [names.index(c) for c in used]


def read_log(path: str | os.PathLike[str], *, velocity_limit: float | None = None,
             ignore_columns: Iterable[str] = ()) -> RigLog:
    """Read a rig log CSV (format in the module docstring) and check it with :func:`check_log`.

    Parameters
    ----------
    path : str or path-like
        The CSV file (UTF-8, a byte-order mark is tolerated).
    velocity_limit : float, optional
        Motor velocity limit, rad/s; see :func:`check_log`.
    ignore_columns : iterable of str, optional
        Header names to skip; their cells are not read, so they may hold anything. An optional
        column named here is treated as absent. A single string is one name.

    Returns
    -------
    RigLog
        The checked log, with ``source`` set to ``str(path)``.

    Raises
    ------
    InvalidParameterError
        If the file does not exist, is a directory, is not UTF-8 or not a
        readable CSV; is empty, has no header or no data rows; the header is
        not comma-separated, has an empty, repeated or unknown name, or lacks
        a required column; a row has the wrong number of cells or a cell that
        is not a number; or at the first failed check of :func:`check_log`
        (naming the CSV lines).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.deploy import simulate_open_loop
    >>> from sea_impedance.identify import RigLog, excitation
    >>> p = SEAParameters.paper()
    >>> e = excitation(band_hz=(0.5, 40.0), duration=6.0, rate_hz=200.0)
    >>> m = simulate_open_loop(p, e.omega_d, e.rate_hz).measured(seed=0)
    >>> log = RigLog.from_arrays(m["t"], m["omega_d"], m["tau_L"], phi_A=m["phi_A"])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = log.to_csv(Path(tmp) / "run.csv")
    ...     back = read_log(path, velocity_limit=p.velocity_limit)
    ...     print(back.columns, back.t.size, bool((back.tau_L == log.tau_L).all()))
    ('t', 'omega_d', 'tau_L', 'phi_A') 1200 True

    A misnamed column is refused, never ignored:

    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "run.csv"
    ...     _ = path.write_text("t,omega_d,tau_l\\n0.0,1.0,0.1\\n", encoding="utf-8")
    ...     try:
    ...         read_log(path)
    ...     except ValueError as err:
    ...         print(err)
    rig log '.../run.csv' is missing the required column(s) ['tau_L'] (found ['t', 'omega_d', 'tau_l']);
    column 'tau_l' is not known, did you mean 'tau_L'?; the header must name ['t', 'omega_d', 'tau_L']
    (case-sensitive).
    """
    src = f"rig log {str(path)!r}"
    ignore = {ignore_columns} if isinstance(ignore_columns, str) else {str(c).strip() for c in ignore_columns}
    data: list[list[float]] = []
    lines: list[int] = []
    try:
        with open(path, newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle)
            header = next(reader, None)
            while header is not None and not "".join(header).strip():  # leading blank lines
                header = next(reader, None)
            if header is None:
                raise InvalidParameterError(f"{src} is empty; give a CSV with the header "
                                            f"{','.join(REQUIRED)} and one row per sample.")
            used, index = _header(src, header, reader.line_num, ignore)
            for row in reader:
                if not row:
                    continue
                if len(row) != len(header):
                    raise InvalidParameterError(
                        f"{src}: CSV line {reader.line_num} has {len(row)} cells but the header has "
                        f"{len(header)}; every row needs one cell per column (fix or delete that line).")
                try:
                    data.append([float(row[i]) for i in index])
                except ValueError:  # an empty cell (read as NaN, refused by the check) or not a number
                    values = []
                    for name, i in zip(used, index, strict=True):
                        try:
                            values.append(float(row[i]) if row[i].strip() else math.nan)
                        except ValueError:
                            raise InvalidParameterError(
                                f"{src}: row {len(data) + 1} (CSV line {reader.line_num}), column {name!r}: "
                                f"{row[i]!r} is not a number; give plain decimal numbers in {UNITS[name]} "
                                "with '.' as the decimal point.") from None
                    data.append(values)
                lines.append(reader.line_num)
    except FileNotFoundError:
        raise InvalidParameterError(f"{src} does not exist; check the path.") from None
    except IsADirectoryError:
        raise InvalidParameterError(f"{src} is a directory; give the CSV file.") from None
    except UnicodeDecodeError:
        raise InvalidParameterError(f"{src} is not UTF-8 text; export the log as a UTF-8 CSV.") from None
    except csv.Error as exc:
        raise InvalidParameterError(f"{src} is not a readable CSV ({exc}); export it as plain CSV.") from None
    if not data:
        raise InvalidParameterError(f"{src} has a header but no data rows; log some samples.")
    table = np.array(data, dtype=np.float64)
    log = RigLog(**{c: table[:, j] for j, c in enumerate(used)}, source=str(path))
    return _check(log, velocity_limit, np.array(lines))
