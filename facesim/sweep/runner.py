"""Run a sweep: expand the cases, skip the finished ones, run the rest, append rows."""

from __future__ import annotations

import hashlib
import sys
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from facesim.api import configure
from facesim.scenario.schema import Scenario
from facesim.sweep.engines import check_engine, default_workers, run_dask, run_local
from facesim.sweep.spec import Axis, expand_cases
from facesim.sweep.store import ResultStore


@dataclass(frozen=True)
class SweepSummary:
    """What a sweep call did."""

    total: int
    ran: int
    skipped: int
    out: Path


def run_sweep(
    base: Scenario,
    axes: list[Axis],
    seeds: int,
    out: str | Path,
    *,
    hours: float | None = None,
    fidelity: str | None = "fast",
    engine: str = "local",
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> SweepSummary:
    """Run every combination of ``axes`` × seeds 0..seeds-1 into the dataset ``out``.

    ``hours`` and ``fidelity`` override the scenario's run table before the axes are
    applied. Runs already in ``out`` are skipped, so calling again resumes.

    Raises:
        UserInputError: a bad axis, seed count, engine option or ``out`` of other settings.
    """
    check_engine(engine, scheduler, workers)
    base = configure(base, hours=hours, fidelity=fidelity)
    cases = expand_cases(base, axes, seeds)
    store = ResultStore(out)
    store.open(
        {
            "scenario": base.name,
            "base_sha1": hashlib.sha1(repr(base).encode()).hexdigest(),
            "varied": [axis.path for axis in axes],
        }
    )
    done = store.done_keys()
    todo = [case for case in cases if case.key not in done]
    n_workers = workers or default_workers()
    if not todo:
        return SweepSummary(len(cases), 0, len(cases), store.path)
    if engine == "dask":
        finished = run_dask(base, todo, scheduler, n_workers)
    else:
        finished = run_local(base, todo, n_workers)
    bar = tqdm(
        total=len(cases),
        initial=len(cases) - len(todo),
        unit="run",
        file=sys.stderr,
        disable=not progress,
    )
    with bar:
        for case, row in finished:
            store.append(case, row)
            bar.update()
    return SweepSummary(len(cases), len(todo), len(cases) - len(todo), store.path)
