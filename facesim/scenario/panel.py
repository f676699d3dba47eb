"""A panel: the advance to mine and its ground zones (``[panel]`` and ``[[panel.zones]]``).

A zone is a range of advance ``[from_m, to_m)`` with dotted overrides (``set``) of the
fields ground changes: the roof and floor rock, the seam height, the cutting speed, the
longest unsupported roof span and the delay rates. Outside every zone the scenario's own
values hold. A zone may carry a ``remedy``: a task of ``duration_h_per_web`` per web that
restores the overrides it names (floor treatment, roof meshing).

A zone's overrides are validated like :func:`facesim.scenario.with_overrides` (the
loader hands :func:`panel_from_table` the check), except that the pressure windows they
leave are not refused: ground that leaves no window is what a panel run must stop at,
and ``facesim check`` reports it (:mod:`facesim.scenario.ground`). This module imports
no other of the scenario package: the schema holds a :class:`Panel`.
"""

from __future__ import annotations

import bisect
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from facesim.errors import ScenarioError

#: The fields a zone's ``set`` may override (``*``: any key of that table).
GROUND_FIELDS = (
    "face.roof.*",
    "face.floor.*",
    "face.seam_height_m",
    "robots.cutter.cutting_speed_m_per_min",
    "strategy.max_unsupported_length_m",
    "strategy.support_first",  # the working order a zone's roof calls for
    "delays.*.mtbf_h",
    "delays.*.mttr_h",
)
MAX_ZONES = 200
MAX_PANEL_M = 20_000.0  # a panel of 20 km is far beyond any panel mined
BASE_NAME = "base"  # the name of the scenario's own ground between zones

Overrides = tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class Remedy:
    """A task run once per web in its zone, which restores the ground it names."""

    name: str
    duration_h_per_web: float
    overrides: Overrides = ()


@dataclass(frozen=True)
class Zone:
    """Ground over ``[from_m, to_m)`` of advance: the scenario with ``overrides``."""

    from_m: float
    to_m: float
    name: str
    overrides: Overrides = ()
    remedy: Remedy | None = None


@dataclass(frozen=True)
class Segment:
    """A stretch of the panel with one ground: a zone, or the scenario's own (``zone`` -1)."""

    from_m: float
    to_m: float
    name: str
    zone: int


@dataclass(frozen=True)
class Panel:
    """The advance to mine, ``length_m``, and its zones sorted by ``from_m``."""

    length_m: float
    zones: tuple[Zone, ...] = ()

    def zone_at(self, advance_m: float) -> int:
        """Index of the zone whose ``[from_m, to_m)`` holds ``advance_m``, or -1."""
        starts = [z.from_m for z in self.zones]
        i = bisect.bisect_right(starts, advance_m + 1e-9) - 1
        if i >= 0 and advance_m < self.zones[i].to_m - 1e-9:
            return i
        return -1

    def segments(self) -> list[Segment]:
        """The panel cut into stretches of one ground each, zones and base, in order."""
        out: list[Segment] = []
        at = 0.0
        for i, zone in enumerate(self.zones):
            if zone.from_m > at + 1e-9:
                out.append(Segment(at, zone.from_m, BASE_NAME, -1))
            out.append(Segment(zone.from_m, zone.to_m, zone.name, i))
            at = zone.to_m
        if at < self.length_m - 1e-9:
            out.append(Segment(at, self.length_m, BASE_NAME, -1))
        return out

    def to_table(self) -> dict[str, Any]:
        """The TOML-shaped table of this panel (inverse of :func:`panel_from_table`)."""
        zones = []
        for zone in self.zones:
            table: dict[str, Any] = {
                "from_m": zone.from_m,
                "to_m": zone.to_m,
                "name": zone.name,
                "set": dict(zone.overrides),
            }
            if zone.remedy is not None:
                table["remedy"] = {
                    "name": zone.remedy.name,
                    "duration_h_per_web": zone.remedy.duration_h_per_web,
                    "set": dict(zone.remedy.overrides),
                }
            zones.append(table)
        return {"length_m": self.length_m, "zones": zones}


#: Validates dotted overrides on the scenario a panel belongs to; raises ScenarioError.
OverrideCheck = Callable[[Mapping[str, Any]], object]


def _keys(
    table: Mapping[str, Any], path: str, known: tuple[str, ...], needed: tuple[str, ...]
) -> None:
    for key in table:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise ScenarioError(
                f"{path}.{key}", f"unknown key{hint}; expected one of {', '.join(known)}"
            )
    for key in needed:
        if key not in table:
            raise ScenarioError(f"{path}.{key}", "expected a value: it is required")


def _number(value: Any, path: str, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ScenarioError(path, f"expected a number, got {value!r}")
    if not low <= value <= high:
        raise ScenarioError(path, f"expected a number in [{low:g}, {high:g}], got {value!r}")
    return float(value)


def _name(value: Any, path: str) -> str:
    if not isinstance(value, str) or not value.strip() or len(value) > 80:
        raise ScenarioError(path, f"expected a name of 1-80 characters, got {value!r}")
    return value


def _flatten(table: Any, path: str, prefix: str = "") -> dict[str, Any]:
    """Dotted keys of a ``set`` table: ``{"face.floor.ucs_pa": 1e6}`` and the nested
    ``{face = {floor = {ucs_pa = 1e6}}}`` that TOML makes of unquoted dotted keys."""
    if not isinstance(table, Mapping):
        raise ScenarioError(path, f"expected a table of dotted overrides, got {table!r}")
    flat: dict[str, Any] = {}
    for key, value in table.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, path, dotted + "."))
        else:
            flat[dotted] = value
    return flat


