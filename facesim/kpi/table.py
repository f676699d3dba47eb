"""The KPI table that `facesim run` prints (display units)."""

from __future__ import annotations

from typing import Any


def format_kpis(kpis: dict[str, Any]) -> str:
    """A planner's summary of a run's KPIs."""
    util = kpis["utilisation"]
    groups = [v for k, v in util.items() if k.startswith("group_")]
    platforms = [v for k, v in util.items() if k.startswith("platform_")]
    refusals = {k: v for k, v in kpis["gate_refusals"].items() if k != "total"}
    limit = kpis["cylinder_force_limit_n"]
    margin = kpis["friction_margin_min"]
    cycle_mean = kpis["cycle_time_s_mean"]
    rows = [
        (
            "scenario",
            f"{kpis['scenario']} ({kpis['strategy']}, {kpis['fidelity']}, seed {kpis['seed']})",
        ),
        ("simulated", f"{kpis['sim_time_s'] / 3600:.2f} h"),
        (
            "advance",
            f"{kpis['advance_m_per_h']:.3f} m/h, {kpis['advance_m_per_shift']:.2f} "
            f"m/shift, {kpis['advance_m_per_day']:.2f} m/day",
        ),
        (
            "cycles",
            f"{kpis['cycles']}, mean "
            + ("-" if cycle_mean is None else f"{cycle_mean / 60:.1f} min")
            + (
                ""
                if kpis["cycle_time_s_std"] is None
                else f" (std {kpis['cycle_time_s_std'] / 60:.1f} min)"
            ),
        ),
        ("coal", f"{kpis['coal_t_per_shift']:.0f} t/shift"),
        (
            "utilisation",
            f"cutter {util['cutter']:.0%}, TSR groups "
            f"{sum(groups) / max(len(groups), 1):.0%}, platforms "
            f"{sum(platforms) / max(len(platforms), 1):.0%}",
        ),
        ("busiest robot", kpis["bottleneck"]["busiest_robot"]),
        (
            "roof exposure",
            f"max {kpis['roof_exposure_max_m2']:.1f} m², longest "
            f"{kpis['roof_exposure_max_s'] / 60:.1f} min, total "
            f"{kpis['roof_exposure_total_m2s'] / 3600:.1f} m²·h",
        ),
        (
            "cylinder force",
            f"max {kpis['cylinder_force_max_n'] / 1e3:.1f} kN"
            + ("" if limit is None else f" of {limit / 1e3:.1f} kN limit"),
        ),
        ("friction margin", "-" if margin is None else f"min {margin:+.1%}"),
        (
            "gate refusals",
            f"{kpis['gate_refusals']['total']}"
            + (f" ({', '.join(f'{k} {v}' for k, v in refusals.items())})" if refusals else ""),
        ),
        ("faults", str(kpis["faults"])),
    ]
    if "wall_s" in kpis:
        rows.append(("wall time", f"{kpis['wall_s']:.2f} s"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)
