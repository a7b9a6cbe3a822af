"""Command-line interface: ``sea-impedance reproduce | design | analyze | compare | export |
experiment | sweep | excite | identify``.

Bad input ends with a one-line message on stderr and exit code 2; no traceback.
The commands live in ``design_commands``, ``deploy_commands``, ``sweep_commands``
and ``identify_commands``; the design
options they share, generated from the declared request, in :mod:`.options`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import SeaImpedanceError
from .deploy_commands import add_deploy_commands
from .design_commands import add_design_commands
from .identify_commands import add_identify_commands
from .sweep_commands import add_sweep_commands

__all__ = ["main", "build_parser"]

_DESCRIPTION = """\
Design, verify and deploy mixed H2/H-infinity impedance controllers for series
elastic actuators (after Yu & Zou, Assembly Automation 2017).

The desired impedance is tau_L / (-phi_L) = M_d s^2 + B_d s + K_d. Without
--params the paper's platform (Table 1) is used; with --params FILE.toml your
own actuator, a TOML file whose keys are the SEAParameters fields:

    J_A = 6.9e-4        # motor-side inertia, kg m^2
    b_f = 0.0059        # viscous damping, Nm/(rad/s)
    K_s = 0.0484        # spring stiffness, Nm/rad
    K_pv = 0.0457       # velocity-loop P gain, Nm/(rad/s)
    K_iv = 1.3455       # velocity-loop I gain, Nm/rad
    r = 0.00725         # output shaft radius, m
    K_g = 14.0          # gear ratio
    velocity_limit = 44 # motor velocity limit, rad/s
"""

_EPILOG = """\
examples:
  sea-impedance reproduce --out results/
  sea-impedance design --kd-fraction 0.6 --gamma-e 0.033 --gamma-u 29.9
  sea-impedance design --params my_sea.toml --kd-fraction 0.5 --gamma-e 0.05 --out K.json
  sea-impedance analyze --kd-fraction 0.9 --gamma-e 0.0222 --gamma-u 0.685 --out analysis/
  sea-impedance export --format c --rate 1000 --out build/
  sea-impedance sweep grid.toml --out sweep/
  sea-impedance excite --out excite.csv
  sea-impedance identify log.csv --known K_pv=0.0457 K_iv=1.3455 r=0.00725 K_g=14 \
      velocity_limit=44 --out my_sea.toml
"""



def build_parser() -> argparse.ArgumentParser:
    """The ``sea-impedance`` argument parser with every command.

    The commands ``reproduce``, ``design``, ``analyze``, ``compare``, ``export``,
    ``experiment``, ``sweep``, ``excite`` and ``identify``; each parsed namespace
    carries ``command`` and ``func``, the handler :func:`main` calls.

    Returns
    -------
    argparse.ArgumentParser
        The parser, a command required.

    Examples
    --------
    >>> parser = build_parser()
    >>> args = parser.parse_args(["design", "--kd-fraction", "0.9", "--robust", "0.1"])
    >>> args.command, args.kd_fraction, args.robust
    ('design', 0.9, 0.1)
    """
    parser = argparse.ArgumentParser(
        prog="sea-impedance", description=_DESCRIPTION, epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    from ..version import __version__

    parser.add_argument("--version", action="version", version=f"sea-impedance {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    add_design_commands(sub, _EPILOG)
    add_deploy_commands(sub)
    add_sweep_commands(sub)
    add_identify_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``sea-impedance`` command line; returns its exit status.

    A package error (:class:`~sea_impedance.errors.SeaImpedanceError`) or an
    :class:`OSError` of the command ends with a one-line message on stderr,
    ``sea-impedance COMMAND: error: ...``, and status 2, without a traceback.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name; default None: ``sys.argv[1:]``.

    Returns
    -------
    int
        The command's status: 0 done; 2 bad input or a failed command (the message
        on stderr); 3 with ``--strict`` when the design's metrics carry a warning;
        130 interrupted.

    Raises
    ------
    SystemExit
        From argparse: status 2 on a usage error (an unknown option, a missing
        argument), 0 after ``--help`` or ``--version``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     main(["excite", "--type", "chirp", "--duration", "20",
    ...           "--out", str(Path(folder) / "excite.csv")])
    chirp 0.1-40 Hz, 20000 samples at 1000 Hz (20 s), peak 11 rad/s ... crest factor 1.43
    wrote .../excite.csv
    wrote .../excite.reference.toml (the actuator it was sized for: ...)
    0
    >>> main(["design", "--kd", "0.02", "--kd-fraction", "0.5"])   # the message on stderr
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except SeaImpedanceError as exc:
        print(f"sea-impedance {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"sea-impedance {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        print("interrupted", file=sys.stderr)
        return 130

