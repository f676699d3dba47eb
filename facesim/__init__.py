"""facesim: a plan-view simulator of a short-wall coal face worked by robots."""

__version__ = "0.1.0"
