"""Getting a Dask client for rendering: a local cluster or an existing scheduler.

A local cluster has ``workers`` processes of ``threads`` render threads each (numba's
threads inside the renderer; Dask runs one task at a time per worker, because a frame
chunk already uses all of the worker's threads). An existing cluster is one started
with Dask's own commands (``dask scheduler``, ``dask worker tcp://HOST:PORT``).

Either way the workers must run the same versions of the packages that decide a
frame's pixels or how the animation travels (kinegraph, numpy, numba, cloudpickle,
Python itself); a mismatch is a :class:`~kinegraph.errors.FarmError` naming the
package and both versions, before anything renders.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator

from kinegraph.errors import FarmError

# Packages whose versions must agree between this process and every worker: the
# renderer's pixels depend on kinegraph, numpy and numba; the animation is shipped
# with cloudpickle, whose byte code is Python-version specific.
CHECKED_PACKAGES = ("kinegraph", "numpy", "numba", "cloudpickle", "dask", "distributed")


def import_distributed():
    """``dask.distributed``, or a FarmError saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise FarmError("rendering on workers needs Dask: pip install 'dask[distributed]' "
                        "(or pip install 'kinegraph[farm]')") from None
    return distributed


@contextlib.contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None, threads: int = 1,
                dashboard: bool = False, quiet: bool = True) -> Iterator:
    """A ``distributed.Client`` for the length of the ``with`` block, then closed (a
    local cluster's worker processes are stopped with it, also on Ctrl-C).

    workers : worker processes of a new local cluster (1–256).
    scheduler : ``tcp://HOST:PORT`` of a running Dask scheduler (instead of ``workers``).
    threads : render threads per worker of a local cluster (1–256).
    dashboard : print the Dask dashboard's link (a local cluster then serves one).
    """
    distributed = import_distributed()
    if (workers is None) == (scheduler is None):
        raise FarmError("give either a number of workers or a scheduler address, not both")
    if workers is not None and not (isinstance(workers, int) and 1 <= workers <= 256):
        raise FarmError(f"--workers {workers!r}: give a whole number of worker processes, 1–256")
    if not (isinstance(threads, int) and 1 <= threads <= 256):
        raise FarmError(f"--threads-per-worker {threads!r}: give a whole number, 1–256")
    if quiet:
        # Dask logs every worker start and stop at INFO; a render shows its own bar.
        for name in ("distributed", "distributed.nanny", "distributed.scheduler",
                     "distributed.worker", "distributed.core", "distributed.http.proxy"):
            logging.getLogger(name).setLevel(logging.WARNING)
    cluster = None
    try:
        if scheduler is not None:
            try:
                client = distributed.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise FarmError(f"--scheduler {scheduler!r}: no Dask scheduler answers there "
                                f"({' '.join(str(exc).split())}); start one with `dask scheduler`"
                                ) from None
        else:
            cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True,
                dashboard_address=":0",  # a free port: never a clash with another cluster
                env={"NUMBA_NUM_THREADS": str(threads)},
                silence_logs=logging.WARNING if quiet else logging.INFO)
            client = distributed.Client(cluster)
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    try:
        check_versions(client)
        if dashboard:
            print(f"Dask dashboard: {client.dashboard_link}")
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def check_versions(client) -> None:
    """A FarmError naming the first package (of :data:`CHECKED_PACKAGES` and Python)
    whose version differs between this process and a worker; no worker at all is an
    error too (the cluster could never render)."""
    versions = client.get_versions(check=False, packages=list(CHECKED_PACKAGES))
    here = _flatten(versions["client"])
    workers = versions.get("workers") or {}
    if not workers:
        client.wait_for_workers(1, timeout=30)
        workers = client.get_versions(check=False, packages=list(CHECKED_PACKAGES))["workers"]
    for address, info in sorted(workers.items()):
        there = _flatten(info)
        for package, version in here.items():
            if there.get(package) != version:
                raise FarmError(f"worker {address} runs {package} {there.get(package) or 'missing'}"
                                f", this machine {version or 'missing'}: install the same {package} version "
                                f"on every worker")


def _flatten(info: dict) -> dict:
    """{package: version} of one ``get_versions`` entry, Python included (its micro
    version too: byte code shipped by cloudpickle is version specific)."""
    packages = dict(info.get("packages") or {})
    host = info.get("host") or {}
    python = host.get("python") or packages.get("python")
    if python:
        packages["python"] = python
    return {k: v for k, v in packages.items() if k in CHECKED_PACKAGES or k == "python"}
