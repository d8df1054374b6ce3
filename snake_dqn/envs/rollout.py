"""A policy rolled out in a vector env from the documented start state, recorded step by step."""

from __future__ import annotations

import numpy as np


def rollout(policy, env, duration: float, start=None) -> dict[str, np.ndarray]:
    """Roll `policy(obs, env) -> actions (K,)` out for `duration` seconds in the K copies of `env` (a
    SnakeVectorEnv or a wrapper of one) from joint angles `start` (default: the robot's
    `start_shape()`, wheeled (-pi/4, pi/4), swimmer all joints 0, as the released code) and theta = 0.

    Returns arrays with a leading seed axis: t (n+1,), x, y, theta (unwrapped), alpha (K, n+1, n_joints),
    action (K, n+1; -1 at t = 0), rejected (K, n+1) and reward (K, n+1; 0 at t = 0)."""
    n_seeds = env.num_envs
    n_steps = max(1, int(round(duration / env.t_interval)))
    alpha = env.robot.start_shape() if start is None else np.asarray(start, dtype=float)
    obs, info = env.reset(seed=0, options={"alpha": alpha, "theta": 0.0})
    record = {key: [info[key]] for key in ("x", "y", "theta_unwrapped", "rejected")}
    record["alpha"], record["action"] = [env.alpha.copy()], [np.full(n_seeds, -1)]
    record["reward"] = [np.zeros(n_seeds)]
    for _ in range(n_steps):
        actions = policy(obs, env)
        obs, reward, _, _, info = env.step(actions)
        for key in ("x", "y", "theta_unwrapped", "rejected"):
            record[key].append(info[key])
        record["alpha"].append(env.alpha.copy())
        record["action"].append(actions)
        record["reward"].append(reward)
    out = {key: np.stack(values, axis=1) for key, values in record.items()}
    out["theta"] = out.pop("theta_unwrapped")
    out["t"] = np.arange(n_steps + 1) * env.t_interval
    return out
