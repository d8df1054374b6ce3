"""Aggregate sweeps into the paper's table and figures.

    python -m snake_dqn.report table1 --runs results/table1/runs --tinterval results/tinterval/runs \
        --out results/table1
    python -m snake_dqn.report tinterval --runs results/tinterval/runs --out results/tinterval
    python -m snake_dqn.report grid --runs results/grid/runs --out results/grid
    python -m snake_dqn.report study --runs results/ablation/runs --out results/ablation

A job directory is one Hydra job of a multirun (its .hydra/config.yaml, and metrics.json and
rollout.csv per seed); a job without them is reported as failed.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from scipy import stats

from .config import AgentConfig, env_kwargs
from .envs import TASKS, RewardConfig, SnakeEnv
from .gaits import best_gait, cycle_geometry, find_cycle, joint_loop, mean_step_reward, score_motion
from .io import atomic_write, write_csv, write_json

ROBOT_ORDER = ("wheeled", "swimmer")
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
#: A seed succeeds when its evaluation progress reaches this fraction of the optimal policy's.
SUCCESS_FRACTION = 0.9


@dataclass
class SeedRun:
    seed: int
    metrics: dict
    rollout: dict[str, np.ndarray]


@dataclass
class Job:
    path: Path
    cfg: object | None
    seeds: list[SeedRun] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)  #: seeds left out: the file and why

    @property
    def failed(self) -> bool:
        return self.cfg is None or not self.seeds

    @property
    def error(self) -> str:
        path = self.path / "error.txt"
        return path.read_text().strip() if path.is_file() else "no metrics.json"

    def env(self) -> SnakeEnv:
        return SnakeEnv(**env_kwargs(self.cfg))


def read_rollout(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    columns = {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}
    joints = sorted(k for k in columns if k.startswith("alpha") and not k.startswith("alpha_dot"))
    return {
        "t": columns["t"],
        "x": columns["x"],
        "y": columns["y"],
        "theta": columns["theta"],
        "alpha": np.stack([columns[k] for k in joints], axis=1),
        "action": columns["action"].astype(int),
    }


def load_job(path: Path) -> Job:
    config = path / ".hydra" / "config.yaml"
    cfg = OmegaConf.load(config) if config.is_file() else None
    job = Job(path, cfg)
    seed_dirs = sorted(p for p in path.glob("seed_*") if p.is_dir())
    for directory in seed_dirs or [path]:
        metrics_path, rollout_path = directory / "metrics.json", directory / "rollout.csv"
        if not seed_dirs and not metrics_path.exists():
            break  # a one-seed job without results: the job itself failed (error.txt or killed)
        try:
            metrics = json.loads(metrics_path.read_text())
            rollout = read_rollout(rollout_path)
            job.seeds.append(SeedRun(metrics["seed"], metrics, rollout))
        except (OSError, ValueError, KeyError, IndexError) as error:
            job.problems.append(f"{directory}: left out, {type(error).__name__}: {error}")
    job.seeds.sort(key=lambda s: s.seed)
    return job


def load_jobs(runs: Path) -> list[Job]:
    return [load_job(p) for p in sorted(Path(runs).iterdir()) if p.is_dir() and (p / ".hydra").is_dir()]


def mean_ci(values) -> tuple[float, float]:
    """Mean and the half-width of its 95% confidence interval (Student t) over seeds."""
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        return float(values.mean()) if len(values) else math.nan, math.nan
    half = stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values))
    return float(values.mean()), float(half)


def progress_of(reward: RewardConfig, result: dict) -> float:
    return float(reward.progress(result["dx"], result["dtheta"]))


def convergence_iteration(reward: RewardConfig, metrics: dict) -> int | None:
    """The first periodic evaluation that reaches 90% of the run's final value (None if it never moves)."""
    final = progress_of(reward, metrics["eval"])
    if final <= 0:
        return None
    for entry in metrics["eval_history"]:
        if progress_of(reward, entry) >= 0.9 * final:
            return int(entry["iteration"])
    return int(metrics["iterations"])


def learned_step_reward(reward: RewardConfig, rollout: dict) -> float:
    """Mean per-step reward (Eqs. 8-10) along a greedy rollout."""
    dx, dtheta = np.diff(rollout["x"]), np.diff(rollout["theta"])
    return float(np.mean(reward(dx, dtheta, rollout["theta"][1:])))


