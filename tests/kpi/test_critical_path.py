"""The critical path matches networkx's longest path over the same start-on links,
ties included, on runs and on records built to tie."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from facesim import load_scenario, simulate
from facesim.kpi import critical_path
from facesim.plan.executor import Outcome
from facesim.plan.tasks import Task, TaskKind
from facesim.records import TaskRecord


def networkx_critical_path(records: list[TaskRecord], cycle: int) -> list[str]:
    """The chain as networkx's dag_longest_path finds it (the reference)."""
    mine = [r for r in records if r.task.cycle == cycle]
    if not mine:
        return []
    g = nx.DiGraph()
    ends = sorted(mine, key=lambda r: (r.end_s, r.start_s))
    end_times = np.array([e.end_s for e in ends])
    for i, r in enumerate(ends):
        k = min(int(np.searchsorted(end_times, r.start_s + 1e-9, side="right")), i)
        g.add_node(i)
        if k > 0:
            g.add_edge(k - 1, i, weight=r.end_s - r.start_s)
    return [ends[i].task.id for i in nx.dag_longest_path(g, weight="weight", default_weight=0.0)]


def _record(section: int, start_s: float, end_s: float) -> TaskRecord:
    task = Task(0, TaskKind.CUT, section)
    return TaskRecord(task, ("cutter",), start_s, start_s, end_s, "", Outcome(end_s - start_s), 0.0)


@pytest.mark.parametrize("name", ["face_15m", "face_40m"])
def test_the_critical_path_of_every_cycle_is_networkx_longest_path(name: str) -> None:
    records = simulate(load_scenario(name), hours=8.0, fidelity="fast").records
    cycles = {r.task.cycle for r in records}
    assert len(cycles) >= 3
    for cycle in sorted(cycles):
        assert critical_path(records, cycle) == networkx_critical_path(records, cycle)


def test_ties_go_where_networkx_puts_them() -> None:
    rng = np.random.default_rng(7)
    for _ in range(200):
        # Whole-second durations on a short horizon: many chains of equal length.
        starts = rng.integers(0, 6, 12).astype(float)
        records = [
            _record(i, s, s + float(rng.integers(0, 3))) for i, s in enumerate(starts.tolist())
        ]
        assert critical_path(records, 0) == networkx_critical_path(records, 0)
    assert critical_path(records, 1) == []
