"""Step records: what the simulation did, for the KPIs, Rerun and result files."""

from __future__ import annotations

from dataclasses import dataclass, field

from facesim.plan.executor import Outcome
from facesim.plan.tasks import Task


@dataclass(frozen=True, slots=True)
class TaskRecord:
    """One executed task: who did what, when, with which forces (a step record)."""

    task: Task
    robots: tuple[str, ...]
    ready_s: float  # all predecessors done
    start_s: float
    end_s: float
    waited_on: str  # what held the start after ready: a gate, a busy robot, or ""
    outcome: Outcome
    fault_s: float  # repair time added by a random delay


@dataclass(frozen=True, slots=True)
class Event:
    """A log line: gate refusals, faults, cycle ends."""

    t_s: float
    level: str  # "info", "warning", "error"
    robot: str
    text: str


@dataclass
class ExposureTrack:
    """Unsupported cut roof: strips of one TSR width and one web, cut but not yet under
    an advanced support 1."""

    strip_area_m2: float
    open_since: dict[tuple[int, int], float] = field(default_factory=dict)  # (cycle, tsr)
    area_m2: float = 0.0
    max_area_m2: float = 0.0
    max_duration_s: float = 0.0
    total_m2s: float = 0.0
    last_t: float = 0.0
    series: list[tuple[float, float]] = field(default_factory=list)

    def _integrate(self, t: float) -> None:
        self.total_m2s += self.area_m2 * (t - self.last_t)
        self.last_t = t

    def open(self, key: tuple[int, int], t: float) -> None:
        """A strip is cut."""
        self._integrate(t)
        self.open_since[key] = t
        self.area_m2 += self.strip_area_m2
        self.max_area_m2 = max(self.max_area_m2, self.area_m2)
        self.series.append((t, self.area_m2))

    def close(self, key: tuple[int, int], t: float) -> None:
        """A strip comes under support 1."""
        self._integrate(t)
        self.max_duration_s = max(self.max_duration_s, t - self.open_since.pop(key))
        self.area_m2 -= self.strip_area_m2
        self.series.append((t, self.area_m2))

    def finish(self, t: float) -> None:
        """Close the books at the end of the run (open strips count as they stand)."""
        self._integrate(t)
        for since in self.open_since.values():
            self.max_duration_s = max(self.max_duration_s, t - since)
