"""Where a batch of FMU runs is evaluated: in this process, in a local process pool, or on a
Dask cluster.

Every executor takes a batch of parameter sets and returns one `RunResult` per set, in the
order given. A run is a pure function of its parameters (a fresh FMU instance each time), so
how a batch is split or where its runs execute never changes the results; that is what makes
the tunings reach the same gains bit for bit on any executor and any number of workers, and
what makes re-running a lost task safe.

`DaskExecutor` assumes no shared filesystem: the FMU's bytes travel to the workers in a
worker plugin (kept by the scheduler, so a worker that joins or is restarted later gets them
too); each worker process extracts the FMU once into its own scratch folder and keeps it,
keyed by the FMU's SHA-256, for every later task. The workers need this package and fmpy
installed (the same versions as the driver), not the FMU.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Protocol

from .fmu import Runner, RunResult, WmrFmu

Batch = Sequence[Mapping[str, Any]]


class Executor(Protocol):
    """Evaluates batches of full FMU runs; results in request order."""

    #: How many runs it can make at once (reported, never changes a result).
    workers: int

    def run(self, batch: Batch) -> list[RunResult]: ...

    def close(self) -> None: ...


def _chunks(batch: Batch, parts: int) -> list[list[dict[str, Any]]]:
    """`batch` in at most `parts` consecutive chunks of near-equal size, order kept."""
    size = -(-len(batch) // max(1, parts))
    return [[dict(p) for p in batch[i : i + size]] for i in range(0, len(batch), size)]


class InProcess:
    """Runs every batch here, one run after the other, on one loaded library."""

    workers = 1

    def __init__(self, fmu: WmrFmu) -> None:
        self._runner = Runner(fmu)

    def run(self, batch: Batch) -> list[RunResult]:
        return [self._runner.run(p) for p in batch]

    def close(self) -> None:
        self._runner.close()


_pool_runner: Runner | None = None


def _init_pool_worker(path: str, unzip_dir: str) -> None:
    global _pool_runner
    _pool_runner = Runner(WmrFmu(path, unzip_dir=unzip_dir))


def _run_in_pool(batch: list[dict[str, Any]]) -> list[RunResult]:
    assert _pool_runner is not None, "worker not initialised"
    return [_pool_runner.run(p) for p in batch]


class LocalPool:
    """A pool of `workers` spawned processes on this machine, sharing the parent's extracted
    FMU folder; a script using it needs the usual `if __name__ == "__main__":` guard."""

    def __init__(self, fmu: WmrFmu, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"a local pool needs at least 1 worker process, got {workers}")
        self.workers = workers
        # spawn, not fork: each worker loads the library itself instead of inheriting a copy
        # of the parent's loaded library and fmpy callback state.
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=get_context("spawn"),
            initializer=_init_pool_worker,
            initargs=(str(fmu.path), fmu.unzip_dir),
        )

    def run(self, batch: Batch) -> list[RunResult]:
        # One chunk per worker: a run takes about a millisecond, so round trips dominate.
        chunks = _chunks(batch, self.workers)
        return [r for chunk in self._pool.map(_run_in_pool, chunks) for r in chunk]

    def close(self) -> None:
        self._pool.shutdown()


def local_executor(fmu: WmrFmu, workers: int = 1) -> InProcess | LocalPool:
    """This process for one worker, else a local pool of `workers` processes."""
    return InProcess(fmu) if workers <= 1 else LocalPool(fmu, workers)


# --- Dask -------------------------------------------------------------------------------------

#: The accepted forms of `--dask`, for error messages.
DASK_FORMS = (
    "a scheduler address SCHEME://HOST:PORT (scheme tcp, tls, ws, wss or ucx) or HOST:PORT, "
    "or local (a LocalCluster of one worker process per core) or local:N (N >= 1 processes)"
)
# ASCII digits only: str.isdigit also accepts "²", which int() refuses.
_DIGITS = re.compile(r"[0-9]+")
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
_ADDRESS = re.compile(
    r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>[^/:\[\]]+|\[[^\]]+\]):(?P<port>[^/:]*)$"
)


@dataclass(frozen=True)
class DaskTarget:
    """A parsed `--dask` value: a running scheduler's address, or a local cluster's size."""

    address: str | None = None
    #: Worker processes of a LocalCluster (None with an address).
    local_workers: int | None = None


def parse_dask_target(text: str) -> DaskTarget:
    """`local`, `local:N`, `SCHEME://HOST:PORT` or `HOST:PORT`; ValueError naming the value and
    the accepted forms otherwise."""

    def bad(why: str) -> ValueError:
        return ValueError(f"invalid --dask value {text!r}: {why}; expected {DASK_FORMS}")

    value = text.strip()
    if value == "local":
        return DaskTarget(local_workers=os.cpu_count() or 1)
    if value.startswith("local:"):
        count = value.removeprefix("local:")
        if not _DIGITS.fullmatch(count):
            raise bad(f"{count!r} is not a whole number of worker processes")
        if int(count) < 1:
            raise bad("a local cluster needs at least 1 worker process")
        return DaskTarget(local_workers=int(count))
    match = _ADDRESS.match(value)
    if match is None:
        raise bad("not an address of the form HOST:PORT")
    scheme = match["scheme"]
    if scheme is not None and scheme.lower() not in _SCHEMES:
        raise bad(f"unknown scheme {scheme!r}")
    port = match["port"]
    if not _DIGITS.fullmatch(port) or not 1 <= int(port) <= 65535:
        raise bad(f"the port {port!r} is not a number in 1..65535")
    return DaskTarget(address=value)


#: Seconds a Dask cluster may have no worker before a batch fails (`--dask-timeout`).
DEFAULT_DASK_TIMEOUT = 60.0


def dask_executor(
    fmu: WmrFmu,
    target: DaskTarget | Any,
    retries: int = 3,
    timeout: float = DEFAULT_DASK_TIMEOUT,
) -> Executor:
    """A `DaskExecutor` (see `wmr_fmu.dask_executor`), with a clear error when the optional
    dask packages are missing."""
    try:
        from .dask_executor import DaskExecutor
    except ImportError as exc:
        raise RuntimeError(
            f"--dask needs the dask and distributed packages ({exc}): pip install 'wmr_fmu[dask]'"
        ) from None
    return DaskExecutor(fmu, target, retries, timeout)
