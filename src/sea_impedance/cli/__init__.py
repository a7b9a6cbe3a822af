"""The ``sea-impedance`` command line (see :mod:`sea_impedance.cli.main`)."""

from .main import build_parser, main

__all__ = ["main", "build_parser"]
