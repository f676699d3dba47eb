"""Env steps per second: facesim's face env under a random masked policy, side by side
with PettingZoo's pistonball (20 pistons, continuous) as the reference.

Run: ``python benchmarks/bench_env.py``. Prints one table; the target is a ratio of at
least 50x pistonball in fast fidelity.
"""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path
from typing import Any

import numpy as np

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
SECONDS = 3.0
TARGET_RATIO = 50.0


def _masked_random(observations: dict[str, Any], rng: np.random.Generator) -> dict[str, int]:
    """A uniformly random legal action per agent, drawn for all agents at once."""
    agents = list(observations)
    masks = np.stack([observations[a]["action_mask"] for a in agents])
    picks = np.argmax(masks * rng.random(masks.shape), axis=1)
    return dict(zip(agents, picks.tolist(), strict=True))


def _steps_per_s(env: Any, masked: bool, seconds: float = SECONDS) -> float:
    """Steps per second of a parallel env under a random (masked) policy."""
    rng = np.random.default_rng(0)
    observations, _ = env.reset(seed=0)
    for agent in env.possible_agents:
        env.action_space(agent).seed(int(rng.integers(2**31)))
    steps = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        if masked:
            actions = _masked_random(observations, rng)
        else:
            actions = {a: env.action_space(a).sample() for a in env.agents}
        observations, *_ = env.step(actions)
        steps += 1
        if not env.agents:
            observations, _ = env.reset()
    return steps / (time.perf_counter() - start)


def main() -> None:
    """Measure and print the table."""
    from pettingzoo.butterfly import pistonball_v6

    import facesim.env as face_env

    pistonball = _steps_per_s(pistonball_v6.parallel_env(n_pistons=20, continuous=True), False)
    fidelities = ["fast"]
    if importlib.util.find_spec("facesim.physics.executor") is not None:
        fidelities.append("physics")
    rows = [("pistonball_v6 (20, continuous)", "-", pistonball, 1.0)]
    for name in ("face_30m", "face_40m"):
        for fidelity in fidelities:
            env = face_env.parallel_env(scenario=SCENARIOS / f"{name}.toml", run__fidelity=fidelity)
            rate = _steps_per_s(env, True)
            rows.append((name, fidelity, rate, rate / pistonball))
    print(f"{'env':<32} {'fidelity':<8} {'steps/s':>10} {'x pistonball':>13}")
    for env_name, fidelity, rate, ratio in rows:
        print(f"{env_name:<32} {fidelity:<8} {rate:>10.0f} {ratio:>12.1f}x")
    if "physics" not in fidelities:
        print("physics fidelity: facesim.physics.executor is not available, not measured")
    print(f"target: fast >= {TARGET_RATIO:.0f}x pistonball")


if __name__ == "__main__":
    main()
