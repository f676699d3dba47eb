"""facesim.physics: the plan-view pymunk worlds (the only package that imports pymunk)."""

from facesim.physics.tsr import DriveResult, RampResult, TsrRig, TsrTrace, TsrWorld

__all__ = ["DriveResult", "RampResult", "TsrRig", "TsrTrace", "TsrWorld"]
