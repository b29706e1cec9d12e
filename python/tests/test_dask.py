"""Tunings on a Dask cluster: the same gains as a local run, bit for bit, with 1 and 2 worker
processes and when a worker is killed mid-run; and the `--dask` flag's rules.

One 2-process-capable LocalCluster on the loopback serves the whole module (starting worker
processes is the slow part); each test scales it to the size it needs.
"""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace

import cloudpickle
import pytest
from distributed import Client, LocalCluster, WorkerPlugin

from wmr_fmu.cli import build_parser
from wmr_fmu.dask_executor import DaskExecutor
from wmr_fmu.executors import DaskTarget, InProcess, parse_dask_target
from wmr_fmu.fmu import WmrFmu
from wmr_fmu.global_search import GlobalSettings
from wmr_fmu.optimizer import Settings
from wmr_fmu.scenarios import SCENARIOS, gains_parameters
from wmr_fmu.tuner import scenario_parameters, tune, tune_global

CIRCLE = SCENARIOS["circle"]
GRADIENT = Settings(max_iterations=3)
GLOBAL = GlobalSettings(budget=60, seed=2)

#: No dashboard, everything on the loopback: the scheduler's HTTP server (health, metrics)
#: too, on a free port rather than 8787.
LOOPBACK = {
    "host": "127.0.0.1",
    "scheduler_port": 0,
    "dashboard_address": None,
    "scheduler_kwargs": {"dashboard_address": "127.0.0.1:0"},
}

# The killer plugin below is defined here, a module the workers cannot import: ship it by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def cluster() -> Iterator[tuple[LocalCluster, Client]]:
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            **LOOPBACK,
        ) as local,
        Client(local) as client,
    ):
        yield local, client


def _wait_for(client: Client, workers: int) -> None:
    """Until exactly `workers` workers are running. Polls the scheduler through the client:
    `Client.wait_for_workers` would go through the cluster object, whose worker table it
    overwrites with a snapshot that can race the scheduler's add/remove stream."""
    for _ in range(600):
        info = client.scheduler_info(n_workers=-1)["workers"].values()
        if sum(w["status"] == "running" for w in info) == workers == len(info):
            return
        time.sleep(0.1)
    raise TimeoutError(f"the cluster did not reach {workers} workers in 60 s")


def _client_with(cluster: tuple[LocalCluster, Client], workers: int) -> Client:
    local, client = cluster
    local.scale(workers)
    _wait_for(client, workers)
    return client


@pytest.fixture(scope="module")
def local_gradient(fmu: WmrFmu):
    return tune(fmu, CIRCLE, GRADIENT)


def _same_tuning(a, b) -> None:
    assert a.result == b.result, "same iterates, evaluations and stop reason"
    for scheme in ("start", "scheme1", "scheme2"):
        assert getattr(a, scheme) == getattr(b, scheme), f"{scheme}: same gains and metrics"
    assert a.failed_runs == b.failed_runs


def test_a_batch_with_failed_runs_comes_back_whole_and_in_order(fmu: WmrFmu, cluster) -> None:
    client = _client_with(cluster, 2)
    circle = scenario_parameters(CIRCLE)
    diverging = {**scenario_parameters(CIRCLE, "backstepping"), "backstepping.c1": 500.0}
    rejected = {**circle, "limits.v_cm2": 1.6}
    batch = [
        circle,
        diverging,
        rejected,
        {**circle, **gains_parameters((3.0, 8.0, 10.0, 1.0, 1.0))},
        circle,
    ]
    here = InProcess(fmu)
    expected = here.run(batch)
    here.close()
    executor = DaskExecutor(fmu, client)
    got = executor.run(batch)
    executor.close()
    assert [r.failed for r in got] == [False, True, True, False, False]
    assert any("limits.v_cm2 = 1.6" in str(m) for m in got[2].log), "the FMU's message travels"
    assert got == expected


