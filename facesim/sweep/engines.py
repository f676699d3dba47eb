"""Where a sweep's runs execute: a local process pool or a Dask cluster.

Both engines yield ``(case, row)`` pairs as runs finish, in any order; the caller
writes each one as it arrives, so the workers need no shared file system.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from facesim.api import simulate
from facesim.errors import UserInputError
from facesim.scenario.schema import Scenario
from facesim.sweep.spec import Case
from facesim.sweep.store import case_row

ENGINES = ("local", "dask")


def run_case(base: Scenario, case: Case) -> dict[str, Any]:
    """Run one case of a sweep and return its results row."""
    scenario = base.with_overrides(dict(case.overrides)) if case.overrides else base
    return case_row(case, simulate(scenario, seed=case.seed, keep_history=False).kpis)


def default_workers() -> int:
    """One worker per CPU this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def run_local(
    base: Scenario, cases: list[Case], workers: int
) -> Iterator[tuple[Case, dict[str, Any]]]:
    """Run ``cases`` on a process pool of ``workers`` processes.

    At most two runs per worker are queued at a time, so an interrupted sweep stops
    promptly instead of draining a long queue.
    """
    pending = iter(cases)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        running: dict[Future, Case] = {}
        try:
            while True:
                while len(running) < 2 * workers and (case := next(pending, None)) is not None:
                    running[pool.submit(run_case, base, case)] = case
                if not running:
                    return
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield running.pop(future), future.result()
        finally:
            for future in running:
                future.cancel()


def run_dask(
    base: Scenario, cases: list[Case], scheduler: str | None, workers: int
) -> Iterator[tuple[Case, dict[str, Any]]]:
    """Run ``cases`` on Dask: the cluster at ``scheduler``, or a LocalCluster of
    ``workers`` single-threaded worker processes.

    Raises:
        UserInputError: the scheduler cannot be reached.
    """
    from dask.distributed import Client, LocalCluster, as_completed

    if scheduler is None:
        # Workers log heartbeat errors while the cluster shuts down; task errors still
        # reach the caller through future.result().
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,
        )
        client = Client(cluster)
    else:
        cluster = None
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as err:
            raise UserInputError("--scheduler", f"could not reach {scheduler!r}: {err}") from None
    try:
        scenario = client.scatter(base, broadcast=True)
        futures = {client.submit(run_case, scenario, case, pure=False): case for case in cases}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def check_engine(engine: str, scheduler: str | None, workers: int | None) -> None:
    """Refuse engine options that do not fit together.

    Raises:
        UserInputError: an unknown engine, --scheduler without Dask, or workers < 1.
    """
    if engine not in ENGINES:
        raise UserInputError("--engine", f"one of {', '.join(ENGINES)}, got {engine!r}")
    if scheduler is not None and engine != "dask":
        raise UserInputError("--scheduler", "only with --engine dask")
    if scheduler is not None and workers is not None:
        raise UserInputError("--workers", "the cluster at --scheduler has its own workers")
    if workers is not None and workers < 1:
        raise UserInputError("--workers", f"a whole number >= 1, got {workers!r}")
