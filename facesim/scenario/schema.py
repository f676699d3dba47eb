"""Scenario schema: frozen dataclasses, one per TOML table, with documented defaults.

Every field is SI unless its name says otherwise. Each default names its source:
"paper" (Ma et al. 2025, Tables 1–3 and §4.4) or "assumed", with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from facesim.model import TsrParams
from facesim.scenario.panel import Panel
from facesim.scenario.series import (
    BoltingParams,
    HydraulicsParams,
    LineDelay,
    OperationalDelays,
)
from facesim.scenario.uncertainty import Uncertain


@dataclass(frozen=True)
class RoofRock:
    """Roof rock of the pillar (Table 1) and the roof criterion in force."""

    sigma_t_pa: float = 1.2e6  # paper, Table 1: roof tensile strength
    # assumed: a physical rock load; gives p_min ≈ 0.021 MPa at b = 30 m in the plate form
    q0_pa: float = 0.28e6
    paper_q0_pa: float = 233e6  # paper, Table 1: q0 as printed, used only by criterion "paper"
    a_m: float = 15.0  # paper, Table 1: length of the empty roof along the side walls
    delta_m: float = 4.0  # paper, Table 1: roof thickness
    criterion: str = "plate"  # "plate" (governing form), "paper" (Eq. 21 as printed) or "fixed"
    p_min_fixed_pa: float = 0.02e6  # paper, §3: the p_min its simulations adopt; used by "fixed"


@dataclass(frozen=True)
class FloorRock:
    """Floor rock and its bearing limit p_max = C·σb (Eq. 22)."""

    ucs_pa: float = 4.1e6  # paper: floor uniaxial compressive strength σb
    c: float = 0.05  # paper: defect coefficient C
    youngs_modulus_pa: float = 34e9  # paper, Table 4: sandstone
    poisson_ratio: float = 0.233  # paper, Table 4: sandstone


@dataclass(frozen=True)
class FaceParams:
    """The face: a short wall between two roadways, b = length_m along y."""

    length_m: float = 30.0  # paper: b = 30 m
    seam_height_m: float = 3.0  # paper, Table 3: H = 3 m roof to floor
    web_depth_m: float = 0.8  # paper, §4.4: one 0.8 m drive per cut
    section_width_m: float = 4.0  # assumed: two 2 m wide TSRs side by side
    tsr_width_m: float = 2.0  # assumed: 2 m plan width of a TSR
    coal_density_kg_m3: float = 1350.0  # assumed: typical bituminous coal
    roof: RoofRock = field(default_factory=RoofRock)
    floor: FloorRock = field(default_factory=FloorRock)


@dataclass(frozen=True)
class CutterParams:
    """The cutting robot on the conveyor.

    It sumps into the new web once per pass, in the pass's first section (with its end
    zone), then cuts the full web section after section: an assumption, as a shearer
    on a snaked conveyor works; sumping at each section would mean backing out of the
    web and cutting back in on a continuous traverse.
    """

    cutting_speed_m_per_min: float = 3.0  # assumed: short-wall shearer cutting a 0.8 m web
    sump_time_s: float = 120.0  # assumed: one sump into the new web per pass
    flit_speed_m_per_min: float = 12.0  # assumed: unloaded return run
    mass_kg: float = 25_000.0  # assumed: short-wall cutter


@dataclass(frozen=True)
class ConveyorParams:
    """The scraper conveyor: a chain of pans across the face."""

    pan_length_m: float = 1.5  # assumed: standard AFC pan
    pan_width_m: float = 0.8  # assumed: pan plan width
    pan_mass_kg: float = 1_500.0  # assumed: pan with its share of chain
    max_articulation_deg: float = 1.0  # assumed: horizontal articulation per joint
    push_stroke_m: float = 0.9  # assumed: must exceed the web depth
    push_force_n: float = 200e3  # assumed: push-cylinder thrust limit
    push_speed_m_per_s: float = 0.02  # assumed: advance speed of a push cylinder
    floor_friction: float = 0.4  # assumed: steel pan on a cut coal floor


@dataclass(frozen=True)
class DriveParams:
    """The drive under pressure of each TSR part (the paper, §4.4)."""

    duration_s: float = 60.0  # paper, §4.4: 0.8 m in 60 s
    ramp_s: float = 16.0  # paper, §4.4: accelerate over 0–16 s
    transition_s: float = 10.0  # paper, §4.4: 60–70 s between push and pull
    stable_pressure_pa: float = 0.2e6  # paper: P12s = P22s = 0.2 MPa
    support_1_pressure_pa: float = 0.1e6  # paper: P12d = 0.1 MPa while support 1 moves
    support_2_pressure_pa: float = 0.07e6  # paper: P22d ≈ 0.07 MPa while support 2 moves
    setpoint_rule: str = "paper"  # "paper" (the values above) or "balanced" (§4.4 optimiser)
    a_max: float = 0.2  # paper: largest acceleration while driving, m/s²
    reset_time_s: float = 15.0  # assumed: time to lower or reset a support's pressure


@dataclass(frozen=True)
class TsrRobotParams:
    """A TSR: the paper's force model plus its moving cylinders."""

    model: TsrParams = field(default_factory=TsrParams)
    thrust_limit_n: float = 600e3  # assumed: above the 427 kN breakaway of §4.4
    area_ratio: float = 1.3  # paper, §4.4: pull limit = thrust / 1.3
    stroke_m: float = 0.9  # assumed: must exceed the web depth
    drive: DriveParams = field(default_factory=DriveParams)


