"""What the Table 1 reports read from a job: each seed's evaluation progress, the loop its rollout
settles into with that loop's geometry (§3.3), and the yardsticks (the optimal policy of the lattice
MDP, snake_dqn.analysis.oracle; the best simple cycle, snake_dqn.analysis.gaits)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..analysis.gaits import best_gait, cycle_geometry, find_cycle, joint_loop, mean_step_reward, score_motion
from ..envs import RewardConfig, SnakeEnv
from ..run.config import env_kwargs
from .jobs import Job, load_jobs

ROBOT_ORDER = ("wheeled", "swimmer")
#: A seed succeeds when its evaluation progress reaches this fraction of the optimal policy's.
SUCCESS_FRACTION = 0.9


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


def analyse_seed(run, env: SnakeEnv, duration: float, optimal_progress: float, best) -> dict:
    """One seed of a job: its progress, the fraction of the optimal policy's, and its loop."""
    reward = env.reward_fn
    progress = progress_of(reward, run.metrics["eval"])
    cycle = learned_cycle(env, run.rollout)
    geometry = cycle_geometry(env.robot, *cycle, env.t_interval) if cycle is not None else None
    # The loop alone, scored like the best gait (a transient before a still loop does not count).
    loop_score = (
        float(score_motion(geometry.motion, reward, geometry.period * env.t_interval, duration))
        if geometry is not None
        else None
    )
    fraction = progress / optimal_progress if optimal_progress > 0 else math.nan
    best_progress = best.score * duration
    return {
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
    optimal = optimal_of(job, duration)
    seeds = [analyse_seed(run, env, duration, optimal["progress"], best) for run in job.seeds]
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
        "best_progress": best.score * duration,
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


def optimal_of(job: Job, duration: float) -> dict:
    """The optimal policy's evaluation progress for a job: from its metrics.json (written by runs of
    this version), else computed (snake_dqn.analysis.oracle) for runs written before the yardstick existed."""
    saved = job.seeds[0].metrics.get("optimal") if job.seeds else None
    if saved is not None:
        return saved
    from ..analysis.oracle import Yardstick

    stick = Yardstick(env_kwargs(job.cfg), float(job.cfg.agent.gamma), duration)
    return {"progress": stick.optimal_progress, "steady_rate": stick.optimal_steady}


def best_seed(analysis: dict) -> dict | None:
    return max(analysis["seeds"], key=lambda s: s["progress"]) if analysis["seeds"] else None


def reference_loops(analysis: dict) -> list:
    """The best simple cycle and the loop the optimal policy settles into, as figure overlays."""
    from ..analysis.oracle import optimal_rollout

    env, best = analysis["env"], analysis["best"]
    loops = [("best gait", joint_loop(env.robot, best.start, best.velocities, env.t_interval), "tab:green")]
    rollout = optimal_rollout(analysis["env_kwargs"], max(800.0, analysis["duration"]))
    cycle = learned_cycle(env, {"alpha": rollout["alpha"][0], "action": rollout["action"][0]})
    if cycle is not None:  # the loop it settles into (its way in depends on the heading)
        loops.append(("optimal policy's loop", joint_loop(env.robot, *cycle, env.t_interval), "k"))
    return loops


def finest_tinterval_gait(runs: Path | None):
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
