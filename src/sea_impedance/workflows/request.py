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
_BOUNDS = "norm bounds (paper eq. 15-16)"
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
    r"""The actuator, target, weights and bounds a request resolves to (the mixed design's
    inputs), and a name for messages.

    Made by :meth:`DesignRequest.design_spec` (or, for a saved design, by
    :func:`given_design`); :func:`design_from_spec` designs it.

    Parameters
    ----------
    params : SEAParameters
        The actuator.
    target : ImpedanceTarget
        The desired impedance :math:`P_d(s) = M_d s^2 + B_d s + K_d` (N·m/rad,
        N·m·s/rad, kg·m²).
    weights : Weights
        The weights of the generalized plant (W_e, W_u, W_d, W_n, W_phi).
    gamma_e : float or None
        Bound on :math:`\|T_{w \tilde e}\|_\infty`, the weighted error channel
        (Eq. (15)); None: none given.
    gamma_u : float or None
        Bound on :math:`\|T_{w \tilde u}\|_2`, the weighted motor-effort channel
        (Eq. (16)); None: none given. With neither bound the design chooses them
        (:func:`~sea_impedance.design.mixed.design_impedance_controller`).
    name : str
        A short label for messages, e.g. ``"K_d=0.6K_s"``.

    References
    ----------
    Yu & Zou (2017), Eq. (6) (the target), Eq. (15)-(16) (the bounds), Table 1
    (the weights).

    Examples
    --------
    >>> spec = DesignRequest(kd_fraction=0.3).design_spec()
    >>> spec.name, round(spec.target.K_d, 5), spec.gamma_e, spec.gamma_u
    ('K_d=0.3K_s', 0.01452, None, None)
    """

    params: SEAParameters
    target: ImpedanceTarget
    weights: Weights
    gamma_e: float | None
    gamma_u: float | None
    name: str