@dataclass(frozen=True)
class PlatformParams:
    """A drilling and anchoring platform, pulled by its TSR group."""

    mass_kg: float = 12_000.0  # assumed: two-rig bolting platform
    floor_friction: float = 0.3  # assumed: like the TSR's fs
    bolts_per_row: int = 4  # assumed: 4 roof bolts across a 4 m section
    bolting: BoltingParams = field(default_factory=BoltingParams)  # one bolt from its parts
    rigs: int = 2  # assumed: a crew works two drill rigs at once (rigs per crew)
    # assumed: a crew of two rigs for each of the 30 m face's six platforms; at published
    # bolting rates (6.9 bolts a rig-hour) fewer crews limit the face (docs/series.md)
    crews: int = 6
    crew_travel_s: float = 30.0  # assumed: a crew walks 4 m to the next platform and rigs up
    pull_duration_s: float = 60.0  # assumed: like one TSR drive
    length_m: float = 3.0  # assumed: plan length behind support 2


@dataclass(frozen=True)
class EndSupportParams:
    """End supports at the two face ends, moved as fixed-duration moves."""

    count: int = 2  # one at each roadway end
    move_time_s: float = 300.0  # assumed: advance one end support by a web
    width_m: float = 1.5  # assumed: plan width of an end support


@dataclass(frozen=True)
class FillerParams:
    """The waste-filling robot: it fills the void behind the face, web by web, and leaves
    the two side roadways open (the method's "backfill" and "retention", §2.1)."""

    # assumed: a waste-rock backfill machine placing about 400 t/h at 2 t/m³
    fill_rate_m3_per_h: float = 200.0
    roadway_width_m: float = 4.0  # assumed: each retained roadway, a usual gateroad width
    max_unfilled_m: float = 4.0  # assumed: five 0.8 m webs of open goaf behind the supports
    reposition_s: float = 120.0  # assumed: move up one web and set the fill formwork
    material_density_kg_m3: float = 2_000.0  # assumed: compacted waste rock as placed


@dataclass(frozen=True)
class TransportParams:
    """Coal clearance (scraper conveyor → loader → belt) and fill material delivery.

    An availability is the long-run fraction of time an element is in service; its
    outages last ``*_mean_outage_min`` on average (see docs/series.md). The scraper
    conveyor's breakdowns are ``[delays.conveyor]``, over its running time.
    """

    # assumed: a short-wall scraper conveyor above the cutter's 583 t/h cutting rate
    conveyor_capacity_t_per_h: float = 700.0
    belt_capacity_t_per_h: float = 800.0  # assumed: a gateroad belt above the conveyor
    belt_availability: float = 0.95  # assumed
    belt_mean_outage_min: float = 30.0  # assumed: a belt splice, drive or tripped sensor
    loader_availability: float = 1.0  # the loader's breakdowns are off unless set
    loader_mean_outage_min: float = 30.0  # assumed: like the belt
    # assumed: the loader's hopper and the belt's slack take a surge of coal this large
    loader_surge_t: float = 20.0
    # assumed: the waste-rock line brings more than the filler places
    material_capacity_t_per_h: float = 500.0
    material_availability: float = 0.9  # assumed
    material_mean_outage_min: float = 30.0  # assumed: a blocked chute or a tripped feeder


