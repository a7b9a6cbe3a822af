"""What a user asks of an impedance controller, in physical units: the specification.

A user does not think in gamma bounds on weighted norms. They think in the
tracking error on a hand motion, the motor's velocity limit, passivity where a
person touches the device, how well they know their actuator and the loop
rate of their real-time target. :class:`ImpedanceSpec` says exactly that, with
defaults derived from the actuator; :class:`ParameterUncertainty` says how
well the actuator is known and generates the models a robust design and its
verification are checked on.

References
----------
Yu and Zou (2017), Section 4.1 (the hand motion 2 sin(2 pi 2 t) rad and the
motor velocity threshold), Section 4.2 (the interaction band below 5 Hz and
the relaxed passivity it asks for). J. E. Colgate and N. Hogan, "Robust
control of dynamically interacting systems", Int. J. Control 48(1), 1988
(passivity for safe interaction).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import finite_float, read_toml
from ..errors import InvalidParameterError
from .motion import Chirp, Multisine, RecordedMotion, Sinusoid
from .motion_lines import MotionLines, motion_lines
from .paper import HAND_MOTION_AMPLITUDE, HAND_MOTION_FREQUENCY, RELAXED_PASSIVITY_BAND_HZ
from .parameters import PAPER_PLATFORM, SEAParameters

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = ["ParameterUncertainty", "ImpedanceSpec", "DYNAMIC_FIELDS", "RequestOption",
           "request_defaults", "request_options", "default_amplitude_rad",
           "default_controller_gain", "PAPER_VELOCITY_LIMIT", "PAPER_K_S",
           "DEFAULT_MOTION_BAND_HZ", "MOTION_SHAPES", "CHIRP_SWEEP_S", "MOTION_FIELDS"]

#: The paper's platform (Table 1): velocity limit, rad/s, and spring stiffness, Nm/rad, to
#: which the paper's hand motion (2 rad, Section 4.1) and gain bound (1e4 (rad/s)/Nm above
#: 20 Hz) belong; the defaults of another actuator are these, scaled to it.
PAPER_VELOCITY_LIMIT, PAPER_K_S = PAPER_PLATFORM.velocity_limit, PAPER_PLATFORM.K_s


#: The band of a default broadband hand motion off the paper's platform, Hz: a human
#: hand's interaction band (the paper's Section 4.2 gives 5 Hz as its top).
DEFAULT_MOTION_BAND_HZ = (0.1, RELAXED_PASSIVITY_BAND_HZ)

#: The shapes of a broadband motion over ``motion_band_hz``: a 1/f multisine, or a linear
#: chirp from its low to its high edge over :data:`CHIRP_SWEEP_S`.
MOTION_SHAPES = ("multisine", "chirp")
#: The sweep time of a chirp motion, s.
CHIRP_SWEEP_S = 20.0
#: The fields of :class:`ImpedanceSpec` that say what the hand motion is.
MOTION_FIELDS = ("amplitude_rad", "frequency_hz", "motion_band_hz", "motion_components",
                 "motion_shape", "motion_file")

# The lines of a motion, by what makes them (a recording by its path and modification time).
_LINES_CACHE: dict[tuple[Any, ...], MotionLines] = {}
_LINES_CACHE_SIZE = 64


def default_amplitude_rad(params: SEAParameters) -> float:
    """The hand-motion amplitude of a default specification on this actuator, rad.

    The paper's 2 rad scaled by the velocity limit, ``2 v_lim / (44 rad/s)``: the motion
    asks the same share of the actuator's velocity as the paper's asks of its own (at 2 Hz
    it peaks at 0.571 of the limit), so every % error and velocity check is about a motion
    the actuator can make. On the paper's platform, the paper's 2 rad.

    Parameters
    ----------
    params : SEAParameters
        The actuator (its ``velocity_limit``, rad/s).

    Returns
    -------
    float
        The amplitude, rad.

    References
    ----------
    Yu & Zou (2017), Section 4.1 (2 rad at 2 Hz, the 44 rad/s threshold).

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.spec import default_amplitude_rad
    >>> default_amplitude_rad(SEAParameters.paper())
    2.0
    >>> round(default_amplitude_rad(SEAParameters.paper().replace(velocity_limit=6.0)), 4)
    0.2727
    """
    return HAND_MOTION_AMPLITUDE * (params.velocity_limit / PAPER_VELOCITY_LIMIT)


def default_controller_gain(params: SEAParameters) -> float:
    """The controller-gain bound of a default specification above its gain band, (rad/s)/Nm.

    The paper platform's 1e4 scaled by the spring, ``1e4 x 0.0484 / K_s``: ``|C| K_s /
    omega`` is the size of the loop gain there (``G1 ~ K_s / s`` across the spring), so the
    bound keeps the loop gain at 20 Hz where the paper's bound keeps it on its platform
    (3.85), and a torque noise relative to the spring's torques is amplified alike.

    Parameters
    ----------
    params : SEAParameters
        The actuator (its ``K_s``, N·m/rad).

    Returns
    -------
    float
        The gain bound, (rad/s)/(N·m).

    Examples
    --------
    >>> from sea_impedance import SEAParameters
    >>> from sea_impedance.model.spec import default_controller_gain
    >>> default_controller_gain(SEAParameters.paper())
    10000.0
    >>> round(default_controller_gain(SEAParameters.paper().replace(K_s=300.0)), 4)
    1.6133
    """
    return 1e4 * (PAPER_K_S / params.K_s)

#: The fields of :class:`SEAParameters` that enter the SEA dynamics (plant.py); ``r`` and
#: ``K_g`` do not, and ``velocity_limit`` is a limit, not a model parameter.
DYNAMIC_FIELDS = ("J_A", "b_f", "K_s", "K_pv", "K_iv")


@dataclass(frozen=True)
class ParameterUncertainty:
    """Relative uncertainty of the actuator's parameters: each field within ``+-relative``.

    The uncertainty set is the box ``p_i in [p_i (1 - r_i), p_i (1 + r_i)]``.
    Its models are the nominal actuator, the box vertices (``2^k`` for ``k``
    uncertain fields) and random interior points.

    Attributes
    ----------
    relative : mapping of str to float
        Field name (one of :data:`DYNAMIC_FIELDS`) to its relative half-width,
        dimensionless, ``0 <= r < 1`` (e.g. 0.1 for +-10 %); default empty
        (no uncertainty). Stored as a dict sorted by name, the zero
        half-widths dropped.

    Raises
    ------
    InvalidParameterError
        If ``relative`` is not a mapping, names a field outside
        :data:`DYNAMIC_FIELDS`, or holds a half-width that is not a finite
        number in ``[0, 1)``.

    Examples
    --------
    >>> from sea_impedance import ParameterUncertainty, SEAParameters
    >>> u = ParameterUncertainty.uniform(0.1)  # +-10 % on J_A, b_f, K_s, K_pv, K_iv
    >>> len(u.vertices(SEAParameters.paper()))
    32
    """

    relative: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.relative, Mapping):
            raise InvalidParameterError(
                "ParameterUncertainty.relative must map field names to relative half-widths, "
                f"e.g. {{'K_s': 0.1}}; got {type(self.relative).__name__}.")
        clean: dict[str, float] = {}
        for name, value in self.relative.items():
            if name not in DYNAMIC_FIELDS:
                raise InvalidParameterError(
                    f"unknown uncertain parameter {name!r}; the parameters that enter the SEA "
                    f"dynamics are {list(DYNAMIC_FIELDS)}.")
            r = finite_float(f"uncertainty of {name} (relative)", value, nonnegative=True)
            if r >= 1.0:
                raise InvalidParameterError(
                    f"uncertainty of {name} is +-{r:g} relative, which allows zero or negative "
                    "values; give a fraction below 1, e.g. 0.1 for +-10 %.")
            if r > 0.0:
                clean[name] = r
        object.__setattr__(self, "relative", dict(sorted(clean.items())))

    @classmethod
    def uniform(cls, relative: float, fields: tuple[str, ...] = DYNAMIC_FIELDS
                ) -> ParameterUncertainty:
        """The same ``+-relative`` on each of ``fields`` (default all dynamic fields).

        Parameters
        ----------
        relative : float
            The relative half-width, dimensionless, ``0 <= relative < 1``.
        fields : tuple of str
            The uncertain fields (default :data:`DYNAMIC_FIELDS`).

        Returns
        -------
        ParameterUncertainty
            The uncertainty set.

        Raises
        ------
        InvalidParameterError
            If the constructor refuses a field or ``relative``.
        """
        return cls({name: relative for name in fields})

    @classmethod
    def from_toml(cls, path: str | Path) -> ParameterUncertainty | None:
        """The ``[uncertainty]`` table of a parameter file, or None when it has none.

        The table maps field names to relative half-widths, e.g.
        ``K_s = 0.1`` for +-10 % on the spring stiffness.

        Parameters
        ----------
        path : str or pathlib.Path
            The TOML parameter file (UTF-8).

        Returns
        -------
        ParameterUncertainty or None
            The uncertainty set, or None when the file has no
            ``[uncertainty]`` table.

        Raises
        ------
        InvalidParameterError
            If the file does not exist, cannot be read or is not valid TOML, if
            ``uncertainty`` is not a table, or if the constructor refuses it.
        """
        data = read_toml(path, "parameter file")
        table = data.get("uncertainty")
        if table is None:
            return None
        if not isinstance(table, Mapping):
            raise InvalidParameterError(
                f"{str(path)!r}: [uncertainty] must be a table of name = relative half-width "
                "pairs, e.g. K_s = 0.1.")
        return cls(dict(table))

    @property
    def is_empty(self) -> bool:
        """No parameter is uncertain: the set is the nominal actuator alone."""
        return not self.relative

    def vertices(self, params: SEAParameters) -> list[SEAParameters]:
        """The ``2^k`` corners of the uncertainty box around ``params``.

        Parameters
        ----------
        params : SEAParameters
            The nominal actuator.

        Returns
        -------
        list of SEAParameters
            The ``2^k`` actuators with each uncertain field at
            ``p (1 - r)`` or ``p (1 + r)``; empty when no field is uncertain.
        """
        names = list(self.relative)
        out = []
        for signs in itertools.product((-1.0, 1.0), repeat=len(names)):
            out.append(params.replace(**{n: getattr(params, n) * (1 + s * self.relative[n])
                                         for n, s in zip(names, signs, strict=True)}))
        return out if names else []

    def samples(self, params: SEAParameters, n: int, seed: int = 0) -> list[SEAParameters]:
        """``n`` points drawn uniformly from the box by ``numpy.random.default_rng(seed)``.

        Parameters
        ----------
        params : SEAParameters
            The nominal actuator.
        n : int
            Number of points, >= 0.
        seed : int
            Seed of the generator (default 0).

        Returns
        -------
        list of SEAParameters
            ``n`` actuators; empty when no field is uncertain.

        Raises
        ------
        InvalidParameterError
            If ``n`` is not an integer >= 0.
        """
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise InvalidParameterError(f"the number of samples must be an integer >= 0, got {n!r}.")
        if not self.relative:
            return []
        rng = np.random.default_rng(seed)
        names = list(self.relative)
        return [params.replace(**{name: getattr(params, name)
                                  * (1 + self.relative[name] * float(rng.uniform(-1.0, 1.0)))
                                  for name in names}) for _ in range(n)]

    def models(self, params: SEAParameters, samples: int, seed: int = 0
               ) -> list[tuple[SEAParameters, str]]:
        """The models of the set and their kinds, the nominal first.

        ``params`` (``"nominal"``), the :meth:`vertices` (``"vertex"``) and
        ``samples`` :meth:`samples` (``"random"``).

        Parameters
        ----------
        params : SEAParameters
            The nominal actuator.
        samples : int
            Number of random interior points, >= 0.
        seed : int
            Seed of those points (default 0).

        Returns
        -------
        list of (SEAParameters, str)
            Each model with its kind; ``[(params, "nominal")]`` alone when no
            field is uncertain.

        Raises
        ------
        InvalidParameterError
            If ``samples`` is not an integer >= 0.

        Examples
        --------
        >>> from sea_impedance import ParameterUncertainty, SEAParameters
        >>> u = ParameterUncertainty({"K_s": 0.1, "J_A": 0.2})
        >>> [kind for _, kind in u.models(SEAParameters.paper(), samples=2)]
        ['nominal', 'vertex', 'vertex', 'vertex', 'vertex', 'random', 'random']
        """
        return ([(params, "nominal")] + [(p, "vertex") for p in self.vertices(params)]
                + [(p, "random") for p in self.samples(params, samples, seed)])

    def to_dict(self) -> dict[str, float]:
        """The half-widths by field name (the constructor's argument).

        Returns
        -------
        dict of str to float
            A copy of :attr:`relative`.
        """
        return dict(self.relative)


@dataclass(frozen=True)
class RequestOption:
    """How a field of :class:`ImpedanceSpec` is asked for on the command line.

    Declared with the field (its ``metadata``), so that the option, its help
    and its default are written once: ``sea-impedance design`` and the sweep
    grids are generated from these (:func:`request_options`).

    Attributes
    ----------
    flag : str
        The option, e.g. ``"--rate"``; its argparse destination is the flag's
        words joined by underscores.
    metavar : str or tuple of str
        The value's name in ``--help`` (a tuple for ``nargs`` values).
    help : str
        What it asks, without the default (added from the field's); may hold
        ``{field}`` placeholders filled by :meth:`help_text`.
    nargs : int or None
        Number of values (argparse's ``nargs``; default None: one).
    when_none : str
        The help's wording of a default of None (or of an empty uncertainty).
    kind : type
        The type argparse converts each value to (default ``float``).
    field : str
        The field it sets; filled in by :func:`request_options` (default
        empty).
    from_actuator : str
        The help's wording of a default :meth:`ImpedanceSpec.for_actuator` derives
        (empty: the field's own default).
    group : str
        The heading it is listed under in ``--help`` (empty: the specification's).

    Examples
    --------
    >>> from sea_impedance.model.spec import RequestOption
    >>> option = RequestOption("--rate", "HZ", "loop rate, Hz", field="rate_hz")
    >>> option.dest, option.help_text({"rate_hz": 1000.0})
    ('rate', 'loop rate, Hz (default 1000)')
    """

    flag: str
    metavar: str | tuple[str, ...]
    help: str
    nargs: int | None = None
    when_none: str = ""
    kind: type = float
    field: str = ""
    from_actuator: str = ""
    group: str = ""

    @property
    def dest(self) -> str:
        """The argparse destination: the flag without dashes, ``-`` as ``_``."""
        return self.flag.lstrip("-").replace("-", "_")

    def help_text(self, defaults: Mapping[str, Any]) -> str:
        """The help with ``{field}`` placeholders filled from ``defaults`` and the default appended.

        Parameters
        ----------
        defaults : mapping of str to object
            Every field's default by name (:func:`request_defaults`); it must
            hold :attr:`field` and every placeholder.

        Returns
        -------
        str
            ``"<help> (<default_text>)"``.
        """
        return f"{self.help.format(**defaults)} ({self.default_text(defaults[self.field])})"

    def default_text(self, default: float | tuple[float, ...] | ParameterUncertainty | None
                     ) -> str:
        """``"default 1000"``, or the field's wording when its default is None or comes from the actuator.

        Parameters
        ----------
        default : float, tuple of float, ParameterUncertainty or None
            The field's default. An integer or a string is written as it is, a float and
            the entries of a tuple with ``:g``; None or a
            :class:`ParameterUncertainty` take :attr:`when_none`.

        Returns
        -------
        str
            ``"default "`` and :attr:`from_actuator` when it is set, else the
            default written as above.
        """
        if self.from_actuator:
            return f"default {self.from_actuator}"
        if default is None or isinstance(default, ParameterUncertainty):
            return f"default {self.when_none}"
        if isinstance(default, int | str) and not isinstance(default, bool):
            return f"default {default}"
        if isinstance(default, tuple):
            return "default " + " ".join(f"{v:g}" for v in default)
        return f"default {default:g}"


def _asked(flag: str, metavar: str | tuple[str, ...], help: str, **more: Any) -> dict[str, Any]:
    return {"option": RequestOption(flag, metavar, help, **more)}


def request_defaults(declared: type[DataclassInstance] | None = None) -> dict[str, Any]:
    """Every field's default, by name, of a dataclass that declares its options.

    Parameters
    ----------
    declared : dataclass type or None
        The dataclass (default None: :class:`ImpedanceSpec`).

    Returns
    -------
    dict of str to object
        Each field's default, a ``default_factory`` called; a field without
        a default maps to ``dataclasses.MISSING``.

    Examples
    --------
    >>> from sea_impedance.model.spec import request_defaults
    >>> defaults = request_defaults()
    >>> defaults["rate_hz"], defaults["passivity_band_hz"]
    (1000.0, (0.1, 5.0))
    """
    out: dict[str, Any] = {}
    for f in dataclasses.fields(ImpedanceSpec if declared is None else declared):
        if f.default_factory is not dataclasses.MISSING:
            out[f.name] = f.default_factory()
        else:
            out[f.name] = f.default
    return out


def request_options(declared: type[DataclassInstance] | None = None) -> list[RequestOption]:
    """The :class:`RequestOption` of every field the command line asks for, in the order of the fields.

    Parameters
    ----------
    declared : dataclass type or None
        The dataclass that declares them in its fields' ``metadata["option"]``
        (default None: :class:`ImpedanceSpec`).

    Returns
    -------
    list of RequestOption
        One per declared field, its ``field`` set to the field's name.

    Examples
    --------
    >>> from sea_impedance.model.spec import request_options
    >>> [(o.flag, o.field) for o in request_options()][:2]
    [('--amplitude', 'amplitude_rad'), ('--frequency', 'frequency_hz')]
    """
    return [dataclasses.replace(f.metadata["option"], field=f.name)
            for f in dataclasses.fields(ImpedanceSpec if declared is None else declared)
            if "option" in f.metadata]


def _band(name: str, value: Any) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"{name} must be a pair (lo, hi) in Hz, got {value!r}.") from None
    lo = finite_float(f"{name}[0] (Hz)", lo, nonnegative=True)
    hi = finite_float(f"{name}[1] (Hz)", hi, positive=True)
    if not lo < hi:
        raise InvalidParameterError(f"{name} must have lo < hi, got ({lo:g}, {hi:g}) Hz.")
    return lo, hi


@dataclass(frozen=True)
class ImpedanceSpec:
    """What the controller must do, in physical units.

    Every field has a default. Built directly, the hand motion and the gain
    bound are the paper's (2 rad at 2 Hz, 1e4 (rad/s)/Nm): the paper's scenario,
    a preset. :meth:`for_actuator` (which the command line, ``design_for_spec``
    and ``compare`` use) derives them from the actuator instead
    (:func:`default_amplitude_rad`, :func:`default_controller_gain`), which gives
    the paper's values on the paper's platform. The bands (0-5 Hz tracking,
    0.1-5 Hz passivity, the gain bound above 20 Hz) are those of a human hand's
    motion, not of an actuator, and are the same on every actuator.

    Attributes
    ----------
    amplitude_rad, frequency_hz : float
        The hand tone, rad and Hz: the motion on which the tracking error is
        minimized unless ``motion_band_hz`` is given (then the tone is reported
        beside it, and ``amplitude_rad`` is the broadband motion's too); default
        the paper's 2 rad at 2 Hz (Section 4.1).
    motion_band_hz : (float, float) or None
        The user's broadband hand motion: a multisine of ``motion_components``
        lines over this band with a 1/f spectrum (equal velocity per line, as in
        human arm motion) whose amplitudes sum to ``amplitude_rad`` (a bound on
        ``|phi_L|``). Given, the design minimizes the worst model's RMS error on it
        and holds the velocity limit for its peak (the sum over the lines, a bound
        for any phases). Default None: the tone alone.
    motion_components : int
        Lines of the broadband motion (default 10).
    motion_shape : str
        The broadband motion's shape over ``motion_band_hz``: ``"multisine"``
        (default) or ``"chirp"`` (a linear sweep from the band's low edge to its
        high one over :data:`CHIRP_SWEEP_S`, amplitude ``amplitude_rad``).
    motion_file : str or None
        A recorded hand motion, a CSV with the columns ``time`` (s) and
        ``phi_L`` (rad) (:meth:`~sea_impedance.RecordedMotion.from_csv`): the
        motion the design is made and judged for instead of the band or the tone
        (the tone is reported beside it). Its lines are the record's spectrum up
        to ``tracking_band_hz`` (:mod:`~sea_impedance.model.motion_lines`).
        Default None.
    tracking_band_hz : float
        Upper end of the band over which the worst tracking error is
        reported, Hz (default 5, the paper's interaction band).
    max_band_error_Nm : float or None
        Largest tracking error allowed on the nominal actuator over
        ``0 .. tracking_band_hz`` with the hand-motion amplitude at every
        frequency (:attr:`DesignMetrics.worst_band_error_Nm`), Nm; default
        None (reported, not bounded).
    max_velocity_rad_s : float or None
        Peak velocity command allowed on the nominal actuator for the hand
        motion, rad/s; default (None) the actuator's ``velocity_limit``. On
        every model of the uncertainty it never exceeds ``velocity_limit``.
    passivity_band_hz : (float, float)
        Band where the rendered impedance must be passive, Hz (default 0.1-5).
    passivity_margin_deg : float
        Phase the rendered impedance must keep inside +-90 degrees there, on
        every model (default 0: passive).
    uncertainty : ParameterUncertainty
        How well the actuator is known; default none (the nominal model only).
    rate_hz : float or None
        Loop rate of the real-time target, Hz (default 1000); the design must
        hold in the sampled-data loop there. None designs in continuous time.
    computation_delay : bool
        The command is applied one sample late (default True), as when the
        controller writes its output at the next tick.
    max_sensitivity : float
        Peak of the sensitivity at the plant input, ``|1 / (1 + L)|``, on
        every model (default 2, a modulus margin of 0.5).
    max_controller_gain : float
        Largest gain of the controller above ``gain_band_hz``, (rad/s)/Nm
        (default 1e4): a bound on noise amplification.
    gain_band_hz : float
        Frequency above which ``max_controller_gain`` holds, Hz (default 20).
    max_order : int or None
        Largest number of controller states; default None (the minimal
        realization of the design's structure, 12-14 states). A smaller order
        is reached by balanced truncation and verified like any design.
    verification_samples : int
        Random interior models (beside the vertices) on which the design is
        verified, none of them used by the design (default 64).
    seed : int
        Seed of those samples and of the broadband motion's phases (default 0).

    Raises
    ------
    InvalidParameterError
        If a value is out of its range: a positive field not a finite
        positive number, a band not a pair ``lo < hi``, a motion band above
        ``tracking_band_hz``, ``frequency_hz`` above it, ``motion_components``
        not from 1 to 200, a margin not below 90 degrees, an uncertainty not
        a :class:`ParameterUncertainty`, ``max_sensitivity <= 1``, a count not
        an integer in range, or ``gain_band_hz`` not below the Nyquist
        frequency of ``rate_hz``.

    See Also
    --------
    ImpedanceSpec.for_actuator : The defaults derived from an actuator.

    References
    ----------
    Yu & Zou (2017), Section 4.1 (the hand motion and the velocity
    threshold) and Section 4.2 (relaxed passivity below 5 Hz); J. E. Colgate
    and N. Hogan, "Robust control of dynamically interacting systems", Int.
    J. Control 48(1), 1988 (passivity).

    Examples
    --------
    >>> from sea_impedance import ImpedanceSpec
    >>> spec = ImpedanceSpec()
    >>> spec.motion()
    Sinusoid(amplitude_rad=2.0, frequency_hz=2.0, phase_rad=0.0)
    >>> spec.delay_s  # half a sample of hold and one of computation at 1 kHz, s
    0.0015
    """

    amplitude_rad: float = field(default=HAND_MOTION_AMPLITUDE, metadata=_asked(
        "--amplitude", "RAD", "the hand motion's amplitude (of the tone; of the broadband "
        "motion, the sum of its lines' amplitudes), rad",
        from_actuator="from the actuator: 2 rad x velocity limit / 44 rad/s, the paper's "
                      "2 rad on its platform"))
    frequency_hz: float = field(default=HAND_MOTION_FREQUENCY, metadata=_asked(
        "--frequency", "HZ", "the hand tone's frequency, Hz"))
    motion_band_hz: tuple[float, float] | None = field(default=None, metadata=_asked(
        "--motion-band", ("LO", "HI"), "the user's broadband hand motion instead of the tone: "
        "a 1/f multisine over this band, Hz, its amplitudes summing to the hand-motion "
        "amplitude; the design minimizes its worst-model RMS error", nargs=2,
        when_none="the tone alone (from the actuator: 0.1-5 Hz off the paper's platform)"))
    motion_components: int = field(default=10, metadata=_asked(
        "--motion-lines", "N", "lines of the broadband motion", kind=int))
    motion_shape: str = field(default="multisine", metadata=_asked(
        "--motion-shape", "SHAPE", "the broadband motion's shape: multisine (1/f) or chirp (a "
        f"linear sweep over the band in {CHIRP_SWEEP_S:g} s)", kind=str))
    motion_file: str | None = field(default=None, metadata=_asked(
        "--motion-file", "FILE.csv", "a recorded hand motion (columns time in s, phi_L in rad) "
        "the design is made and judged for, instead of the band or the tone", kind=Path,
        when_none="none"))
    tracking_band_hz: float = RELAXED_PASSIVITY_BAND_HZ
    max_band_error_Nm: float | None = field(default=None, metadata=_asked(
        "--max-band-error", "NM", "largest nominal tracking error over 0-{tracking_band_hz:g} Hz "
        "(the hand motion's amplitude at every frequency), Nm", when_none="reported, not bounded"))
    max_velocity_rad_s: float | None = field(default=None, metadata=_asked(
        "--max-velocity", "RAD_S", "peak velocity command allowed on the nominal actuator for "
        "the {frequency_hz:g} Hz hand motion (its amplitude from the actuator: 2 rad x "
        "velocity limit / 44 rad/s, the paper's 2 rad on its platform)",
        when_none="the actuator's velocity limit"))
    passivity_band_hz: tuple[float, float] = field(
        default=(0.1, RELAXED_PASSIVITY_BAND_HZ), metadata=_asked(
        "--passivity-band", ("LO", "HI"), "band where the rendered impedance must be passive "
        "on every model, Hz", nargs=2))
    passivity_margin_deg: float = field(default=0.0, metadata=_asked(
        "--passivity-margin", "DEG", "phase margin inside +-90 deg kept there"))
    uncertainty: ParameterUncertainty = field(default_factory=ParameterUncertainty, metadata=_asked(
        "--robust", "R", "+-R relative uncertainty on J_A, b_f, K_s, K_pv and K_iv; a --params "
        "file's [uncertainty] table takes its place", when_none="none: the nominal actuator"))
    rate_hz: float | None = field(default=1000.0, metadata=_asked(
        "--rate", "HZ", "loop rate the design must hold at, with one sample of delay"))
    computation_delay: bool = True
    max_sensitivity: float = field(default=2.0, metadata=_asked(
        "--max-sensitivity", "S", "peak |S| at the plant input on every model"))
    max_controller_gain: float = field(default=1e4, metadata=_asked(
        "--max-gain", "G", "controller gain bound above {gain_band_hz:g} Hz, (rad/s)/Nm",
        from_actuator="1e4 x 0.0484 / K_s, the paper's 1e4 on its platform"))
    gain_band_hz: float = 20.0
    max_order: int | None = field(default=None, metadata=_asked(
        "--order", "N", "largest number of controller states (balanced truncation, verified)",
        when_none="the minimal realization", kind=int))
    verification_samples: int = field(default=64, metadata=_asked(
        "--verify-samples", "N", "random models the design is verified on, beside the vertices",
        kind=int))
    seed: int = 0

    def __post_init__(self) -> None:
        pos = {"amplitude_rad": "hand-motion amplitude, rad",
               "frequency_hz": "hand-motion frequency, Hz",
               "tracking_band_hz": "tracking band, Hz",
               "max_controller_gain": "controller gain bound, (rad/s)/Nm",
               "gain_band_hz": "start of the gain bound, Hz"}
        for name, what in pos.items():
            object.__setattr__(self, name, finite_float(f"ImpedanceSpec.{name} ({what})",
                                                        getattr(self, name), positive=True))
        if self.max_band_error_Nm is not None:
            object.__setattr__(self, "max_band_error_Nm", finite_float(
                "ImpedanceSpec.max_band_error_Nm (Nm)", self.max_band_error_Nm, positive=True))
        if self.max_velocity_rad_s is not None:
            object.__setattr__(self, "max_velocity_rad_s", finite_float(
                "ImpedanceSpec.max_velocity_rad_s (rad/s)", self.max_velocity_rad_s,
                positive=True))
        object.__setattr__(self, "passivity_band_hz",
                           _band("ImpedanceSpec.passivity_band_hz", self.passivity_band_hz))
        if self.motion_band_hz is not None:
            band = _band("ImpedanceSpec.motion_band_hz", self.motion_band_hz)
            if band[1] > self.tracking_band_hz:
                raise InvalidParameterError(
                    f"ImpedanceSpec.motion_band_hz reaches {band[1]:g} Hz, above the tracking "
                    f"band ({self.tracking_band_hz:g} Hz); raise tracking_band_hz or narrow "
                    "the motion's band.")
            object.__setattr__(self, "motion_band_hz", band)
        if self.motion_shape not in MOTION_SHAPES:
            raise InvalidParameterError(
                f"ImpedanceSpec.motion_shape must be one of {MOTION_SHAPES}, got "
                f"{self.motion_shape!r}.")
        if self.motion_file is not None:
            if not isinstance(self.motion_file, str | Path):
                raise InvalidParameterError(
                    "ImpedanceSpec.motion_file must be the path of a CSV (time, phi_L), got "
                    f"{type(self.motion_file).__name__}.")
            object.__setattr__(self, "motion_file", str(self.motion_file))
            if self.motion_band_hz is not None:
                raise InvalidParameterError(
                    f"ImpedanceSpec has both motion_file={self.motion_file!r} and "
                    f"motion_band_hz={self.motion_band_hz}; give one motion.")
        n = self.motion_components
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 200:
            raise InvalidParameterError(
                f"ImpedanceSpec.motion_components must be an integer from 1 to 200 (lines of "
                f"the broadband motion), got {n!r}.")
        margin = finite_float("ImpedanceSpec.passivity_margin_deg (deg)",
                              self.passivity_margin_deg, nonnegative=True)
        if margin >= 90.0:
            raise InvalidParameterError(
                f"ImpedanceSpec.passivity_margin_deg={margin:g} deg leaves no phase for an "
                "impedance; give a margin below 90 deg, e.g. 1.")
        object.__setattr__(self, "passivity_margin_deg", margin)
        if not isinstance(self.uncertainty, ParameterUncertainty):
            raise InvalidParameterError(
                "ImpedanceSpec.uncertainty must be a ParameterUncertainty, e.g. "
                f"ParameterUncertainty.uniform(0.1); got {type(self.uncertainty).__name__}.")
        if self.rate_hz is not None:
            object.__setattr__(self, "rate_hz", finite_float("ImpedanceSpec.rate_hz (Hz)",
                                                             self.rate_hz, positive=True))
        if self.motion_file is not None:
            self.motion_spectrum()       # read and checked now, not in the middle of a design
        if not isinstance(self.computation_delay, bool):
            raise InvalidParameterError(
                f"ImpedanceSpec.computation_delay must be True or False, got "
                f"{self.computation_delay!r}.")
        s_max = finite_float("ImpedanceSpec.max_sensitivity", self.max_sensitivity,
                             positive=True)
        if s_max <= 1.0:
            raise InvalidParameterError(
                f"ImpedanceSpec.max_sensitivity={s_max:g}: no feedback loop keeps |S| <= 1 at "
                "every frequency (Bode's sensitivity integral); give a value above 1, e.g. 2.")
        object.__setattr__(self, "max_sensitivity", s_max)
        if self.max_order is not None and (isinstance(self.max_order, bool) or not isinstance(
                self.max_order, int) or self.max_order < 1):
            raise InvalidParameterError(
                f"ImpedanceSpec.max_order must be a positive integer (controller states) or "
                f"None, got {self.max_order!r}.")
        for name in ("verification_samples", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise InvalidParameterError(
                    f"ImpedanceSpec.{name} must be an integer >= 0, got {value!r}.")
        if self.frequency_hz > self.tracking_band_hz:
            raise InvalidParameterError(
                f"ImpedanceSpec.frequency_hz={self.frequency_hz:g} Hz lies above the tracking "
                f"band ({self.tracking_band_hz:g} Hz); raise tracking_band_hz.")
        if self.rate_hz is not None and self.gain_band_hz >= self.rate_hz / 2:
            raise InvalidParameterError(
                f"ImpedanceSpec.gain_band_hz={self.gain_band_hz:g} Hz is not below the Nyquist "
                f"frequency {self.rate_hz / 2:g} Hz of rate_hz={self.rate_hz:g}.")

    @classmethod
    def for_actuator(cls, params: SEAParameters, **fields: Any) -> ImpedanceSpec:
        """A specification whose defaults come from the actuator; ``fields`` as given.

        The hand-motion amplitude (unless given) is :func:`default_amplitude_rad`, the
        paper's 2 rad scaled by the velocity limit; the gain bound is
        :func:`default_controller_gain`, the paper's 1e4 scaled by the spring. On the
        paper's platform both are the paper's; elsewhere the motion is broadband
        (:data:`DEFAULT_MOTION_BAND_HZ`, a human hand's band), the tone reported beside it.

        Parameters
        ----------
        params : SEAParameters
            The actuator.
        **fields
            Any fields of :class:`ImpedanceSpec`, in their units; they take the
            place of the derived defaults.

        Returns
        -------
        ImpedanceSpec
            The specification.

        Raises
        ------
        InvalidParameterError
            If ``params`` is not an :class:`SEAParameters`, or the constructor
            refuses a field.

        Examples
        --------
        >>> from sea_impedance import ImpedanceSpec, SEAParameters
        >>> spec = ImpedanceSpec.for_actuator(SEAParameters.paper().replace(
        ...     K_s=300.0, velocity_limit=6.0))
        >>> round(spec.amplitude_rad, 4), round(spec.max_controller_gain, 4)
        (0.2727, 1.6133)
        """
        if not isinstance(params, SEAParameters):
            raise InvalidParameterError(
                f"params must be SEAParameters, got {type(params).__name__}.")
        fields.setdefault("amplitude_rad", default_amplitude_rad(params))
        fields.setdefault("max_controller_gain", default_controller_gain(params))
        if params != PAPER_PLATFORM and fields.get("motion_file") is None:
            fields.setdefault("motion_band_hz", DEFAULT_MOTION_BAND_HZ)
        return cls(**fields)

    @property
    def broadband(self) -> bool:
        """The design is made for a broadband motion (a band or a recording), not the tone."""
        return self.motion_band_hz is not None or self.motion_file is not None

    def motion(self) -> Sinusoid | Multisine | Chirp | RecordedMotion:
        """The hand motion the design is made and judged for.

        The recording of ``motion_file`` when given; else over ``motion_band_hz``
        the 1/f multisine (``motion_components`` lines, phases from ``seed``) or
        the chirp of ``motion_shape``; else the tone. Each runs in
        :func:`~sea_impedance.simulate` too.

        Returns
        -------
        Sinusoid, Multisine, Chirp or RecordedMotion
            The motion; but for a recording, its amplitude is ``amplitude_rad``.

        Raises
        ------
        InvalidParameterError
            If ``motion_file`` cannot be read as a motion
            (:meth:`~sea_impedance.RecordedMotion.from_csv`).
        """
        if self.motion_file is not None:
            return RecordedMotion.from_csv(self.motion_file)
        if self.motion_band_hz is None:
            return Sinusoid(amplitude_rad=self.amplitude_rad, frequency_hz=self.frequency_hz)
        lo, hi = self.motion_band_hz
        if self.motion_shape == "chirp":
            return Chirp(f0_hz=lo, f1_hz=hi, amplitude_rad=self.amplitude_rad,
                         sweep_time_s=CHIRP_SWEEP_S)
        return Multisine(band_hz=self.motion_band_hz, amplitude_rad=self.amplitude_rad,
                         n_components=self.motion_components, seed=self.seed, spectrum="1/f")

    def motion_spectrum(self) -> MotionLines:
        """The lines the judge reads the loop at for :meth:`motion` (:mod:`.motion_lines`).

        Returns
        -------
        MotionLines
            The tone's one line, the multisine's lines, or a chirp's or a
            recording's spectrum up to ``tracking_band_hz`` gathered into bands.

        Raises
        ------
        InvalidParameterError
            If the motion cannot be read, or holds no motion below
            ``tracking_band_hz``.
        """
        key: tuple[Any, ...]
        if self.motion_file is not None:
            path = Path(self.motion_file)
            stamp = path.stat().st_mtime_ns if path.is_file() else None
            key = ("file", str(path.resolve()), stamp, self.tracking_band_hz)
        else:
            key = ("made", self.motion_band_hz, self.motion_shape, self.motion_components,
                   self.seed, self.amplitude_rad, self.frequency_hz, self.tracking_band_hz)
        lines = _LINES_CACHE.get(key)
        if lines is None:
            lines = motion_lines(self.motion(), top_hz=self.tracking_band_hz)
            if len(_LINES_CACHE) >= _LINES_CACHE_SIZE:
                _LINES_CACHE.pop(next(iter(_LINES_CACHE)))     # the oldest
            _LINES_CACHE[key] = lines
        return lines

    def motion_lines(self) -> tuple[np.ndarray, np.ndarray]:
        """The motion's lines: frequencies, Hz, and amplitudes, rad (one line for the tone).

        Returns
        -------
        frequencies : numpy.ndarray
            ``(k,)``, Hz.
        amplitudes : numpy.ndarray
            ``(k,)``, rad (:meth:`motion_spectrum`'s).
        """
        lines = self.motion_spectrum()
        return lines.frequencies_hz, lines.amplitudes_rad

    def models(self, params: SEAParameters, samples: int | None = None,
               seed: int | None = None) -> list[tuple[SEAParameters, str]]:
        """The models an analysis over the uncertainty runs on (see :meth:`ParameterUncertainty.models`).

        Parameters
        ----------
        params : SEAParameters
            The nominal actuator.
        samples : int or None
            Random interior points (default None: ``verification_samples``).
        seed : int or None
            Their seed (default None: ``seed``).

        Returns
        -------
        list of (SEAParameters, str)
            The nominal actuator, the vertices and the random points, each
            with its kind (``"nominal"``, ``"vertex"``, ``"random"``).

        Raises
        ------
        InvalidParameterError
            If ``samples`` is not an integer >= 0.
        """
        return self.uncertainty.models(params, self.verification_samples if samples is None
                                       else samples, self.seed if seed is None else seed)

    def velocity_cap(self, params: SEAParameters) -> float:
        """The nominal peak velocity allowed, rad/s (never above the actuator's limit).

        Parameters
        ----------
        params : SEAParameters
            The actuator (its ``velocity_limit``, rad/s).

        Returns
        -------
        float
            ``min(max_velocity_rad_s, velocity_limit)``, or ``velocity_limit``
            when ``max_velocity_rad_s`` is None, rad/s.
        """
        cap = params.velocity_limit if self.max_velocity_rad_s is None else self.max_velocity_rad_s
        return min(cap, params.velocity_limit)

    @property
    def checked_passivity_band_hz(self) -> tuple[float, float]:
        """The passivity band as the design and the judge grid it, Hz: a lower edge of 0
        starts at 1e-3 Hz (the phase of a rendered impedance is not defined at DC)."""
        lo, hi = self.passivity_band_hz
        return max(lo, 1e-3), hi

    @property
    def delay_s(self) -> float:
        """The loop's effective dead time for a design model: hold plus computation, s."""
        if self.rate_hz is None:
            return 0.0
        return (0.5 + (1.0 if self.computation_delay else 0.0)) / self.rate_hz

    def to_dict(self) -> dict[str, Any]:
        """The fields by name, as plain data (the inverse of :meth:`from_dict`).

        Returns
        -------
        dict of str to object
            Every field; the uncertainty as its mapping, the bands as lists.
        """
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["uncertainty"] = self.uncertainty.to_dict()
        out["passivity_band_hz"] = list(self.passivity_band_hz)
        if self.motion_band_hz is not None:
            out["motion_band_hz"] = list(self.motion_band_hz)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ImpedanceSpec:
        """Inverse of :meth:`to_dict` (unknown keys are refused).

        Parameters
        ----------
        data : mapping of str to object
            Fields by name, as :meth:`to_dict` writes them (the uncertainty as
            a mapping, the bands as sequences); missing ones take their
            defaults.

        Returns
        -------
        ImpedanceSpec
            The specification.

        Raises
        ------
        InvalidParameterError
            If ``data`` has a key that is not a field, or the constructor or
            :class:`ParameterUncertainty` refuses a value.
        """
        names = set(cls.__dataclass_fields__)
        unknown = sorted(set(data) - names)
        if unknown:
            raise InvalidParameterError(f"unknown ImpedanceSpec field(s) {unknown}; "
                                        f"known: {sorted(names)}.")
        values = dict(data)
        if "uncertainty" in values:
            values["uncertainty"] = ParameterUncertainty(dict(values["uncertainty"]))
        for name in ("passivity_band_hz", "motion_band_hz"):
            if values.get(name) is not None:
                values[name] = tuple(values[name])
        return cls(**values)


def describe_models(n_vertices: int, n_random: int) -> str:
    """A short phrase for reports: how many models of which kind."""
    parts = ["the nominal actuator"]
    if n_vertices:
        parts.append(f"{n_vertices} vertices")
    if n_random:
        parts.append(f"{n_random} random interior points")
    return ", ".join(parts)