@dataclass(frozen=True)
class DesignRequest:
    r"""The options of one design, by the names of ``sea-impedance design``'s options.

    Every field but ``spec`` declares its command-line option (its flag is the
    field's name with dashes: ``kd_fraction`` is ``--kd-fraction``); ``spec``
    holds the specification options given (``--robust``, ``--rate``, ...: the
    :class:`~sea_impedance.model.spec.ImpedanceSpec` fields that declare one), by
    option name. Any of those asks for the specification design
    (:func:`~sea_impedance.design_for_spec`); none, the mixed H2/H-infinity design.
    A field left at None takes the default its option's help states.

    Parameters
    ----------
    params : Path or None
        The actuator's TOML file (keys: the :class:`~sea_impedance.SEAParameters`
        fields; an ``[uncertainty]`` table asks for the specification mode). Default
        None: the paper's Table 1.
    kd_fraction : float or None
        Virtual stiffness :math:`K_d` as a fraction of :math:`K_s` (dimensionless).
        Default None: :data:`DEFAULT_KD_FRACTION` (0.6), unless ``kd`` is given.
    bd_fraction : float
        Virtual damping :math:`B_d` as a fraction of :math:`b_f` (dimensionless);
        default 0.
    md_fraction : float
        Virtual inertia :math:`M_d` as a fraction of :math:`J_A` (dimensionless);
        default 0.
    kd : float or None
        Virtual stiffness :math:`K_d`, N·m/rad, instead of ``kd_fraction`` (not both).
    gamma_e : float or None
        Bound on :math:`\|T_{w \tilde e}\|_\infty` (Eq. (15)); alone, the H2 norm is
        minimized under it. With neither bound (the mixed design), the paper's bounds
        for its stiffness cases on its platform, else 1.5 times the lowest H-infinity
        norm reachable (3 or 10 times if no controller of finite H2 norm is found
        there), with the H2 norm minimized.
    gamma_u : float or None
        Bound on :math:`\|T_{w \tilde u}\|_2` (Eq. (16)); alone, the H-infinity norm
        is minimized under it.
    epsilon : float or None
        W_e's low-frequency error ratio :math:`\varepsilon` (dimensionless, > 0);
        default Table 1's 0.005.
    peak_sensitivity : float or None
        W_e's peak sensitivity :math:`M` (dimensionless, > 0; W_e's high-frequency
        gain is 1/M); default Table 1's 1.
    bandwidth : float or None
        W_e's bandwidth :math:`\omega_0`, rad/s; default Table 1's 60 rad/s times
        the actuator's velocity-loop frequency over the paper's 44.9 rad/s.
    we_rolloff_hz : float or None
        Multiply W_e by a low-pass at this frequency, Hz (removes the H-infinity
        floor of a feedthrough, as in the paper's general case); default None: none.
    we_rolloff_order : int
        Order of that low-pass; default 2.
    wd : float or None
        Disturbance weight :math:`W_d`, rad/s; default Table 1's 0.1.
    wn : float or None
        Noise weight :math:`W_n`, rad; default Table 1's 0.1.
    wphi_cutoff : float or None
        Cutoff of the low-pass :math:`W_\varphi` used when :math:`B_d` or
        :math:`M_d` > 0, rad/s; default Table 1's 500 rad/s scaled as ``bandwidth``.
    track_warning : float or None
        Tracking error, in % of the desired torque, from which the design's metrics
        warn that it does not track; default None: the metrics' own (10 %).
    spec : tuple of (str, value)
        The specification options given, ``(name, value)`` by option name (e.g.
        ``("robust", 0.1)``, ``("motion_band", (0.1, 3.0))``); default empty. Kept in
        the declared order, lists as tuples, None values dropped.

    Raises
    ------
    InvalidParameterError
        If ``spec`` names an option that is not a specification option, or a value
        (of ``spec`` or of a field) is not of its option's kind: a finite number, an
        integer, a file path, or the option's count of numbers.

    See Also
    --------
    design_from_request : The design a request asks for.
    request_option_table : Every option by name.

    References
    ----------
    Yu & Zou (2017), Eq. (6) (the target), Eq. (15)-(16) (the bounds), Eq. (20)
    and Table 1 (the weights).

    Examples
    --------
    >>> request = DesignRequest.from_options({"kd_fraction": 0.3, "robust": 0.1})
    >>> request.spec
    (('robust', 0.1),)
    >>> request.options()
    {'kd_fraction': 0.3, 'robust': 0.1}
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
        values; None means not given.

        Unknown names and values of the wrong kind are refused with the option's name
        (its flag, ``--gamma-e``, with ``by_flag``) and what it takes. A path option
        takes a string as a :class:`~pathlib.Path`, a float field of the request's
        own an integer as a float.

        Parameters
        ----------
        values : mapping of str to value
            Option names (the keys of :func:`request_option_table`) to their values, in
            the options' own units (see :class:`DesignRequest`).
        source : str
            Where the values come from, for the messages; default ``"the request"``.
        by_flag : bool
            Name an option by its flag (``--gamma-e``) in the messages rather than by
            its name (``gamma_e``); default False.

        Returns
        -------
        DesignRequest
            The request.

        Raises
        ------
        InvalidParameterError
            If a name is not an option (the message suggests the closest), or a value
            is not of its option's kind.

        Examples
        --------
        >>> DesignRequest.from_options({"kd": 0.02, "gamma_e": 0.05}).options()
        {'kd': 0.02, 'gamma_e': 0.05}
        >>> DesignRequest.from_options({"kd_frac": 0.3})
        Traceback (most recent call last):
        ...
        sea_impedance.errors.InvalidParameterError: the request: 'kd_frac' ... did you mean 'kd_fraction'? ...
        """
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
        r"""A request from a TOML file whose keys are option names.

        As in a sweep grid, but one value each; ``params`` is relative to the file::

            params = "my_sea.toml"
            kd_fraction = 0.5
            robust = 0.1
            motion_band = [0.1, 3.0]

        Parameters
        ----------
        path : str or Path
            The request file.

        Returns
        -------
        DesignRequest
            The request its keys make (:meth:`from_options`).

        Raises
        ------
        InvalidParameterError
            If the file is missing, not UTF-8 or not valid TOML, or a key or value is
            refused by :meth:`from_options`.

        Examples
        --------
        >>> import tempfile
        >>> from pathlib import Path
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     path = Path(folder) / "request.toml"
        ...     _ = path.write_text("kd_fraction = 0.5\nrobust = 0.1\n")
        ...     DesignRequest.from_toml(path).options()
        {'kd_fraction': 0.5, 'robust': 0.1}
        """
        path = Path(path)
        data = read_toml(path, "request file")
        if isinstance(data.get("params"), str):
            data["params"] = str(path.parent / data["params"])
        return cls.from_options(data, source=f"request file {str(path)!r}")

    def options(self) -> dict[str, Any]:
        """The options given (those that differ from the declared defaults), by name.

        Returns
        -------
        dict of str to value
            The request's own fields that differ from their defaults, then the
            specification options of ``spec``; :meth:`from_options` of it gives this
            request back.
        """
        defaults = request_defaults(DesignRequest)
        out = {o.dest: getattr(self, o.field) for o in request_options(DesignRequest)
               if getattr(self, o.field) != defaults[o.field]}
        out.update(self.spec)
        return out

    def design_spec(self) -> DesignSpec:
        """The actuator, target, weights and bounds of the request, validated.

        The actuator is read from ``params`` (default the paper's Table 1); the target
        is :math:`K_d` = ``kd`` or ``kd_fraction`` :math:`K_s` (default 0.6 :math:`K_s`),
        :math:`B_d` = ``bd_fraction`` :math:`b_f`, :math:`M_d` = ``md_fraction``
        :math:`J_A`; the weights are
        :meth:`Weights.for_actuator <sea_impedance.model.weights.Weights.for_actuator>`
        with the weight options given, W_e rolled off at ``we_rolloff_hz`` if given
        (:func:`~sea_impedance.design.diagnostics.roll_off_error_weight`).

        Returns
        -------
        DesignSpec
            The inputs of the mixed design, with the bounds as given (None when not).

        Raises
        ------
        InvalidParameterError
            If both ``kd`` and ``kd_fraction`` are given, or the parameter file, the
            target or a weight is refused by its own checks (a
            :class:`~sea_impedance.errors.WeightError` for a weight).
        """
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
        ignore the table. ``robust`` is the relative half-width of a uniform
        uncertainty box on the dynamic parameters.

        Parameters
        ----------
        params : SEAParameters or None
            The actuator the unset fields default from
            (:meth:`ImpedanceSpec.for_actuator
            <sea_impedance.model.spec.ImpedanceSpec.for_actuator>`); default None: the
            :class:`~sea_impedance.model.spec.ImpedanceSpec` defaults.

        Returns
        -------
        ImpedanceSpec or None
            The specification; None when the request has no specification option and
            its ``params`` file no ``[uncertainty]`` table.

        Raises
        ------
        InvalidParameterError
            If the specification mode is asked (by an option or by the file's table)
            together with ``gamma_e``, ``gamma_u`` or ``we_rolloff_hz``; if ``robust``
            is given with a file that has an ``[uncertainty]`` table; or if the
            specification refuses a value.

        Examples
        --------
        >>> spec = DesignRequest(spec=(("robust", 0.1),)).impedance_spec()
        >>> spec.uncertainty.to_dict()["K_s"], spec.rate_hz
        (0.1, 1000.0)
        >>> DesignRequest(kd_fraction=0.3).impedance_spec() is None
        True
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
    (their ``group`` set) and the specification's.

    What the command line, a sweep grid and :meth:`DesignRequest.from_options` accept.

    Returns
    -------
    dict of str to RequestOption
        The :class:`~sea_impedance.model.spec.RequestOption` of each option (flag,
        help, kind, ``field`` of the request or of the
        :class:`~sea_impedance.model.spec.ImpedanceSpec`), the request's first, in
        their declared order.

    Examples
    --------
    >>> table = request_option_table()
    >>> table["gamma_e"].flag, table["robust"].flag, table["robust"].field
    ('--gamma-e', '--robust', 'uncertainty')
    >>> len(table)
    32
    """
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
    """Refuse a value that is not of the option's kind (a number, an integer, a path, a word or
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
        if option.kind is str:
            if not isinstance(item, str) or not item:
                raise InvalidParameterError(f"{source}: {key} = {item!r} is not a word.")
            continue
        if isinstance(item, bool) or not isinstance(item, int | float):
            raise InvalidParameterError(f"{source}: {key} = {item!r} is not a number.")
        if option.kind is int and not isinstance(item, int):
            raise InvalidParameterError(f"{source}: {key} = {item!r} must be an integer.")
        if not math.isfinite(float(item)):
            raise InvalidParameterError(f"{source}: {key} = {item!r} must be finite.")


def with_track_warning(design: ImpedanceDesign, percent: float | None) -> ImpedanceDesign:
    """The design with its metrics' "does not track" threshold at ``percent`` (None: as
    it is).

    Parameters
    ----------
    design : ImpedanceDesign
        The design.
    percent : float or None
        Tracking error, in % of the desired torque, from which the metrics warn that
        the design does not track (> 0); None keeps the design's.

    Returns
    -------
    ImpedanceDesign
        ``design`` itself for None, else a copy whose ``metrics.track_warning_percent``
        is ``percent`` (nothing is re-designed).

    Raises
    ------
    InvalidParameterError
        If ``percent`` is not a finite positive number.

    Examples
    --------
    >>> _, design = design_from_request(DesignRequest(kd_fraction=0.9))
    >>> with_track_warning(design, 5.0).metrics.track_warning_percent
    5.0
    >>> with_track_warning(design, None) is design
    True
    """
    if percent is None:
        return design
    from .._validation import finite_float

    percent = finite_float("--track-warning (tracking error, % of the desired torque)",
                           percent, positive=True)
    return dataclasses.replace(design, metrics=dataclasses.replace(
        design.metrics, track_warning_percent=percent))


def design_from_spec(spec: DesignSpec) -> ImpedanceDesign:
    """The mixed H2/H-infinity design a :class:`DesignSpec` describes.

    Parameters
    ----------
    spec : DesignSpec
        The actuator, target, weights and bounds.

    Returns
    -------
    ImpedanceDesign
        :func:`~sea_impedance.design.mixed.design_impedance_controller` of them (with
        neither bound, the bounds it chooses; its notes say which).

    Raises
    ------
    InfeasibleSpecificationError
        If no controller meets the bounds (from the design).
    InvalidParameterError
        If a bound is not a finite positive number.

    References
    ----------
    Yu & Zou (2017), Eq. (15)-(16); Scherer, Gahinet & Chilali (1997),
    "Multiobjective output-feedback control via LMI optimization", IEEE TAC 42(7).

    Examples
    --------
    >>> spec = DesignRequest(kd_fraction=0.9).design_spec()
    >>> design = design_from_spec(spec)
    >>> design.gamma_inf, design.gamma_2          # the paper's bounds for 0.9 K_s
    (0.0222, 0.685)
    >>> bool(design.hinf_norm <= design.gamma_inf)
    True
    """
    from ..design.mixed import design_impedance_controller

    return design_impedance_controller(spec.params, spec.target, weights=spec.weights,
                                       gamma_e=spec.gamma_e, gamma_u=spec.gamma_u)


def design_from_request(request: DesignRequest,
                        progress: Callable[[str], None] | None = None
                        ) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design a request asks for: by :func:`~sea_impedance.design_for_spec` when it
    asks for a specification, else the mixed H2/H-infinity design.

    The one path of ``sea-impedance design``, a sweep point and a script, so that the
    same request makes the same design.

    Parameters
    ----------
    request : DesignRequest
        The options.
    progress : callable, optional
        Called with a line of text at each step of the specification design (not
        called by the mixed design); default None.

    Returns
    -------
    spec : DesignSpec
        The actuator, target, weights and bounds of the request.
    design : ImpedanceDesign
        The design, its "does not track" threshold at ``request.track_warning`` if
        given.

    Raises
    ------
    InvalidParameterError
        If the request's values are refused (:meth:`DesignRequest.design_spec`,
        :meth:`DesignRequest.impedance_spec`).
    InfeasibleSpecificationError
        If no controller meets the bounds or the specification.

    References
    ----------
    Yu & Zou (2017), Eq. (15)-(16).

    Examples
    --------
    >>> spec, design = design_from_request(DesignRequest(kd_fraction=0.9))
    >>> spec.name, design.gamma_inf, design.gamma_2
    ('K_d=0.9K_s', 0.0222, 0.685)
    >>> round(design.hinf_norm, 4)
    0.0217
    """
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
    when given, else the mixed design of the request.

    Parameters
    ----------
    request : DesignRequest
        The options. With ``path``, those a saved design fixes must not be set (see
        Raises), and of the others only ``track_warning`` is used.
    path : Path or None
        A design file (``sea-impedance design --out``,
        :meth:`ImpedanceDesign.save <sea_impedance.design.value.ImpedanceDesign.save>`);
        None: design from ``request`` (its specification options are not used).

    Returns
    -------
    spec : DesignSpec
        The actuator, target, weights and bounds (for a file, those it carries, and a
        name that says where it came from).
    design : ImpedanceDesign
        The design, its "does not track" threshold at ``request.track_warning`` if
        given.

    Raises
    ------
    InvalidParameterError
        If ``path`` is given with any of ``params``, ``kd_fraction``, ``kd``,
        ``gamma_e``, ``gamma_u``, ``we_rolloff_hz``, or a nonzero ``bd_fraction`` or
        ``md_fraction``; or if the file is not a valid design file
        (:func:`~sea_impedance.design.file.load_design`).
    InfeasibleSpecificationError
        Without ``path``, if no controller meets the bounds.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> _, design = given_design(DesignRequest(kd_fraction=0.9), None)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = design.save(Path(folder) / "K.json")
    ...     spec, loaded = given_design(DesignRequest(), path)
    >>> round(loaded.target.K_d / loaded.params.K_s, 3)
    0.9
    >>> given_design(DesignRequest(kd_fraction=0.5), Path("K.json"))
    Traceback (most recent call last):
    ...
    sea_impedance.errors.InvalidParameterError: --design K.json already fixes ...; drop --kd-fraction ...
    """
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
