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
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from distributed import Worker

__all__ = ["dask_setup"]

#: Kept for the worker's lifetime (the limits hold until restored).
_LIMITS: list[Any] = []


def dask_setup(worker: Worker | None) -> None:
    """Load numpy's and scipy's BLAS, then cap every BLAS library loaded at one thread (one
    loaded later reads the worker's environment, which Dask has set by then).

    Dask calls it once in each worker that loads this module as a preload. The cap
    (``threadpoolctl``) holds for the process's lifetime; without ``threadpoolctl`` it
    logs a warning and leaves the threads to the environment.

    Parameters
    ----------
    worker : distributed.Worker or None
        The worker Dask passes; not used (None when called outside a worker).

    Examples
    --------
    Called here, it caps this process's BLAS, which is then set back:

    >>> import scipy.linalg
    >>> from threadpoolctl import threadpool_info, threadpool_limits
    >>> before = {lib["prefix"]: lib["num_threads"] for lib in threadpool_info()
    ...           if lib["user_api"] == "blas"}
    >>> dask_setup(None)
    >>> {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}
    {1}
    >>> _ = threadpool_limits(limits=before)
    """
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
