"""The paper's figures: Fig. 3 (wheeled dA with a gait), Fig. 4 (learned gaits), Fig. 5 (swimmer dA
contours with two learned gaits), and the t_interval learning curves. Matplotlib, Agg backend, each
figure saved as PNG and PDF (atomically)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..common.plotting import plt, save  # noqa: F401  (plt: the figures' pyplot)

COMPONENTS = ("x", "y", r"\theta")


def _closed(loop: np.ndarray) -> np.ndarray:
    return np.vstack([loop, loop[:1]])


def _draw_loop(ax, loop, color, label):
    closed = _closed(loop)
    ax.plot(closed[:, 0], closed[:, 1], "-o", color=color, lw=2, ms=3, label=label)
    middle = len(loop) // 2
    ax.annotate(
        "",
        xy=closed[middle + 1],
        xytext=closed[middle],
        arrowprops={"arrowstyle": "->", "color": color, "lw": 2},
    )


def fig3_wheeled_exterior_derivative(robot, loops, path_stem: Path, c: float = 1.0):
    """Fig. 3: x and theta components of the wheeled robot's dA over the joint box, shown as
    (1/c) arctan(c dA) so the singular corner stays visible, with gaits on top. `loops` holds
    (label, joint-space polygon, colour), or is one learned polygon (or None)."""
    if loops is None:
        loops = []
    elif isinstance(loops, np.ndarray):
        loops = [("learned forward gait", loops, "tab:orange")]
    a1, a2, dA = robot.exterior_derivative_grid(201)
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 3.2), constrained_layout=True)
    for ax, component in zip(axes, (0, 2)):
        values = np.arctan(c * dA[..., component]) / c
        bound = np.nanmax(np.abs(values))
        # rasterized: in the PDF the 201 x 201 cells are one image (the axes, contours and gaits stay
        # vector), not 40 000 paths that take seconds to write and to open
        mesh = ax.pcolormesh(
            a1, a2, values, cmap="RdBu_r", vmin=-bound, vmax=bound, shading="auto", rasterized=True
        )
        ax.contour(a1, a2, values, levels=9, colors="k", linewidths=0.4)
        label = rf"$\arctan(c\, dA_{COMPONENTS[component]})/c$ (c = {c:g})"
        fig.colorbar(mesh, ax=ax, label=label)
        for name, loop, color in loops:
            _draw_loop(ax, loop, color, name)
        _round_ticks(ax, a1, a2)
        ax.set_xlabel(r"$\alpha_1$ (rad)")
        ax.set_ylabel(r"$\alpha_2$ (rad)")
        ax.set_title(rf"wheeled robot: $dA_{COMPONENTS[component]}$")
        ax.set_aspect("equal")
    if loops:
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=len(loops))
    return save(fig, path_stem)


def _round_ticks(ax, a1, a2) -> None:
    """Joint-angle axes ticked at multiples of pi/4 inside the plotted range."""
    ticks = np.arange(-4, 5) * np.pi / 4
    names = {
        -4: r"$-\pi$",
        -3: r"$-3\pi/4$",
        -2: r"$-\pi/2$",
        -1: r"$-\pi/4$",
        0: "0",
        1: r"$\pi/4$",
        2: r"$\pi/2$",
        3: r"$3\pi/4$",
        4: r"$\pi$",
    }
    for axis, values in ((ax.xaxis, a1), (ax.yaxis, a2)):
        inside = [
            (t, names[int(round(t / (np.pi / 4)))])
            for t in ticks
            if np.min(values) - 1e-9 <= t <= np.max(values) + 1e-9
        ]
        axis.set_ticks([t for t, _ in inside], [n for _, n in inside])


def fig4_gaits(panels: list[tuple[str, dict]], path_stem: Path):
    """Fig. 4: each learned gait as joint angles (top) and the pose against time (bottom: x and y in
    link lengths on the left axis, theta in rad on the right). `panels` holds (title, rollout) with
    rollout arrays t, alpha (n, j), x, y, theta. One legend for all panels, below them."""
    fig, axes = plt.subplots(
        2, len(panels), figsize=(3.0 * len(panels), 4.6), sharex="col", squeeze=False, constrained_layout=True
    )
    handles = []
    for col, (title, rollout) in enumerate(panels):
        top, bottom = axes[0, col], axes[1, col]
        angle = bottom.twinx()
        lines = [
            top.plot(rollout["t"], rollout["alpha"][:, j], label=rf"$\alpha_{j + 1}$ (rad)")[0]
            for j in range(rollout["alpha"].shape[1])
        ]
        lines += [
            bottom.plot(rollout["t"], rollout[key], label=f"{key} (length)", color=color)[0]
            for key, color in (("x", "tab:green"), ("y", "tab:red"))
        ]
        lines += angle.plot(
            rollout["t"], rollout["theta"], label=r"$\theta$ (rad)", color="tab:purple", ls="--"
        )
        top.set_title(title)
        bottom.set_xlabel("time (s)")
        angle.tick_params(axis="y", labelcolor="tab:purple")
        if col == 0:
            top.set_ylabel("joint angles (rad)")
            bottom.set_ylabel("x, y (link lengths)")
            handles = lines
        if col == len(panels) - 1:
            angle.set_ylabel(r"$\theta$ (rad)", color="tab:purple")
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center", ncol=len(handles))
    return save(fig, path_stem)


def fig5_swimmer_contours(robot, loops: list[tuple[str, np.ndarray, str]], path_stem: Path):
    """Fig. 5: contour plots of the swimmer's dA (x, y, theta) with learned forward gaits overlaid.
    `loops` holds (label, joint-space polygon, colour)."""
    a1, a2, dA = robot.exterior_derivative_grid(161)
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.3), constrained_layout=True)
    for component, ax in enumerate(axes):
        values = dA[..., component]
        bound = np.max(np.abs(values))
        filled = ax.contourf(a1, a2, values, levels=np.linspace(-bound, bound, 17), cmap="RdBu_r")
        ax.contour(a1, a2, values, levels=np.linspace(-bound, bound, 17), colors="k", linewidths=0.3)
        fig.colorbar(filled, ax=ax, label=rf"$dA_{COMPONENTS[component]}$")
        for label, loop, color in loops:
            _draw_loop(ax, loop, color, label)
        _round_ticks(ax, a1, a2)
        ax.set_title(rf"swimmer: $dA_{COMPONENTS[component]}$")
        ax.set_xlabel(r"$\alpha_1$ (rad)")
        ax.set_aspect("equal")
    axes[0].set_ylabel(r"$\alpha_2$ (rad)")
    if loops:
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=len(loops))
    return save(fig, path_stem)


def learning_curves(
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    target: float | None,
    ylabel: str,
    path_stem: Path,
    title: str,
):
    """Mean evaluation displacement against iterations, one line per setting (shaded: min to max
    over seeds); `curves` maps label -> (iterations (n,), values (seeds, n))."""
    fig, ax = plt.subplots(figsize=(5.5, 3.4), constrained_layout=True)
    for label, (iterations, values) in curves.items():
        (line,) = ax.plot(iterations, values.mean(axis=0), label=label)
        ax.fill_between(
            iterations, values.min(axis=0), values.max(axis=0), color=line.get_color(), alpha=0.15
        )
    if target is not None:
        ax.axhline(target, color="k", ls="--", lw=0.8, label="90% of the best run")
    ax.set_xlabel("training iterations")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend()
    return save(fig, path_stem)


def varying_labels(tags: list[str]) -> dict[str, str]:
    """Legend labels for a sweep's jobs: a tag made of Hydra's `key=value,key=value` overrides is
    shown by the keys whose values vary across `tags` only (named configurations keep their name)."""

    def items(tag: str) -> dict[str, str] | None:
        parts = [p.split("=", 1) for p in tag.split(",")]
        return dict(parts) if all(len(p) == 2 for p in parts) else None

    parsed = {t: items(t) for t in tags}
    keys = {k for d in parsed.values() if d for k in d}
    varying = sorted(k for k in keys if len({(d or {}).get(k) for d in parsed.values() if d}) > 1)
    labels = {}
    for tag, d in parsed.items():
        shown = ",".join(f"{k}={d[k]}" for k in varying if k in d) if d else ""
        labels[tag] = shown or tag
    return labels


def performance_profile(scores: dict[str, list[list[float]]], path_stem: Path, top: int = 10):
    """Agarwal et al.'s performance profile: the share of runs (every task and seed) whose score
    exceeds tau, against tau, one line per configuration (the `top` best by area under the curve)."""
    taus = np.linspace(0.0, 1.2, 121)
    profiles = {}
    for tag, groups in scores.items():
        pooled = np.concatenate([np.asarray(g, dtype=float) for g in groups if len(g)] or [np.array([])])
        if len(pooled):
            profiles[tag] = (pooled[None, :] > taus[:, None]).mean(axis=1)
    chosen = sorted(profiles, key=lambda t: -profiles[t].sum())[:top]
    if not chosen:  # no job has a score yet (an interrupted sweep)
        return None
    labels = varying_labels(list(scores))
    fig, ax = plt.subplots(figsize=(6.0, 3.8), constrained_layout=True)
    for tag in chosen:
        ax.plot(taus, profiles[tag], label=labels[tag])
    ax.axvline(0.9, color="k", ls=":", lw=0.8)
    ax.set_xlabel(r"score $\tau$ (fraction of the optimal policy's displacement)")
    ax.set_ylabel(r"share of runs with score $> \tau$")
    ax.set_ylim(0, 1.02)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    return save(fig, path_stem)[0]


def study_curves(cells_by_tag: dict, path_stem: Path, top: int = 6):
    """IQM of the score over every task and seed against training iterations, per configuration."""
    from scipy import stats

    curves = {}
    for tag, cells in cells_by_tag.items():
        rows = [c for cell in cells for c in cell.curves if len(c)]
        lengths = {len(r) for r in rows}
        if rows and len(lengths) == 1:
            iterations = next(cell.iterations for cell in cells if cell.curves)
            curves[tag] = (np.asarray(iterations), stats.trim_mean(np.asarray(rows), 0.25, axis=0))
    if not curves:
        return None
    chosen = sorted(curves, key=lambda t: -curves[t][1][-1])[:top]
    labels = varying_labels(list(cells_by_tag))
    fig, ax = plt.subplots(figsize=(6.0, 3.6), constrained_layout=True)
    for tag in chosen:
        ax.plot(*curves[tag], label=labels[tag])
    ax.axhline(0.9, color="k", ls=":", lw=0.8)
    ax.set_xlabel("training iterations")
    ax.set_ylabel("IQM fraction of the optimal policy")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    return save(fig, path_stem)[0]


def share_curves(cells: list, path_stem: Path, level: float, budget: int):
    """Per robot x task, the share of seeds at >= `level` of the optimum against training iterations,
    one line per configuration, the goal's budget of iterations marked (the sample-efficiency report)."""
    tasks = list(dict.fromkeys((c.robot, c.task) for c in cells if c.curves))
    if not tasks:
        return None
    columns = min(4, len(tasks))
    rows = -(-len(tasks) // columns)
    fig, axes = plt.subplots(
        rows, columns, figsize=(2.6 * columns, 2.2 * rows), squeeze=False, constrained_layout=True
    )
    for ax, (robot, task) in zip(axes.flat, tasks):
        for cell in (c for c in cells if (c.robot, c.task) == (robot, task) and c.curves):
            width = min(len(curve) for curve in cell.curves)
            values = np.asarray([curve[:width] for curve in cell.curves])
            ax.plot(cell.iterations[:width], np.mean(values >= level, axis=0), label=cell.tag)
        ax.axhline(level, color="k", ls=":", lw=0.8)
        ax.axvline(budget, color="0.5", ls="--", lw=0.8)
        ax.set_title(f"{robot} {task}")
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("iterations")
    for ax in axes.flat[len(tasks) :]:
        ax.set_visible(False)
    axes[0, 0].set_ylabel(f"share of seeds >= {level}")
    axes[0, 0].legend(fontsize=6)
    return save(fig, path_stem)[0]


def _draw_bodies(ax, robot, rollout: dict, every: int, color) -> None:
    """The robot's links at every `every`-th action of a rollout, later ones darker, and the path
    of its reference frame."""
    ax.plot(rollout["x"], rollout["y"], color="0.6", lw=0.8)
    moments = range(0, len(rollout["t"]), every)
    half = robot.link_length / 2.0
    for n, i in enumerate(moments):
        pose = np.array([rollout["x"][i], rollout["y"][i], rollout["theta"][i]])
        links = robot.link_poses(pose, rollout["alpha"][i])
        direction = np.stack([np.cos(links[:, 2]), np.sin(links[:, 2])], axis=-1)
        ends = np.stack([links[:, :2] - half * direction, links[:, :2] + half * direction], axis=1)
        shade = 0.25 + 0.75 * (n + 1) / len(moments)
        for segment in ends:
            ax.plot(segment[:, 0], segment[:, 1], color=color, alpha=shade, lw=2.5, solid_capstyle="round")
    ax.set_aspect("equal")


def body_gaits(panels: list[tuple[str, object, dict]], path_stem: Path, actions: int = 16):
    """Learned gaits of any number of links: per panel (title, robot, rollout) the joint angles over
    the first `actions` actions (top) and the robot drawn along the whole rollout (bottom)."""
    fig, axes = plt.subplots(
        2, len(panels), figsize=(3.2 * len(panels), 6.0), squeeze=False, constrained_layout=True
    )
    for col, (title, robot, rollout) in enumerate(panels):
        top, bottom = axes[0, col], axes[1, col]
        stop = min(actions + 1, len(rollout["t"]))
        for j in range(rollout["alpha"].shape[1]):
            top.step(
                rollout["t"][:stop], rollout["alpha"][:stop, j], where="post", label=rf"$\alpha_{j + 1}$"
            )
        top.set_title(title)
        top.set_xlabel("time (s)")
        top.legend(loc="upper right", ncol=2)
        every = max(1, len(rollout["t"]) // 12)
        _draw_bodies(bottom, robot, rollout, every, "tab:blue")
        bottom.set_xlabel("x (length)")
        if col == 0:
            top.set_ylabel("joint angles (rad)")
            bottom.set_ylabel("y (length)")
    return save(fig, path_stem)
