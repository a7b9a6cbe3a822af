"""``python -m sea_impedance.cli``."""

import sys

from .main import main

sys.exit(main())
