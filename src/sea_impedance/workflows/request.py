"""One design, as a user asks for it: the declared request every entry point builds.

:class:`DesignRequest` declares the options of ``sea-impedance design`` once, each
field with its :class:`~sea_impedance.model.spec.RequestOption` (flag, help, default):
the actuator file, the target, the norm bounds and the weights of the mixed design,
and every field of :class:`~sea_impedance.model.spec.ImpedanceSpec` that declares
an option (the specification mode). The command line (:mod:`sea_impedance.cli`)
generates its options from these declarations; a sweep grid's keys are their names
(:func:`request_option_table`) and its points are requests built from a mapping
(:meth:`DesignRequest.from_options`); the Python API builds one directly. All of
them design through :func:`design_from_request`, so that a point of a sweep, a
command and a script make the same design from the same request.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._validation import read_toml
from ..errors import InvalidParameterError
from ..model.paper import TABLE_1_WEIGHTS
from ..model.spec import RequestOption, request_defaults, request_options

if TYPE_CHECKING:  # imported where used, so that --help does not load python-control
    from ..design.value import ImpedanceDesign
    from ..model.parameters import ImpedanceTarget, SEAParameters
    from ..model.spec import ImpedanceSpec
    from ..model.weights import Weights

__all__ = ["DesignRequest", "DesignSpec", "request_option_table", "design_from_request",
           "design_from_spec", "with_track_warning", "given_design", "DEFAULT_KD_FRACTION",
           "SPEC_GROUP"]

#: The virtual stiffness of a request that names none, as a fraction of K_s.
DEFAULT_KD_FRACTION = 0.6

#: The ``--help`` heading of the specification's options.
SPEC_GROUP = "specification mode (any of these: design for the specification, no gamma needed)"

_ACTUATOR = "actuator and target"
_BOUNDS = "norm bounds (paper eq. 13-14)"
_WEIGHTS = ("weights (by default Weights.for_actuator: the paper's Table 1 scaled to the "
            "actuator's bandwidth, W_u = 1/velocity limit)")


def _table_1(key: str) -> str:
    if key in ("omega_0", "W_phi_cutoff"):      # scaled to the actuator (Weights.for_actuator)
        return (f"{TABLE_1_WEIGHTS[key]:g} (the paper's Table 1) x the actuator's velocity-loop "
                "frequency / the paper's 44.9 rad/s")
    return f"{TABLE_1_WEIGHTS[key]:g}, the paper's Table 1"


# The request's weight options -> the keywords of Weights.for_actuator.
_WEIGHT_KEYWORDS = {"epsilon": "epsilon", "peak_sensitivity": "M", "bandwidth": "omega_0",
                    "wd": "W_d", "wn": "W_n", "wphi_cutoff": "W_phi_cutoff"}


def _asked(flag: str, metavar: str, help: str, group: str, **more: Any) -> dict[str, Any]:
    return {"option": RequestOption(flag, metavar, help, group=group, **more)}


@dataclass(frozen=True)
class DesignSpec:
    """The actuator, target, weights and bounds a request resolves to (the mixed design's
    inputs), and a name for messages."""

    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights
    gamma_e: float | None
    gamma_u: float | None
    name: str


@dataclass(frozen=True)
class DesignRequest:
    """The options of one design, by the names of ``sea-impedance design``'s options.

    Every field but :attr:`spec` declares its command-line option; :attr:`spec`
    holds the specification options given (``--robust``, ``--rate``, ...: the
    :class:`~sea_impedance.model.spec.ImpedanceSpec` fields that declare one), by
    option name. Any of those asks for the specification design
    (:func:`~sea_impedance.design_for_spec`); none, the mixed H2/H-infinity design.

    >>> DesignRequest.from_options({"kd_fraction": 0.3, "robust": 0.1}).spec
    (('robust', 0.1),)
    """

    params: Path | None = field(default=None, metadata=_asked(
        "--params", "FILE.toml", "SEA parameters (keys = SEAParameters fields)", _ACTUATOR,
        when_none="the paper's Table 1", kind=Path))
    kd_fraction: float | None = field(default=None, metadata=_asked(
        "--kd-fraction", "F", "virtual stiffness K_d as a fraction of K_s", _ACTUATOR,
        when_none=f"{DEFAULT_KD_FRACTION:g}"))
    bd_fraction: float = field(default=0.0, metadata=_asked(
        "--bd-fraction", "F", "virtual damping B_d as a fraction of b_f", _ACTUATOR))
    md_fraction: float = field(default=0.0, metadata=_asked(
        "--md-fraction", "F", "virtual inertia M_d as a fraction of J_A", _ACTUATOR))
    kd: float | None = field(default=None, metadata=_asked(
        "--kd", "NM_PER_RAD", "virtual stiffness K_d in Nm/rad (instead of --kd-fraction)",
        _ACTUATOR, when_none="from --kd-fraction"))
    gamma_e: float | None = field(default=None, metadata=_asked(
        "--gamma-e", "G", "bound on ||T_{{w,We e}}||_inf; alone, the H2 norm is minimized "
        "under it", _BOUNDS,
        when_none="without either bound, the paper's bounds for its stiffness cases on its "
                  "platform, else gamma_e = 1.5 x the lowest reachable with the H2 norm "
                  "minimized"))
    gamma_u: float | None = field(default=None, metadata=_asked(
        "--gamma-u", "G", "bound on ||T_{{w,Wu u}}||_2; alone, the H-infinity norm is "
        "minimized", _BOUNDS, when_none="see --gamma-e"))
    epsilon: float | None = field(default=None, metadata=_asked(
        "--epsilon", "EPS", "W_e low-frequency error ratio", _WEIGHTS,
        when_none=_table_1("epsilon")))
    peak_sensitivity: float | None = field(default=None, metadata=_asked(
        "--peak-sensitivity", "M", "W_e high-frequency gain 1/M", _WEIGHTS,
        when_none=_table_1("M")))
    bandwidth: float | None = field(default=None, metadata=_asked(
        "--bandwidth", "RAD_S", "W_e bandwidth omega_0, rad/s", _WEIGHTS,
        when_none=_table_1("omega_0")))
    we_rolloff_hz: float | None = field(default=None, metadata=_asked(
        "--we-rolloff-hz", "HZ", "multiply W_e by a low-pass at this frequency (removes the "
        "H-inf floor)", _WEIGHTS, when_none="none"))
    we_rolloff_order: int = field(default=2, metadata=_asked(
        "--we-rolloff-order", "N", "order of that low-pass", _WEIGHTS, kind=int))
    wd: float | None = field(default=None, metadata=_asked(
        "--wd", "W", "disturbance weight W_d", _WEIGHTS,
        when_none=_table_1("W_d")))
    wn: float | None = field(default=None, metadata=_asked(
        "--wn", "W", "noise weight W_n", _WEIGHTS,
        when_none=_table_1("W_n")))
    wphi_cutoff: float | None = field(default=None, metadata=_asked(
        "--wphi-cutoff", "RAD_S", "cutoff of the low-pass W_phi used when B_d or M_d > 0, "
        "rad/s", _WEIGHTS, when_none=_table_1("W_phi_cutoff")))
    track_warning: float | None = field(default=None, metadata=_asked(
        "--track-warning", "PERCENT", "warn that the design does not track from this "
        "tracking error, % of the desired torque", "report", when_none="10"))
    spec: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        # the specification's options in their declared order, each checked: one request,
        # one value, however it was built
        declared = [o.dest for o in request_options()]
        pairs = dict(self.spec)
        unknown = sorted(set(pairs) - set(declared))
        if unknown:
            raise InvalidParameterError(
                f"DesignRequest.spec: {unknown} are not specification options; use "
                f"{', '.join(declared)} (or the request's own fields).")
        table = request_option_table()
        for name, value in pairs.items():
            check_option_value(table[name], value, "DesignRequest.spec")
        for option in request_options(DesignRequest):
            if getattr(self, option.field) is not None:
                check_option_value(option, getattr(self, option.field), "DesignRequest")
        if self.params is not None:
            object.__setattr__(self, "params", Path(self.params))
        object.__setattr__(self, "spec", tuple(
            (name, tuple(pairs[name]) if isinstance(pairs[name], list | tuple) else pairs[name])
            for name in declared if name in pairs and pairs[name] is not None))

    @classmethod
    def from_options(cls, values: Mapping[str, Any], *, source: str = "the request",
                     by_flag: bool = False) -> DesignRequest:
        """A request from option names (underscored: ``kd_fraction``, ``robust``, ...) and
        values; None means not given. Unknown names and values of the wrong kind are
        refused with the option's name (its flag, ``--gamma-e``, with ``by_flag``) and
        what it takes."""
        table = request_option_table()
        own: dict[str, Any] = {}
        spec: list[tuple[str, Any]] = []
        for name, value in values.items():
            option = option_named(name, table, source)
            if value is None:
                continue
            check_option_value(option, value, source, by_flag=by_flag)
            if option.group:
                own[option.field] = (Path(value) if option.kind is Path else
                                     float(value) if option.kind is float else value)
            else:
                spec.append((name, tuple(value) if option.nargs else value))
        return cls(**own, spec=tuple(spec))

    @classmethod
    def from_toml(cls, path: str | Path) -> DesignRequest:
        """A request from a TOML file whose keys are option names, as in a sweep grid but
        one value each; ``params`` is relative to the file::

            params = "my_sea.toml"
            kd_fraction = 0.5
            robust = 0.1
            motion_band = [0.1, 3.0]
        """
        path = Path(path)
        data = read_toml(path, "request file")
        if isinstance(data.get("params"), str):
            data["params"] = str(path.parent / data["params"])
        return cls.from_options(data, source=f"request file {str(path)!r}")

    def options(self) -> dict[str, Any]:
        """The options given (those that differ from the declared defaults), by name."""
        defaults = request_defaults(DesignRequest)
        out = {o.dest: getattr(self, o.field) for o in request_options(DesignRequest)
               if getattr(self, o.field) != defaults[o.field]}
        out.update(self.spec)
        return out

    def design_spec(self) -> DesignSpec:
        """The actuator, target, weights and bounds of the request, validated."""
        from ..model.parameters import ImpedanceTarget, SEAParameters
        from ..model.weights import Weights

        params = SEAParameters.from_toml(self.params) if self.params else SEAParameters.paper()
        if self.kd is not None and self.kd_fraction is not None:
            raise InvalidParameterError("give either --kd or --kd-fraction, not both.")
        if self.kd is not None:
            K_d = self.kd
            name = f"K_d={self.kd:g}"
        else:
            frac = DEFAULT_KD_FRACTION if self.kd_fraction is None else self.kd_fraction
            K_d = frac * params.K_s
            name = f"K_d={frac:g}K_s"
        target = ImpedanceTarget(K_d=K_d, B_d=self.bd_fraction * params.b_f,
                                 M_d=self.md_fraction * params.J_A)
        if not target.is_stiffness:
            name += f", B_d={self.bd_fraction:g}b_f, M_d={self.md_fraction:g}J_A"
        weights = Weights.for_actuator(params, target, **{
            keyword: getattr(self, name) for name, keyword in _WEIGHT_KEYWORDS.items()
            if getattr(self, name) is not None})
        if self.we_rolloff_hz is not None:
            from ..design.diagnostics import roll_off_error_weight

            weights = roll_off_error_weight(weights, cutoff_hz=self.we_rolloff_hz,
                                            order=self.we_rolloff_order)
        # Without bounds the design function chooses them (the paper's for its cases on its
        # platform, else derived from this actuator) and says which in its notes.
        return DesignSpec(params=params, target=target, weights=weights, gamma_e=self.gamma_e,
                          gamma_u=self.gamma_u, name=name)

    def impedance_spec(self, params: SEAParameters | None = None) -> ImpedanceSpec | None:
        """The specification the request asks for, or None (the mixed design).

        A ``params`` file with an ``[uncertainty]`` table (as ``identify`` writes) asks
        for the specification mode by itself, robust to that table; bounds
        (``--gamma-e``, ``--gamma-u``) with such a file are refused, since they would
        ignore the table. Defaults come from ``params`` (:meth:`ImpedanceSpec.for_actuator`).
        """
        from ..model.spec import ImpedanceSpec, ParameterUncertainty

        given = [f"--{name.replace('_', '-')}" for name in ("gamma_e", "gamma_u",
                                                             "we_rolloff_hz")
                 if getattr(self, name) is not None]
        table = ParameterUncertainty.from_toml(self.params) if self.params else None
        asked = dict(self.spec)
        if not asked:
            if table is None:
                return None
            if given:
                raise InvalidParameterError(
                    f"--params {self.params} has an [uncertainty] table, which asks for a "
                    f"design robust to it (the specification mode); {', '.join(given)} design "
                    "at fixed bounds and would ignore it: drop them, or remove the table from "
                    "the file.")
        if given:
            raise InvalidParameterError(
                f"the specification mode (--robust, --passivity-band, --max-velocity, --rate, "
                f"...) chooses the controller itself; drop {', '.join(given)} or the "
                "specification options.")
        if table is not None and "robust" in asked:
            raise InvalidParameterError(
                f"--params {self.params} has an [uncertainty] table; drop --robust (or the "
                "table).")
        uncertainty = table if table is not None else (
            ParameterUncertainty.uniform(asked["robust"]) if "robust" in asked
            else ParameterUncertainty())
        values: dict[str, Any] = {"uncertainty": uncertainty}
        for option in request_options():
            if option.dest in asked and option.field != "uncertainty":
                values[option.field] = asked[option.dest]
        # defaults from the actuator (the paper's scenario on the paper's platform)
        return ImpedanceSpec.for_actuator(params, **values) if params is not None \
            else ImpedanceSpec(**values)


def request_option_table() -> dict[str, RequestOption]:
    """Every option of a design request by its underscored name: the request's own
    (their ``group`` set) and the specification's. What the command line, a sweep grid and
    :meth:`DesignRequest.from_options` accept."""
    return {o.dest: o for o in (*request_options(DesignRequest), *request_options())}


def option_named(name: str, table: Mapping[str, RequestOption], source: str) -> RequestOption:
    """The option of that name, or an error naming the closest one and every option."""
    if name not in table:
        close = difflib.get_close_matches(name, list(table), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise InvalidParameterError(
            f"{source}: {name!r} is not an option of sea-impedance design{hint} "
            f"Options: {', '.join(sorted(table))}.")
    return table[name]


def check_option_value(option: RequestOption, value: Any, source: str, *,
                       by_flag: bool = False) -> None:
    """Refuse a value that is not of the option's kind (a number, an integer, a path, or
    ``option.nargs`` of them), naming the option (by its flag with ``by_flag``)."""
    key = option.flag if by_flag else option.dest
    several = isinstance(value, list | tuple)
    if option.nargs is None and several:
        raise InvalidParameterError(f"{source}: {key} takes one value, got {value!r}.")
    if option.nargs is not None and (not several or len(value) != option.nargs):
        raise InvalidParameterError(
            f"{source}: {key} takes {option.nargs} numbers (a list of lists sweeps it), got "
            f"{value!r}.")
    items = list(value) if several else [value]
    for item in items:
        if option.kind is Path:
            if not isinstance(item, str | Path) or not str(item):
                raise InvalidParameterError(f"{source}: {key} = {item!r} is not a file path.")
            continue
        if isinstance(item, bool) or not isinstance(item, int | float):
            raise InvalidParameterError(f"{source}: {key} = {item!r} is not a number.")
        if option.kind is int and not isinstance(item, int):
            raise InvalidParameterError(f"{source}: {key} = {item!r} must be an integer.")
        if not math.isfinite(float(item)):
            raise InvalidParameterError(f"{source}: {key} = {item!r} must be finite.")


def with_track_warning(design: ImpedanceDesign, percent: float | None) -> ImpedanceDesign:
    """The design with its metrics' "does not track" threshold at ``percent`` (None: as
    it is)."""
    if percent is None:
        return design
    from .._validation import finite_float

    percent = finite_float("--track-warning (tracking error, % of the desired torque)",
                           percent, positive=True)
    return dataclasses.replace(design, metrics=dataclasses.replace(
        design.metrics, track_warning_percent=percent))


def design_from_spec(spec: DesignSpec) -> ImpedanceDesign:
    """The mixed H2/H-infinity design a :class:`DesignSpec` describes."""
    from ..design.mixed import design_impedance_controller

    return design_impedance_controller(spec.params, spec.target, weights=spec.weights,
                                       gamma_e=spec.gamma_e, gamma_u=spec.gamma_u)


def design_from_request(request: DesignRequest,
                        progress: Callable[[str], None] | None = None
                        ) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design a request asks for: by :func:`~sea_impedance.design_for_spec` when it
    asks for a specification, else the mixed H2/H-infinity design; ``progress`` follows
    the specification design."""
    spec = request.design_spec()
    ispec = request.impedance_spec(spec.params)
    if ispec is None:
        return spec, with_track_warning(design_from_spec(spec), request.track_warning)
    from ..design.spec import design_for_spec

    return spec, with_track_warning(design_for_spec(spec.params, spec.target, ispec,
                                                    weights=spec.weights, progress=progress),
                                    request.track_warning)


