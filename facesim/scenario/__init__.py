"""facesim.scenario: scenario TOML files, their frozen schema, validation and derived values."""

from facesim.scenario.loader import (
    FACE_LENGTH_RANGE_M,
    ScenarioWarning,
    load_scenario,
    scenario_from_dict,
    with_overrides,
)
from facesim.scenario.schema import Scenario

__all__ = [
    "FACE_LENGTH_RANGE_M",
    "Scenario",
    "ScenarioWarning",
    "load_scenario",
    "scenario_from_dict",
    "with_overrides",
]
