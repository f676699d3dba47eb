"""PettingZoo's own API, seed, max-cycles and render tests on every shipped face."""

from __future__ import annotations

import functools
import types
from pathlib import Path
from typing import Any

import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
)

import facesim.env as face_env

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FACES = sorted(p.stem for p in SCENARIOS.glob("face_*.toml"))
CYCLES = 100


def _kwargs(name: str) -> dict[str, Any]:
    return {"scenario": SCENARIOS / f"{name}.toml", "run__fidelity": "fast"}


def test_every_face_scenario_is_covered() -> None:
    assert FACES == ["face_15m", "face_20m", "face_25m", "face_30m", "face_35m", "face_40m"]


@pytest.mark.parametrize("name", FACES)
def test_api(name: str) -> None:
    api_test(face_env.env(**_kwargs(name)), num_cycles=CYCLES)


@pytest.mark.parametrize("name", FACES)
def test_parallel_api(name: str) -> None:
    parallel_api_test(face_env.parallel_env(**_kwargs(name)), num_cycles=CYCLES)


@pytest.mark.parametrize("name", FACES)
def test_seed(name: str) -> None:
    seed_test(functools.partial(face_env.env, **_kwargs(name)), num_cycles=CYCLES)


@pytest.mark.parametrize("name", FACES)
def test_parallel_seed(name: str) -> None:
    parallel_seed_test(functools.partial(face_env.parallel_env, **_kwargs(name)), CYCLES)


@pytest.mark.parametrize("name", FACES)
def test_max_cycles(name: str) -> None:
    mod = types.SimpleNamespace(
        env=functools.partial(face_env.env, **_kwargs(name)),
        parallel_env=functools.partial(face_env.parallel_env, **_kwargs(name)),
    )
    max_cycles_test(mod)


def test_max_cycles_on_the_module_itself() -> None:
    max_cycles_test(face_env)  # the default face: schema defaults, fast fidelity


@pytest.mark.parametrize("name", FACES)
def test_render(name: str) -> None:
    def make(render_mode: str | None = None) -> Any:
        # render_test builds a "human" env only to read its render modes; facesim opens
        # no window, so that one is built without rendering.
        mode = None if render_mode == "human" else render_mode
        return face_env.env(render_mode=mode, **_kwargs(name))

    render_test(make)