def learned_cycle(env: SnakeEnv, rollout: dict):
    """The loop a rollout settles into: (start alpha, action velocities) or None."""
    found = find_cycle(rollout["alpha"], rollout["action"])
    if found is None:
        return None
    start, period = found
    actions = rollout["action"][start + 1 : start + period + 1]
    return rollout["alpha"][start], env.action_values[actions]


def fmt(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.1e}"
    return str(value)


def markdown_table(header: list[str], rows: list[list], digits: int = 3) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(c, digits) for c in row) + " |" for row in rows]
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------- table 1


def analyse_job(job: Job) -> dict:
    """Everything the table says about one robot x task job."""
    env = job.env()
    reward = env.reward_fn
    duration = float(job.cfg.task.eval_duration)
    best, oscillations = best_gait(
        env.robot,
        job.cfg.task.name,
        env.t_interval,
        job.cfg.agent.a_max,
        job.cfg.agent.a_interval,
        duration=duration,
    )
    best_progress = best.score * duration
    optimal = _optimal_of(job, duration)
    seeds = []
    for run in job.seeds:
        progress = progress_of(reward, run.metrics["eval"])
        cycle = learned_cycle(env, run.rollout)
        geometry = cycle_geometry(env.robot, *cycle, env.t_interval) if cycle is not None else None
        # A seed moves when the loop it settles into does (a transient before a still loop does not count).
        loop_score = (
            float(score_motion(geometry.motion, reward, geometry.period * env.t_interval, duration))
            if geometry is not None
            else None
        )
        fraction = progress / optimal["progress"] if optimal["progress"] > 0 else math.nan
        seeds.append(
            {
                "seed": run.seed,
                "progress": progress,
                "dx": run.metrics["eval"]["dx"],
                "dy": run.metrics["eval"]["dy"],
                "dtheta": run.metrics["eval"]["dtheta"],
                "moving": bool(fraction >= SUCCESS_FRACTION),
                "fraction_of_optimal": fraction,
                "steady_fraction": run.metrics["eval"].get("steady_fraction"),
                "loop_fraction_of_best": loop_score / best.score
                if loop_score is not None and best.score > 0
                else None,
                "converged_at": convergence_iteration(reward, run.metrics),
                "step_reward": learned_step_reward(reward, run.rollout),
                "fraction_of_best": progress / best_progress if best_progress > 0 else math.nan,
                "cycle": cycle,
                "geometry": geometry,
            }
        )
    oscillation_reward = max(
        (
            mean_step_reward(env.robot, reward, o.start, o.velocities, env.t_interval, duration)
            for o in oscillations
        ),
        default=math.nan,
    )
    return {
        "robot": job.cfg.robot.name,
        "task": job.cfg.task.name,
        "measure": "dtheta (rad)" if reward.rotation else "dx (length)",
        "duration": duration,
        "seeds": seeds,
        "best": best,
        "best_progress": best_progress,
        "optimal_progress": optimal["progress"],
        "best_geometry": cycle_geometry(env.robot, best.start, best.velocities, env.t_interval),
        "best_step_reward": mean_step_reward(
            env.robot, reward, best.start, best.velocities, env.t_interval, duration
        ),
        "oscillation_step_reward": oscillation_reward,
        "wall_seconds": job.seeds[0].metrics["wall_seconds"],
        "n_seeds_in_process": job.seeds[0].metrics.get("n_seeds_in_process", 1),
        "iterations": job.seeds[0].metrics["iterations"],
        "env": env,
        "env_kwargs": env_kwargs(job.cfg),
    }


def _optimal_of(job: Job, duration: float) -> dict:
    """The optimal policy's evaluation progress for a job: from its metrics.json (written by runs of
    this version), else computed (snake_dqn.oracle) for runs written before the yardstick existed."""
    saved = job.seeds[0].metrics.get("optimal") if job.seeds else None
    if saved is not None:
        return saved
    from .oracle import Yardstick

    stick = Yardstick(env_kwargs(job.cfg), float(job.cfg.agent.gamma), duration)
    return {"progress": stick.optimal_progress, "steady_rate": stick.optimal_steady}


def best_seed(analysis: dict) -> dict | None:
    return max(analysis["seeds"], key=lambda s: s["progress"]) if analysis["seeds"] else None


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


