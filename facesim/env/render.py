"""A plan-view picture of the face, drawn with numpy only (no window, no pygame).

The face runs left to right along the image; the coal is at the top and the face
advances upwards. The view follows the face: it keeps the supports and the cut in frame.
"""

from __future__ import annotations

import numpy as np

from facesim.sim import Simulation, face_advance_m

HEIGHT_PX = 240
WIDTH_PX = 640
VIEW_DEPTH_M = 12.0
COAL = (30, 30, 30)
CUT_FLOOR = (125, 115, 95)
OPEN_ROOF = (190, 60, 50)
CONVEYOR = (235, 145, 30)
SUPPORT_1 = (60, 110, 220)
SUPPORT_2 = (70, 190, 220)
MOVING = (250, 250, 250)
PLATFORM = (70, 170, 70)
CUTTER = (250, 220, 40)
END_SUPPORT = (160, 90, 200)


class PlanView:
    """Draws a Simulation's face in plan view."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        lay = sim.layout
        self.px_per_m_y = WIDTH_PX / lay.face_length_m
        self.px_per_m_x = HEIGHT_PX / VIEW_DEPTH_M

    def _cols(self, y0_m: float, y1_m: float) -> slice:
        return slice(int(round(y0_m * self.px_per_m_y)), int(round(y1_m * self.px_per_m_y)))

    def _tsr_cols(self, tsr: int) -> slice:
        y = self.sim.layout.tsr_y_m[tsr]
        half = 0.45 * self.sim.layout.tsr_width_m
        return self._cols(y - half, y + half)

    def _rows(self, top_m: float, x0_m: float, x1_m: float) -> slice:
        """Rows of x in [x0, x1] (m) when the image's top edge is at x = top."""
        r0 = int(round((top_m - x1_m) * self.px_per_m_x))
        r1 = int(round((top_m - x0_m) * self.px_per_m_x))
        return slice(min(max(r0, 0), HEIGHT_PX), min(max(r1, 0), HEIGHT_PX))

    def draw(self) -> np.ndarray:
        """The current picture, (HEIGHT_PX, WIDTH_PX, 3) uint8."""
        sim = self.sim
        lay = sim.layout
        st = sim.state
        img = np.empty((HEIGHT_PX, WIDTH_PX, 3), np.uint8)
        img[:] = COAL
        top = max(st.cut_depth_m) + 1.5
        moving = {
            (lay.tsrs_of_section(t.section)[t.tsr], t.support) for t in sim.running if t.support
        }
        for s in range(lay.n_sections):
            y0, y1 = lay.section_y_start_m[s], lay.section_y_end_m[s]
            cut = st.cut_depth_m[s]
            img[self._rows(top, top - VIEW_DEPTH_M, cut), self._cols(y0, y1)] = CUT_FLOOR
            tsrs = lay.tsrs_of_section(s)
            for tsr in tsrs:  # cut roof not yet under support 1, beneath the conveyor
                s1 = st.support_x_m[tsr][0]
                if cut > s1 + 1e-9:
                    img[self._rows(top, s1, cut), self._tsr_cols(tsr)] = OPEN_ROOF
            conv_x = lay.conveyor_x_m + st.conveyor_offset_m[s]
            half = lay.pan_width_m / 2
            img[self._rows(top, conv_x - half, conv_x + half), self._cols(y0, y1)] = CONVEYOR
            for tsr in tsrs:
                s1, s2 = st.support_x_m[tsr]
                for support, x0, length, colour in (
                    (1, lay.support_1_x_m + s1, lay.support_1_base_length_m, SUPPORT_1),
                    (2, lay.support_2_x_m + s2, lay.support_2_base_length_m, SUPPORT_2),
                ):
                    shade = MOVING if (tsr, support) in moving else colour
                    rows = self._rows(top, x0 - length / 2, x0 + length / 2)
                    img[rows, self._tsr_cols(tsr)] = shade
            plat_x = lay.platform_x_m + min(st.support_x_m[t][1] for t in tsrs)
            rows = self._rows(top, plat_x - lay.platform_length_m / 2, plat_x)
            img[rows, self._cols(y0 + 0.3, y1 - 0.3)] = PLATFORM
        adv = face_advance_m(sim)
        rows = self._rows(top, lay.support_2_x_m + adv, lay.conveyor_x_m + adv)
        for y0, y1 in zip(lay.end_support_y_start_m, lay.end_support_y_end_m, strict=True):
            img[rows, self._cols(y0, y1)] = END_SUPPORT
        cutter_x = st.cut_depth_m[max(st.cutter_section, 0)]
        y = st.cutter_y_m
        img[self._rows(top, cutter_x - 0.6, cutter_x + 0.4), self._cols(y - 0.8, y + 0.8)] = CUTTER
        return img
