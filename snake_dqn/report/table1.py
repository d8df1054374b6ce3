"""The paper's Table 1 reproduction: evaluation displacement per robot x task, the learned loops
against the geometry (§3.3), how good the gaits are against the optimal policy, symmetry (§5.1) and
Figs. 3-5.

    python -m snake_dqn.report table1 --runs results/table1/runs --tinterval results/tinterval/runs \
        --out results/table1
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..analysis.gaits import joint_loop
from ..common.files import write_csv
from ..common.statistics import mean_ci
from ..common.tables import fmt, markdown_table, write_markdown
from ..envs import TASKS
from ..run.config import AgentConfig
from .analysis import (
    ROBOT_ORDER,
    SUCCESS_FRACTION,
    analyse_job,
    best_seed,
    finest_tinterval_gait,
    reference_loops,
)
from .jobs import load_jobs

#: Table 1 of the paper, keyed by this package's config names.
TABLE1 = {
    "agent.memory_size": ("N_memory", 250),
    "agent.episodes": ("M", 10),
    "agent.iterations_per_episode": ("T", 500),
    "agent.epsilon_start": ("epsilon_0", 1),
    "agent.epsilon_decay": ("tau_decay", 0.99954),
    "agent.replay_start": ("C_memory", 50),
    "agent.minibatch_size": ("N_minibatch", 8),
    "agent.gamma": ("gamma", 0.99),
    "agent.target_update": ("C_update", 20),
    "agent.a_max": ("a_max", "pi/8"),
    "agent.a_interval": ("a_interval", "pi/8"),
    "agent.lr": ("lr", 0.0002),
    "task.c1": ("c1", 10),
    "task.c2": ("c2", 10),
    "task.c3": ("c3", 1),
    "robot.t_interval": ("t_interval", "4 (swimmer), 2 (wheeled) in §5.1"),
}

RESULT_HEADER = [
    "robot",
    "task",
    "measure",
    "mean",
    "95% CI ±",
    "per seed",
    "seeds >= 0.9 of optimal",
    "iterations to 90%",
    "job wall time (s)",
]
RESULT_CSV_HEADER = [
    "robot",
    "task",
    "measure",
    "mean",
    "ci95",
    "per_seed",
    "seeds_at_0.9_of_optimal",
    "seeds",
    "iterations_to_90pct",
    "job_wall_seconds",
    "seeds_in_process",
    "best_gait_displacement",
    "best_seed_fraction_of_optimal",
    "reward_per_step_learned",
    "reward_per_step_best_gait",
    "reward_per_step_oscillation",
    "loop_period",
    "loop_direction",
    "loop_sim_x",
    "loop_stokes_x",
    "loop_sim_theta",
    "loop_stokes_theta",
]
SEED_CSV_HEADER = [
    "robot",
    "task",
    "seed",
    "dx",
    "dy",
    "dtheta",
    "progress",
    "succeeds",
    "iterations_to_90pct",
    "reward_per_step",
    "fraction_of_optimal",
    "loop_fraction_of_best",
    "loop_period",
    "loop_direction",
    "sim_x",
    "sim_y",
    "sim_theta",
    "stokes_x",
    "stokes_y",
    "stokes_theta",
]
GEOMETRY_HEADER = [
    "robot",
    "task",
    "seed",
    "period",
    "direction",
    "sim x",
    "Stokes x",
    "sim θ",
    "Stokes θ",
    "best gait: period, dir.",
    "sim x",
    "Stokes x",
    "sim θ",
    "Stokes θ",
]
QUALITY_HEADER = [
    "robot",
    "task",
    "optimal policy displacement",
    "best gait displacement",
    "its length",
    "best seed",
    "fraction of optimal",
    "mean fraction over seeds",
    "best loop's fraction",
    "reward/step learned",
    "reward/step best gait",
    "reward/step oscillation",
]
SYMMETRY_HEADER = [
    "robot",
    "backward/forward dx",
    "loops opposite",
    "best gaits opposite",
    "right/left dtheta",
    "loops opposite",
    "best gaits opposite",
]


def hyperparameter_rows(cfg, jobs: dict | None = None) -> list[list]:
    """Table 1 beside the values used; t_interval per robot (from each robot's own jobs)."""
    rows = []
    for key, (name, paper) in TABLE1.items():
        used = OmegaConf.select(cfg, key)
        if key == "robot.t_interval" and jobs:
            per_robot = {}
            for (robot, _), job in sorted(jobs.items()):
                per_robot.setdefault(robot, set()).add(float(job.cfg.robot.t_interval))
            used = ", ".join(
                f"{', '.join(f'{v:g}' for v in sorted(values))} ({robot})"
                for robot, values in per_robot.items()
            )
        if key in ("agent.a_max", "agent.a_interval"):
            used = f"{used:.6g} (pi/8 = {math.pi / 8:.6g})"
        rows.append([name, key, paper, used])
    defaults = AgentConfig()
    rows.append(
        ["epsilon_min", "agent.epsilon_min", "not stated", OmegaConf.select(cfg, "agent.epsilon_min")]
    )
    rows.append(
        [
            "RMSprop rho / eps",
            "agent.rmsprop_alpha, agent.rmsprop_eps",
            "not stated",
            f"{cfg.agent.rmsprop_alpha} / {cfg.agent.rmsprop_eps} (Keras defaults; "
            f"package defaults {defaults.rmsprop_alpha} / {defaults.rmsprop_eps})",
        ]
    )
    rows.append(["hidden layers", "agent.hidden", "50, 10 (§4.3)", list(cfg.agent.hidden)])
    return rows


def _analyse_all(runs: Path):
    """Jobs keyed by (robot, task), their analyses, and the (robot, task, reason) of each failed one."""
    jobs = {(job.cfg.robot.name, job.cfg.task.name): job for job in load_jobs(runs) if job.cfg is not None}
    analyses, failed = {}, []
    for robot in ROBOT_ORDER:
        for task in TASKS:
            job = jobs.get((robot, task))
            if job is None or job.failed:
                failed.append((robot, task, "no job directory" if job is None else job.error))
                continue
            print(f"  analysing {robot} {task}", flush=True)
            analyses[(robot, task)] = analyse_job(job)
    return jobs, analyses, failed


def _loop_columns(g) -> list:
    return [
        g.period if g else None,
        g.direction if g else None,
        g.motion[0] if g else None,
        g.stokes[0] if g else None,
        g.motion[2] if g else None,
        g.stokes[2] if g else None,
    ]


def _result_rows(a: dict) -> tuple[list, list]:
    """The markdown row and the CSV row of one robot x task."""
    values = [s["progress"] for s in a["seeds"]]
    mean, half = mean_ci(values)
    converged = [s["converged_at"] for s in a["seeds"] if s["converged_at"] is not None and s["moving"]]
    moving = sum(s["moving"] for s in a["seeds"])
    median_converged = int(np.median(converged)) if converged else None
    row = [
        a["robot"],
        a["task"],
        a["measure"],
        mean,
        half,
        ", ".join(fmt(v) for v in values),
        f"{moving}/{len(values)}",
        median_converged,
        a["wall_seconds"],
    ]
    top = best_seed(a)
    csv_row = [
        a["robot"],
        a["task"],
        a["measure"],
        mean,
        half,
        ";".join(f"{v:.6g}" for v in values),
        moving,
        len(values),
        median_converged,
        a["wall_seconds"],
        a["n_seeds_in_process"],
        a["best_progress"],
        top["fraction_of_optimal"],
        float(np.mean([s["step_reward"] for s in a["seeds"]])),
        a["best_step_reward"],
        a["oscillation_step_reward"],
        *_loop_columns(top["geometry"]),
    ]
    return row, csv_row


def _seed_rows(a: dict) -> list[list]:
    rows = []
    for s in a["seeds"]:
        g = s["geometry"]
        rows.append(
            [
                a["robot"],
                a["task"],
                s["seed"],
                s["dx"],
                s["dy"],
                s["dtheta"],
                s["progress"],
                s["moving"],
                s["converged_at"],
                s["step_reward"],
                s["fraction_of_optimal"],
                s["loop_fraction_of_best"],
                g.period if g else None,
                g.direction if g else None,
                *(g.motion if g else [None] * 3),
                *(g.stokes if g else [None] * 3),
            ]
        )
    return rows


def _geometry_row(a: dict) -> list:
    top = best_seed(a)
    g, bg = top["geometry"], a["best_geometry"]
    learned = _loop_columns(g)[1:]
    return [
        a["robot"],
        a["task"],
        top["seed"],
        g.period if g else "no loop",
        *learned,
        f"{bg.period}, {bg.direction}",
        bg.motion[0],
        bg.stokes[0],
        bg.motion[2],
        bg.stokes[2],
    ]


def _quality_row(a: dict) -> list:
    top = best_seed(a)
    fractions = [s["fraction_of_optimal"] for s in a["seeds"]]
    loop_fractions = [s["loop_fraction_of_best"] or 0.0 for s in a["seeds"]]
    return [
        a["robot"],
        a["task"],
        a["optimal_progress"],
        a["best_progress"],
        len(a["best"].actions),
        top["progress"],
        top["fraction_of_optimal"],
        float(np.mean(fractions)),
        max(loop_fractions),
        float(np.mean([s["step_reward"] for s in a["seeds"]])),
        a["best_step_reward"],
        a["oscillation_step_reward"],
    ]


def _symmetry_row(robot: str, analyses: dict) -> list:
    """Ratios of mean displacements of a task pair, and whether the loops run in opposite directions."""
    pairs = {}
    for name, (one, other, component) in {
        "translation": ("forward", "backward", "dx"),
        "rotation": ("rotate_left", "rotate_right", "dtheta"),
    }.items():
        a, b = analyses.get((robot, one)), analyses.get((robot, other))
        if a is None or b is None:
            pairs[name] = (None, None)
            continue
        mean_a = np.mean([s[component] for s in a["seeds"]])
        mean_b = np.mean([s[component] for s in b["seeds"]])
        ga, gb = best_seed(a)["geometry"], best_seed(b)["geometry"]
        if ga and gb and "none" not in (ga.direction, gb.direction):
            opposite = "yes" if ga.direction != gb.direction else "no"
        else:
            opposite = "n/a (no loop)"
        pairs[name] = (mean_b / mean_a if abs(mean_a) > 1e-9 else math.nan, opposite)
    best_opposite = []
    for one, other in (("forward", "backward"), ("rotate_left", "rotate_right")):
        a, b = analyses.get((robot, one)), analyses.get((robot, other))
        best_opposite.append(
            "yes" if a and b and a["best_geometry"].direction != b["best_geometry"].direction else "no"
        )
    return [
        robot,
        pairs["translation"][0],
        pairs["translation"][1],
        best_opposite[0],
        pairs["rotation"][0],
        pairs["rotation"][1],
        best_opposite[1],
    ]


def _learned_loop(a: dict, label: str):
    top = best_seed(a)
    if top["cycle"] is None:
        return None
    env = a["env"]
    return label.format(seed=top["seed"]), joint_loop(env.robot, *top["cycle"], env.t_interval), "tab:orange"


def _figures(analyses: dict, jobs: dict, out: Path, tinterval_runs: Path | None) -> tuple[list[Path], str]:
    """Figs. 3-5 from the best seeds; returns the files and Fig. 5's overlay labels."""
    from . import figures

    made = []
    if ("wheeled", "forward") in analyses:
        a = analyses[("wheeled", "forward")]
        loops = reference_loops(a)
        learned = _learned_loop(a, "learned (seed {seed})")
        loops += [learned] if learned else []
        made += figures.fig3_wheeled_exterior_derivative(a["env"].robot, loops, out / "fig3_wheeled_dA")
    panels = []
    for key in (
        ("wheeled", "forward"),
        ("wheeled", "rotate_left"),
        ("swimmer", "forward"),
        ("swimmer", "rotate_left"),
    ):
        if key in analyses:
            top = best_seed(analyses[key])
            rollout = next(s.rollout for s in jobs[key].seeds if s.seed == top["seed"])
            panels.append((f"{key[0]} {key[1]} (seed {top['seed']})", rollout))
    if panels:
        made += figures.fig4_gaits(panels, out / "fig4_gaits")
    fig5_note = ""
    if ("swimmer", "forward") in analyses:
        a = analyses[("swimmer", "forward")]
        loops = reference_loops(a)
        fine = finest_tinterval_gait(tinterval_runs) if tinterval_runs else None
        loops += [fine] if fine is not None else []
        label = f"t_interval = {a['env'].t_interval:g} (seed {{seed}}, {a['iterations']} it.)"
        learned = _learned_loop(a, label)
        loops += [learned] if learned else []
        fig5_note = "; ".join(label for label, _, _ in loops) or "no learned loop to overlay"
        made += figures.fig5_swimmer_contours(a["env"].robot, loops, out / "fig5_swimmer_dA")
    return made, fig5_note


EVALUATION_TEXT = (
    "Greedy rollout after training from the start state "
    "(wheeled (-pi/4, pi/4), swimmer (0, 0), theta 0): "
    "dx over 200 s for translation, dtheta over 400 s for rotation, signed so that the task's direction "
    "is positive. Mean and 95% CI (Student t) over seeds. A seed *succeeds* when its evaluation "
    f"displacement reaches {SUCCESS_FRACTION:.0%} of the optimal policy's in the same rollout "
    "(snake_dqn.analysis.oracle: Q* of the lattice MDP). Iterations to 90%: "
    "median over succeeding seeds of the first periodic evaluation reaching 90% of that seed's final "
    "value. "
    "Wall time: the whole job, its seeds trained in lockstep in one process."
)
GEOMETRY_TEXT = (
    "Per cycle of the loop the rollout settles into: the simulated motion in the body frame "
    "at the loop's "
    "start, beside the Stokes estimate -∬dA over the enclosed region (exact for theta). Right: the same "
    "for the best available gait."
)
QUALITY_TEXT = (
    "Optimal policy: the greedy policy of Q* of the task's lattice MDP (`snake_dqn.analysis.oracle`), rolled "
    "out exactly as the evaluation rolls out a learned policy; fractions are of its displacement. "
    "Best gait: the geometric view, the best simple cycle of the discrete actions on the joint "
    "lattice (`snake_dqn.analysis.gaits.best_gait`), scored at its best start heading within "
    "|theta| <= pi/4; "
    "it is not an upper bound on the evaluation (a rollout can end further by its last strokes, and "
    "mixing turning cycles can beat the best simple one). Best loop's fraction: the learned loop "
    "alone, scored like the best gait, of the best gait's score. Mean per-step reward "
    "(Eqs. 8-10) of the learned rollouts, of the best gait, and of the best zero-displacement two-step "
    "oscillation."
)
SYMMETRY_TEXT = (
    "Ratios of mean displacements (ideal -1) and whether the best seeds' loops run in opposite "
    "directions; last columns: the same for the best available gaits."
)


def _header_lines(runs: Path, jobs: dict, failed: list) -> list[str]:
    """The report's opening: where the runs are, what failed or was left out, the hyperparameters."""
    all_dirs = [p for p in Path(runs).iterdir() if p.is_dir()] if Path(runs).is_dir() else []
    text = ["# Table 1 reproduction", ""]
    text += [
        f"Runs: `{runs}` ({len(all_dirs)} job directories). Every figure below is computed from them by "
        "`python -m snake_dqn.report table1`.",
        "",
    ]
    if failed:
        text += ["**Failed jobs:** " + "; ".join(f"{r} {t} ({why})" for r, t, why in failed), ""]
    problems = [p for job in jobs.values() for p in job.problems]
    if problems:
        text += ["**Seeds left out:** " + "; ".join(problems), ""]
    for problem in problems:
        print(f"  warning: {problem}", flush=True)
    any_job = next(iter(jobs.values()), None)
    if any_job is not None:
        hyper = hyperparameter_rows(any_job.cfg, jobs)
        text += ["## Hyperparameters (as used, beside Table 1)", ""]
        text += [markdown_table(["Table 1", "config key", "paper", "used"], hyper, 6), ""]
    return text


def table1_report(runs: Path, out: Path, tinterval_runs: Path | None = None) -> Path:
    jobs, analyses, failed = _analyse_all(runs)
    out.mkdir(parents=True, exist_ok=True)
    rows, csv_rows, seed_rows = [], [], []
    for robot in ROBOT_ORDER:
        for task in TASKS:
            a = analyses.get((robot, task))
            if a is None:
                reason = next(why for r, t, why in failed if (r, t) == (robot, task))
                rows.append([robot, task, "FAILED", None, None, reason, None, None, None])
                csv_rows.append([robot, task, "failed"] + [None] * 19)
                continue
            row, csv_row = _result_rows(a)
            rows.append(row)
            csv_rows.append(csv_row)
            seed_rows += _seed_rows(a)
    print("  drawing figures", flush=True)
    made, fig5_note = _figures(analyses, jobs, out, tinterval_runs)

    text = _header_lines(runs, jobs, failed)
    sections = [
        ("Evaluation displacement", EVALUATION_TEXT, RESULT_HEADER, rows),
        ("Learned loop against the geometry (§3.3, Eq. 6), best seed", GEOMETRY_TEXT, GEOMETRY_HEADER,
         [_geometry_row(a) for a in analyses.values()]),
        ("How good is the learned gait?", QUALITY_TEXT, QUALITY_HEADER,
         [_quality_row(a) for a in analyses.values()]),
        ("Symmetry (§5.1)", SYMMETRY_TEXT, SYMMETRY_HEADER,
         [_symmetry_row(r, analyses) for r in ROBOT_ORDER]),
    ]  # fmt: skip
    for title, explanation, header, body in sections:
        text += [f"## {title}", "", explanation, "", markdown_table(header, body), ""]
    text += ["## Figures", ""]
    text += [f"- `{p.name}`" for p in made if p.suffix == ".png"]
    if fig5_note:
        text += ["", f"Fig. 5 overlays: {fig5_note}."]
    any_job = next(iter(jobs.values()), None)
    write_markdown(out / "table1.md", text)
    write_csv(out / "table1.csv", RESULT_CSV_HEADER, csv_rows)
    write_csv(out / "seeds.csv", SEED_CSV_HEADER, seed_rows)
    hyper = hyperparameter_rows(any_job.cfg) if any_job else []
    write_csv(out / "hyperparameters.csv", ["table1", "key", "paper", "used"], hyper)
    return out / "table1.md"
