"""The design options of the commands, generated from the declared request.

Each option of :class:`~sea_impedance.workflows.request.DesignRequest` and of
:class:`~sea_impedance.model.spec.ImpedanceSpec` is declared once, with its flag,
help and default; this module turns those declarations into argparse options
and a parsed namespace back into a request. Every command that needs a design
either designs one from these options or, with ``--design FILE.json``, loads a
saved one and never re-designs.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..model.spec import MOTION_FIELDS, request_defaults, request_options
from ..workflows.request import (
    SPEC_GROUP,
    DesignRequest,
    DesignSpec,
    design_from_request,
    design_from_spec,
    given_design,
    request_option_table,
)

if TYPE_CHECKING:
    from ..design.value import ImpedanceDesign
    from ..model.motion import Scenario
    from ..model.parameters import SEAParameters
    from ..model.spec import ImpedanceSpec

__all__ = ["DesignSpec", "add_design_options", "add_design_file_option", "add_spec_options",
           "add_motion_options", "motion_from_args",
           "add_request_file_option", "request_from_args", "design_spec_from_args",
           "impedance_spec_from_args", "design_from_args", "spec_and_design",
           "quality_exit_code", "design_from_spec"]


def _add(parser: argparse.ArgumentParser, declared: Any,
         only: tuple[str, ...] | None = None) -> None:
    defaults = request_defaults(declared)
    groups: dict[str, Any] = {}
    for option in request_options(declared):
        if only is not None and option.field not in only:
            continue
        heading = option.group or SPEC_GROUP
        if heading not in groups:
            groups[heading] = parser.add_argument_group(heading)
        # argparse formats help with %: a literal one is written twice
        groups[heading].add_argument(
            option.flag, type=option.kind, nargs=option.nargs, default=None,
            metavar=option.metavar, help=option.help_text(defaults).replace("%", "%%"))


def add_design_options(parser: argparse.ArgumentParser) -> None:
    """The options of the mixed design: actuator file, target, bounds, weights, report.

    One option per :class:`~sea_impedance.workflows.request.DesignRequest` field but
    ``spec`` (``--params``, ``--kd-fraction``, ..., ``--gamma-e``, ``--gamma-u``, the
    weights, ``--track-warning``), under the headings the fields declare, each with
    its help and default; every default is None (not given).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (of a command) to add them to.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> args = parser.parse_args(["--kd-fraction", "0.9", "--gamma-e", "0.03"])
    >>> args.kd_fraction, args.gamma_e, args.gamma_u
    (0.9, 0.03, None)
    """
    _add(parser, DesignRequest)


def add_spec_options(parser: argparse.ArgumentParser) -> None:
    """The options of the specification mode (:func:`~sea_impedance.design_for_spec`), one
    per :class:`~sea_impedance.model.spec.ImpedanceSpec` field that declares one.

    Listed under :data:`~sea_impedance.workflows.request.SPEC_GROUP` in ``--help``;
    every default is None (not given).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (of a command) to add them to.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_spec_options(parser)
    >>> args = parser.parse_args(["--robust", "0.1", "--motion-band", "0.1", "3"])
    >>> args.robust, args.motion_band, args.rate
    (0.1, [0.1, 3.0], None)
    """
    _add(parser, None)


def add_motion_options(parser: argparse.ArgumentParser) -> None:
    """The options of the hand motion alone (:data:`~sea_impedance.model.spec.MOTION_FIELDS`):
    ``--amplitude``, ``--frequency``, ``--motion-band``, ``--motion-lines``,
    ``--motion-shape`` and ``--motion-file``, as :func:`add_spec_options` declares them.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (of a command) to add them to.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_motion_options(parser)
    >>> args = parser.parse_args(["--motion-band", "0.1", "3", "--motion-shape", "chirp"])
    >>> motion_from_args(args, None)
    Chirp(f0_hz=0.1, f1_hz=3.0, amplitude_rad=2.0, sweep_time_s=20.0)
    """
    _add(parser, None, MOTION_FIELDS)


def motion_from_args(args: argparse.Namespace, params: SEAParameters | None
                     ) -> Scenario | None:
    """The hand motion the motion options ask for (:func:`add_motion_options`), or None.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    params : SEAParameters or None
        The actuator the unset motion fields default from
        (:meth:`~sea_impedance.ImpedanceSpec.for_actuator`); None: the
        :class:`~sea_impedance.ImpedanceSpec` defaults.

    Returns
    -------
    Scenario or None
        The motion (:meth:`~sea_impedance.ImpedanceSpec.motion`), or None when no
        motion option is given.

    Raises
    ------
    InvalidParameterError
        If a value is refused (e.g. both ``--motion-file`` and ``--motion-band``).

    Examples
    --------
    >>> import argparse
    >>> import sea_impedance as si
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_motion_options(parser)
    >>> print(motion_from_args(parser.parse_args([]), None))
    None
    >>> p = si.PAPER_PLATFORM.replace(velocity_limit=6.0)   # off the paper's platform: broadband
    >>> motion_from_args(parser.parse_args(["--amplitude", "0.5"]), p).band_hz
    (0.1, 5.0)
    >>> motion_from_args(parser.parse_args(["--frequency", "1"]), si.PAPER_PLATFORM)
    Sinusoid(amplitude_rad=2.0, frequency_hz=1.0, phase_rad=0.0)
    """
    from ..model.spec import ImpedanceSpec

    given: dict[str, Any] = {}
    for option in request_options():
        if option.field in MOTION_FIELDS and getattr(args, option.dest, None) is not None:
            value = getattr(args, option.dest)
            given[option.field] = (tuple(value) if option.nargs else
                                   str(value) if option.kind is Path else value)
    if not given:
        return None
    if params is None:
        return ImpedanceSpec(**given).motion()
    return ImpedanceSpec.for_actuator(params, **given).motion()


def add_design_file_option(parser: argparse.ArgumentParser) -> None:
    """``--design FILE.json``: use a saved design instead of designing one.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (of a command) to add it to; ``args.design`` is a
        :class:`~pathlib.Path` or None.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_file_option(parser)
    >>> str(parser.parse_args(["--design", "K.json"]).design), parser.parse_args([]).design
    ('K.json', None)
    """
    parser.add_argument("--design", metavar="FILE.json", type=Path, default=None,
                        help="use this saved design (from design --out) instead of designing; "
                             "never re-designs")


def add_request_file_option(parser: argparse.ArgumentParser) -> None:
    """``--request FILE.toml``: the design options from a file (the command line's win).

    The file is read by :func:`request_from_args`
    (:meth:`DesignRequest.from_toml
    <sea_impedance.workflows.request.DesignRequest.from_toml>`).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser (of a command) to add it to; ``args.request`` is a
        :class:`~pathlib.Path` or None.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_request_file_option(parser)
    >>> str(parser.parse_args(["--request", "request.toml"]).request)
    'request.toml'
    """
    parser.add_argument("--request", metavar="FILE.toml", type=Path, default=None,
                        help="read the design options from this TOML file (keys: the options' "
                             "names with underscores, e.g. kd_fraction = 0.5, robust = 0.1; "
                             "params relative to the file); options given here override it")


def request_from_args(args: argparse.Namespace) -> DesignRequest:
    """The request a parsed command line makes: the options of its ``--request`` file, if
    any, and over them the options it was given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line; its attributes named as the request's options
        (:func:`~sea_impedance.workflows.request.request_option_table`) that are not
        None are the options given, ``args.request`` (if any) the request file.

    Returns
    -------
    DesignRequest
        The request.

    Raises
    ------
    InvalidParameterError
        If a value given is refused (named by its flag), or the request file is
        missing, invalid or has an unknown key or a bad value.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> add_spec_options(parser)
    >>> args = parser.parse_args(["--kd-fraction", "0.9", "--robust", "0.1"])
    >>> request_from_args(args).options()
    {'kd_fraction': 0.9, 'robust': 0.1}
    """
    table = request_option_table()
    given = {k: v for k, v in vars(args).items() if k in table and v is not None}
    path = getattr(args, "request", None)
    if path is None:
        return DesignRequest.from_options(given, source="the command line", by_flag=True)
    DesignRequest.from_options(given, source="the command line", by_flag=True)  # names them
    return DesignRequest.from_options({**DesignRequest.from_toml(path).options(), **given},
                                      source="the command line", by_flag=True)


def design_spec_from_args(args: argparse.Namespace) -> DesignSpec:
    """The actuator, target, weights and bounds the options give.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (see :func:`request_from_args`).

    Returns
    -------
    DesignSpec
        :meth:`DesignRequest.design_spec
        <sea_impedance.workflows.request.DesignRequest.design_spec>` of its request.

    Raises
    ------
    InvalidParameterError
        If an option is refused (:func:`request_from_args`,
        :meth:`~sea_impedance.workflows.request.DesignRequest.design_spec`).

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> spec = design_spec_from_args(parser.parse_args(["--kd-fraction", "0.9"]))
    >>> spec.name, round(spec.target.K_d, 5)
    ('K_d=0.9K_s', 0.04356)
    """
    return request_from_args(args).design_spec()


def impedance_spec_from_args(args: argparse.Namespace,
                             params: SEAParameters | None = None) -> ImpedanceSpec | None:
    """The specification the options ask for, or None (see
    :meth:`~sea_impedance.workflows.request.DesignRequest.impedance_spec`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (see :func:`request_from_args`).
    params : SEAParameters, optional
        The actuator the specification's unset fields default from; default None:
        the :class:`~sea_impedance.model.spec.ImpedanceSpec` defaults.

    Returns
    -------
    ImpedanceSpec or None
        The specification; None when no specification option is given and the
        ``--params`` file has no ``[uncertainty]`` table (the mixed design).

    Raises
    ------
    InvalidParameterError
        If an option is refused, or the specification is asked together with
        ``--gamma-e``, ``--gamma-u`` or ``--we-rolloff-hz``.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> add_spec_options(parser)
    >>> spec = impedance_spec_from_args(parser.parse_args(["--robust", "0.1"]))
    >>> spec.uncertainty.to_dict()["K_s"]
    0.1
    >>> impedance_spec_from_args(parser.parse_args(["--kd-fraction", "0.9"])) is None
    True
    """
    return request_from_args(args).impedance_spec(params)


def design_from_args(args: argparse.Namespace, progress: Callable[[str], None] | None = None
                     ) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design the ``design`` command makes from its parsed options.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (see :func:`request_from_args`).
    progress : callable, optional
        Called with a line of text at each step of a specification design; default
        None.

    Returns
    -------
    spec : DesignSpec
        The actuator, target, weights and bounds.
    design : ImpedanceDesign
        :func:`~sea_impedance.workflows.request.design_from_request` of the request:
        the specification design when a specification is asked, else the mixed
        design.

    Raises
    ------
    InvalidParameterError
        If an option is refused.
    InfeasibleSpecificationError
        If no controller meets the bounds or the specification.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> add_spec_options(parser)
    >>> spec, design = design_from_args(parser.parse_args(["--kd-fraction", "0.9"]))
    >>> spec.name, design.gamma_inf, round(design.hinf_norm, 4)
    ('K_d=0.9K_s', 0.0222, 0.0217)
    """
    return design_from_request(request_from_args(args), progress)


def spec_and_design(args: argparse.Namespace) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design the options describe: loaded from ``--design FILE.json``, else designed now.

    Designed now, it is the mixed design (the specification options are not read).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (see :func:`request_from_args`); ``args.design``,
        if present, the design file.

    Returns
    -------
    spec : DesignSpec
        The actuator, target, weights and bounds (a loaded design's own).
    design : ImpedanceDesign
        The design (:func:`~sea_impedance.workflows.request.given_design`).

    Raises
    ------
    InvalidParameterError
        If an option is refused, ``--design`` is given with options that a saved
        design fixes (``--params``, ``--kd-fraction``, ``--gamma-e``, ...), or the
        design file is invalid.
    InfeasibleSpecificationError
        Without ``--design``, if no controller meets the bounds.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="demo")
    >>> add_design_options(parser)
    >>> add_design_file_option(parser)
    >>> spec, design = spec_and_design(parser.parse_args(["--kd-fraction", "0.9"]))
    >>> spec.name, round(design.hinf_norm, 4)
    ('K_d=0.9K_s', 0.0217)
    """
    return given_design(request_from_args(args), getattr(args, "design", None))


def quality_exit_code(result: ImpedanceDesign, strict: bool) -> int:
    """Exit status for a design's metrics: 3 with --strict when any warning was printed.

    With ``strict`` and a warning, a line saying so is printed on stderr.

    Parameters
    ----------
    result : ImpedanceDesign
        The design; its ``metrics.warnings()`` (velocity limit, relaxed passivity,
        tracking) decide.
    strict : bool
        The command's ``--strict``.

    Returns
    -------
    int
        3 when ``strict`` and the metrics carry a warning, else 0.

    Examples
    --------
    >>> from sea_impedance.workflows.request import (DesignRequest, design_from_request,
    ...                                             with_track_warning)
    >>> _, design = design_from_request(DesignRequest(kd_fraction=0.9))
    >>> quality_exit_code(design, strict=True)          # 5.7 % tracking error: no warning
    0
    >>> warned = with_track_warning(design, 1.0)         # warn from 1 % on
    >>> quality_exit_code(warned, strict=True), quality_exit_code(warned, strict=False)
    (3, 0)
    """
    warnings = result.metrics.warnings()
    if warnings and strict:
        print(f"--strict: {len(warnings)} warning(s) on the design's quality; exit status 3",
              file=sys.stderr)
        return 3
    return 0