@pytest.mark.parametrize("workers", [1, 2])
def test_gradient_tuning_on_dask_equals_the_local_run(
    fmu: WmrFmu, cluster, local_gradient, workers: int
) -> None:
    client = _client_with(cluster, workers)
    executor = DaskExecutor(fmu, client)
    assert executor.workers == workers
    on_dask = tune(fmu, CIRCLE, GRADIENT, executor=executor)
    executor.close()
    assert client.status != "closed", "a caller's client stays open"
    _same_tuning(on_dask, local_gradient)
    assert on_dask.scheme1 is not None and on_dask.scheme1.keeps_limits
    # Bit for bit, not approximately: the metrics' floats are the same objects' values.
    assert on_dask.scheme1.run.metrics == local_gradient.scheme1.run.metrics
    # Each worker process extracted the FMU once, under its own scratch folder.
    folders = client.run(
        lambda dask_worker: sorted(Path(dask_worker.local_directory).glob("wmr-fmu-*"))
    )
    assert len(folders) == workers
    assert all(len(f) == 1 for f in folders.values())


@pytest.mark.parametrize("method", ["multistart", "cmaes"])
def test_global_tuning_on_dask_equals_the_local_run(fmu: WmrFmu, cluster, method: str) -> None:
    client = _client_with(cluster, 2)
    local = tune_global(fmu, CIRCLE, method, GLOBAL, GRADIENT)
    executor = DaskExecutor(fmu, client)
    on_dask = tune_global(fmu, CIRCLE, method, GLOBAL, GRADIENT, executor=executor)
    executor.close()
    assert on_dask.result == local.result
    assert on_dask.scheme == local.scheme and on_dask.scheme is not None
    _same_tuning(on_dask.gradient, local.gradient)


class _KillOnTask(WorkerPlugin):
    """Kills its worker's process (SIGKILL, no cleanup) when its `n`-th task starts, unless
    another worker already did (the marker file, created exclusively, says who)."""

    def __init__(self, n: int, marker: str) -> None:
        self.n, self.marker, self.started = n, marker, 0

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish != "executing":
            return
        self.started += 1
        if self.started == self.n:
            try:
                fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return
            os.write(fd, f"{os.getpid()} {key}".encode())
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)


async def _install_killer(n: int, marker: str, dask_worker) -> None:
    await dask_worker.plugin_add(plugin=_KillOnTask(n, marker), name="test-killer")


def test_a_worker_killed_mid_tuning_costs_a_resubmission_not_the_result(
    fmu: WmrFmu, cluster, local_gradient, tmp_path: Path
) -> None:
    client = _client_with(cluster, 2)
    executor = DaskExecutor(fmu, client)
    before = client.run(os.getpid)
    marker = tmp_path / "killed"
    # On both workers, so whichever gets more tasks dies: the tuning makes about 19 (two per
    # batch), so one worker reaches its 4th inside the second iteration. Replacements that
    # the nanny starts have no killer.
    client.run(_install_killer, n=4, marker=str(marker))
    on_dask = tune(fmu, CIRCLE, GRADIENT, executor=executor)
    assert marker.is_file(), "a worker was killed during the tuning"
    killed_pid = int(marker.read_text().split()[0])
    assert killed_pid in before.values()
    _same_tuning(on_dask, local_gradient)
    # A new process takes its place: the nanny restarts it, or, when the LocalCluster has
    # closed that nanny meanwhile (it races the restart), scaling back to 2 starts one. The
    # next tuning uses it too.
    _client_with(cluster, 2)
    after = client.run(os.getpid)
    assert killed_pid not in after.values()
    assert len(set(after.values()) & set(before.values())) == 1, "the other worker lived on"
    _same_tuning(tune(fmu, CIRCLE, GRADIENT, executor=executor), local_gradient)
    executor.close()


