"""Greedy rollouts of a trained Q-network from the documented start state, and their outputs."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .dqn import FastQ, QNetwork
from .dqn.network import greedy_actions, q_function  # noqa: F401  (greedy_actions: public here too)
from .envs import make_backend_env
from .io import atomic_write


def rollout(
    policy, n_seeds: int, env_kwargs: dict, duration: float, backend: dict | None = None, perturbation=None
) -> dict[str, np.ndarray]:
    """Roll `policy(obs, env) -> actions (K,)` out for `duration` seconds in K copies of the env from the
    robot's `start_shape()` (wheeled (-pi/4, pi/4), swimmer all joints 0, as the released code) and
    theta = 0.

    `backend`: make_backend_env's backend and physics (None: the exact kinematic step);
    `perturbation`: a snake_dqn.perturb.Perturbation of the robot the policy runs on (None: exact).
    Returns arrays with a leading seed axis: t (n+1,), x, y, theta (unwrapped), alpha (K, n+1, n_joints),
    action (K, n+1; -1 at t = 0), rejected (K, n+1) and reward (K, n+1; 0 at t = 0)."""
    if perturbation is not None and not perturbation.exact:
        from .perturb import PerturbedVectorEnv, perturbed_kwargs

        base = make_backend_env(n_seeds, **(backend or {}), **perturbed_kwargs(env_kwargs, perturbation))
        env = PerturbedVectorEnv(base, perturbation, seed=0)
    else:
        env = make_backend_env(n_seeds, **(backend or {}), **env_kwargs)
    n_steps = max(1, int(round(duration / env.t_interval)))
    obs, info = env.reset(seed=0, options={"alpha": env.robot.start_shape(), "theta": 0.0})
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


def greedy_rollout(
    network: QNetwork | FastQ,
    env_kwargs: dict,
    duration: float,
    masked: bool = False,
    backend=None,
    perturbation=None,
) -> dict[str, np.ndarray]:
    """Every seed's greedy policy (argmax_a Q; with `masked`, over the actions that move the joints,
    as agent.mask_null_actions trains it) rolled out by `rollout`."""
    network = q_function(network)
    k = network.n_seeds

    def policy(obs, env):
        return greedy_actions(network, obs, env.action_masks() if masked else None)

    return rollout(policy, k, env_kwargs, duration, backend, perturbation)


def displacement(rollout: dict, seed_index: int) -> dict[str, float]:
    """Net dx, dy, dtheta (unwrapped) of one seed's rollout, and its duration."""
    return {
        "duration": float(rollout["t"][-1]),
        "dx": float(rollout["x"][seed_index, -1] - rollout["x"][seed_index, 0]),
        "dy": float(rollout["y"][seed_index, -1] - rollout["y"][seed_index, 0]),
        "dtheta": float(rollout["theta"][seed_index, -1] - rollout["theta"][seed_index, 0]),
    }


def write_rollout_csv(path: Path, rollout: dict, seed_index: int, action_values: np.ndarray) -> None:
    """t, x, y, theta, alpha_1..n, action index and its joint velocities, one row per action."""
    n_joints = rollout["alpha"].shape[-1]

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as f:
            out = csv.writer(f)
            out.writerow(
                [
                    "t",
                    "x",
                    "y",
                    "theta",
                    *[f"alpha{j + 1}" for j in range(n_joints)],
                    "action",
                    *[f"alpha_dot{j + 1}" for j in range(n_joints)],
                ]
            )
            for i, t in enumerate(rollout["t"]):
                a = int(rollout["action"][seed_index, i])
                velocity = action_values[a] if a >= 0 else np.zeros(n_joints)
                out.writerow(
                    [
                        f"{t:.6g}",
                        *(f"{rollout[k][seed_index, i]:.12g}" for k in ("x", "y", "theta")),
                        *(f"{v:.12g}" for v in rollout["alpha"][seed_index, i]),
                        a,
                        *(f"{v:.12g}" for v in velocity),
                    ]
                )

    atomic_write(path, write)


def write_gait_figure(path: Path, rollout: dict, seed_index: int, title: str) -> None:
    """Fig. 4 style: joint angles, then x, y, theta against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = rollout["t"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    for j in range(rollout["alpha"].shape[-1]):
        top.plot(t, rollout["alpha"][seed_index, :, j], label=rf"$\alpha_{j + 1}$")
    top.set_ylabel("joint angle (rad)")
    top.legend(loc="upper right", fontsize=8)
    for key, label in (("x", "x"), ("y", "y"), ("theta", r"$\theta$ (rad)")):
        bottom.plot(t, rollout[key][seed_index], label=label)
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("pose")
    bottom.legend(loc="upper left", fontsize=8)
    top.set_title(title)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=120))
    plt.close(fig)


def write_learning_curve(path: Path, history: list[dict], title: str) -> None:
    """learning_curve.png: the periodic evaluations' displacement and its fraction of the optimal
    policy's, against training iterations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not history:
        return
    iterations = [e["iteration"] for e in history]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    top.plot(iterations, [e["progress"] for e in history], "-o", ms=3)
    top.set_ylabel("evaluation progress")
    bottom.plot(iterations, [e["fraction_of_optimal"] for e in history], "-o", ms=3)
    bottom.axhline(0.9, color="k", ls=":", lw=0.8)
    bottom.set_ylabel("fraction of optimal")
    bottom.set_xlabel("training iterations")
    top.set_title(title)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    plt.close(fig)
