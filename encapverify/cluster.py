"""Dask clients for the commands and the API: an existing scheduler, or a local cluster.

One place decides how a scheduler address is reached and how an unreachable one is refused, so
``--scheduler`` on the command line and ``scheduler=`` in :mod:`encapverify.api` refuse it alike.
Pure: no printing, no files.
"""

from __future__ import annotations

import threading
from typing import Any

from encapverify.errors import UsageError

SCHEDULER_TIMEOUT = 5
"""Seconds a connection to a scheduler may take before its address is refused."""


def connect(address: str) -> Any:
    """A Dask client of the scheduler at ``address``, or a :class:`UsageError` when none answers there within
    :data:`SCHEDULER_TIMEOUT` seconds (and a second more for the handshake). Whatever goes wrong is a refusal:
    a closed port, and also a server that is not Dask's (an HTTP server's reply, read as a Dask frame, asks for
    exabytes, or the handshake waits for good). The attempt runs in a daemon thread, so one that never ends is
    left behind without holding up the caller or the interpreter's exit; a client that arrives after the
    refusal (or after the caller was interrupted) is closed. The client is not made dask's default (every
    caller passes it on explicitly), so a late one cannot change dask's configuration for later clients."""
    from distributed import Client

    lock = threading.Lock()
    box: dict[str, Any] = {}

    def attempt() -> None:
        try:
            client = Client(address, timeout=f"{SCHEDULER_TIMEOUT}s", set_as_default=False)
        except BaseException as exc:  # any failure refuses the address
            box["error"] = exc
            return
        with lock:
            box["client"] = client
            late = "refused" in box
        if late:
            client.close()

    worker = threading.Thread(target=attempt, name="encapverify-connect", daemon=True)
    worker.start()
    try:
        worker.join(SCHEDULER_TIMEOUT + 1)
    except BaseException:  # interrupted: the attempt's client, now or when it arrives, is closed
        with lock:
            box["refused"] = True
            arrived = box.get("client")
        if arrived is not None:
            arrived.close()
        raise
    with lock:
        if "client" in box:
            return box["client"]
        box["refused"] = True
    exc = box.get("error")
    why = "no answer" if exc is None else f"{type(exc).__name__}: {exc}"[:300]
    raise UsageError(f"--scheduler {address}: cannot connect to a Dask scheduler there within {SCHEDULER_TIMEOUT} s "
                     f"({why}); start one (dask scheduler) or give the address it prints")


def local(workers: int) -> tuple[Any, Any]:
    """A local cluster of ``workers`` single-threaded worker processes and a client of it (close both)."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    try:
        return cluster, Client(cluster)
    except BaseException:
        cluster.close()
        raise