def table1_report(runs: Path, out: Path, tinterval_runs: Path | None = None) -> Path:
    from . import figures

    jobs = {(job.cfg.robot.name, job.cfg.task.name): job for job in load_jobs(runs) if job.cfg is not None}
    all_dirs = [p for p in Path(runs).iterdir() if p.is_dir()] if Path(runs).is_dir() else []
    analyses, failed = {}, []
    for robot in ROBOT_ORDER:
        for task in TASKS:
            job = jobs.get((robot, task))
            if job is None or job.failed:
                failed.append((robot, task, "no job directory" if job is None else job.error))
                continue
            print(f"  analysing {robot} {task}", flush=True)
            analyses[(robot, task)] = analyse_job(job)
    out.mkdir(parents=True, exist_ok=True)

    header = [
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
    rows, csv_rows, seed_rows = [], [], []
    for robot in ROBOT_ORDER:
        for task in TASKS:
            a = analyses.get((robot, task))
            if a is None:
                reason = next(why for r, t, why in failed if (r, t) == (robot, task))
                rows.append([robot, task, "FAILED", None, None, reason, None, None, None])
                csv_rows.append([robot, task, "failed"] + [None] * 19)
                continue
            values = [s["progress"] for s in a["seeds"]]
            mean, half = mean_ci(values)
            converged = [
                s["converged_at"] for s in a["seeds"] if s["converged_at"] is not None and s["moving"]
            ]
            moving = sum(s["moving"] for s in a["seeds"])
            rows.append(
                [
                    robot,
                    task,
                    a["measure"],
                    mean,
                    half,
                    ", ".join(fmt(v) for v in values),
                    f"{moving}/{len(values)}",
                    int(np.median(converged)) if converged else None,
                    a["wall_seconds"],
                ]
            )
            top = best_seed(a)
            geometry = top["geometry"]
            csv_rows.append(
                [
                    robot,
                    task,
                    a["measure"],
                    mean,
                    half,
                    ";".join(f"{v:.6g}" for v in values),
                    moving,
                    len(values),
                    int(np.median(converged)) if converged else None,
                    a["wall_seconds"],
                    a["n_seeds_in_process"],
                    a["best_progress"],
                    top["fraction_of_optimal"],
                    float(np.mean([s["step_reward"] for s in a["seeds"]])),
                    a["best_step_reward"],
                    a["oscillation_step_reward"],
                    geometry.period if geometry else None,
                    geometry.direction if geometry else None,
                    geometry.motion[0] if geometry else None,
                    geometry.stokes[0] if geometry else None,
                    geometry.motion[2] if geometry else None,
                    geometry.stokes[2] if geometry else None,
                ]
            )
            for s in a["seeds"]:
                g = s["geometry"]
                seed_rows.append(
                    [
                        robot,
                        task,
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

    geometry_rows, quality_rows = [], []
    for (robot, task), a in analyses.items():
        top = best_seed(a)
        g = top["geometry"]
        bg = a["best_geometry"]
        geometry_rows.append(
            [
                robot,
                task,
                top["seed"],
                g.period if g else "no loop",
                g.direction if g else None,
                g.motion[0] if g else None,
                g.stokes[0] if g else None,
                g.motion[2] if g else None,
                g.stokes[2] if g else None,
                f"{bg.period}, {bg.direction}",
                bg.motion[0],
                bg.stokes[0],
                bg.motion[2],
                bg.stokes[2],
            ]
        )
        fractions = [s["fraction_of_optimal"] for s in a["seeds"]]
        loop_fractions = [s["loop_fraction_of_best"] or 0.0 for s in a["seeds"]]
        quality_rows.append(
            [
                robot,
                task,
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
        )

    symmetry_rows = []
    for robot in ROBOT_ORDER:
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
        symmetry_rows.append(
            [
                robot,
                pairs["translation"][0],
                pairs["translation"][1],
                best_opposite[0],
                pairs["rotation"][0],
                pairs["rotation"][1],
                best_opposite[1],
            ]
        )

    figures_made = []
    print("  drawing figures", flush=True)
    if ("wheeled", "forward") in analyses:
        a = analyses[("wheeled", "forward")]
        top = best_seed(a)
        env = a["env"]
        loops = _reference_loops(a)
        if top["cycle"] is not None:
            learned = joint_loop(env.robot, *top["cycle"], env.t_interval)
            loops.append((f"learned (seed {top['seed']})", learned, "tab:orange"))
        figures_made += figures.fig3_wheeled_exterior_derivative(env.robot, loops, out / "fig3_wheeled_dA")
    panels = []
    for robot, task in (
        ("wheeled", "forward"),
        ("wheeled", "rotate_left"),
        ("swimmer", "forward"),
        ("swimmer", "rotate_left"),
    ):
        if (robot, task) in analyses:
            top = best_seed(analyses[(robot, task)])
            job = jobs[(robot, task)]
            rollout = next(s.rollout for s in job.seeds if s.seed == top["seed"])
            panels.append((f"{robot} {task} (seed {top['seed']})", rollout))
    if panels:
        figures_made += figures.fig4_gaits(panels, out / "fig4_gaits")
    fig5_note = ""
    if ("swimmer", "forward") in analyses:
        a = analyses[("swimmer", "forward")]
        env = a["env"]
        loops = _reference_loops(a)
        fine = _finest_tinterval_gait(tinterval_runs) if tinterval_runs else None
        if fine is not None:
            loops.append(fine)
        top = best_seed(a)
        if top["cycle"] is not None:
            loops.append(
                (
                    f"t_interval = {env.t_interval:g} (seed {top['seed']}, {a['iterations']} it.)",
                    joint_loop(env.robot, *top["cycle"], env.t_interval),
                    "tab:orange",
                )
            )
        fig5_note = "; ".join(label for label, _, _ in loops) or "no learned loop to overlay"
        figures_made += figures.fig5_swimmer_contours(env.robot, loops, out / "fig5_swimmer_dA")

    any_job = next(iter(jobs.values()), None)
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
    if any_job is not None:
        text += [
            "## Hyperparameters (as used, beside Table 1)",
            "",
            markdown_table(
                ["Table 1", "config key", "paper", "used"], hyperparameter_rows(any_job.cfg, jobs), 6
            ),
            "",
        ]
    text += [
        "## Evaluation displacement",
        "",
        "Greedy rollout after training from the start state "
        "(wheeled (-pi/4, pi/4), swimmer (0, 0), theta 0): "
        "dx over 200 s for translation, dtheta over 400 s for rotation, signed so that the task's direction "
        "is positive. Mean and 95% CI (Student t) over seeds. A seed *succeeds* when its evaluation "
        f"displacement reaches {SUCCESS_FRACTION:.0%} of the optimal policy's in the same rollout "
        "(snake_dqn.oracle: Q* of the lattice MDP). Iterations to 90%: "
        "median over succeeding seeds of the first periodic evaluation reaching 90% of that seed's final "
        "value. "
        "Wall time: the whole job, its seeds trained in lockstep in one process.",
        "",
        markdown_table(header, rows),
        "",
    ]
    text += [
        "## Learned loop against the geometry (§3.3, Eq. 6), best seed",
        "",
        "Per cycle of the loop the rollout settles into: the simulated motion in the body frame "
        "at the loop's "
        "start, beside the Stokes estimate -∬dA over the enclosed region (exact for theta). Right: the same "
        "for the best available gait.",
        "",
        markdown_table(
            [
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
            ],
            geometry_rows,
        ),
        "",
    ]
    text += [
        "## How good is the learned gait?",
        "",
        "Optimal policy: the greedy policy of Q* of the task's lattice MDP (`snake_dqn.oracle`), rolled "
        "out exactly as the evaluation rolls out a learned policy; fractions are of its displacement. "
        "Best gait: the geometric view, the best simple cycle of the discrete actions on the joint "
        "lattice (`snake_dqn.gaits.best_gait`), scored at its best start heading within |theta| <= pi/4; "
        "it is not an upper bound on the evaluation (a rollout can end further by its last strokes, and "
        "mixing turning cycles can beat the best simple one). Best loop's fraction: the learned loop "
        "alone, scored like the best gait, of the best gait's score. Mean per-step reward "
        "(Eqs. 8-10) of the learned rollouts, of the best gait, and of the best zero-displacement two-step "
        "oscillation.",
        "",
        markdown_table(
            [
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
            ],
            quality_rows,
        ),
        "",
    ]
    text += [
        "## Symmetry (§5.1)",
        "",
        "Ratios of mean displacements (ideal -1) and whether the best seeds' loops run in opposite "
        "directions; last columns: the same for the best available gaits.",
        "",
        markdown_table(
            [
                "robot",
                "backward/forward dx",
                "loops opposite",
                "best gaits opposite",
                "right/left dtheta",
                "loops opposite",
                "best gaits opposite",
            ],
            symmetry_rows,
        ),
        "",
    ]
    text += ["## Figures", ""]
    text += [f"- `{p.name}`" for p in figures_made if p.suffix == ".png"]
    if fig5_note:
        text += ["", f"Fig. 5 overlays: {fig5_note}."]
    markdown = "\n".join(text) + "\n"
    atomic_write(out / "table1.md", lambda tmp: tmp.write_text(markdown))
    write_csv(
        out / "table1.csv",
        [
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
        ],
        csv_rows,
    )
    write_csv(
        out / "seeds.csv",
        [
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
        ],
        seed_rows,
    )
    write_csv(
        out / "hyperparameters.csv",
        ["table1", "key", "paper", "used"],
        hyperparameter_rows(any_job.cfg) if any_job else [],
    )
    return out / "table1.md"


# ------------------------------------------------------------------------------------- t_interval


def _reference_loops(analysis: dict) -> list:
    """The best simple cycle and the loop the optimal policy settles into, as figure overlays."""
    from .oracle import optimal_rollout

    env, best = analysis["env"], analysis["best"]
    loops = [("best gait", joint_loop(env.robot, best.start, best.velocities, env.t_interval), "tab:green")]
    rollout = optimal_rollout(analysis["env_kwargs"], max(800.0, analysis["duration"]))
    cycle = learned_cycle(env, {"alpha": rollout["alpha"][0], "action": rollout["action"][0]})
    if cycle is not None:  # the loop it settles into (its way in depends on the heading)
        loops.append(("optimal policy's loop", joint_loop(env.robot, *cycle, env.t_interval), "k"))
    return loops


def _finest_tinterval_gait(runs: Path | None):
    """The best seed's loop of the smallest t_interval in a t_interval study (Fig. 5's black gait)."""
    if runs is None or not Path(runs).is_dir():
        return None
    jobs = [j for j in load_jobs(runs) if not j.failed]
    if not jobs:
        return None
    job = min(jobs, key=lambda j: j.cfg.robot.t_interval)
    env = job.env()
    reward = env.reward_fn
    for run in sorted(job.seeds, key=lambda s: -progress_of(reward, s.metrics["eval"])):
        cycle = learned_cycle(env, run.rollout)
        if cycle is not None and progress_of(reward, run.metrics["eval"]) > 0:
            label = f"t_interval = {env.t_interval:g} (seed {run.seed}, {run.metrics['iterations']} it.)"
            return label, joint_loop(env.robot, *cycle, env.t_interval), "k"
    return None


def tinterval_report(runs: Path, out: Path) -> Path:
    from . import figures

    jobs = sorted((j for j in load_jobs(runs) if not j.failed), key=lambda j: j.cfg.robot.t_interval)
    if not jobs:
        raise SystemExit(f"no finished jobs in {runs}")
    reward = jobs[0].env().reward_fn
    best_any = max(progress_of(reward, e) for j in jobs for s in j.seeds for e in s.metrics["eval_history"])
    target = 0.9 * best_any
    rows, curves = [], {}
    for job in jobs:
        reached = []
        for run in job.seeds:
            hit = next(
                (e["iteration"] for e in run.metrics["eval_history"] if progress_of(reward, e) >= target),
                None,
            )
            reached.append(hit)
        hits = [r for r in reached if r is not None]
        finals = [progress_of(reward, s.metrics["eval"]) for s in job.seeds]
        mean, half = mean_ci(finals)
        rows.append(
            [
                job.cfg.robot.t_interval,
                f"{len(hits)}/{len(reached)}",
                int(np.median(hits)) if hits else None,
                ", ".join(fmt(r) for r in reached),
                mean,
                half,
                job.seeds[0].metrics["wall_seconds"],
            ]
        )
        iterations = np.array([e["iteration"] for e in job.seeds[0].metrics["eval_history"]])
        values = np.array([[progress_of(reward, e) for e in s.metrics["eval_history"]] for s in job.seeds])
        curves[f"t_interval = {job.cfg.robot.t_interval:g} s"] = (iterations, values)
    out.mkdir(parents=True, exist_ok=True)
    made = figures.learning_curves(
        curves,
        target,
        "evaluation dx over 200 s",
        out / "tinterval_curves",
        "swimmer forward: learning speed against t_interval",
    )
    header = [
        "t_interval (s)",
        "seeds reaching 90%",
        "median iterations to 90%",
        "per seed",
        "final dx mean",
        "95% CI ±",
        "job wall time (s)",
    ]
    text = [
        "# t_interval study (§5.2, Fig. 5)",
        "",
        f"Runs: `{runs}`. Best evaluation displacement any run reached: {best_any:.4g}; target 90% of it = "
        f"{target:.4g}. Iterations: the first periodic evaluation at or above the target.",
        "",
        markdown_table(header, rows),
        "",
        f"Figure: `{made[0].name}`",
    ]
    atomic_write(out / "tinterval.md", lambda tmp: tmp.write_text("\n".join(text) + "\n"))
    write_csv(out / "tinterval.csv", header, rows)
    return out / "tinterval.md"


# -------------------------------------------------------------------------------------------- grid


def grid_report(runs: Path, out: Path) -> Path:
    """Rank the jobs of a hyperparameter sweep by mean evaluation progress over seeds."""
    jobs = load_jobs(runs)
    rows = []
    for job in jobs:
        if job.failed:
            rows.append([job.path.name, None, None, f"failed: {job.error}"])
            continue
        reward = job.env().reward_fn
        values = [progress_of(reward, s.metrics["eval"]) for s in job.seeds]
        mean, half = mean_ci(values)
        rows.append([job.path.name, mean, half, ", ".join(fmt(v) for v in values)])
    rows.sort(key=lambda r: math.inf if r[1] is None else -r[1])  # failed jobs last
    ranked = [[i + 1, *row] for i, row in enumerate(rows)]
    header = ["rank", "overrides", "mean progress", "95% CI ±", "per seed"]
    out.mkdir(parents=True, exist_ok=True)
    text = [
        "# Hyperparameter grid (§4.4)",
        "",
        f"Runs: `{runs}`, ranked by mean evaluation displacement.",
        "",
        markdown_table(header, ranked),
    ]
    atomic_write(out / "grid.md", lambda tmp: tmp.write_text("\n".join(text) + "\n"))
    write_csv(out / "grid.csv", header, ranked)
    write_json(out / "grid.json", [dict(zip(header, r)) for r in ranked])
    return out / "grid.md"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m snake_dqn.report", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    study = sub.add_parser("study", help="IQM, bootstrap CIs, success shares, profiles: any set of configs")
    study.add_argument("--runs", type=Path, required=True, help="a sweep directory (jobs at any depth)")
    study.add_argument("--out", type=Path, required=True, help="where to write tables and figures")
    study.add_argument("--title", default="Ablation study")
    sweep = sub.add_parser(
        "sweep", help="any sweep: one row per job (its overrides, or its tag) x seed summary"
    )
    sweep.add_argument("--runs", type=Path, required=True, help="a sweep directory (jobs at any depth)")
    sweep.add_argument("--out", type=Path, required=True, help="where to write tables and figures")
    sweep.add_argument("--title", default="Sweep")
    for name in ("table1", "tinterval", "grid"):
        p = sub.add_parser(name)
        p.add_argument("--runs", type=Path, required=True, help="the multirun sweep directory")
        p.add_argument("--out", type=Path, required=True, help="where to write tables and figures")
        if name == "table1":
            p.add_argument(
                "--tinterval", type=Path, default=None, help="t_interval study runs (Fig. 5's gait)"
            )
    args = parser.parse_args(argv)
    if not args.runs.is_dir():
        raise SystemExit(f"--runs {args.runs} is not a directory")
    if args.command in ("study", "sweep"):
        from .study import study_report

        path, failed = study_report(args.runs, args.out, args.title)
        print(f"wrote {path}")
        if failed:
            raise SystemExit(f"some jobs failed or were skipped: see {path}")
        return
    if args.command == "table1":
        path = table1_report(args.runs, args.out, args.tinterval)
    elif args.command == "tinterval":
        path = tinterval_report(args.runs, args.out)
    else:
        path = grid_report(args.runs, args.out)
    print(f"wrote {path}")
    if args.command == "table1" and any(
        job.failed or job.problems for job in load_jobs(args.runs) if job.cfg is not None
    ):
        raise SystemExit(f"some jobs or seeds failed or were left out: see {path}")


if __name__ == "__main__":
    main()
