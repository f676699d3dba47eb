"""facesim.model: the paper's TSR force model, pure and vectorised (SI units)."""

from facesim.model.params import G_EARTH, TsrParams
from facesim.model.profile import DriveProfile, drive_profile
from facesim.model.roof import (
    floor_max_pressure,
    plate_capacity,
    plate_shape_factor,
    roof_min_support,
)
from facesim.model.tsr import (
    PressureWindow,
    breakaway_force,
    cylinder_moment_split,
    cylinder_resistance,
    drive_force,
    drive_margin,
    floor_pressure_for_roof,
    loads,
    pressure_window,
    roof_pressure,
    stribeck,
    stribeck_coefficient,
)

__all__ = [
    "G_EARTH",
    "DriveProfile",
    "PressureWindow",
    "TsrParams",
    "breakaway_force",
    "cylinder_moment_split",
    "cylinder_resistance",
    "drive_force",
    "drive_margin",
    "drive_profile",
    "floor_max_pressure",
    "floor_pressure_for_roof",
    "loads",
    "plate_capacity",
    "plate_shape_factor",
    "pressure_window",
    "roof_min_support",
    "roof_pressure",
    "stribeck",
    "stribeck_coefficient",
]
