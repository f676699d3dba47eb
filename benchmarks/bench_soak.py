"""Soak: 100 cycles of face_40m in fast fidelity with random delays; RSS stays flat.

Prints the resident set size at the start and every 25 cycles, twice: keeping every
step record and event (what Rerun and the env need; memory grows with them, about
0.6 KiB per task), and with ``keep_history=False`` (what sweeps use: running KPI totals
and only the last finished cycle's records). The task graph of finished cycles is
pruned in both.
"""

from __future__ import annotations

import time
from pathlib import Path

from facesim import load_scenario
from facesim.api import configure
from facesim.kpi import compute_kpis
from facesim.sim import Simulation, scheduler_policy

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
CYCLES = 100


def rss_mb() -> float:
    """Current resident set size in MiB (Linux /proc)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * 4096 / 2**20


def soak(keep_history: bool) -> None:
    """Run 100 cycles and print the RSS every 25."""
    scenario = load_scenario(SCENARIOS / "face_40m.toml").with_overrides(
        {"delays.enabled": True, "delays.cutter.mtbf_h": 5.0, "delays.tsr.mtbf_h": 10.0}
    )
    scenario = configure(scenario, hours=10_000, seed=1, fidelity="fast")
    sim = Simulation(scenario, keep_history=keep_history)
    start_rss = rss_mb()
    marks = [(0, 0.0, start_rss, 0, 0)]
    wall0 = time.perf_counter()
    while len(sim.cycle_end_s) < CYCLES:
        scheduler_policy(sim)
        if not sim.advance(scenario.run.hours * 3600):
            break
        done = len(sim.cycle_end_s)
        if done and done % 25 == 0 and marks[-1][0] != done:
            marks.append((done, sim.t / 3600, rss_mb(), len(sim.graph), len(sim.records)))
    wall = time.perf_counter() - wall0
    kpis = compute_kpis(sim)
    print(
        f"soak: face_40m, fast, random delays on, keep_history={keep_history}, "
        f"{CYCLES} cycles in {wall:.2f} s wall"
    )
    print(f"{'cycles':>6} {'sim h':>8} {'RSS MiB':>8} {'graph nodes':>11} {'records':>8}")
    for cycles, hours, rss, nodes, records in marks:
        print(f"{cycles:>6} {hours:>8.1f} {rss:>8.1f} {nodes:>11} {records:>8}")
    print(
        f"RSS start {start_rss:.1f} MiB, end {marks[-1][2]:.1f} MiB, "
        f"growth {marks[-1][2] - start_rss:+.1f} MiB; faults {kpis['faults']}, "
        f"advance {kpis['advance_m']:.1f} m"
    )


def main() -> None:
    """Both soaks, one after the other in one process (the flat one first)."""
    soak(keep_history=False)
    soak(keep_history=True)


if __name__ == "__main__":
    main()
