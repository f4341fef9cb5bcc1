"""Frames of the VTS drive: pendulum, drive disc, spring coloured by stiffness, reference ghost."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw

if TYPE_CHECKING:
    from ..params import VTSParams


SIZE = 400


class Renderer:
    """Draws 400x400 RGB frames; `human=True` also shows them in a matplotlib window."""

    def __init__(self, params: VTSParams, human: bool = False) -> None:
        self.params = params
        self.human = human
        self._fig = None
        self._img = None

    def draw(self, state: np.ndarray, stiffness_nm_per_rad: float, q_ref_rad: float, time_s: float) -> np.ndarray:
        p = self.params
        img = Image.new("RGB", (SIZE, SIZE), (250, 250, 250))
        d = ImageDraw.Draw(img)
        pivot = (SIZE // 2, 120)
        length = 200
        # spring between the drive (left) and the link axis: colour from soft (blue) to stiff (red)
        span = p.stiffness_max_nm_per_rad - p.stiffness_min_nm_per_rad
        u = (stiffness_nm_per_rad - p.stiffness_min_nm_per_rad) / span
        u = min(max(u, 0.0), 1.0)
        colour = (int(40 + 200 * u), 60, int(240 - 200 * u))
        zig = [(60 + 10 * j, pivot[1] + (8 if j % 2 else -8)) for j in range(13)]
        d.line([(40, pivot[1])] + zig + [pivot], fill=colour, width=4)
        # drive disc with a mark at the drive angle q_i
        q_i = float(state[2])
        d.ellipse([10, pivot[1] - 30, 70, pivot[1] + 30], outline=(30, 30, 30), width=3)
        d.line([(40, pivot[1]), (40 + 28 * math.sin(q_i), pivot[1] + 28 * math.cos(q_i))], fill=(30, 30, 30), width=3)
        # reference ghost and pendulum (q = 0 hangs straight down)
        for angle, fill, width in ((q_ref_rad, (170, 200, 170), 6), (float(state[0]), (20, 20, 20), 8)):
            end = (pivot[0] + length * math.sin(angle), pivot[1] + length * math.cos(angle))
            d.line([pivot, end], fill=fill, width=width)
            d.ellipse([end[0] - 18, end[1] - 18, end[0] + 18, end[1] + 18], fill=fill)
        d.ellipse([pivot[0] - 6, pivot[1] - 6, pivot[0] + 6, pivot[1] + 6], fill=(200, 40, 40))
        d.text((10, 10), f"t = {time_s:5.2f} s   k = {stiffness_nm_per_rad:6.1f} Nm/rad", fill=(0, 0, 0))
        d.text((10, 26), f"q_o = {math.degrees(float(state[0])):6.2f} deg   q_d = {math.degrees(q_ref_rad):6.2f} deg",
               fill=(0, 0, 0))
        frame = np.asarray(img, dtype=np.uint8)
        if self.human:
            self._show(frame)
        return frame

    def _show(self, frame):
        import matplotlib.pyplot as plt

        if self._fig is None:
            plt.ion()
            self._fig, ax = plt.subplots()
            ax.axis("off")
            self._img = ax.imshow(frame)
        else:
            self._img.set_data(frame)
        self._fig.canvas.draw_idle()
        plt.pause(0.001)

    def close(self) -> None:
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None
