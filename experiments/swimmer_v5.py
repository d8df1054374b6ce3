"""The learned swimmer gait on Gymnasium's own Swimmer-v5, an environment this package did not write,
and DQN trained on Swimmer-v5 itself through the same discrete joint-velocity actions.

    .venv/bin/python experiments/swimmer_v5.py [--run results/reliable/runs/swimmer-forward]
                                               [--out results/swimmer_v5]

Swimmer-v5's actions are joint torques (gear 150, control in [-1, 1]); its reward is the torso's
x velocity minus 1e-4 |u|^2 per 0.04 s step, 1,000 steps. The gait is the loop of joint states the
run's best seed settles into (by steady_fraction), played as straight strokes between its corners
and tracked by a PD controller on the joints (kp 300, kd 10, clipped to the torque range). Swimmer-v5
draws its chain toward -x and rewards +x, and its drag is MuJoCo's fluid model, not RFT, so two
things are chosen on seeds 0-9: the loop's direction (as learned, or reversed: the backward gait,
§5.1) and the stroke duration; the return is reported on seeds 10-19, never looked at while choosing.

The zero-training reference (Raffin et al., "An Open-Loop Baseline for RL Locomotion Tasks", RLC
2024): each joint tracks its own sine, q_i(t) = A sin(2 pi t / T + i phi), with the same PD
controller; amplitude A, period T and phase lag phi chosen on seeds 0-9 from a grid
(`OPEN_LOOP_GRID`), the return reported on seeds 10-19.

DQN on Swimmer-v5 (snake_dqn.physics.gym_swimmer.GymSwimmerVectorEnv): the reliable config, 5,000
iterations, 10 seeds in lockstep, each action a joint velocity of {-a, 0, a}^2 held for the stroke
time the gait above was played best at on seeds 0-9, with a = (pi / 2) / stroke, so that an action
is a quarter-turn stroke (chosen before training, not tuned); each seed's greedy policy is scored by
Swimmer-v5's own return from its own resets, seeds 10-19.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from snake_dqn.report.analysis import learned_cycle
from snake_dqn.report.jobs import load_job

STROKES = (0.08, 0.12, 0.2, 0.4, 0.8, 1.6, 3.2)  #: seconds per stroke tried on the choosing seeds
KP, KD = 300.0, 10.0
#: the open-loop oscillator's grid, searched on the choosing seeds: amplitude (rad), period (s),
#: phase lag between the joints (rad)
OPEN_LOOP_GRID = {
    "amplitude": (0.6, 0.9, 1.2, 1.5),
    "period": (1.0, 1.3, 1.6, 2.0, 2.5, 3.2, 4.0),
    "phase": tuple(sign * np.pi / d for sign in (1, -1) for d in (12, 8, 6, 4, 3, 2, 1.5)),
}


def loop_corners(
    start: np.ndarray, velocities: np.ndarray, t_interval: float, limits: np.ndarray
) -> np.ndarray:
    """The loop's joint states, one per stroke end: (N, n_joints), the last equal to `start`."""
    corners, alpha = [], np.asarray(start, dtype=float)
    for v in velocities:
        alpha = np.clip(alpha + v * t_interval, limits[:, 0], limits[:, 1])
        corners.append(alpha)
    return np.array(corners)


