"""The robustness study: every seed of a saved run's greedy policy under each perturbation of
SWEEPS (snake_dqn.envs.perturb), as fractions of the exact robot's optimal policy.

    python -m snake_dqn.apps.robustness run_dirs=[RUN,...] out=results/robustness
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..analysis.oracle import Yardstick
from ..common.errors import UsageError
from ..common.files import write_csv
from ..common.plotting import plt, save
from ..common.statistics import iqm
from ..common.tables import markdown_table, write_markdown
from ..envs import perturb
from ..envs.perturb import Perturbation, perturbed_kwargs
from ..run.checkpoint import latency_of, load_checkpoint, load_network, trained_with_mask
from ..run.config import backend_kwargs
from ..run.evaluation import greedy_rollout
from .cli import parse_key_values, run_command

#: the table's opening line: the perturbation wrapper's own description
PERTURBATIONS = perturb.__doc__.split("\n\n")[1].strip()


#: each perturbation's values in the robustness study (the first is the exact robot)
SWEEPS = {
    "velocity_scale": [1.0, 0.5, 0.75, 0.9, 1.1, 1.25, 1.5],
    "velocity_noise": [0.0, 0.05, 0.1, 0.2, 0.4],
    "latency": [0, 1, 2],  # in actions (times t_interval)
    "angle_quantum": [0.0, math.radians(5), math.radians(10), math.radians(20)],
    "pose_noise": [0.0, 0.05, 0.1, 0.2, 0.4],
    "drag_ratio_error": [0.0, -0.5, -0.25, 0.25, 0.5, 1.0],
    "link_length_error": [0.0, -0.2, -0.1, 0.1, 0.2],
}


#: perturbations that change the robot itself, so that its optimal policy changes too
MODEL_MISMATCH = ("drag_ratio_error", "link_length_error")


def robustness_rows(run_dir) -> list[dict]:
    """Every seed of a saved run under every perturbation of SWEEPS: the evaluation's displacement as
    a fraction of the exact robot's optimal policy (its Yardstick) and, for a model mismatch, of the
    changed robot's own optimal policy."""
    checkpoint = load_checkpoint(run_dir)
    cfg = OmegaConf.create(checkpoint["config"])
    network, kwargs = load_network(checkpoint)
    duration = float(cfg.task.eval_duration)
    stick = Yardstick(kwargs, float(cfg.agent.gamma), duration)
    backend = backend_kwargs(cfg) if OmegaConf.select(cfg, "robot.backend") else None
    rows = []
    for name, values in SWEEPS.items():
        if name == "drag_ratio_error" and cfg.robot.name != "swimmer":
            continue
        for value in values:
            setting = value * float(cfg.robot.t_interval) if name == "latency" else value
            perturbation = Perturbation(**{name: setting})
            masked = trained_with_mask(cfg)
            rollout = greedy_rollout(
                network, kwargs, duration, masked, backend, perturbation, latency_of(cfg)
            )
            seeds = range(len(checkpoint["seeds"]))
            fractions = [stick.fraction(stick.progress(rollout, k)) for k in seeds]
            # a changed robot has its own optimum: the gait measured against that one as well
            changed = name in MODEL_MISMATCH and value != 0
            own = (
                Yardstick(perturbed_kwargs(kwargs, perturbation), float(cfg.agent.gamma), duration)
                if changed
                else stick
            )
            own_fractions = [own.fraction(own.progress(rollout, k)) for k in seeds]
            rows.append(
                {
                    "config": str(cfg.get("tag") or "default"),
                    "robot": cfg.robot.name,
                    "task": cfg.task.name,
                    "perturbation": name,
                    "value": value,
                    "seeds": len(fractions),
                    "iqm": iqm(fractions),
                    "share_0.9": float(np.mean(np.asarray(fractions) >= 0.9)),
                    "iqm_of_own_optimum": iqm(own_fractions),
                    "fractions": fractions,
                }
            )
    return rows


