"""Rollout animations: the links moving, the trail of the reference frame, time and displacement in
the corner. The frames are blitted on matplotlib's Agg canvas and written by Pillow (it comes with
matplotlib); an MP4 beside the GIF (matplotlib.animation) where ffmpeg is on the PATH."""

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
    marked = [] if marks is None else ax.plot(marks[:, 0], marks[:, 1], "x", color="tab:red", ms=8, mew=2)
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
        return [trail, *marked, *segments, label]  # blitted in this order: the marks over the trail

    return fig, ax, label, draw


def rollout_frames(fig, draw, count: int):
    """The frames of an animation figure as RGB arrays, drawn by blitting: the still parts (axes,
    ticks, labels, title) are drawn once, and each frame restores them and draws only what draw(i)
    returns. One full draw for the whole animation instead of two or three a frame, so a 50-frame
    GIF takes a fraction of a second rather than seconds."""
    canvas = fig.canvas
    moving = draw(0)
    for artist in moving:
        artist.set_animated(True)  # left out of the full draw: the background is what stays still
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    for i in range(count):
        canvas.restore_region(background)
        for artist in draw(i):
            fig.draw_artist(artist)
        yield np.asarray(canvas.buffer_rgba())[..., :3].copy()


def write_gif(path: Path, frames: list[np.ndarray], fps: int) -> None:
    """An animated GIF of RGB frames, looping, with Pillow. One palette for every frame, taken from
    the first, middle and last frames together: the figure has few colours, and mapping each frame
    onto a shared palette is ten times faster than choosing a palette per frame."""
    from PIL import Image

    sample = np.concatenate([frames[0], frames[len(frames) // 2], frames[-1]], axis=0)
    palette = Image.fromarray(sample).quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    images[0].save(
        path, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0
    )


def write_rollout_animation(
    path: Path, robot, rollout: dict, seed_index: int, title: str, fps: int = 8, marks=None
) -> list[Path]:
    """rollout.gif (and rollout.mp4 with ffmpeg) of one seed of a rollout (evaluation.rollout's arrays);
    `marks` (M, 2): points drawn on the plane (navigation's waypoints), kept in view."""
    import matplotlib.pyplot as plt

    fig, _, _, draw = animation_figure(robot, rollout, seed_index, title, marks)
    poses_count = len(rollout["x"][seed_index])
    frames = list(rollout_frames(fig, draw, poses_count))
    written = []
    atomic_write(path, lambda tmp: write_gif(tmp, frames, fps))
    written.append(path)
    if shutil.which("ffmpeg"):
        from matplotlib import animation

        for artist in draw(0):
            artist.set_animated(False)
        movie = animation.FuncAnimation(fig, draw, frames=poses_count, blit=False)
        mp4 = path.with_suffix(".mp4")
        atomic_write(mp4, lambda tmp: movie.save(str(tmp), writer=animation.FFMpegWriter(fps=fps)))
        written.append(mp4)
    plt.close(fig)
    return written
