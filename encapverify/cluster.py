"""Dask clients for the commands and the API: an existing scheduler, or a local cluster.

One place decides how a scheduler address is reached and how an unreachable one is refused, so
``--scheduler`` on the command line and ``scheduler=`` in :mod:`encapverify.api` refuse it alike.
Pure: no printing, no files.
"""

from __future__ import annotations

from typing import Any

from encapverify.errors import UsageError

SCHEDULER_TIMEOUT = 5
"""Seconds a connection to a scheduler may take before its address is refused."""


def connect(address: str) -> Any:
    """A Dask client of the scheduler at ``address``, or a :class:`UsageError` when it cannot be
    reached within :data:`SCHEDULER_TIMEOUT` seconds."""
    from distributed import Client

    try:
        return Client(address, timeout=f"{SCHEDULER_TIMEOUT}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise UsageError(f"--scheduler {address}: cannot connect to a Dask scheduler there within {SCHEDULER_TIMEOUT} s "
                         f"({exc}); start one (dask scheduler) or give the address it prints") from None


def local(workers: int) -> tuple[Any, Any]:
    """A local cluster of ``workers`` single-threaded worker processes and a client of it (close both)."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    try:
        return cluster, Client(cluster)
    except BaseException:
        cluster.close()
        raise
