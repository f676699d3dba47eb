"""A small learner for the face env: a linear masked policy trained by the
cross-entropy method (CEM), in numpy only.

Every agent shares one policy (the observation layout is the same for all): the logits
of the env's actions are a linear function of the agent's observation, scaled to its
bounds; illegal actions are masked out and the agent takes the best legal one. CEM
samples weight matrices around a mean, scores each by its mean team reward over the
training seeds, and moves the mean to the best few. It needs no gradients and no
torch; with a population of a dozen it learns within minutes on two cores.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from facesim.env.commands import ACTIONS, WAIT
from facesim.env.face_env import FaceParallelEnv, scheduler_actions

Policy = Callable[[FaceParallelEnv, dict[str, Any]], dict[str, int]]


@dataclass(frozen=True)
class LinearPolicy:
    """Masked argmax over ``[observation / scale, 1] @ weights``.

    Attributes:
        weights: (OBS_SIZE + 1, len(ACTIONS)) logits per observation field (and bias).
        scale: the observation's span per field (its bounds' high - low, at least 1).
    """

    weights: np.ndarray
    scale: np.ndarray

    def __call__(self, env: FaceParallelEnv, observations: dict[str, Any]) -> dict[str, int]:
        """Each live agent's best legal action."""
        agents = list(observations)
        if not agents:
            return {}
        features = np.stack([observations[a]["observation"] for a in agents]) / self.scale
        features = np.hstack([features, np.ones((len(agents), 1))])
        logits = features @ self.weights
        masks = np.stack([observations[a]["action_mask"] for a in agents])
        logits = np.where(masks > 0, logits, -np.inf)
        return dict(zip(agents, np.argmax(logits, axis=1).tolist(), strict=True))


def random_policy(seed: int) -> Policy:
    """Uniformly random legal actions, from its own generator."""
    rng = np.random.default_rng(seed)

    def act(env: FaceParallelEnv, observations: dict[str, Any]) -> dict[str, int]:
        return {
            a: int(rng.choice(np.flatnonzero(o["action_mask"]))) for a, o in observations.items()
        }

    return act


def scheduler_policy(env: FaceParallelEnv, observations: dict[str, Any]) -> dict[str, int]:
    """The built-in scheduler of the env's strategy (``scheduler_actions``)."""
    return scheduler_actions(env)


def episode(env: FaceParallelEnv, policy: Policy, seed: int) -> tuple[float, dict[str, Any]]:
    """One shift under ``policy``: the team return (one agent's summed reward, which
    every agent shares) and the run's KPIs."""
    observations, _ = env.reset(seed=seed)
    total = 0.0
    infos: dict[str, Any] = {}
    agent = env.possible_agents[0]
    while env.agents:
        observations, rewards, _, _, infos = env.step(policy(env, observations))
        total += rewards[agent]
    return total, infos[agent]["kpis"]


@dataclass
class CemResult:
    """What a CEM run found.

    Attributes:
        policy: the best policy scored during training.
        best_score: its mean return over the training seeds.
        history: per iteration, the best score so far (never decreasing).
        episodes: the training episodes run.
    """

    policy: LinearPolicy
    best_score: float
    history: list[float] = field(default_factory=list)
    episodes: int = 0


def train_cem(
    env: FaceParallelEnv,
    seeds: Sequence[int],
    iterations: int = 8,
    population: int = 12,
    elite: int = 3,
    sigma: float = 1.0,
    wait_prior: float = 2.0,
    rng_seed: int = 0,
) -> CemResult:
    """Train a LinearPolicy on ``env`` by the cross-entropy method.

    Args:
        env: the env to train on (reset with each of ``seeds``).
        seeds: the training seeds; a candidate's score is its mean return over them.
        iterations: CEM generations.
        population: candidates per generation.
        elite: candidates the mean and spread are refit to.
        sigma: the initial spread of the weights.
        wait_prior: how far the initial mean's bias puts wait below the other actions.
        rng_seed: seeds the candidates' draws.
    """
    if not 0 < elite <= population:
        raise ValueError(f"elite: expected 1..population ({population}), got {elite}")
    rng = np.random.default_rng(rng_seed)
    space = env.observation_space(env.possible_agents[0])
    box = space["observation"] if "observation" in getattr(space, "spaces", {}) else space
    scale = np.maximum(box.high - box.low, 1.0)
    shape = (len(scale) + 1, len(ACTIONS))
    mean = np.zeros(shape)
    mean[-1, WAIT] = -wait_prior  # start near "act when you can": waiting must be learned
    spread = np.full(shape, sigma)
    best: CemResult | None = None
    history: list[float] = []
    episodes = 0
    for _ in range(iterations):
        candidates = mean + spread * rng.standard_normal((population, *shape))
        scores = []
        for weights in candidates:
            policy = LinearPolicy(weights, scale)
            scores.append(float(np.mean([episode(env, policy, s)[0] for s in seeds])))
            episodes += len(seeds)
        order = np.argsort(scores)[::-1]
        top = candidates[order[:elite]]
        mean = top.mean(axis=0)
        spread = top.std(axis=0) + 0.05 * sigma
        if best is None or scores[order[0]] > best.best_score:
            best = CemResult(LinearPolicy(candidates[order[0]], scale), scores[order[0]])
        history.append(best.best_score)
    assert best is not None  # iterations >= 1
    best.history = history
    best.episodes = episodes
    return best
