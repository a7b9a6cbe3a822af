"""What every worker of a sweep's LocalCluster runs when it starts (a Dask worker preload).

:func:`dask_setup` caps each BLAS library at one thread. The environment a
worker starts with normally says so already (``runner.WORKER_ENV``), but not
when it was forked from a forkserver that another part of the session started,
or spawned by Dask after a crash: the cap makes one thread per worker hold
whatever the worker's history.
"""

from __future__ import annotations

from typing import Any

__all__ = ["dask_setup"]

#: Kept for the worker's lifetime (the limits hold until restored).
_LIMITS: list[Any] = []


def dask_setup(worker: Any) -> None:
    """Load the BLAS libraries a design uses, then cap every one at one thread."""
    import numpy  # noqa: F401  - loaded first, so that the cap reaches them
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_limits

    _LIMITS.append(threadpool_limits(limits=1, user_api="blas"))
