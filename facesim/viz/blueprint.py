"""The default Rerun blueprint of a recording, and the KPI page, built in code."""

from __future__ import annotations

from typing import Any

import rerun.blueprint as rrb


def kpi_markdown(kpis: dict[str, Any]) -> str:
    """The KPI dictionary as a markdown table, nested keys dotted."""
    rows: list[tuple[str, Any]] = []

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict):
            for key, sub in value.items():
                walk(f"{prefix}.{key}" if prefix else str(key), sub)
        else:
            rows.append((prefix, value))

    walk("", kpis)
    lines = ["# KPIs", "", "| KPI | value |", "|---|---|"]
    lines += [
        f"| {key} | {value:.6g} |" if isinstance(value, float) else f"| {key} | {value} |"
        for key, value in rows
    ]
    return "\n".join(lines) + "\n"


def default_blueprint(n_tsrs: int) -> rrb.Blueprint:
    """Plan view and event log on the left; per-TSR force panels, states, graph on the right."""
    tsr_tabs = [
        rrb.Vertical(
            rrb.TimeSeriesView(origin=f"tsr/{j}/force_kn", name=f"TSR {j} cylinder force (kN)"),
            rrb.TimeSeriesView(origin=f"tsr/{j}/pressure_mpa", name=f"TSR {j} pressures (MPa)"),
            rrb.TimeSeriesView(origin=f"tsr/{j}/friction_margin", name=f"TSR {j} friction margin"),
            name=f"TSR {j}",
        )
        for j in range(n_tsrs)
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(origin="face", name="plan view"),
                rrb.TextLogView(origin="events", name="events"),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.Tabs(*tsr_tabs, name="forces"),
                rrb.Tabs(
                    rrb.StateTimelineView(origin="robots", name="robot states"),
                    rrb.TimeSeriesView(origin="roof", name="unsupported roof"),
                    rrb.GraphView(origin="tasks", name="task graph"),
                    rrb.TextDocumentView(origin="kpis", name="KPIs"),
                    rrb.TextDocumentView(origin="about", name="about this recording"),
                ),
                row_shares=[3, 2],
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="sim_time"),
        collapse_panels=False,
    )
