"""What every worker of a sweep's LocalCluster runs when it starts (a Dask worker preload).

:func:`dask_setup` caps the BLAS libraries a design uses at one thread. The
environment a worker starts with normally says so already (``runner.WORKER_ENV``),
but not when it was forked from a forkserver that another part of the session
started with other variables, nor when Dask respawned it after a crash (with this
session's environment, where a user's ``OPENBLAS_NUM_THREADS=8`` wins): the cap
makes one thread per worker hold whatever the worker's start.
"""

from __future__ import annotations

import logging
from typing import Any

__all__ = ["dask_setup"]

#: Kept for the worker's lifetime (the limits hold until restored).
_LIMITS: list[Any] = []


def dask_setup(worker: Any) -> None:
    """Load numpy's and scipy's BLAS, then cap every BLAS library loaded at one thread (one
    loaded later reads the worker's environment, which Dask has set by then)."""
    import numpy  # noqa: F401  - loaded first, so that the cap reaches them
    import scipy.linalg  # noqa: F401

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # one warning per worker; its environment usually says one thread
        logging.getLogger(__name__).warning(
            "threadpoolctl is missing: BLAS threads of this worker are left to its "
            "environment (pip install 'sea-impedance[sweep]').")
        return
    _LIMITS.append(threadpool_limits(limits=1, user_api="blas"))