USAGE = """python -m snake_dqn.apps.robustness run_dirs=[RUN,...] [out=results/robustness]
Robustness curves: every seed of each run's greedy policy under each perturbation of
snake_dqn.apps.robustness.SWEEPS, as fractions of the exact robot's optimal policy:
robustness.md, .csv, .png."""


def _label(row: dict) -> str:
    return f"{row['config']}: {row['robot']} {row['task']}"


def _plot(rows: list[dict], path_stem) -> list:
    """One panel per perturbation; a colour per robot and task, a marker and line style per config."""
    names = list(dict.fromkeys(r["perturbation"] for r in rows))
    tasks = list(dict.fromkeys((r["robot"], r["task"]) for r in rows))
    configs = list(dict.fromkeys(r["config"] for r in rows))
    styles = [("o", "-"), ("s", "--"), ("^", "-."), ("D", (0, (5, 1, 1, 1, 1, 1)))]
    fig, axes = plt.subplots(
        1, len(names), figsize=(2.6 * len(names), 3.0), squeeze=False, constrained_layout=True
    )
    for ax, name in zip(axes[0], names):
        for label in dict.fromkeys(_label(r) for r in rows):
            mine = sorted(
                (r for r in rows if r["perturbation"] == name and _label(r) == label),
                key=lambda r: r["value"],
            )
            if not mine:
                continue
            color = f"C{tasks.index((mine[0]['robot'], mine[0]['task'])) % 10}"
            marker, style = styles[configs.index(mine[0]["config"]) % len(styles)]
            x = [r["value"] for r in mine]
            ax.plot(x, [r["iqm"] for r in mine], marker=marker, ls=style, ms=3, color=color, label=label)
            if name in MODEL_MISMATCH:  # dotted: of the changed robot's own optimum
                ax.plot(x, [r["iqm_of_own_optimum"] for r in mine], ":", color=color, lw=0.8)
        ax.axhline(0.9, color="0.6", lw=0.8, ls="--")
        ax.set_title(name + (" (actions)" if name == "latency" else ""))
        ax.set_ylim(-0.1, max(1.2, ax.get_ylim()[1]))
    axes[0, 0].set_ylabel("IQM fraction of the optimum")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", fontsize=7)
    return save(fig, path_stem)


def _run(argv: list[str]) -> dict:
    args = parse_key_values(argv, {"run_dirs", "out"}, USAGE)
    run_dirs = args.get("run_dirs")
    if not isinstance(run_dirs, list) or not run_dirs:
        raise UsageError(f"run_dirs={run_dirs!r} is invalid: a list of run directories, [RUN,...]")
    out = Path(args.get("out", "results/robustness"))
    rows = [row for run_dir in run_dirs for row in robustness_rows(run_dir)]
    out.mkdir(parents=True, exist_ok=True)
    header = [
        "config",
        "robot",
        "task",
        "perturbation",
        "value",
        "seeds",
        "iqm",
        "share_0.9",
        "iqm_of_own_optimum",
    ]
    table = [[r[h] for h in header] for r in rows]
    write_csv(
        out / "robustness.csv",
        header + ["fractions"],
        [t + [";".join(f"{f:.4g}" for f in r["fractions"])] for t, r in zip(table, rows)],
    )
    made = _plot(rows, out / "robustness")
    text = ["# Robustness of the learned gaits", "", PERTURBATIONS, ""]
    text += [f"Runs: {', '.join(f'`{d}`' for d in run_dirs)}. Latency in actions (x t_interval).", ""]
    text += [markdown_table(header, table), "", f"Figure: `{made[0].name}`"]
    write_markdown(out / "robustness.md", text)
    return {"out": str(out / "robustness.md"), "rows": len(rows)}


def main(argv: list[str] | None = None) -> None:
    run_command(argv, USAGE, _run)


if __name__ == "__main__":
    main()
