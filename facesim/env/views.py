"""What the env shows of the face: the agents' observations, the global state, the
plan view (drawn or streamed to Rerun) and the KPIs so far.

A mixin of FaceParallelEnv (facesim.env.face_env), which holds the attributes it reads.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium
import numpy as np

from facesim.env.observe import Observer
from facesim.env.render import PlanView
from facesim.plan.tasks import Task
from facesim.sim import Simulation, face_advance_m

if TYPE_CHECKING:
    from facesim.viz.live import LiveView


class FaceViews:
    """The env's observations, state, rendering and KPIs (a mixin of FaceParallelEnv)."""

    sim: Simulation
    agents: list[str]
    possible_agents: list[str]
    flatten_observations: bool
    observation_key: str
    _observer: Observer
    _first_ready: list[tuple[Task, str | None] | None]  # CommandOffers's
    _masks: np.ndarray
    _plan_view: PlanView | None
    _live: LiveView | None

    def _observations(self) -> dict[str, Any]:
        rows = self._observer.observations(self._first_ready)
        # Agents end together, so live agents are all of them, in the rows' order.
        if self.flatten_observations:
            return dict(zip(self.agents, rows, strict=True))
        key = self.observation_key
        return {
            a: {key: obs, "action_mask": mask}
            for a, obs, mask in zip(self.agents, rows, self._masks.copy(), strict=True)
        }

    # -- state, render, KPIs ------------------------------------------------------
    def state(self) -> np.ndarray:
        """The global state vector (layout in Observer.state)."""
        return self._observer.state()

    def render(self) -> np.ndarray | None:
        """The plan view: an (H, W, 3) uint8 array in "rgb_array" mode; in "human" mode,
        streamed to the Rerun viewer with the face advance, returning None."""
        if self._plan_view is None:
            gymnasium.logger.warn("render() without a render_mode draws nothing")
            return None
        picture = self._plan_view.draw()
        if self._live is None:
            return picture
        sim = self.sim
        figures = {
            "face_advance_m": face_advance_m(sim),
            "open_roof_m2": sim.exposure.area_m2,
        }
        self._live.log(sim.t, picture, figures)
        return None

    def close(self) -> None:
        """End the Rerun stream of "human" mode, if one is open."""
        if self._live is not None:
            self._live.close()
            self._live = None

    def kpis(self) -> dict[str, Any]:
        """The run's KPIs so far, as ``facesim run`` reports them."""
        from facesim.kpi import compute_kpis

        return compute_kpis(self.sim)
