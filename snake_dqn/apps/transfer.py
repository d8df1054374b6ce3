"""Transfer to the physical stand-in: learned gaits on the kinematic robots and in MuJoCo.

    python -m snake_dqn.apps.transfer kinematic=results/physics/kinematic mujoco=results/physics/mujoco \
        out=results/physics

Per task, as fractions of the kinematic optimum (the optimal policy of the paper's task, same
rollout): kinematic-trained policies on the kinematic robot (their own evaluation), the same
policies unchanged in MuJoCo (evaluated here, into eval_<duration>s_mujoco/), and policies trained in
MuJoCo on MuJoCo (their own evaluation). IQM with a bootstrap 95% CI, share of seeds >= 0.9.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..common.statistics import SUCCESS, TASK_ORDER, bootstrap_iqm, iqm
from ..common.tables import fmt_fixed, markdown_table, write_markdown

HEADER = [
    "robot",
    "task",
    "seeds",
    "kinematic-trained, kinematic",
    "kinematic-trained, MuJoCo",
    "MuJoCo-trained, MuJoCo",
]


def _jobs(runs: Path) -> dict[tuple[str, str], Path]:
    """Job directories under `runs` (any depth) by (robot, task)."""
    from omegaconf import OmegaConf

    jobs = {}
    for config in sorted(Path(runs).glob("**/.hydra/config.yaml")):
        job = config.parent.parent
        if (job / "checkpoint.pt").is_file():
            cfg = OmegaConf.load(config)
            jobs[(str(cfg.robot.name), str(cfg.task.name))] = job
    return jobs


def _fractions_of(job: Path) -> list[float]:
    return [
        json.loads(p.read_text())["eval"]["fraction_of_optimal"]
        for p in sorted(job.glob("seed_*/metrics.json"))
    ]


def _cell(values: list[float], rng) -> str:
    if not values:
        return "-"
    low, high = bootstrap_iqm([np.asarray(values)], rng)
    share = float(np.mean(np.asarray(values) >= SUCCESS))
    return f"{iqm(values):.2f} [{low:.2f}, {high:.2f}] / {share:.2f}"


def transfer_table(kinematic: Path, mujoco: Path | None) -> list[list]:
    from ..run.evaluation import evaluate_run

    rng = np.random.default_rng(0)
    trained_mujoco = _jobs(mujoco) if mujoco is not None and Path(mujoco).is_dir() else {}
    rows = []
    trained_kinematic = _jobs(kinematic)
    for pair in [p for p in TASK_ORDER if p in trained_kinematic]:
        job = trained_kinematic[pair]
        own = _fractions_of(job)
        moved = [r["fraction_of_optimal"] for r in evaluate_run(job, gait_figure=False, backend="mujoco")]
        native = _fractions_of(trained_mujoco[pair]) if pair in trained_mujoco else []
        rows.append([*pair, len(own), _cell(own, rng), _cell(moved, rng), _cell(native, rng)])
    return rows


USAGE = """python -m snake_dqn.apps.transfer kinematic=DIR [mujoco=DIR] [out=results/physics]
Kinematic-trained runs (jobs under kinematic=) evaluated unchanged in MuJoCo, beside runs
trained in MuJoCo (jobs under mujoco=): writes transfer.md under out."""


def _run(argv: list[str]) -> dict:
    from ..common.errors import UsageError
    from .cli import parse_key_values

    args = parse_key_values(argv, {"kinematic", "mujoco", "out"}, USAGE)
    if "kinematic" not in args or not Path(str(args["kinematic"])).is_dir():
        raise UsageError(f"kinematic={args.get('kinematic')!r} is not a directory of runs")
    out = Path(args.get("out", "results/physics"))
    mujoco = Path(str(args["mujoco"])) if "mujoco" in args else None
    rows = transfer_table(Path(str(args["kinematic"])), mujoco)
    out.mkdir(parents=True, exist_ok=True)
    text = [
        "# Transfer: the kinematic robots' gaits in MuJoCo",
        "",
        __doc__.split("\n\n", 2)[2].strip(),
        "",
    ]
    text += [
        "Cells: IQM [95% CI] / share of seeds >= 0.9.",
        "",
        markdown_table(HEADER, rows, 2, cell=fmt_fixed),
        "",
        "The wheeled snake's MuJoCo model rolls on passive wheel pairs whose friction holds Eq. 4's",
        "constraint only approximately (snake_dqn.physics.model); the swimmer's applies Eq. 5's drag.",
    ]
    write_markdown(out / "transfer.md", text)
    return {"out": str(out / "transfer.md"), "tasks": len(rows)}


def main(argv: list[str] | None = None) -> None:
    from .cli import run_command

    run_command(argv, USAGE, _run)


if __name__ == "__main__":
    main()
