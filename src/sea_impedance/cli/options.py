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

from ..model.spec import request_defaults, request_options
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
    from ..model.parameters import SEAParameters
    from ..model.spec import ImpedanceSpec

__all__ = ["DesignSpec", "add_design_options", "add_design_file_option", "add_spec_options",
           "add_request_file_option", "request_from_args", "design_spec_from_args",
           "impedance_spec_from_args", "design_from_args", "spec_and_design",
           "quality_exit_code", "design_from_spec"]


def _add(parser: argparse.ArgumentParser, declared: Any) -> None:
    defaults = request_defaults(declared)
    groups: dict[str, Any] = {}
    for option in request_options(declared):
        heading = option.group or SPEC_GROUP
        if heading not in groups:
            groups[heading] = parser.add_argument_group(heading)
        # argparse formats help with %: a literal one is written twice
        groups[heading].add_argument(
            option.flag, type=option.kind, nargs=option.nargs, default=None,
            metavar=option.metavar, help=option.help_text(defaults).replace("%", "%%"))


def add_design_options(parser: argparse.ArgumentParser) -> None:
    """The options of the mixed design: actuator file, target, bounds, weights, report."""
    _add(parser, DesignRequest)


def add_spec_options(parser: argparse.ArgumentParser) -> None:
    """The options of the specification mode (:func:`~sea_impedance.design_for_spec`), one
    per :class:`~sea_impedance.model.spec.ImpedanceSpec` field that declares one."""
    _add(parser, None)


def add_design_file_option(parser: argparse.ArgumentParser) -> None:
    """``--design FILE.json``: use a saved design instead of designing one."""
    parser.add_argument("--design", metavar="FILE.json", type=Path, default=None,
                        help="use this saved design (from design --out) instead of designing; "
                             "never re-designs")


def add_request_file_option(parser: argparse.ArgumentParser) -> None:
    """``--request FILE.toml``: the design options from a file (the command line's win)."""
    parser.add_argument("--request", metavar="FILE.toml", type=Path, default=None,
                        help="read the design options from this TOML file (keys: the options' "
                             "names with underscores, e.g. kd_fraction = 0.5, robust = 0.1; "
                             "params relative to the file); options given here override it")


def request_from_args(args: argparse.Namespace) -> DesignRequest:
    """The request a parsed command line makes: the options of its ``--request`` file, if
    any, and over them the options it was given."""
    table = request_option_table()
    given = {k: v for k, v in vars(args).items() if k in table and v is not None}
    path = getattr(args, "request", None)
    if path is None:
        return DesignRequest.from_options(given, source="the command line", by_flag=True)
    DesignRequest.from_options(given, source="the command line", by_flag=True)  # names them
    return DesignRequest.from_options({**DesignRequest.from_toml(path).options(), **given},
                                      source="the command line", by_flag=True)


def design_spec_from_args(args: argparse.Namespace) -> DesignSpec:
    """The actuator, target, weights and bounds the options give (raises SeaImpedanceError)."""
    return request_from_args(args).design_spec()


def impedance_spec_from_args(args: argparse.Namespace,
                             params: SEAParameters | None = None) -> ImpedanceSpec | None:
    """The specification the options ask for, or None (see
    :meth:`~sea_impedance.workflows.request.DesignRequest.impedance_spec`)."""
    return request_from_args(args).impedance_spec(params)


def design_from_args(args: argparse.Namespace, progress: Callable[[str], None] | None = None
                     ) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design the ``design`` command makes from its parsed options."""
    return design_from_request(request_from_args(args), progress)


def spec_and_design(args: argparse.Namespace) -> tuple[DesignSpec, ImpedanceDesign]:
    """The design the options describe: loaded from ``--design FILE.json``, else designed now."""
    return given_design(request_from_args(args), getattr(args, "design", None))


def quality_exit_code(result: ImpedanceDesign, strict: bool) -> int:
    """Exit status for a design's metrics: 3 with --strict when any warning was printed."""
    warnings = result.metrics.warnings()
    if warnings and strict:
        print(f"--strict: {len(warnings)} warning(s) on the design's quality; exit status 3",
              file=sys.stderr)
        return 3
    return 0
