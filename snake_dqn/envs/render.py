"""Drawing a robot and the path of its reference frame, as an RGB array (env.render)."""

from __future__ import annotations

import numpy as np


def draw_robot(robot, pose, alpha, path: np.ndarray, size_px: int = 400) -> np.ndarray:
    """An (size_px, size_px, 3) uint8 image: links as thick segments, the path so far as a thin line."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    links = robot.link_poses(pose, alpha)
    half = robot.link_length / 2.0
    direction = np.stack([np.cos(links[:, 2]), np.sin(links[:, 2])], axis=-1)
    starts, ends = links[:, :2] - half * direction, links[:, :2] + half * direction
    figure = Figure(figsize=(4, 4), dpi=size_px / 4)
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_axes((0, 0, 1, 1))
    if len(path) > 1:
        ax.plot(path[:, 0], path[:, 1], color="0.6", lw=1)
    for start, end in zip(starts, ends):
        ax.plot([start[0], end[0]], [start[1], end[1]], color="tab:blue", lw=6, solid_capstyle="round")
    ax.plot(links[:, 0], links[:, 1], "o", color="k", ms=4)
    reach = robot.n_links * robot.link_length
    centre = links[:, :2].mean(axis=0)
    ax.set_xlim(centre[0] - reach, centre[0] + reach)
    ax.set_ylim(centre[1] - reach, centre[1] + reach)
    ax.set_aspect("equal")
    ax.axis("off")
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
