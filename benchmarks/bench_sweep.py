"""Sweep throughput: runs per minute on 1 and 2 local workers, and Dask's overhead.

Each case runs the same 8 h fast-fidelity sweep (face lengths × strategies × seeds,
random delays on) into a fresh results directory; the time includes starting the
pool or cluster, so enough runs are used to amortise it; each case keeps its
fastest of REPEATS interleaved repeats. Target: 2 workers ≥ 1.8×.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from facesim.scenario import load_scenario
from facesim.sweep import parse_vary, run_sweep

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "face_30m.toml"
AXES = ("face.length_m=15:40:5", "strategy.name=paper,pipelined", "delays.enabled=true")
SEEDS = 16  # 6 lengths × 2 strategies × 16 seeds = 192 runs of 8 h
TARGET_SPEEDUP = 1.8
#: Each case runs this many times, interleaved, and keeps its fastest: the machine is shared.
REPEATS = 2


def timed_sweep(engine: str, workers: int) -> tuple[int, float]:
    """Run the benchmark sweep once; return the number of runs and the wall time in s."""
    base = load_scenario(SCENARIO)
    axes = [parse_vary(text) for text in AXES]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        summary = run_sweep(
            base,
            axes,
            SEEDS,
            Path(tmp) / "bench.parquet",
            hours=8.0,
            fidelity="fast",
            engine=engine,
            workers=workers,
            progress=False,
        )
        return summary.ran, time.perf_counter() - t0


def main() -> None:
    """Print runs per minute per case, the 2-vs-1 speed-up and Dask's overhead."""
    cases = [("local", 1), ("local", 2), ("dask", 2)]
    results: dict[tuple[str, int], tuple[int, float]] = {}
    for _ in range(REPEATS):
        for case in cases:
            runs, wall = timed_sweep(*case)
            results[case] = min(results.get(case, (runs, wall)), (runs, wall), key=lambda r: r[1])
    print(f"{'engine':<8}{'workers':>8}{'runs':>6}{'wall s':>9}{'runs/min':>10}")
    for (engine, workers), (runs, wall) in results.items():
        print(f"{engine:<8}{workers:>8}{runs:>6}{wall:>9.2f}{60 * runs / wall:>10.0f}")
    speedup = results[("local", 1)][1] / results[("local", 2)][1]
    overhead = results[("dask", 2)][1] / results[("local", 2)][1] - 1
    verdict = "ok" if speedup >= TARGET_SPEEDUP else "below target"
    print(f"speed-up 2 vs 1 local workers: {speedup:.2f}x (target >= {TARGET_SPEEDUP}x: {verdict})")
    print(f"Dask LocalCluster overhead vs local, 2 workers: {100 * overhead:+.1f} %")


if __name__ == "__main__":
    main()
