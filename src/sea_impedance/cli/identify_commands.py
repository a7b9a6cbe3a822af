"""The rig commands: ``excite`` (a velocity command to play) and ``identify`` (fit a log).

``sea-impedance excite --type multisine --band 0.1 40 --duration 60 --rate 1000
--out excite.csv`` writes ``t, omega_d``; the rig (or ``sea-impedance experiment
--excite excite.csv --log log.csv``, the stand-in) plays it and logs
``t, omega_d, tau_L`` (and ``phi_L``, ``phi_A``, ``omega_A`` if measured);
``sea-impedance identify log.csv --known K_pv=0.0457 K_iv=1.3455 r=0.00725
K_g=14 velocity_limit=44 --out my_sea.toml`` writes the parameter file with
its ``[uncertainty]`` table, which ``design --params my_sea.toml`` designs for.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import InvalidParameterError

__all__ = ["add_identify_commands", "parse_known", "EXCITATION_KINDS"]

#: ``sea_impedance.identify.KINDS``, written out so that ``--help`` does not import numpy
#: (tests/test_identify.py checks that the two agree).
EXCITATION_KINDS = ("multisine", "chirp", "prbs")

_IDENTIFY_EPILOG = """\
The log is a CSV with a header: t (s), omega_d (rad/s, the command), tau_L (Nm);
optional phi_L (rad; absent: the link is clamped), phi_A (rad), omega_A (rad/s).

examples:
  sea-impedance excite --out excite.csv                       # 60 s multisine 0.1-40 Hz
  sea-impedance experiment --excite excite.csv --log log.csv  # the stand-in plays it
  sea-impedance identify log.csv --excitation excite.csv --known K_pv=0.0457 \\
      K_iv=1.3455 r=0.00725 K_g=14 velocity_limit=44 --out my_sea.toml --report ident/
  sea-impedance design --params my_sea.toml --kd-fraction 0.6   # robust to the intervals