def _is_ground(dotted: str) -> bool:
    parts = dotted.split(".")
    for allowed in GROUND_FIELDS:
        pattern = allowed.split(".")
        if len(parts) == len(pattern) and all(
            p in ("*", q) for p, q in zip(pattern, parts, strict=True)
        ):
            return True
    return False


def _overrides(table: Any, path: str, check: OverrideCheck, under: Overrides = ()) -> Overrides:
    """Validated overrides of a ``set`` table, on top of ``under``, checked like a file."""
    flat = _flatten(table, path)
    for dotted in flat:
        if not _is_ground(dotted):
            raise ScenarioError(
                f"{path}.{dotted}",
                f"expected a field that ground changes ({', '.join(GROUND_FIELDS)})",
            )
    try:
        check({**dict(under), **flat})
    except ScenarioError as err:
        raise ScenarioError(f"{path}.{err.field}", err.expected) from None
    return tuple(sorted(flat.items()))


def _remedy(table: Any, path: str, check: OverrideCheck, under: Overrides) -> Remedy:
    if not isinstance(table, Mapping):
        raise ScenarioError(
            path, f"expected a table {{ name, duration_h_per_web, set }}, got {table!r}"
        )
    _keys(table, path, ("name", "duration_h_per_web", "set"), ("name", "duration_h_per_web"))
    duration = table["duration_h_per_web"]
    if isinstance(duration, int | float) and not isinstance(duration, bool) and duration <= 0:
        raise ScenarioError(
            f"{path}.duration_h_per_web", f"expected a duration > 0 h, got {duration!r}"
        )
    return Remedy(
        _name(table["name"], f"{path}.name"),
        _number(duration, f"{path}.duration_h_per_web", 1e-6, 24.0),
        _overrides(table.get("set", {}), f"{path}.set", check, under),
    )


def _zone(table: Any, path: str, check: OverrideCheck, length_m: float) -> Zone:
    if not isinstance(table, Mapping):
        raise ScenarioError(path, f"expected a table, got {table!r}")
    _keys(table, path, ("from_m", "to_m", "name", "set", "remedy"), ("from_m", "to_m", "name"))
    from_m = _number(table["from_m"], f"{path}.from_m", 0.0, MAX_PANEL_M)
    to_m = _number(table["to_m"], f"{path}.to_m", 0.0, MAX_PANEL_M)
    if to_m <= from_m:
        raise ScenarioError(
            f"{path}.to_m", f"expected to_m > from_m = {from_m:g} m, got {to_m:g} m"
        )
    if to_m > length_m + 1e-9:
        raise ScenarioError(
            f"{path}.to_m",
            f"expected a zone inside the panel (to_m <= {length_m:g} m), got {to_m:g} m",
        )
    name = _name(table["name"], f"{path}.name")
    overrides = _overrides(table.get("set", {}), f"{path}.set", check)
    remedy = table.get("remedy")
    if remedy is not None:
        remedy = _remedy(remedy, f"{path}.remedy", check, overrides)
    return Zone(from_m, to_m, name, overrides, remedy)


def panel_from_table(table: Any, check: OverrideCheck, web_depth_m: float) -> Panel:
    """Build and validate ``[panel]``; ``check`` validates a zone's overrides on the
    scenario the panel belongs to, whose web is ``web_depth_m`` long.

    Raises:
        ScenarioError: an unknown key, a reversed zone or one past the panel's end,
            overlapping zones, an override of a field ground does not change or out of
            its range, a remedy without a duration.
    """
    if not isinstance(table, Mapping):
        raise ScenarioError("panel", f"expected a table, got {table!r}")
    _keys(table, "panel", ("length_m", "zones"), ("length_m",))
    length_m = _number(table["length_m"], "panel.length_m", web_depth_m, MAX_PANEL_M)
    raw = table.get("zones", [])
    if not isinstance(raw, list | tuple) or len(raw) > MAX_ZONES:
        raise ScenarioError("panel.zones", f"expected an array of at most {MAX_ZONES} zone tables")
    zones = [_zone(z, f"panel.zones[{i}]", check, length_m) for i, z in enumerate(raw)]
    order = sorted(range(len(zones)), key=lambda i: zones[i].from_m)
    for before, after in zip(order, order[1:], strict=False):
        if zones[after].from_m < zones[before].to_m - 1e-9:
            raise ScenarioError(
                f"panel.zones[{after}].from_m",
                f"expected zones not to overlap: {zones[after].name!r} starts at "
                f"{zones[after].from_m:g} m inside {zones[before].name!r} "
                f"({zones[before].from_m:g}-{zones[before].to_m:g} m)",
            )
    names = [z.name for z in zones]
    for i, name in enumerate(names):
        if name in names[:i] or name == BASE_NAME:
            raise ScenarioError(
                f"panel.zones[{i}].name",
                f"expected a name of its own (not {BASE_NAME!r}, not another zone's), got {name!r}",
            )
    return Panel(length_m, tuple(zones[i] for i in order))
