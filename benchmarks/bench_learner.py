"""A small learner against random and the built-in schedulers, over held-out seeds.

Run: ``python benchmarks/bench_learner.py``. On each face, a linear masked policy is
trained by the cross-entropy method (facesim.env.learner) on the env under the
``pipelined`` strategy (its graph lets two groups work at once; whether a group starts
or holds, which TSR drives next and at which pressure, whole or half pushes, the way
the cutter starts each pass and which bolting crew bolts are the agents' choices),
with random delays on. It is then scored on 10 held-out seeds against a random legal
policy in the same env and against the ``paper`` and ``pipelined`` schedulers (the
env's scheduler_actions, which give exactly ``facesim run``'s KPIs). The full budget
stays under 10 minutes on 2 cores.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import facesim.env as face_env
from facesim.env.learner import episode, random_policy, scheduler_policy, train_cem

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
FACES = ("face_15m", "face_40m")
TRAIN_SEEDS = (0, 1)
HELD_OUT_SEEDS = tuple(range(100, 110))
ITERATIONS = 8
POPULATION = 12


def _env(face: str, strategy: str) -> face_env.FaceParallelEnv:
    return face_env.parallel_env(
        scenario=SCENARIOS / f"{face}.toml",
        run__fidelity="fast",
        delays__enabled=True,
        strategy__name=strategy,
    )


def main() -> None:
    """Train on each face, score every policy on the held-out seeds, print the table."""
    start = time.perf_counter()
    print(
        f"CEM: {ITERATIONS} iterations x {POPULATION} candidates x {len(TRAIN_SEEDS)} "
        f"training seeds; scored on seeds {HELD_OUT_SEEDS[0]}-{HELD_OUT_SEEDS[-1]}, delays on"
    )
    print(f"{'face':<9} {'policy':<26} {'return':>8} {'advance m/shift':>16} {'sd':>6}")
    for face in FACES:
        env = _env(face, "pipelined")
        t0 = time.perf_counter()
        result = train_cem(env, TRAIN_SEEDS, iterations=ITERATIONS, population=POPULATION)
        train_s = time.perf_counter() - t0
        policies = [
            ("learner (CEM, pipelined env)", result.policy, env),
            ("random legal (pipelined env)", random_policy(7), env),
            ("scheduler paper", scheduler_policy, _env(face, "paper")),
            ("scheduler pipelined", scheduler_policy, env),
        ]
        for name, policy, run_env in policies:
            scores = [episode(run_env, policy, s) for s in HELD_OUT_SEEDS]
            returns = [r for r, _ in scores]
            advances = [k["advance_m"] for _, k in scores]
            print(
                f"{face:<9} {name:<26} {statistics.mean(returns):>8.2f} "
                f"{statistics.mean(advances):>16.2f} {statistics.stdev(advances):>6.2f}"
            )
        print(
            f"{face:<9} training: {result.episodes} episodes in {train_s:.0f} s, best "
            f"training return by iteration {[round(h, 1) for h in result.history]}"
        )
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