def play(corners: np.ndarray, stroke: float, seed: int, steps: int = 1000) -> float:
    """Episodic return of Swimmer-v5 tracking the loop: first a stroke from the reset shape to the
    loop's last corner (its start), then the loop, round and round."""
    env = gym.make("Swimmer-v5")
    env.reset(seed=seed)
    q0 = env.unwrapped.data.qpos[3:5].copy()  # the reset shape of `track`'s own env (same seed)
    env.close()
    path = np.vstack([q0, np.tile(np.vstack([corners[-1:], corners]), (steps, 1))])

    def targets(t: float):
        k, frac = int(t // stroke), (t % stroke) / stroke
        a, b = path[k], path[k + 1]
        return a + (b - a) * frac, (b - a) / stroke

    return track(targets, seed, steps)


def track(targets, seed: int, steps: int = 1000) -> float:
    """Episodic return of Swimmer-v5 whose joints follow `targets(t) -> (q, q_dot)` through the PD
    controller (torques clipped to the actuators' range)."""
    env = gym.make("Swimmer-v5")
    env.reset(seed=seed)
    sim = env.unwrapped
    gear = sim.model.actuator_gear[:, 0]
    total = 0.0
    for i in range(steps):
        target, velocity = targets(i * sim.dt)
        q, qd = sim.data.qpos[3:5], sim.data.qvel[3:5]
        action = np.clip((KP * (target - q) + KD * (velocity - qd)) / gear, -1.0, 1.0)
        _, reward, terminated, truncated, _ = env.step(action)
        total += reward
        if terminated or truncated:
            break
    env.close()
    return float(total)


def oscillator(amplitude: float, period: float, phase: float):
    """Joint i's target A sin(w t + i phi) and its velocity: the open-loop gait, no learning."""
    w, lags = 2 * np.pi / period, np.array([0.0, phase])

    def targets(t: float):
        return amplitude * np.sin(w * t + lags), amplitude * w * np.cos(w * t + lags)

    return targets


def open_loop_reference() -> dict:
    """The oscillator chosen on seeds 0-9 over OPEN_LOOP_GRID, and its returns on seeds 10-19."""
    grid = OPEN_LOOP_GRID
    choosing = {
        (a, t, p): float(np.mean([track(oscillator(a, t, p), seed) for seed in range(10)]))
        for a in grid["amplitude"]
        for t in grid["period"]
        for p in grid["phase"]
    }
    (a, t, p), best = max(choosing.items(), key=lambda item: item[1])
    returns = [track(oscillator(a, t, p), seed) for seed in range(10, 20)]
    return {
        "amplitude": a,
        "period_seconds": t,
        "phase": p,
        "choosing_mean_seeds_0_9": best,
        "grid_size": len(choosing),
        "returns_seeds_10_19": returns,
        "mean": float(np.mean(returns)),
        "std": float(np.std(returns, ddof=1)),
    }


def train_dqn(stroke: float, n_seeds: int = 10, overrides=(), evaluations=range(10, 20)) -> list[float]:
    """The reliable config's DQN on Swimmer-v5 (Algorithm 1's loop over the agent's seam), each action
    a quarter-turn stroke of `stroke` seconds; returns each seed's mean Swimmer-v5 return over resets
    `evaluations` (10-19). `overrides` go on top of the reliable config (a test's short budget)."""
    from omegaconf import OmegaConf

    from snake_dqn.dqn.loop import algorithm1
    from snake_dqn.physics.gym_swimmer import GymSwimmerVectorEnv, swimmer_v5_return
    from snake_dqn.run.checkpoint import Policy
    from snake_dqn.run.config import compose_train_config
    from snake_dqn.run.learner import build_agent

    cfg = compose_train_config(["+variant=reliable", "robot=swimmer", "task=forward", *overrides])
    a = OmegaConf.to_object(cfg.agent)
    a.a_max = a.a_interval = speed = (np.pi / 2) / stroke
    kwargs = {"task": "forward", "t_interval": stroke, "a_max": speed, "a_interval": speed}
    kwargs.update(c1=cfg.task.c1, c2=cfg.task.c2, c3=cfg.task.c3)
    env = GymSwimmerVectorEnv(n_seeds, max_episode_steps=None, **kwargs)
    seeds = list(range(n_seeds))
    agent = build_agent(a, env, seeds)
    algorithm1(agent, env, seeds)
    returns = []
    for k, seed in enumerate(seeds):
        policy = Policy(agent.q, {}, k, seed)
        runs = [swimmer_v5_return(policy, env.action_values, stroke, s) for s in evaluations]
        returns.append(float(np.mean(runs)))
    return returns


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, default=Path("results/reliable/runs/swimmer-forward"))
    parser.add_argument("--out", type=Path, default=Path("results/swimmer_v5"))
    args = parser.parse_args()
    job = load_job(args.run)
    env = job.env()
    looped = [s for s in job.seeds if learned_cycle(env, s.rollout) is not None]
    best = max(looped, key=lambda s: s.metrics["eval"]["steady_fraction"])
    start, velocities = learned_cycle(env, best.rollout)
    corners = loop_corners(start, velocities, env.t_interval, env.robot.joint_limits)
    loops = {
        "as learned": corners,
        "reversed": loop_corners(corners[-1], -velocities[::-1], env.t_interval, env.robot.joint_limits),
    }
    choosing = {
        (name, stroke): float(np.mean([play(c, stroke, seed) for seed in range(10)]))
        for name, c in loops.items()
        for stroke in STROKES
    }
    (name, stroke), _ = max(choosing.items(), key=lambda item: item[1])
    returns = [play(loops[name], stroke, seed) for seed in range(10, 20)]
    result = {
        "run": str(args.run),
        "seed_of_the_gait": best.seed,
        "loop_corners": loops[name].tolist(),
        "direction": name,
        "stroke_seconds": stroke,
        "choosing_seeds_0_9": {f"{n}, {s} s": v for (n, s), v in choosing.items()},
        "returns_seeds_10_19": returns,
        "mean": float(np.mean(returns)),
        "std": float(np.std(returns, ddof=1)),
    }
    result["open_loop"] = open_loop_reference()
    dqn = train_dqn(stroke)
    result["dqn_stroke_seconds"] = stroke
    result["dqn_returns_per_seed"] = dqn
    result["dqn_mean"], result["dqn_std"] = float(np.mean(dqn)), float(np.std(dqn, ddof=1))
    args.out.mkdir(parents=True, exist_ok=True)
    tmp = args.out / "swimmer_v5.json.tmp"
    tmp.write_text(json.dumps(result, indent=2))
    tmp.replace(args.out / "swimmer_v5.json")
    print(json.dumps({k: v for k, v in result.items() if k != "choosing_seeds_0_9"}, indent=1))
    for key, value in result["choosing_seeds_0_9"].items():
        print(f"  choosing: {key:<22} mean return {value:8.1f}")


if __name__ == "__main__":
    main()
