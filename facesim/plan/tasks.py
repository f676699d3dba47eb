"""The command vocabulary and the task graph of one cycle (one web of face advance).

The built-in scheduler and PettingZoo agents drive the simulation with the same
tasks: cut a section, push the conveyor, advance support 1 or 2 of a TSR, pull a
platform, bolt, move an end support, flit the cutter back.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import networkx as nx

from facesim.layout import FaceLayout
from facesim.scenario.schema import Scenario


class TaskKind(StrEnum):
    """What a task does."""

    CUT = "cut"
    FLIT = "flit"
    PUSH = "push"
    ADVANCE = "advance"
    PULL = "pull"
    BOLT = "bolt"
    END_SUPPORT = "end_support"


@dataclass(frozen=True, order=True, slots=True)
class Task:
    """One command for one or more robots, in one cycle.

    ``section`` is -1 where none applies; ``tsr`` is the TSR's index within its group
    (0 or 1) and ``support`` is 1 or 2 for ADVANCE; ``passno`` numbers partial pushes.
    """

    cycle: int
    kind: TaskKind
    section: int = -1
    tsr: int = -1
    support: int = 0
    passno: int = 0
    side: str = ""
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Tasks key every dict and set of the event loop: hash once, not at every lookup.
        key = (self.cycle, self.kind, self.section, self.tsr, self.support, self.passno, self.side)
        object.__setattr__(self, "_hash", hash(key))

    def __hash__(self) -> int:
        return self._hash

    @property
    def id(self) -> str:
        """A readable unique name, e.g. ``c3/advance/s2/t1/p1``."""
        parts = [f"c{self.cycle}", self.kind.value]
        if self.section >= 0:
            parts.append(f"s{self.section}")
        if self.tsr >= 0:
            parts.append(f"t{self.tsr}")
        if self.support:
            parts.append(f"p{self.support}")
        if self.kind is TaskKind.PUSH:
            parts.append(f"n{self.passno}")
        if self.side:
            parts.append(self.side)
        return "/".join(parts)

    @property
    def robots(self) -> tuple[str, ...]:
        """The robots this task occupies."""
        if self.kind in (TaskKind.CUT, TaskKind.FLIT):
            return ("cutter",)
        if self.kind in (TaskKind.PUSH, TaskKind.ADVANCE):
            return (group_id(self.section),)
        if self.kind is TaskKind.PULL:
            return (group_id(self.section), platform_id(self.section))
        if self.kind is TaskKind.BOLT:
            return (platform_id(self.section),)
        return (f"end_support_{self.side}",)

    @property
    def robot_kind(self) -> str:
        """The delay class of the task's first robot: cutter, conveyor, tsr or platform."""
        return {
            TaskKind.CUT: "cutter",
            TaskKind.FLIT: "cutter",
            TaskKind.PUSH: "conveyor",
            TaskKind.ADVANCE: "tsr",
            TaskKind.PULL: "platform",
            TaskKind.BOLT: "platform",
            TaskKind.END_SUPPORT: "tsr",
        }[self.kind]


def group_id(section: int) -> str:
    """Robot id of the TSR group of a section."""
    return f"group_{section}"


def platform_id(section: int) -> str:
    """Robot id of the platform of a section."""
    return f"platform_{section}"


def robot_ids(layout: FaceLayout) -> list[str]:
    """Every robot on the face, in display order."""
    ids = ["cutter"]
    ids += [group_id(i) for i in range(layout.n_sections)]
    ids += [platform_id(i) for i in range(layout.n_sections)]
    ids += ["end_support_left", "end_support_right"]
    return ids


def cut_order(layout: FaceLayout, scenario: Scenario, cycle: int) -> list[int]:
    """Sections in the order the cutter takes them in ``cycle``.

    Left to right, except that the bidirectional strategy cuts right to left on odd
    cycles (it has no flit).
    """
    order = list(range(layout.n_sections))
    if scenario.strategy.name == "bidirectional" and cycle % 2 == 1:
        order.reverse()
    return order


def cycle_graph(layout: FaceLayout, scenario: Scenario, cycle: int) -> nx.DiGraph:
    """The task graph of one cycle under the scenario's strategy.

    Per section, in §2.1's order: cut → push the conveyor (in ``partial_pushes``
    passes) → advance each TSR, support 1 then support 2, TSR by TSR → pull the
    platform → bolt. The strategy adds edges between sections:
    - ``paper``: one group at a time, left to right (group i+1 starts after group i's pull);
    - ``pipelined`` and ``bidirectional``: up to ``pipeline_depth`` groups at once.
    End supports move when the cutter has passed their face end; ``paper`` and
    ``pipelined`` flit the cutter back to the left end after the pass.
    """
    strategy = scenario.strategy
    passes = max(1, strategy.partial_pushes)
    g = nx.DiGraph()
    order = cut_order(layout, scenario, cycle)
    pulls: list[Task] = []
    previous_cut: Task | None = None
    for rank, s in enumerate(order):
        cut = Task(cycle, TaskKind.CUT, s)
        g.add_node(cut, rank=rank)
        if previous_cut is not None:
            g.add_edge(previous_cut, cut)
        previous_cut = cut
        chain: list[Task] = [cut]
        chain += [Task(cycle, TaskKind.PUSH, s, passno=k) for k in range(passes)]
        chain += [
            Task(cycle, TaskKind.ADVANCE, s, tsr=t, support=p) for t in (0, 1) for p in (1, 2)
        ]
        pull = Task(cycle, TaskKind.PULL, s)
        chain += [pull, Task(cycle, TaskKind.BOLT, s)]
        nx.add_path(g, chain)
        for task in chain:
            g.nodes[task]["rank"] = rank
        depth = 1 if strategy.name == "paper" else strategy.pipeline_depth
        if rank >= depth:
            g.add_edge(pulls[rank - depth], Task(cycle, TaskKind.PUSH, s, passno=0))
        pulls.append(pull)
    first, last = order[0], order[-1]
    sides = {0: "left", layout.n_sections - 1: "right"}
    for s in (first, last):
        end = Task(cycle, TaskKind.END_SUPPORT, side=sides[s])
        g.add_node(end, rank=order.index(s))
        g.add_edge(Task(cycle, TaskKind.CUT, s), end)
    if strategy.name != "bidirectional":
        flit = Task(cycle, TaskKind.FLIT)
        g.add_node(flit, rank=len(order))
        g.add_edge(Task(cycle, TaskKind.CUT, last), flit)
    return g
