"""The env's action vocabulary: one Discrete space shared by every agent.

Each agent is one robot. An action names a command of DESIGN.md's vocabulary; it
starts the agent's ready task of that kind. The mask says which are legal now.
"""

from __future__ import annotations

from facesim.plan.tasks import Task, TaskKind, platform_id

#: Action names, by index. 0 waits (a busy robot can only continue, i.e. wait).
ACTIONS: tuple[str, ...] = (
    "wait",
    "cut",
    "flit",
    "push",
    "advance_tsr0_support1",
    "advance_tsr0_support2",
    "advance_tsr1_support1",
    "advance_tsr1_support2",
    "pull",
    "bolt",
    "end_support",
)
WAIT = 0

#: The actions each kind of agent may ever take (besides wait).
AGENT_ACTIONS: dict[str, frozenset[int]] = {
    "cutter": frozenset({1, 2}),
    "group": frozenset({3, 4, 5, 6, 7}),
    "platform": frozenset({8, 9}),
    "end_support": frozenset({10}),
}

_KIND_ACTION = {
    TaskKind.CUT: 1,
    TaskKind.FLIT: 2,
    TaskKind.PUSH: 3,
    TaskKind.PULL: 8,
    TaskKind.BOLT: 9,
    TaskKind.END_SUPPORT: 10,
}


def action_of(task: Task) -> int:
    """The action index that starts ``task``."""
    if task.kind is TaskKind.ADVANCE:
        return 4 + 2 * task.tsr + (task.support - 1)
    return _KIND_ACTION[task.kind]


def agent_of(task: Task) -> str:
    """The agent that commands ``task``: its robot, or the platform for a pull (which
    also occupies the group that pulls it)."""
    if task.kind is TaskKind.PULL:
        return platform_id(task.section)
    return task.robots[0]


def agent_kind(agent: str) -> str:
    """``cutter``, ``group``, ``platform`` or ``end_support``."""
    if agent.startswith("end_support"):
        return "end_support"
    return agent.split("_")[0]
