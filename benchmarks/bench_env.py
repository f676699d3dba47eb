"""Env steps per second: facesim's face env under a random masked policy, side by side
with PettingZoo's pistonball (20 pistons, continuous) as the reference.

Run: ``python benchmarks/bench_env.py``. The envs are measured in interleaved rounds
(pistonball, then each face, then pistonball again ...), so that a load change on a
shared machine hits every env alike; each rate counts the resets its episodes needed.
Prints the median rate per env over the rounds and its ratio to pistonball's; the
target is at least 100x pistonball in fast fidelity on face_15m and face_40m.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
ROUNDS = 5
SECONDS = 1.5
TARGET_RATIO = 100.0
FACES = ("face_15m", "face_40m")


class Runner:
    """One env under a random policy, resumable across rounds (resets counted)."""

    def __init__(self, env: Any, masked: bool, seed: int = 0) -> None:
        self.env = env
        self.masked = masked
        self.rng = np.random.default_rng(seed)
        self.observations, _ = env.reset(seed=seed)
        for agent in env.possible_agents:
            env.action_space(agent).seed(int(self.rng.integers(2**31)))
        self.resets = 0

    def _actions(self) -> dict[str, Any]:
        if not self.masked:
            return {a: self.env.action_space(a).sample() for a in self.env.agents}
        masks = np.array([o["action_mask"] for o in self.observations.values()])
        picks = np.argmax(masks * self.rng.random(masks.shape), axis=1)
        return dict(zip(self.observations, picks.tolist(), strict=True))

    def steps_per_s(self, seconds: float) -> float:
        """Steps per second over about ``seconds``, resets included in the time."""
        steps = 0
        start = time.perf_counter()
        while time.perf_counter() - start < seconds:
            self.observations, *_ = self.env.step(self._actions())
            steps += 1
            if not self.env.agents:
                self.observations, _ = self.env.reset()
                self.resets += 1
        return steps / (time.perf_counter() - start)


def main() -> None:
    """Measure in interleaved rounds and print the table."""
    from pettingzoo.butterfly import pistonball_v6

    import facesim.env as face_env

    runners = {
        "pistonball_v6 (20, continuous)": Runner(
            pistonball_v6.parallel_env(n_pistons=20, continuous=True), masked=False
        )
    }
    for name in FACES:
        env = face_env.parallel_env(scenario=SCENARIOS / f"{name}.toml", run__fidelity="fast")
        runners[f"{name} fast"] = Runner(env, masked=True)
    rates: dict[str, list[float]] = {name: [] for name in runners}
    for _ in range(ROUNDS):
        for name, runner in runners.items():
            rates[name].append(runner.steps_per_s(SECONDS))
    reference = "pistonball_v6 (20, continuous)"
    ratios = {
        name: statistics.median(r / p for r, p in zip(rates[name], rates[reference], strict=True))
        for name in runners
    }
    print(f"{ROUNDS} interleaved rounds of {SECONDS:g} s each; random (masked) actions")
    print(f"{'env':<32} {'median steps/s':>15} {'resets':>7} {'x pistonball':>13}")
    for name, runner in runners.items():
        median = statistics.median(rates[name])
        print(f"{name:<32} {median:>15.0f} {runner.resets:>7} {ratios[name]:>12.1f}x")
    print(f"target: fast >= {TARGET_RATIO:.0f}x pistonball (median of the per-round ratios)")


if __name__ == "__main__":
    main()