# Options that a saved design replaces (it carries them).
_REPLACED_BY_DESIGN = ("params", "kd_fraction", "kd", "gamma_e", "gamma_u", "we_rolloff_hz")


def given_design(request: DesignRequest, path: Path | None
                 ) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design a command uses: loaded from ``path`` (a saved design, never re-designed)
    when given, else the mixed design of the request."""
    if path is None:
        spec = request.design_spec()
        return spec, with_track_warning(design_from_spec(spec), request.track_warning)
    given = [f"--{name.replace('_', '-')}" for name in _REPLACED_BY_DESIGN
             if getattr(request, name) is not None]
    given += [f"--{name.replace('_', '-')}" for name in ("bd_fraction", "md_fraction")
              if getattr(request, name) != 0.0]
    if given:
        raise InvalidParameterError(
            f"--design {path} already fixes the actuator, target, weights and controller; "
            f"drop {', '.join(given)} (or drop --design to design anew).")
    from ..design.file import load_design

    design = load_design(path)
    spec = DesignSpec(params=design.params, target=design.target, weights=design.weights,
                      gamma_e=design.gamma_inf, gamma_u=design.gamma_2,
                      name=f"from {path} (K_d={design.target.K_d:.4g}, B_d={design.target.B_d:.4g}"
                           f", M_d={design.target.M_d:.4g})")
    return spec, with_track_warning(design, request.track_warning)