def test_an_fmu_the_workers_cannot_load_is_a_clear_error(tmp_path: Path) -> None:
    broken = tmp_path / "broken.fmu"
    broken.write_bytes(b"not a zip archive")
    # Threads in this process: enough to run the plugin's setup, and quick to start.
    with (
        LocalCluster(
            n_workers=1,
            processes=False,
            protocol="tcp://",
            **LOOPBACK,
        ) as local,
        Client(local) as client,
    ):
        with pytest.raises(RuntimeError, match=r"could not load the FMU .*broken\.fmu.*BadZip"):
            DaskExecutor(SimpleNamespace(path=broken), client)
        plugins = client.run_on_scheduler(
            lambda dask_scheduler: list(dask_scheduler.worker_plugins)
        )
        assert not [p for p in plugins if p.startswith("wmr-fmu-")], "the plugin was withdrawn"


def _cli(command_line: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "wmr_fmu", *shlex.split(command_line)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        env={**os.environ, **env},
    )


def test_optimize_command_on_a_running_scheduler(fmu_file: Path, cluster) -> None:
    client = _client_with(cluster, 2)
    command = f"optimize --scenario circle --max-iterations 5 --quiet --json --fmu {fmu_file}"
    local = _cli(command)
    on_dask = _cli(f"{command} --dask {client.scheduler.address}")
    assert local.returncode == 0, local.stderr
    assert on_dask.returncode == 0, on_dask.stderr
    a, b = json.loads(local.stdout), json.loads(on_dask.stdout)
    assert (a.pop("workers"), b.pop("workers")) == (1, 2)
    del a["elapsed"], b["elapsed"]
    assert a == b


def test_several_cases_on_dask_equal_the_local_run(fmu_file: Path, cluster, tmp_path: Path) -> None:
    """A config with [[case]] tables: a scenario at its own limit and a tuner/paths table."""
    lane = Path(__file__).parents[2] / "tuner" / "paths" / "lane-change.csv"
    config = tmp_path / "cases.toml"
    config.write_text(
        'name = "cases"\n[limits]\ntau1_max = 2\ntau2_max = 2\n'
        '[[case]]\nname = "spiral"\nscenario = "spiral"\n[case.limits]\ntau1_max = 3\n'
        f'tau2_max = 3\n[[case]]\nname = "lane"\ntable = "{lane}"\n'
        "[case.reference]\nthetad0 = -1.570796327\n"
    )
    client = _client_with(cluster, 2)
    command = f"optimize --config {config} --max-iterations 2 --quiet --json --fmu {fmu_file}"
    local = _cli(command)
    on_dask = _cli(f"{command} --dask {client.scheduler.address}")
    assert local.returncode in (0, 3), local.stderr
    assert on_dask.returncode == local.returncode, on_dask.stderr
    a, b = json.loads(local.stdout), json.loads(on_dask.stdout)
    assert a["cases"]["names"] == ["spiral", "lane"]
    assert (a.pop("workers"), b.pop("workers")) == (1, 2)
    del a["elapsed"], b["elapsed"]
    assert a == b


def test_an_unreachable_scheduler_is_a_clear_error(fmu_file: Path) -> None:
    # Port 9 on the loopback: nothing listens there, so the connection is refused at once.
    done = _cli(
        f"optimize --max-iterations 1 --quiet --fmu {fmu_file} --dask tcp://127.0.0.1:9",
        DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s",
    )
    assert done.returncode == 1
    assert "could not reach the Dask scheduler at tcp://127.0.0.1:9" in done.stderr


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ("local:0", "at least 1 worker process"),
        ("local:two", "'two' is not a whole number"),
        ("local:", "'' is not a whole number"),
        ("local:²", "'²' is not a whole number"),
        ("local:-1", "'-1' is not a whole number"),
        ("tcp://", "not an address of the form HOST:PORT"),
        ("scheduler", "not an address of the form HOST:PORT"),
        ("tcp://host:port", "the port 'port' is not a number in 1..65535"),
        ("tcp://host:70000", "the port '70000' is not a number in 1..65535"),
        ("http://host:8786", "unknown scheme 'http'"),
        ("", "not an address"),
    ],
)
def test_bad_dask_values_are_usage_errors(value: str, why: str, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["optimize", "--dask", value])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert f"invalid --dask value {value!r}" in err
    assert why in err
    assert "SCHEME://HOST:PORT" in err and "local:N" in err