@dataclass(frozen=True)
class RobotsParams:
    """Every robot kind on the face."""

    cutter: CutterParams = field(default_factory=CutterParams)
    conveyor: ConveyorParams = field(default_factory=ConveyorParams)
    tsr: TsrRobotParams = field(default_factory=TsrRobotParams)
    platform: PlatformParams = field(default_factory=PlatformParams)
    end_supports: EndSupportParams = field(default_factory=EndSupportParams)
    filler: FillerParams = field(default_factory=FillerParams)


@dataclass(frozen=True)
class StrategyParams:
    """How the scheduler sequences the robots."""

    name: str = "paper"  # "paper", "pipelined" or "bidirectional"
    pipeline_depth: int = 2  # groups that may work behind the cutter at once ("pipelined")
    partial_pushes: int = 0  # 0 or 1: one push per section and web; n: n passes of web/n
    max_unsupported_length_m: float = 24.0  # assumed: cut roof length ahead of the TSRs;
    # must exceed one S-bend (16.5 m at 1°, 1.5 m pans) plus a section (4 m)
    # no cut starts whose roof its TSRs could not support before the production window
    # closes (no face is left with cut roof open across a maintenance shift)
    support_before_window_end: bool = True
    # the paper's order (§2.1: cut, push, drives, pull), except where the roof span is
    # below what a pass needs push-first (facesim.scenario.ground.works_support_first);
    # True: every web support-first (immediate forward support: drives, then the push)
    support_first: bool = False


@dataclass(frozen=True)
class RunParams:
    """One run."""

    hours: float = 8.0  # one shift
    seed: int = 0
    dt_s: float = 0.05  # physics step
    fidelity: str = "physics"  # "physics" (pymunk) or "fast" (closed form)
    # 0: run ``hours`` of uninterrupted production (no roster, the ideal rate);
    # > 0: run this many calendar days through the ``[roster]``
    days: float = 0.0


@dataclass(frozen=True)
class PlannedStoppage:
    """A planned stop of production (an inspection, a belt move, a holiday)."""

    day: int = 0  # calendar day it falls on, 0 = the first day of the run
    every_day: bool = False  # repeat it on every day of the run
    start_h: float = 0.0  # hours after the day's start (the first shift's start)
    duration_h: float = 1.0
    reason: str = "planned stoppage"


@dataclass(frozen=True)
class RosterParams:
    """The calendar a ``days`` run works through: shifts, shift changes, stoppages.

    Each production shift loses ``shift_change_min + travel_min + pre_start_min`` at
    its start; a maintenance shift produces nothing. Time after the last shift of a
    day (when the shifts do not fill 24 h) is idle.
    """

    # assumed: longwall practice of 18 h production and 6 h maintenance a day
    shifts: str = "PPPM"  # one letter per shift of the day: P produces, M maintenance
    shift_h: float = 6.0  # assumed: four 6 h shifts fill the day
    shift_change_min: float = 15.0  # assumed: handover at the face
    travel_min: float = 30.0  # assumed: man-riding from the portal to the face
    pre_start_min: float = 15.0  # assumed: gas test, machine and roof checks
    stoppages: tuple[PlannedStoppage, ...] = ()


@dataclass(frozen=True)
class RobotDelay:
    """Random breakdowns of one robot kind (exponential MTBF and MTTR, in operating h)."""

    mtbf_h: float = 20.0  # assumed
    mttr_h: float = 0.5  # assumed


