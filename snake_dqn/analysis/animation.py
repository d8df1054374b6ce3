"""Rollout animations: the links moving, the trail of the reference frame, time and displacement in
the corner. matplotlib.animation with its Pillow writer (Pillow comes with matplotlib); an MP4 beside
the GIF where ffmpeg is on the PATH."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..common.files import atomic_write


def animation_figure(robot, rollout: dict, seed_index: int, title: str, marks=None):
    """The animation's figure: the plane (axes), the text line under it, and draw(i) for frame i.
    Returns (fig, ax, label, draw)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = seed_index
    poses = np.stack([rollout["x"][k], rollout["y"][k], rollout["theta"][k]], axis=-1)
    alphas = rollout["alpha"][k]
    links = robot.link_poses(poses, alphas)  # (n + 1, n_links, 3)
    half = robot.link_length / 2.0
    direction = np.stack([np.cos(links[..., 2]), np.sin(links[..., 2])], axis=-1)
    starts, ends = links[..., :2] - half * direction, links[..., :2] + half * direction
    reach = robot.n_links * robot.link_length / 2.0
    low = np.minimum(starts.min(axis=(0, 1)), ends.min(axis=(0, 1))) - 0.5
    high = np.maximum(starts.max(axis=(0, 1)), ends.max(axis=(0, 1))) + 0.5
    if marks is not None:
        marks = np.asarray(marks, dtype=float)
        low, high = np.minimum(low, marks.min(axis=0) - 1.0), np.maximum(high, marks.max(axis=0) + 1.0)
    # The text (time and displacement) sits in its own panel under the plane, never over the path.
    aspect = max(0.4, (high[1] - low[1]) / max(high[0] - low[0], reach))
    fig, (ax, panel) = plt.subplots(
        2, 1, figsize=(5, 5 * aspect + 0.7), gridspec_kw={"height_ratios": [5 * aspect, 0.7]}
    )
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (length)")
    ax.set_ylabel("y (length)")
    panel.axis("off")
    (trail,) = ax.plot([], [], color="0.6", lw=1)
    if marks is not None:
        ax.plot(marks[:, 0], marks[:, 1], "x", color="tab:red", ms=8, mew=2)
    segments = [
        ax.plot([], [], color="tab:blue", lw=5, solid_capstyle="round")[0] for _ in range(robot.n_links)
    ]
    label = panel.text(0.0, 0.5, "", transform=panel.transAxes, va="center", fontsize=8, family="monospace")
    fig.tight_layout()

    def draw(i):
        trail.set_data(poses[: i + 1, 0], poses[: i + 1, 1])
        for j, segment in enumerate(segments):
            segment.set_data([starts[i, j, 0], ends[i, j, 0]], [starts[i, j, 1], ends[i, j, 1]])
        d = poses[i] - poses[0]
        label.set_text(
            f"t = {rollout['t'][i]:6.1f} s   dx = {d[0]:7.2f}  dy = {d[1]:7.2f}  dtheta = {d[2]:6.2f} rad"
        )
        return [trail, *segments, label]

    return fig, ax, label, draw


def write_rollout_animation(
    path: Path, robot, rollout: dict, seed_index: int, title: str, fps: int = 8, marks=None
) -> list[Path]:
    """rollout.gif (and rollout.mp4 with ffmpeg) of one seed of a rollout (evaluation.rollout's arrays);
    `marks` (M, 2): points drawn on the plane (navigation's waypoints), kept in view."""
    from matplotlib import animation

    fig, _, _, draw = animation_figure(robot, rollout, seed_index, title, marks)
    poses_count = len(rollout["x"][seed_index])
    movie = animation.FuncAnimation(fig, draw, frames=poses_count, blit=False)
    written = []
    atomic_write(path, lambda tmp: movie.save(str(tmp), writer=animation.PillowWriter(fps=fps)))
    written.append(path)
    if shutil.which("ffmpeg"):
        mp4 = path.with_suffix(".mp4")
        atomic_write(mp4, lambda tmp: movie.save(str(tmp), writer=animation.FFMpegWriter(fps=fps)))
        written.append(mp4)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return written