def test_good_dask_values() -> None:
    assert parse_dask_target("local:3") == DaskTarget(local_workers=3)
    assert parse_dask_target("local") == DaskTarget(local_workers=os.cpu_count())
    for address in ("tcp://10.0.0.5:8786", "scheduler.example:8786", "tls://[::1]:8786"):
        assert parse_dask_target(address) == DaskTarget(address=address)


def test_workers_and_dask_together_are_a_usage_error(capsys) -> None:
    from wmr_fmu.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(["optimize", "--workers", "2", "--dask", "local:2"])
    assert exit_info.value.code == 2
    assert "--workers 2 sets the local process pool" in capsys.readouterr().err


@pytest.mark.parametrize(("value", "why"), [("0", "at least 1 process"), ("x", "not a whole")])
def test_bad_workers_values_are_usage_errors(value: str, why: str, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args(["optimize", "--workers", value])
    assert exit_info.value.code == 2
    assert why in capsys.readouterr().err


def test_a_cluster_that_loses_every_worker_mid_tuning_fails_after_the_timeout(
    fmu: WmrFmu,
) -> None:
    # Worker threads in this process: quick to start, and closed by scaling to 0.
    with (
        LocalCluster(n_workers=1, processes=False, protocol="tcp://", **LOOPBACK) as local,
        Client(local) as client,
    ):
        executor = DaskExecutor(fmu, client, timeout=1.0)
        lost_at: list[float] = []

        def lose_every_worker(record) -> None:
            if record.iteration == 1:
                local.scale(0)
                _wait_for(client, 0)
                lost_at.append(time.monotonic())

        with pytest.raises(RuntimeError) as error:
            tune(fmu, CIRCLE, GRADIENT, on_iteration=lose_every_worker, executor=executor)
        waited = time.monotonic() - lost_at[0]
        executor.close()
        message = str(error.value)
        assert (
            f"the Dask cluster at {client.scheduler.address} has had no worker for 1 s" in message
        )
        assert "--dask-timeout 1" in message
        assert 1.0 <= waited < 10.0, "it fails once the timeout is over, not before nor never"


def test_robust_tuning_on_dask_equals_the_local_run(fmu: WmrFmu, cluster) -> None:
    """Each robust evaluation is a batch of (gains x samples) runs spread over the workers."""
    from wmr_fmu.optimizer import Optimizer
    from wmr_fmu.robust import RobustEvaluator
    from wmr_fmu.uncertainty import DEFAULT_UNCERTAINTY

    client = _client_with(cluster, 2)
    spiral = SCENARIOS["spiral"]
    limits = (spiral.tau_max, spiral.tau_max)
    base = scenario_parameters(spiral)
    results = []
    for executor in (InProcess(fmu), DaskExecutor(fmu, client)):
        with RobustEvaluator(fmu, base, DEFAULT_UNCERTAINTY, executor=executor) as evaluator:
            results.append(Optimizer(evaluator, limits, GRADIENT).run(fmu.start_gains()))
            assert evaluator.simulations == DEFAULT_UNCERTAINTY.size * results[-1].evaluations
        executor.close()
    assert results[0] == results[1]


def test_bad_dask_timeouts_are_usage_errors(capsys) -> None:
    from wmr_fmu.cli import main

    for value in ("0", "-1", "inf", "x"):
        with pytest.raises(SystemExit) as exit_info:
            build_parser().parse_args(["optimize", "--dask", "local:1", "--dask-timeout", value])
        assert exit_info.value.code == 2
    with pytest.raises(SystemExit) as exit_info:
        main(["optimize", "--dask-timeout", "5"])
    assert exit_info.value.code == 2
    assert "--dask-timeout applies to --dask only" in capsys.readouterr().err