@dataclass(frozen=True)
class DelaysParams:
    """Random delays, seeded from the run's seed.

    A breakdown strikes a robot kind's task after an exponential operating time of mean
    ``mtbf_h`` and lasts an exponential ``mttr_h``. ``supplies`` is an operational
    delay: a bolting row waits for bolts and mesh brought by the shuttle, at an
    exponential interval of mean ``mtbf_h`` of bolting, for an exponential ``mttr_h``.
    """

    enabled: bool = False
    cutter: RobotDelay = field(default_factory=RobotDelay)
    conveyor: RobotDelay = field(default_factory=RobotDelay)
    tsr: RobotDelay = field(default_factory=RobotDelay)
    platform: RobotDelay = field(default_factory=RobotDelay)
    end_support: RobotDelay = field(default_factory=RobotDelay)
    supplies: RobotDelay = field(default_factory=RobotDelay)
    operational: OperationalDelays = field(default_factory=OperationalDelays)
    filler: LineDelay = field(default_factory=LineDelay)  # the filler, over its filling time


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the PettingZoo env's named reward terms."""

    advance: float = 1.0  # per metre of face advance: the KPI, the main term
    cut: float = 0.0  # per metre of mean cut depth (off: it duplicates advance)
    roof_exposure: float = -0.01  # per m²·h of unsupported roof (agents' timing sets it)
    gate_violation: float = -1.0  # per refused or invalid command
    fault: float = 0.0  # per fault event (off: random breakdowns are no agent's doing)
    drive_margin: float = 0.0  # per drive, times its safety margin (off: it pays per drive)


FAULT_KINDS = ("leak", "stall", "wet_floor", "soft_floor", "breakdown", "pan_joint")


@dataclass(frozen=True)
class FaultSpec:
    """One fault of a ``[[faults]]`` entry: what fails, where, and when.

    ``trigger = "time"`` fires at ``at_h``; ``"random"`` fires after an exponential time
    of mean ``mtbf_h``, drawn from the run's seed. Where: ``section`` and ``tsr`` (0 or 1
    within the section's group) and ``support`` for TSR faults; ``section`` for floor,
    platform and pan-joint faults; ``robot`` for a breakdown. All defaults are assumed.
    """

    kind: str = "leak"  # one of FAULT_KINDS
    trigger: str = "time"  # "time" or "random"
    at_h: float = 1.0  # when, for trigger "time"
    mtbf_h: float = 8.0  # mean time to the fault, for trigger "random"
    section: int = 0
    tsr: int = 0
    support: int = 2
    robot: str = "cutter"  # breakdown: a robot id such as cutter, group_3, platform_1
    leak_rate_pa_per_s: float = 200.0  # leak: base pressure lost per second
    force_factor: float = 0.5  # stall: fraction of the cylinder's force that remains
    friction_factor: float = 0.8  # wet floor: fs and fd are scaled by it
    p_max_factor: float = 0.8  # soft floor: p_max is scaled by it
    mttr_h: float = 0.5  # repair time: hose, cylinder, robot or pan joint


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file."""

    name: str = "scenario"
    face: FaceParams = field(default_factory=FaceParams)
    robots: RobotsParams = field(default_factory=RobotsParams)
    transport: TransportParams = field(default_factory=TransportParams)
    hydraulics: HydraulicsParams = field(default_factory=HydraulicsParams)
    strategy: StrategyParams = field(default_factory=StrategyParams)
    run: RunParams = field(default_factory=RunParams)
    delays: DelaysParams = field(default_factory=DelaysParams)
    roster: RosterParams = field(default_factory=RosterParams)
    reward: RewardWeights = field(default_factory=RewardWeights)
    faults: tuple[FaultSpec, ...] = ()
    panel: Panel | None = None  # [panel]: the advance to mine and its ground zones
    #: The ``[uncertainty]`` table: assumed values' ranges (facesim.scenario.uncertainty).
    uncertainty: tuple[Uncertain, ...] = ()

    def with_overrides(self, overrides: Mapping[str, Any]) -> Scenario:
        """A copy with dotted-path overrides (``{"face.length_m": 20}``), validated like a file."""
        from facesim.scenario.loader import with_overrides  # the loader imports this module

        return with_overrides(self, overrides)

    def __hash__(self) -> int:
        """The fields' hash, worked out once: a scenario keys the caches that every run
        of it reads (the ground's stretches at every cut gate, the cycle graphs, the
        gates' model), and hashing its nested tables each time cost ~3 % of a run."""
        cached = self.__dict__.get("_hash")
        if cached is None:
            cached = hash(tuple(getattr(self, f) for f in self.__dataclass_fields__))
            object.__setattr__(self, "_hash", cached)
        return cached

    def __getstate__(self) -> dict[str, Any]:
        """The fields without the cached hash, which another process works out anew
        (a str's hash differs between processes)."""
        return {k: v for k, v in self.__dict__.items() if k != "_hash"}
