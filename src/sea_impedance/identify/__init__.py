"""From the rig to the design: excitation signals, rig logs, identification.

The data flow is ``excitation -> (the rig, or the stand-in's simulate_open_loop)
-> rig log CSV -> read_log -> identify -> Identification.to_toml -> design
--params`` (robust to the identified ``[uncertainty]``). ``frequency_response``
gives the non-parametric estimate and its coherence, ``write_report`` the
figures and HTML that compare the data with the fitted model.
"""

from .excitation import KINDS, Excitation, excitation, excitation_reference, reference_path
from .fit import Identification, identify
from .frequency import FrequencyResponse, frequency_response
from .model import DYNAMIC, STATIC, undetermined
from .rig_log import OPTIONAL, REQUIRED, RigLog, check_log, read_log

__all__ = [
    "KINDS",
    "Excitation",
    "excitation",
    "excitation_reference",
    "reference_path",
    "Identification",
    "identify",
    "FrequencyResponse",
    "frequency_response",
    "DYNAMIC",
    "STATIC",
    "undetermined",
    "OPTIONAL",
    "REQUIRED",
    "RigLog",
    "check_log",
    "read_log",
]