"""


def parse_known(items: list[str] | None) -> dict[str, float]:
    """``["K_pv=0.0457", ...]`` as a mapping; bad items name the fix.

    Parameters
    ----------
    items : list of str or None
        ``NAME=VALUE`` words, the values in the field's own unit (N·m/(rad/s) for
        ``K_pv``, m for ``r``, ...); None: none.

    Returns
    -------
    dict of str to float
        Each name (stripped) to its value, in the given order.

    Raises
    ------
    InvalidParameterError
        If an item is not ``NAME=VALUE`` (for a ``.csv`` word, the message says
        that the log goes before ``--known``), a name is given twice, or a value is
        not a number.

    Examples
    --------
    >>> parse_known(["K_pv=0.0457", "r=0.00725"])
    {'K_pv': 0.0457, 'r': 0.00725}
    >>> parse_known(["K_pv"])
    Traceback (most recent call last):
    ...
    sea_impedance.errors.InvalidParameterError: --known 'K_pv' is not NAME=VALUE; write e.g. ...
    """
    known: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            where = (" If it is the log, put it before --known, which takes every word after "
                     "it." if item.endswith(".csv") else "")
            raise InvalidParameterError(
                f"--known {item!r} is not NAME=VALUE; write e.g. --known K_pv=0.0457 "
                f"K_iv=1.3455.{where}")
        name = name.strip()
        if name in known:
            raise InvalidParameterError(f"--known gives {name} twice; give it once.")
        try:
            known[name] = float(value)
        except ValueError:
            raise InvalidParameterError(
                f"--known {name}={value!r}: {value!r} is not a number; give e.g. {name}=0.05."
            ) from None
    return known


def _cmd_excite(args: argparse.Namespace) -> int:
    from ..identify import excitation, reference_path
    from ..model.parameters import SEAParameters

    params = SEAParameters.from_toml(args.params) if args.params else SEAParameters.paper()
    ex = excitation(args.type, band_hz=tuple(args.band), duration=args.duration,
                    rate_hz=args.rate, amplitude=args.amplitude, params=params,
                    fraction=args.fraction, seed=args.seed)
    path = ex.to_csv(args.out, reference=params)
    period = f", period {ex.period_s:g} s" if ex.period_s else ""
    print(f"{ex.kind} {ex.band_hz[0]:g}-{ex.band_hz[1]:g} Hz, {ex.t.size} samples at "
          f"{ex.rate_hz:g} Hz ({ex.t.size / ex.rate_hz:g} s{period}), peak {ex.amplitude:.4g} "
          f"rad/s ({100 * ex.amplitude / params.velocity_limit:.0f} % of the "
          f"{params.velocity_limit:g} rad/s limit), crest factor {ex.crest_factor:.2f}")
    print(f"wrote {path}")
    print(f"wrote {reference_path(path)} (the actuator it was sized for: identify LOG.csv "
          f"--excitation {path} starts its fit there)")
    return 0


def _writable_file(flag: str, path: Path) -> None:
    if path.is_dir():
        raise InvalidParameterError(f"{flag} {str(path)!r} is a directory; give a file name.")
    if not path.parent.exists() and str(path.parent) not in ("", "."):
        path.parent.mkdir(parents=True, exist_ok=True)


def _cmd_identify(args: argparse.Namespace) -> int:
    from ..identify import excitation_reference, identify, read_log
    from ..model.parameters import SEAParameters

    known = parse_known(args.known)
    if args.log is None:
        raise InvalidParameterError(
            "give the log first: sea-impedance identify LOG.csv --known NAME=VALUE ... "
            "(--known takes every word after it).")
    # The outputs are checked before the fit, which takes a while.
    _writable_file("--out", Path(args.out))
    if args.json is not None:
        _writable_file("--json", Path(args.json))
    if args.report is not None and Path(args.report).exists() and not Path(args.report).is_dir():
        raise InvalidParameterError(f"--report {args.report!r} is a file; give a folder.")
    log = read_log(args.log, velocity_limit=known.get("velocity_limit"))
    # The search's centre: --reference, else the actuator the excitation was sized for.
    if args.reference:
        reference = SEAParameters.from_toml(args.reference)
    elif args.excitation:
        reference = excitation_reference(args.excitation)
    else:
        reference = None
    result = identify(log, known, reference=reference, validation=args.validation,
                      max_half_width=args.max_half_width, friction=not args.no_friction,
                      progress=lambda line: print(f"identify: {line} ...", file=sys.stderr,
                                                  flush=True))
    print(f"{args.log}: {log.t.size} samples at {log.rate_hz:g} Hz, columns "
          f"{', '.join(log.columns)}; command delay {result.delay_samples} sample(s)")
    for name in result.estimated:
        value = getattr(result.params, name)
        lo, hi = result.interval(name)
        print(f"  {name:>5} = {value:.6g}  95 % [{lo:.6g}, {hi:.6g}]  "
              f"(+-{100 * result.half_width[name]:.2f} %)")
    if result.coulomb_friction:
        print(f"  Coulomb friction {result.coulomb_friction:.4g} Nm (not a model parameter)")
    print("  held-out fit: " + ", ".join(f"{c} {v:.2f} %" for c, v in result.fit_percent.items())
          + f" (last {100 * args.validation:.0f} % of the log)")
    path = result.to_toml(args.out, source=str(args.log))
    print(f"wrote {path}")
    if args.report is not None:
        from ..identify.report import write_report

        for written in write_report(log, result, Path(args.report)):
            print(f"wrote {written}")
    if args.json is not None:
        Path(args.json).write_text(json.dumps(result.to_dict(), indent=2), encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def add_identify_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``excite`` and ``identify`` on the main parser's subparsers.

    ``excite --out FILE.csv`` writes a velocity command (``t, omega_d``) for the
    rig, sized inside the velocity limit; ``identify LOG.csv --known NAME=VALUE ...
    --out FILE.toml`` fits the actuator's parameters to a rig log and writes the
    parameter file with its ``[uncertainty]`` table.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        What ``ArgumentParser.add_subparsers`` returned.

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="sea-impedance")
    >>> add_identify_commands(parser.add_subparsers(dest="command"))
    >>> args = parser.parse_args(["identify", "log.csv", "--known", "K_pv=0.0457",
    ...                           "r=0.00725", "--out", "my_sea.toml"])
    >>> str(args.log), parse_known(args.known), args.validation
    ('log.csv', {'K_pv': 0.0457, 'r': 0.00725}, 0.2)
    """
    p = sub.add_parser("excite", help="write a velocity-command excitation for the rig",
                       description="Write a velocity command t, omega_d (CSV) for identifying "
                                   "the actuator, sized inside its velocity limit.",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=_IDENTIFY_EPILOG)
    p.add_argument("--type", choices=EXCITATION_KINDS, default="multisine",
                   help="signal (default multisine, crest-factor optimized)")
    p.add_argument("--band", type=float, nargs=2, default=(0.1, 40.0), metavar=("LOW", "HIGH"),
                   help="excited band, Hz (default 0.1 40)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S",
                   help="length, s (default 60)")
    p.add_argument("--rate", type=float, default=1000.0, metavar="HZ",
                   help="rate the rig sends commands at, Hz (default 1000)")
    p.add_argument("--amplitude", type=float, default=None, metavar="RAD_S",
                   help="peak command, rad/s (default: --fraction of the velocity limit)")
    p.add_argument("--fraction", type=float, default=0.25,
                   help="peak as a fraction of the velocity limit (default 0.25)")
    p.add_argument("--params", type=Path, default=None, metavar="FILE.toml",
                   help="the actuator (its velocity_limit); default the paper's Table 1")
    p.add_argument("--seed", type=int, default=0, help="PRBS register start (default 0)")
    p.add_argument("--out", required=True, metavar="FILE.csv", help="the command file")
    p.set_defaults(func=_cmd_excite)

    p = sub.add_parser("identify", help="fit the actuator's parameters to a rig log",
                       description="Estimate the SEA's parameters from a rig log with 95 % "
                                   "intervals and write a parameter file with an [uncertainty] "
                                   "table for design --params.",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=_IDENTIFY_EPILOG)
    p.add_argument("log", metavar="LOG.csv", type=Path, nargs="?", default=None,
                   help="the rig log (before --known)")
    p.add_argument("--known", nargs="+", metavar="NAME=VALUE", default=None,
                   help="fields you know (r, K_g and velocity_limit are required, the drive's "
                        "K_pv and K_iv usual); the other dynamic fields are estimated")
    p.add_argument("--out", required=True, metavar="FILE.toml", help="the parameter file")
    p.add_argument("--report", default=None, metavar="DIR",
                   help="write data-against-model figures and report.html there")
    p.add_argument("--json", default=None, metavar="FILE.json", help="the estimates as JSON")
    p.add_argument("--excitation", type=Path, default=None, metavar="FILE.csv",
                   help="the excitation the rig played (from excite): the search starts at the "
                        "actuator it was sized for (its FILE.reference.toml)")
    p.add_argument("--reference", type=Path, default=None, metavar="FILE.toml",
                   help="centre of the search (default: the --excitation's actuator, else the "
                        "paper's Table 1; the search spans 1/30 to 30 times it)")
    p.add_argument("--validation", type=float, default=0.2,
                   help="fraction of the log held out for validation (default 0.2)")
    p.add_argument("--max-half-width", type=float, default=0.5,
                   help="refuse a 95 %% interval wider than this relative half-width "
                        "(default 0.5)")
    p.add_argument("--no-friction", action="store_true",
                   help="do not estimate a Coulomb friction torque")
    p.set_defaults(func=_cmd_identify)
