"""A learned alternative to navigation's switching rule: DQN on a goal-conditioned task.

The observation is the joint angles and the goal seen from the robot (`goal_features`: its distance
in body lengths and its bearing from the reference frame's heading, as an angle or as the angle's
cosine and sine, or the goal's coordinates in the heading's frame); the reward is c1 times the distance
gained toward the goal in the step (Eq. 8's weight on progress), minus c2 when the robot did not move
(Eq. 8's P0). Within one body length of the goal a new one is drawn, a leg of 2-4 body lengths in a
random direction (the courses' own legs, `navigate.random_courses`), so one episode is a course
without end. Trained by Algorithm 1's loop (snake_dqn.dqn.loop) with a named config of conf/variant/
(`variant=`, the reliable one by default; `make goal-nav` uses goal_nav); then run on navigation's
random courses, the goal always the next waypoint.

    python -m snake_dqn.apps.goal_nav robot=wheeled variant=goal_nav out=results/navigate/goal_wheeled
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from ..common.errors import UsageError
from ..common.files import write_json
from ..common.tables import markdown_table, write_markdown
from ..envs.goal import GOAL_FEATURES, GoalVectorEnv
from ..run.config import CONFIG_DIR, compose_train_config, env_kwargs
from .cli import parse_key_values, run_command


def train_goal_policy(
    robot: str,
    seeds: list[int],
    iterations: int,
    variant: str = "reliable",
    bearing_potential: float = 0.0,
    goal_features: str = "bearing",
):
    """A named config (`variant`, default reliable; the robot's own t_interval) on GoalVectorEnv, with
    a memory of the whole run and epsilon reaching its floor near the end; `bearing_potential` shapes
    the reward (GoalVectorEnv) with the agent's own discount; `goal_features` is how the goal is
    observed (GoalVectorEnv)."""
    from ..dqn.loop import algorithm1  # torch and the kernels: once a study runs, not for a bad input
    from ..run.learner import build_agent

    cfg = compose_train_config([f"+variant={variant}", f"robot={robot}", "task=forward"])
    a = OmegaConf.to_object(cfg.agent)
    a.episodes = max(1, iterations // a.iterations_per_episode)
    a.memory_size = max(a.memory_size, iterations)
    a.epsilon_decay = 0.1 ** (1.0 / (0.95 * iterations))  # epsilon reaches its floor near the end
    kwargs = env_kwargs(cfg)
    env = GoalVectorEnv(
        len(seeds),
        None,
        goal_seed=seeds,
        bearing_potential=bearing_potential,
        gamma=a.gamma,
        goal_features=goal_features,
        **kwargs,
    )
    agent = build_agent(a, env, seeds)
    algorithm1(agent, env, seeds)
    return agent, kwargs


def run_courses(
    agent, seed_index: int, kwargs: dict, waypoints: np.ndarray, max_steps: int, goal_features: str
) -> dict:
    """One seed's greedy policy on every course at once (C copies), the goal the next waypoint, seen
    as in its training: `goal_features` must be the training's (no default; a feature set of another
    length is refused)."""
    from ..run.checkpoint import Policy

    courses, n_wp = waypoints.shape[:2]
    env = GoalVectorEnv(courses, None, goal_features=goal_features, **kwargs)
    if env.single_observation_space.shape[0] != agent.q.n_state:
        raise ValueError(
            f"goal_features={goal_features!r} gives {env.single_observation_space.shape[0]} numbers; "
            f"the policy was trained on {agent.q.n_state}"
        )
    env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.0})
    target = np.zeros(courses, dtype=int)
    env.fixed_goals = waypoints
    env.goal = waypoints[:, 0].copy()
    obs = env._goal_observation(np.concatenate([env.alpha, env.pose[:, 2:]], axis=1))
    done, steps, path = np.zeros(courses, bool), np.zeros(courses, int), np.zeros(courses)
    masked = bool(agent.cfg.mask_null_actions)  # trained among the moving actions: run the same way
    policy = Policy(agent.q, kwargs, seed_index, agent.seeds[seed_index], masked)  # the seed's greedy policy
    for _ in range(max_steps):
        if done.all():
            break
        actions = policy(obs)
        before = env.pose[:, :2].copy()
        obs, _, _, _, info = env.step(actions)
        moved = np.linalg.norm(env.pose[:, :2] - before, axis=1)
        active = ~done
        path += np.where(active, moved, 0.0)
        steps += active
        target += active & info["reached"]
        done |= target >= n_wp
        env.goal = waypoints[np.arange(courses), np.minimum(target, n_wp - 1)]
        obs = env._goal_observation(np.concatenate([env.alpha, env.pose[:, 2:]], axis=1))
    legs = np.diff(np.concatenate([np.zeros((courses, 1, 2)), waypoints], axis=1), axis=1)
    return {
        "success": done,
        "reached": target,
        "time": steps * env.t_interval,
        "path_over_course": path / np.linalg.norm(legs, axis=-1).sum(axis=1),
    }


USAGE = """usage: python -m snake_dqn.apps.goal_nav robot=wheeled|swimmer out=DIR [seed=100] [seeds=8]
                                   [iterations=40000] [courses=50] [max_steps=2000] [variant=reliable]
                                   [bearing_potential=0] [goal_features=bearing]

  Train DQN on the goal-conditioned task (seeds seed..seed+seeds-1 in lockstep; variant: a named
  config of conf/variant/, the reliable one by default) and run every seed's
  greedy policy on navigation's random courses (course seed 0, the courses of make navigate), each
  course within max_steps actions; writes goal_nav.md and goal_nav.json under out.
  bearing_potential: w in [0, 1000), the training reward shaped by Phi = w x body length x cos(bearing).
  goal_features: how the policy sees the goal: bearing (distance and bearing angle), cos_sin (distance,
  the bearing's cosine and sine) or xy (the goal in the heading's frame)."""
KEYS = {
    "robot",
    "out",
    "seed",
    "seeds",
    "iterations",
    "courses",
    "max_steps",
    "variant",
    "bearing_potential",
    "goal_features",
}


def _positive_int(args: dict, key: str, default: int) -> int:
    value = args.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise UsageError(f"{key}={value!r} is invalid: must be a positive integer")
    return value


def _arguments(argv: list[str]):
    """The study's key=value arguments, checked: robot, out, seeds, iterations, courses, max_steps,
    variant, bearing_potential and goal_features."""
    args = parse_key_values(argv, KEYS, USAGE)
    robot = args.get("robot")
    if robot not in ("wheeled", "swimmer"):
        raise UsageError(f"robot={robot!r} is invalid: 'wheeled' or 'swimmer'")
    if "out" not in args:
        raise UsageError("out is required (out=DIR)")
    seed = args.get("seed", 100)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UsageError(f"seed={seed!r} is invalid: must be a non-negative integer")
    n, iterations = _positive_int(args, "seeds", 8), _positive_int(args, "iterations", 40000)
    courses, max_steps = _positive_int(args, "courses", 50), _positive_int(args, "max_steps", 2000)
    seeds = list(range(seed, seed + n))
    variant = str(args.get("variant", "reliable"))
    if not (Path(CONFIG_DIR) / "variant" / f"{variant}.yaml").is_file():
        raise UsageError(f"variant={variant!r} is invalid: no conf/variant/{variant}.yaml")
    potential = args.get("bearing_potential", 0.0)
    if isinstance(potential, bool) or not isinstance(potential, (int, float)) or not 0 <= potential < 1e3:
        raise UsageError(f"bearing_potential={potential!r} is invalid: a number from 0 to below 1000")
    features = args.get("goal_features", "bearing")
    if features not in GOAL_FEATURES:
        raise UsageError(f"goal_features={features!r} is invalid: one of {', '.join(GOAL_FEATURES)}")
    return (
        robot,
        Path(args["out"]),
        seeds,
        iterations,
        courses,
        max_steps,
        variant,
        float(potential),
        features,
    )


def _write_markdown(path: Path, summary: dict, rows) -> None:
    """goal_nav.md: the settings of `summary` (goal_nav.json's) and a row per seed."""
    seeds, potential, features = summary["seeds"], summary["bearing_potential"], summary["goal_features"]
    header = [
        "seed",
        "courses with all 5 waypoints",
        "waypoints reached (mean)",
        "time of a successful course, s (median)",
        "path / course (median of successes)",
    ]
    text = [
        f"# Goal-conditioned DQN on navigation's courses: {summary['robot']}",
        "",
        __doc__.split("\n\n")[1].strip(),
        "",
        f"`+variant={summary['variant']}`, seeds {seeds[0]}-{seeds[-1]}, {summary['iterations']} "
        f"iterations, {summary['courses']} courses (course seed 0), {summary['max_steps']} actions per "
        "course at most"
        + (f"; reward shaped by the bearing potential {potential:g}" if potential else "")
        + (f"; the goal seen as {features}" if features != "bearing" else "")
        + ".",
        "",
        markdown_table(header, rows),
    ]
    write_markdown(path, text)


def _study(argv: list[str]) -> dict:
    robot, out, seeds, iterations, courses, max_steps, variant, potential, features = _arguments(argv)
    print(
        f"goal_nav: training {robot}, seeds {seeds[0]}-{seeds[-1]} in lockstep, {iterations} iterations "
        f"(the goal seen as {features}), then {courses} courses a seed; it prints nothing more until the end",
        file=sys.stderr,
    )
    from ..common.statistics import wilson_interval  # scipy and torch: not for a bad input
    from .navigate import random_courses

    agent, kwargs = train_goal_policy(robot, seeds, iterations, variant, potential, features)
    body = GoalVectorEnv(1, None, **kwargs).body_length
    waypoints = random_courses(courses, body, seed=0)
    rows, per_seed = [], []
    for k, s in enumerate(seeds):
        r = run_courses(agent, k, kwargs, waypoints, max_steps, features)
        ok = r["success"]
        low, high = wilson_interval(int(ok.sum()), courses)
        times = r["time"][ok]
        ratio = r["path_over_course"][ok]
        entry = {
            "seed": s,
            "success_rate": float(ok.mean()),
            "success_ci95": [low, high],
            "waypoints_reached_mean": float(r["reached"].mean()),
            "time_s_median_of_successes": float(np.median(times)) if ok.any() else None,
            "path_over_course_median_of_successes": float(np.median(ratio)) if ok.any() else None,
        }
        per_seed.append(entry)
        rows.append(
            [
                s,
                f"{ok.sum()}/{courses}",
                entry["waypoints_reached_mean"],
                entry["time_s_median_of_successes"],
                entry["path_over_course_median_of_successes"],
            ]
        )
    out.mkdir(parents=True, exist_ok=True)
    summary = {
        "robot": robot,
        "seeds": seeds,
        "iterations": iterations,
        "courses": courses,
        "max_steps": max_steps,
        "variant": variant,
        "bearing_potential": potential,
        "goal_features": features,
        "body_length": body,
        "per_seed": per_seed,
    }
    write_json(out / "goal_nav.json", summary)
    _write_markdown(out / "goal_nav.md", summary, rows)
    return {"out": str(out / "goal_nav.md"), "success_rates": [e["success_rate"] for e in per_seed]}


def main(argv: list[str] | None = None) -> None:
    run_command(argv, USAGE, _study)


if __name__ == "__main__":
    main()
