"""Batches of FMU runs on a Dask cluster (the optional `dask` extra).

No shared filesystem is assumed. The FMU's bytes travel in a worker plugin, which the
scheduler keeps and hands to every worker that joins later (a restarted one included); each
worker process extracts the FMU once into its scratch folder and caches it by SHA-256, and
each worker thread keeps one loaded `Runner` on it. Tasks are pure (their result depends on
their arguments only), so Dask may run one again when its worker dies: that costs a
resubmission, not the result. A cluster that has no worker at all for longer than
`timeout` seconds (a remote cluster that lost every worker) fails the batch with an error
naming the scheduler, rather than waiting forever.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import threading
import time
from pathlib import Path
from typing import Any

import fmpy
from distributed import Client, LocalCluster, WorkerPlugin, get_worker, wait

from .executors import DEFAULT_DASK_TIMEOUT, Batch, DaskTarget, _chunks
from .fmu import Runner, RunResult, WmrFmu

# Worker side: one extracted FMU per worker process (by digest), one Runner per thread.
_worker_fmus: dict[str, WmrFmu] = {}
_worker_lock = threading.Lock()
_worker_local = threading.local()


def _plugin_name(digest: str) -> str:
    return f"wmr-fmu-{digest[:16]}"


def _load_on_worker(digest: str, data: bytes, folder: str) -> WmrFmu:
    """The FMU with this digest, extracted under `folder` the first time (then cached)."""
    with _worker_lock:
        fmu = _worker_fmus.get(digest)
        if fmu is None:
            if hashlib.sha256(data).hexdigest() != digest:
                raise ValueError(f"the FMU bytes received do not hash to {digest}")
            root = Path(folder) / _plugin_name(digest)
            root.mkdir(parents=True, exist_ok=True)
            archive = root / "WmrTracking.fmu"
            archive.write_bytes(data)
            unzip = str(fmpy.extract(str(archive), unzipdir=str(root / "unzipped")))
            fmu = WmrFmu(archive, unzip_dir=unzip)
            _worker_fmus[digest] = fmu
        return fmu


class FmuPlugin(WorkerPlugin):
    """Carries an FMU's bytes to every worker and loads them there once."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.digest = hashlib.sha256(data).hexdigest()
        self.name = _plugin_name(self.digest)

    def setup(self, worker: Any) -> None:
        _load_on_worker(self.digest, self.data, worker.local_directory)


def run_on_worker(digest: str, batch: list[dict[str, Any]]) -> list[RunResult]:
    """A task: the runs of `batch`, in order, on this worker's copy of the FMU `digest`."""
    fmu = _worker_fmus.get(digest)
    if fmu is None:
        # Not loaded in this process yet (the plugin's setup runs first, normally).
        worker = get_worker()
        fmu = _load_on_worker(
            digest, worker.plugins[_plugin_name(digest)].data, worker.local_directory
        )
    runners = getattr(_worker_local, "runners", None)
    if runners is None:
        runners = _worker_local.runners = {}
    runner = runners.get(digest)
    if runner is None:
        runner = runners[digest] = Runner(fmu)
    return [runner.run(p) for p in batch]


class DaskExecutor:
    """Runs each batch as one task per worker thread of a Dask cluster.

    `target` is a `DaskTarget` (a running scheduler's address, or a LocalCluster to start on
    this machine) or a `distributed.Client` the caller owns (then `close` leaves it open). A
    task that raises is retried up to `retries` times; one whose worker dies is rescheduled
    by the scheduler. A batch fails with a RuntimeError once the cluster has had no worker for
    `timeout` seconds.
    """

    def __init__(
        self,
        fmu: WmrFmu,
        target: DaskTarget | Client,
        retries: int = 3,
        timeout: float = DEFAULT_DASK_TIMEOUT,
    ) -> None:
        if not (timeout > 0.0 and math.isfinite(timeout)):
            raise ValueError(f"the Dask timeout must be positive and finite, got {timeout}")
        self.timeout = timeout
        self._cluster: LocalCluster | None = None
        self._owns_client = isinstance(target, DaskTarget)
        if isinstance(target, DaskTarget):
            if target.local_workers is not None:
                self._cluster = LocalCluster(
                    n_workers=target.local_workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address=None,
                    # No dashboard, and the scheduler's HTTP server (health, metrics) on a
                    # free loopback port rather than 8787 on the host's address.
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                )
                self.client = Client(self._cluster)
            else:
                try:
                    self.client = Client(target.address)
                except OSError as exc:
                    raise RuntimeError(
                        f"could not reach the Dask scheduler at {target.address}: {exc}"
                    ) from exc
        else:
            self.client = target
        self.retries = retries
        plugin = FmuPlugin(Path(fmu.path).read_bytes())
        self.digest = plugin.digest
        try:
            self.client.register_plugin(plugin, name=plugin.name)
        except Exception as exc:
            # Else workers that join later would try it again.
            with contextlib.suppress(Exception):
                self.client.unregister_worker_plugin(plugin.name)
            self.close()
            # Typically a worker without this package, where the plugin cannot be unpickled.
            raise RuntimeError(
                f"the Dask workers could not load the FMU {fmu.path} ({type(exc).__name__}:"
                f" {exc}); every worker needs the wmr_fmu package and python/requirements.txt"
                " installed"
            ) from exc
        except BaseException:
            self.close()
            raise
        self._size_asked = -math.inf
        self.workers = self._threads()

    def _threads(self) -> int:
        """Worker threads in the cluster, asked of the scheduler at most once a second (a
        round trip per batch would cost as much as a run)."""
        now = time.monotonic()
        if now - self._size_asked >= 1.0:
            self._size = max(1, sum(self.client.nthreads().values()))
            self._size_asked = now
        return self._size

    def run(self, batch: Batch) -> list[RunResult]:
        if not batch:
            return []
        # The chunking follows the cluster's size now (it can change during a run); it only
        # sets the number of round trips, never a result.
        chunks = _chunks(batch, self._threads())
        futures = [
            self.client.submit(run_on_worker, self.digest, chunk, pure=True, retries=self.retries)
            for chunk in chunks
        ]
        try:
            self._wait(futures)
            # In submission order, whichever task finished first.
            results = self.client.gather(futures)
        finally:
            for future in futures:
                future.release()
        return [r for chunk in results for r in chunk]

    def _wait(self, futures: list[Any]) -> None:
        """Until every task is done (or failed), checking between short waits that the
        cluster still has a worker; none for `timeout` seconds is an error."""
        poll = min(1.0, self.timeout / 4.0)
        alone_since: float | None = None
        while True:
            try:
                wait(futures, timeout=poll)
                return
            except TimeoutError:
                pass
            if self.client.nthreads():
                alone_since = None
                continue
            now = time.monotonic()
            if alone_since is None:
                alone_since = now
            elif now - alone_since >= self.timeout:
                address = self.client.scheduler.address
                raise RuntimeError(
                    f"the Dask cluster at {address} has had no worker for {self.timeout:g} s"
                    f" (--dask-timeout {self.timeout:g}); {sum(not f.done() for f in futures)}"
                    " tasks of the batch were left unfinished: start workers for it, or"
                    " raise the timeout"
                )

    def close(self) -> None:
        if self._owns_client:
            self.client.close()
            if self._cluster is not None:
                self._cluster.close()
            self._owns_client = False
