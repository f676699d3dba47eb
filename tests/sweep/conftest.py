"""Shared settings of the sweep tests: small fast runs with random delays on."""

from pathlib import Path

import pytest

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "face_20m.toml"


@pytest.fixture
def scenario_path() -> Path:
    """The 20 m face."""
    return SCENARIO


@pytest.fixture
def sweep_args() -> list[str]:
    """Two face lengths × two strategies × two seeds, two hours each, delays seeded."""
    return [
        "sweep",
        str(SCENARIO),
        "--vary",
        "face.length_m=15:20:5",
        "--vary",
        "strategy.name=paper,pipelined",
        "--vary",
        "delays.enabled=true",
        "--seeds",
        "2",
        "--hours",
        "2",
    ]
