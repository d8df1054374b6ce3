"""Gymnasium's own Swimmer-v5, an environment this package did not write: the learned swimmer gait
on it, the open-loop oscillator, and DQN trained on it through joint-velocity strokes and through
torque bins on its own observation.

    .venv/bin/python experiments/swimmer_v5.py [--run results/reliable/runs/swimmer-forward]
        [--out results/swimmer_v5] [--parts gait,open_loop,action_sets,velocity_dqn,torque_dqn]
        [--config TORQUE_CONFIG]
    .venv/bin/python experiments/swimmer_v5.py --parts choose --candidates A,B,...
        [--choose-seeds 0-1] [--choose-steps 300000]

Each part is written into OUT/swimmer_v5.json as it finishes (parts not run are kept from it), then
the tables OUT/swimmer_v5.md.

Swimmer-v5's actions are joint torques (gear 150, control in [-1, 1]); its reward is the torso's
x velocity minus 1e-4 |u|^2 per 0.04 s step, 1,000 steps. The gait is the loop of joint states the
run's best seed settles into (by steady_fraction), played as straight strokes between its corners
and tracked by a PD controller on the joints (kp 300, kd 10, clipped to the torque range). Swimmer-v5
draws its chain toward -x and rewards +x, and its drag is MuJoCo's fluid model, not RFT, so two
things are chosen on resets 0-9: the loop's direction (as learned, or reversed: the backward gait,
§5.1) and the stroke duration; the return is reported on resets 10-19, never looked at while choosing.

The zero-training reference (Raffin et al., "An Open-Loop Baseline for RL Locomotion Tasks", RLC
2024): each joint tracks its own sine, q_i(t) = A sin(2 pi t / T + i phi), with the same PD
controller; amplitude A, period T and phase lag phi chosen on resets 0-9 from a grid
(`OPEN_LOOP_GRID`), the return reported on resets 10-19.

DQN on Swimmer-v5 (snake_dqn.physics.gym_swimmer.GymSwimmerVectorEnv): the reliable config, 5,000
iterations, 10 seeds in lockstep, each action a joint velocity of {-a, 0, a}^2 held for the stroke
time the gait above was played best at on resets 0-9, with a = (pi / 2) / stroke, so that an action
is a quarter-turn stroke (chosen before training, not tuned); each seed's greedy policy is scored by
Swimmer-v5's own return from its own resets 10-19.

DQN on Swimmer-v5's own observation (snake_dqn.physics.swimmer_v5_env.SwimmerV5TorqueEnv, the
`torque_dqn` part): a named config of conf/swimmer_v5/ (bins, repeat, env steps, the agent's
overrides; TORQUE_CONFIG, chosen on training seeds 0-3 and resets 0-9), seeds TORQUE_SEEDS, each
greedy policy scored on resets 10-19 every EVAL_EVERY episodes and at the end. The `choose` part
(not among the default parts) is how TORQUE_CONFIG is chosen: candidate configs trained on training
seeds of their own, their greedy policies scored on resets 0-9, a round per set of seeds and budget
(CHOICE_KEY in swimmer_v5.json, a table each in swimmer_v5.md). The `action_sets` part
probes what each candidate action set can carry: the oscillator's PD torques rounded to the set's
bins and held for its steps.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import re
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from snake_dqn.common.files import write_json
from snake_dqn.dqn.fast_engine import greedy_actions
from snake_dqn.physics.swimmer_v5_env import EPISODE_STEPS, policy_returns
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


#: the torque DQN's candidate action sets, (bins per joint, steps a torque pair is held)
ACTION_SETS = ((3, 4), (5, 4), (3, 2), (5, 2), (3, 1))
#: the oscillators each action set is probed with (amplitude, period, phase lag)
HELD_GRID = [
    (a, t, p) for a in (0.9, 1.2, 1.5) for t in (1.3, 1.6, 2.0) for p in (-np.pi / 12, -np.pi / 8, -np.pi / 6)
]


def held_torque_oscillator(bins: int, repeat: int, targets, seed: int, steps: int = 1000) -> float:
    """Swimmer-v5's return of the PD-tracked oscillator `targets` when its torques are rounded to
    the action set's nearest bin pair and held for `repeat` steps (the PD torque of the hold's middle):
    a controller that one action set can carry, the probe of what it costs a gait."""
    from snake_dqn.physics.swimmer_v5_env import torque_bins

    pairs = torque_bins(bins)
    env = gym.make("Swimmer-v5")
    env.reset(seed=seed)
    sim = env.unwrapped
    gear, total = sim.model.actuator_gear[:, 0], 0.0
    for i in range(0, steps, repeat):
        target, velocity = targets((i + repeat / 2) * sim.dt)
        q, qd = sim.data.qpos[3:5], sim.data.qvel[3:5]
        u = np.clip((KP * (target - q) + KD * (velocity - qd)) / gear, -1.0, 1.0)
        torque = pairs[np.abs(pairs - u).sum(axis=1).argmin()]
        for _ in range(repeat):
            total += float(sim.step(torque)[1])
    env.close()
    return total


def action_set_probe(resets=range(5)) -> dict:
    """Each candidate action set's best held-torque oscillator over HELD_GRID, mean over `resets`
    (choosing resets only): how much of the oscillator's return the action set can carry."""
    out = {}
    for bins, repeat in ACTION_SETS:
        scores = [
            np.mean([held_torque_oscillator(bins, repeat, oscillator(*g), r) for r in resets])
            for g in HELD_GRID
        ]
        best = int(np.argmax(scores))
        out[f"{bins} bins, {repeat} steps"] = {
            "return": float(scores[best]),
            "oscillator": list(HELD_GRID[best]),
        }
    return out


def open_loop_reference() -> dict:
    """The oscillator chosen on resets 0-9 over OPEN_LOOP_GRID, and its returns on resets 10-19."""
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


TORQUE_CONFIGS = Path(__file__).resolve().parents[1] / "conf" / "swimmer_v5"


def greedy_returns(agent, env, resets) -> np.ndarray:
    """(K, len(resets)) each seed's greedy policy (argmax_a Q, no exploration draw) on Swimmer-v5."""
    return policy_returns(
        lambda obs: greedy_actions(agent.online, obs, agent.allowed(obs)), env, list(resets)
    )


#: the keys of a conf/swimmer_v5/ file (`base` only in a file that names one)
TORQUE_KEYS = ("base", "bins", "repeat", "env_steps", "previous_action", "overrides")


def torque_config(name: str, _seen: tuple = ()) -> dict:
    """conf/swimmer_v5/NAME.yaml: the action set (bins, repeat, previous_action), the env-step budget
    per seed and the agent's overrides on top of the train config. A file with `base: OTHER` is
    OTHER with its own keys, its overrides after OTHER's (the later one wins). A name without a
    file, an unknown key, a base that leads back to itself and a value out of range are refused
    with one line naming the file, the key and the value."""
    from omegaconf import OmegaConf

    path = TORQUE_CONFIGS / f"{name}.yaml"
    where = f" (the base of {_seen[-1]}.yaml)" if _seen else ""
    if not path.is_file():
        known = sorted(p.stem for p in TORQUE_CONFIGS.glob("*.yaml"))
        raise SystemExit(
            f"swimmer_v5 config={name!r}{where}: no conf/swimmer_v5/{name}.yaml (known: {known})"
        )
    if name in _seen:
        raise SystemExit(
            f"swimmer_v5 config={name!r}: its bases lead back to it ({' -> '.join([*_seen, name])})"
        )
    c = OmegaConf.to_container(OmegaConf.load(path), resolve=True) or {}
    unknown = [k for k in c if k not in TORQUE_KEYS]
    if unknown:
        raise SystemExit(
            f"conf/swimmer_v5/{name}.yaml: unknown key {unknown[0]!r} (known: {', '.join(TORQUE_KEYS)})"
        )
    overrides = c.get("overrides") or []
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise SystemExit(f"conf/swimmer_v5/{name}.yaml: overrides={overrides!r}: need a list of overrides")
    if "base" in c:  # a config that names its base changes only what it lists
        if not isinstance(c["base"], str):
            raise SystemExit(f"conf/swimmer_v5/{name}.yaml: base={c['base']!r}: need the name of a config")
        base = torque_config(c.pop("base"), (*_seen, name))
        c = {**base, **c, "overrides": [*base["overrides"], *overrides]}
    else:
        c = {"previous_action": False, **c, "overrides": overrides}
    if not _seen:
        _check_torque_values(name, c)
    return c


def _integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _whole_episodes(env_steps) -> bool:
    """A budget of env steps a seed the torque DQN can train for: whole episodes, at most 1M."""
    return _integer(env_steps) and 0 < env_steps <= 1_000_000 and env_steps % EPISODE_STEPS == 0


def _check_torque_values(name: str, c: dict) -> None:
    """The resolved config's action set and budget, each refused by key and value."""
    missing = [k for k in ("bins", "repeat", "env_steps") if k not in c]
    if missing:
        raise SystemExit(f"conf/swimmer_v5/{name}.yaml: no {missing[0]} (nor in its bases)")
    checks = {
        "bins": (_integer(c["bins"]) and c["bins"] >= 2, "an integer >= 2"),
        "repeat": (
            _integer(c["repeat"]) and c["repeat"] >= 1 and EPISODE_STEPS % c["repeat"] == 0,
            "a divisor of 1000",
        ),
        "env_steps": (_whole_episodes(c["env_steps"]), "whole episodes of 1,000, at most 1M"),
        "previous_action": (isinstance(c["previous_action"], bool), "true or false"),
    }
    for key, (ok, need) in checks.items():
        if not ok:
            raise SystemExit(f"conf/swimmer_v5/{name}.yaml: {key}={c[key]!r}: need {need}")


class EpisodeReturns:
    """A harness for `algorithm1` that keeps each training episode's return per seed (epsilon-greedy,
    a learning curve), prints their mean every `every` episodes and, every `eval_every` episodes,
    scores the greedy policies on Swimmer-v5's resets `resets` (an env of its own, so training's
    sims and generators are untouched) and hands the scores to `on_eval(episodes, returns)`."""

    def __init__(self, agent, every: int = 25, eval_every: int = 0, eval_env=None, resets=(), on_eval=None):
        self.agent, self.n_seeds, self.every, self.curve = agent, len(agent.seeds), every, []
        self.eval_every, self.eval_env, self.resets, self.on_eval = eval_every, eval_env, resets, on_eval

    def begin(self):
        return 0, None, np.zeros(self.n_seeds)

    def log_losses(self, t, td_error, q_values) -> None:
        pass

    def after_iteration(self, t, epsilon, obs, episode_return, episode_end) -> None:
        if not episode_end:
            return
        self.curve.append([float(r) for r in episode_return])
        episodes = len(self.curve)
        if episodes % self.every == 0:
            recent = np.mean(self.curve[-self.every :], axis=0).round(1).tolist()
            print(f"episode {episodes}, epsilon {epsilon:.3f}: returns {recent}", flush=True)
        if self.eval_every and episodes % self.eval_every == 0:
            returns = greedy_returns(self.agent, self.eval_env, self.resets)
            means = returns.mean(axis=1).round(1).tolist()
            print(f"episode {episodes}: greedy on resets {list(self.resets)}: {means}", flush=True)
            self.on_eval(episodes, returns)

    def finish(self):
        return self.curve


def train_torque_dqn(
    name: str, seeds, resets, env_steps=None, overrides=(), keep=None, eval_every=0, on_eval=None
) -> dict:
    """DQN on Swimmer-v5's own observation and torque bins (conf/swimmer_v5/NAME.yaml), seeds in
    lockstep, each for env_steps 0.04 s steps (the config's budget unless given); each seed's greedy
    policy is scored by Swimmer-v5's return from every reset in `resets`. A list `keep` gets the
    trained (agent, env). `overrides` go on top of the config's (a test's short budget). With
    eval_every, the greedy policies are scored on `resets` every eval_every episodes too (on_eval)."""
    from omegaconf import OmegaConf

    from snake_dqn.common.threads import compute_threads
    from snake_dqn.dqn.loop import algorithm1
    from snake_dqn.physics.swimmer_v5_env import SwimmerV5TorqueEnv
    from snake_dqn.run.config import compose_train_config
    from snake_dqn.run.learner import build_agent

    c = torque_config(name)
    env_steps = int(env_steps or c["env_steps"])
    if not _whole_episodes(env_steps):
        raise SystemExit(f"swimmer_v5 env_steps={env_steps}: need whole episodes of 1,000, at most 1M")
    sims = {"bins": c["bins"], "repeat": c["repeat"], "previous_action": c["previous_action"]}
    env = SwimmerV5TorqueEnv(len(seeds), **sims)
    episodes = [f"agent.episodes={env_steps // EPISODE_STEPS}"]
    per_episode = [f"agent.iterations_per_episode={env.decisions_per_episode}"]
    cfg = compose_train_config([*c["overrides"], *episodes, *per_episode, *overrides])
    with compute_threads(int(cfg.torch_threads)):  # torch's and the BLAS libraries', as a training's
        agent = build_agent(OmegaConf.to_object(cfg.agent), env, list(seeds))
        eval_env = SwimmerV5TorqueEnv(len(seeds), **sims) if eval_every else None
        harness = EpisodeReturns(
            agent, eval_every=eval_every, eval_env=eval_env, resets=resets, on_eval=on_eval
        )
        started = time.time()
        curve = algorithm1(agent, env, list(seeds), harness=harness)
        trained = time.time() - started
        returns = greedy_returns(agent, env, resets)
    if keep is not None:
        keep.append((agent, env))
    return {
        "config": name,
        "seeds": list(seeds),
        "resets": list(resets),
        "env_steps_per_seed": env_steps,
        "train_seconds": trained,
        "returns": returns.tolist(),
        "mean_per_seed": returns.mean(axis=1).tolist(),
        "training_episode_returns": curve,
    }


#: the torque DQN's config, chosen in five rounds on training seeds 0-1 and 0-3 (resets 0-9): conf/swimmer_v5/
TORQUE_CONFIG = "torque3_r4_prev_u4_m50k_lrdecay"
#: the reported training seeds, none of them looked at while choosing. 100-104 were reported before
#: and seen while the second round of candidates was designed, 105-109 (the second round's choice
#: reported there) while the third was (docs/swimmer_v5.md), so the fifth round's choice is
#: reported on 110-114; no round is ever run on any of them
TORQUE_SEEDS = range(110, 115)
REPORTED_SEEDS = range(100, 115)
HELD_OUT = range(10, 20)  #: Swimmer-v5's resets every reported return is the mean over
EVAL_EVERY = 100  #: episodes between the torque DQN's greedy scores on HELD_OUT (a learning curve)
CHOOSING_SEEDS = range(2)  #: the training seeds the torque configs are chosen on (the `choose` part)
CHOOSING_RESETS = range(10)  #: ... and the resets their greedy policies are scored on there
CHOOSING_STEPS = 300_000  #: env steps a seed each candidate trains for in the `choose` part
#: earlier torque DQNs on the reported seeds (their dqn_* fields and `why` they are kept), rows of the table
EARLIER_KEY = "torque_dqn_earlier"
CHOICE_KEY = "torque_choice_resets_0_9"  #: the `choose` part's rounds in swimmer_v5.json (choice_round)


def gait_part(run: Path) -> dict:
    """The learned kinematic gait, its direction and stroke chosen on resets 0-9, on resets 10-19."""
    job = load_job(run)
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
    returns = [play(loops[name], stroke, seed) for seed in HELD_OUT]
    return {
        "run": str(run),
        "seed_of_the_gait": best.seed,
        "loop_corners": loops[name].tolist(),
        "direction": name,
        "stroke_seconds": stroke,
        "choosing_seeds_0_9": {f"{n}, {s} s": v for (n, s), v in choosing.items()},
        "returns_seeds_10_19": returns,
        "mean": float(np.mean(returns)),
        "std": float(np.std(returns, ddof=1)),
    }


def velocity_dqn_part(stroke: float) -> dict:
    """DQN through the package's joint-velocity strokes (train_dqn), 10 seeds, resets 10-19."""
    dqn = train_dqn(stroke)
    return {
        "dqn_velocity_stroke_seconds": stroke,
        "dqn_velocity_returns_per_seed": dqn,
        "dqn_velocity_mean": float(np.mean(dqn)),
        "dqn_velocity_std": float(np.std(dqn, ddof=1)),
    }


def torque_fields(name: str, seeds, env_steps: int, returns, progress: dict) -> dict:
    """The snapshot's torque-DQN fields for greedy policies after env_steps a seed: `returns` (K, 10)
    on resets 10-19, or (K,) their means when only those are kept (a progress point)."""
    returns = np.asarray(returns, dtype=float)
    per_seed = returns.mean(axis=1) if returns.ndim == 2 else returns
    fields = {
        "dqn_config": name,
        "dqn_training_seeds": list(seeds),
        "dqn_env_steps_per_seed": int(env_steps),
        "dqn_returns_per_seed": per_seed.tolist(),
        "dqn_mean": float(per_seed.mean()),
        "dqn_std": float(per_seed.std(ddof=1)),
        "dqn_progress": {str(k): v for k, v in progress.items()},
    }
    if returns.ndim == 2:
        fields["dqn_returns"] = returns.tolist()
    return fields


def torque_dqn_part(name: str = TORQUE_CONFIG, seeds=TORQUE_SEEDS, on_eval=None) -> dict:
    """DQN on Swimmer-v5's own observation and torque bins (train_torque_dqn), resets 10-19, and the
    greedy policies' returns there every EVAL_EVERY episodes (`dqn_progress`). on_eval gets the
    fields as of each such point, so a run stopped early leaves the snapshot of its last one."""
    progress, seeds = {}, list(seeds)

    def evaluated(episodes, returns):
        steps = episodes * EPISODE_STEPS
        progress[steps] = returns.mean(axis=1).tolist()
        if on_eval:
            on_eval(torque_fields(name, seeds, steps, returns, progress))

    r = train_torque_dqn(name, seeds, HELD_OUT, eval_every=EVAL_EVERY, on_eval=evaluated)
    fields = torque_fields(name, seeds, r["env_steps_per_seed"], r["returns"], progress)
    fields["dqn_train_seconds"] = r["train_seconds"]
    fields["dqn_training_episode_returns"] = r["training_episode_returns"]
    return fields


def choose_part(names, seeds=CHOOSING_SEEDS, env_steps: int = CHOOSING_STEPS, on_eval=None) -> dict:
    """Each candidate config of conf/swimmer_v5/ trained on `seeds` for env_steps a seed, its
    greedy policies scored on CHOOSING_RESETS every EVAL_EVERY episodes and at the end: {name: {env
    steps: mean return per seed}}. on_eval gets the whole table at each such point (a stopped run
    keeps it)."""
    table: dict = {}
    for name in names:
        table[name] = {}

        def evaluated(episodes, returns, name=name):
            table[name][str(episodes * EPISODE_STEPS)] = returns.mean(axis=1).round(1).tolist()
            if on_eval:
                on_eval(table)

        r = train_torque_dqn(
            name, seeds, CHOOSING_RESETS, env_steps, eval_every=EVAL_EVERY, on_eval=evaluated
        )
        if str(env_steps) not in table[name]:  # a budget that does not end on an evaluation: its end's
            table[name][str(env_steps)] = np.round(r["mean_per_seed"], 1).tolist()
            if on_eval:
                on_eval(table)
    return table


def choice_round(seeds, env_steps: int) -> str:
    """The name of a round of the `choose` part: its training seeds and budget."""
    return f"seeds {seeds[0]}-{seeds[-1]}, {env_steps:,} env steps a seed"


def choose_into(out: Path, result: dict, names, seeds=CHOOSING_SEEDS, env_steps=CHOOSING_STEPS) -> dict:
    """choose_part for `names` (every name's file checked before any training) as a round of
    result's CHOICE_KEY (a candidate run again in a round replaces its row), written to OUT at each
    evaluation (write_result: another `choose` process's candidates in OUT are kept); returns
    CHOICE_KEY's rounds as last written."""
    for name in names:
        torque_config(name)
    seeds = list(seeds)
    key = choice_round(seeds, env_steps)
    written = {"rounds": merged_rounds(result.get(CHOICE_KEY, {}), {key: {}})}

    def write(table):
        written["rounds"] = write_result(out, result, own={key: table})

    choose_part(names, seeds, env_steps, on_eval=write)
    return written["rounds"]


def merged_rounds(*layers: dict) -> dict:
    """Choosing rounds ({round: {candidate: curve}}) merged, a later layer's candidate replacing an
    earlier one's in the same round."""
    rounds: dict = {}
    for layer in layers:
        for key, table in layer.items():
            rounds[key] = {**rounds.get(key, {}), **table}
    return rounds


@contextlib.contextmanager
def _locked(out: Path):
    """OUT's swimmer_v5.json to this process alone while it reads and rewrites it (an advisory lock
    on OUT/.swimmer_v5.lock, which stays: removing it would race with a process waiting on it)."""
    import fcntl

    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".swimmer_v5.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def earlier_row(result: dict, why: str) -> dict:
    """The torque DQN's fields of `result` (torque_fields) without its training curve, with `why`
    it is kept: an entry of EARLIER_KEY."""
    fields = {k: v for k, v in result.items() if k.startswith("dqn_") and not k.startswith("dqn_velocity")}
    fields.pop("dqn_training_episode_returns", None)
    return {**fields, "why": why}


def _check_composes(name: str) -> None:
    """conf/swimmer_v5/NAME.yaml resolves (torque_config) and its overrides compose onto the train
    config, or one line naming the file and Hydra's reason."""
    from snake_dqn.run.config import compose_train_config

    c = torque_config(name)
    try:
        compose_train_config(c["overrides"])
    except Exception as error:  # Hydra's and OmegaConf's errors, several lines: the first names the key
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise SystemExit(f"conf/swimmer_v5/{name}.yaml: {first}") from None


def write_result(out: Path, result: dict, own: dict | None = None) -> dict:
    """`result` as OUT/swimmer_v5.json, whole or not at all (snake_dqn.common.files.write_json), under
    OUT's lock, with the choosing rounds (CHOICE_KEY) OUT holds now kept: another `choose` process
    into the same folder may have added candidates since this one read it. `own` ({round: {candidate:
    curve}}) is a `choose` part's write: its candidates replace theirs, and every other field is OUT's
    as it is now (a part that writes fields, run beside it into OUT, keeps them). Two such parts at
    once into one OUT are not merged: the last one written holds its fields. Returns the rounds written."""
    with _locked(out):
        path = out / "swimmer_v5.json"
        on_disk = json.loads(path.read_text()) if path.is_file() else {}
        rounds = merged_rounds(result.get(CHOICE_KEY, {}), on_disk.get(CHOICE_KEY, {}), own or {})
        whole = {**result, **(on_disk if own is not None else {})}
        write_json(path, {**whole, CHOICE_KEY: rounds} if rounds else whole)
    return rounds


PUBLISHED = "366, 359, 355, 346, 282"  #: rl-baselines3-zoo, 1M steps: TRPO, TD3, ARS, SAC, PPO


def _mean_std(values) -> str:
    return f"{np.mean(values):.0f} +- {np.std(values, ddof=1):.0f}" if len(values) > 1 else "-"


def table_rows(result: dict) -> list[list]:
    """The table's rows for every part the result holds: what it is, mean +- std, per-seed range (for
    the torque DQNs, the reported one and the earlier ones kept, also the IQM over seeds with its 95%
    bootstrap CI and the seeds at 360)."""
    rows = []
    if "open_loop" in result:
        returns = result["open_loop"]["returns_seeds_10_19"]
        rows.append(["open-loop oscillator (zero training, chosen on resets 0-9)", _mean_std(returns), "-"])
    if "returns_seeds_10_19" in result:
        name = f"the learned kinematic gait, tracked (seed {result['seed_of_the_gait']})"
        rows.append([name, _mean_std(result["returns_seeds_10_19"]), "-"])
    if "dqn_velocity_returns_per_seed" in result:
        v, stroke = result["dqn_velocity_returns_per_seed"], result["dqn_velocity_stroke_seconds"]
        name = f"DQN, joint-velocity strokes of {stroke} s (reliable, 5,000 actions, {len(v)} seeds)"
        rows.append([name, _mean_std(v), f"{min(v):.0f} to {max(v):.0f}"])
    if "dqn_config" in result:
        rows.append(
            _torque_row(
                result, f"; seeds {result['dqn_training_seeds'][0]}-{result['dqn_training_seeds'][-1]}"
            )
        )
    for earlier in result.get(EARLIER_KEY, []):
        rows.append(_torque_row(earlier, f"; {earlier['why']}"))
    rows.append(
        ["published, 1M steps (rl-baselines3-zoo, on Swimmer-v3): TRPO, TD3, ARS, SAC, PPO", PUBLISHED, "-"]
    )
    return rows


def _torque_row(fields: dict, note: str = "") -> list:
    """A torque DQN's row from its dqn_* fields (torque_fields): mean +- std over seeds, their
    range, the IQM with its 95% bootstrap CI and the seeds at 360."""
    from snake_dqn.common.statistics import bootstrap_iqm, iqm

    d, steps = fields["dqn_returns_per_seed"], fields["dqn_env_steps_per_seed"]
    name = f"DQN, torque bins (`{fields['dqn_config']}`, {steps:,} steps, {len(d)} seeds{note})"
    low, high = bootstrap_iqm([np.asarray(d)], np.random.default_rng(0))
    spread = f"{min(d):.0f} to {max(d):.0f}; IQM {iqm(d):.0f} [{low:.0f}, {high:.0f}]"
    return [name, _mean_std(d), f"{spread}; {sum(x >= 360 for x in d)}/{len(d)} at 360"]


def write_table(out: Path, result: dict) -> None:
    """swimmer_v5.md: every row the result holds, on Swimmer-v5's resets 10-19, and the torque DQN
    seed by seed."""
    from snake_dqn.common.tables import markdown_table, write_markdown

    header = ["Swimmer-v5, resets 10-19", "return (mean +- std over seeds)", "per seed"]
    lines = ["# Swimmer-v5 (make swimmer-v5)", "", "## Returns on resets 10-19", ""]
    lines += [markdown_table(header, table_rows(result)), "", "Gymnasium's reward threshold: 360."]
    if "dqn_returns" in result:  # each reset's return (a run's end; a progress point keeps means)
        lines += ["", "## The torque DQN seed by seed", ""]
        pairs = zip(result["dqn_training_seeds"], result["dqn_returns"])
        table = [[seed, np.mean(r), np.min(r), np.max(r)] for seed, r in pairs]
        header = ["training seed", "mean over resets 10-19", "lowest", "highest"]
        lines.append(markdown_table(header, table, digits=4))
    if result.get("dqn_progress"):
        lines += ["", "## The torque DQN's greedy policies during training", ""]
        seeds = result.get("dqn_training_seeds", [])
        header = ["env steps a seed", "mean over seeds", *[f"seed {s}" for s in seeds]]
        rows = [[f"{int(k):,}", np.mean(v), *v] for k, v in result["dqn_progress"].items()]
        lines.append(markdown_table(header, rows, digits=4))
    if "action_set_probe_resets_0_4" in result:
        lines += ["", "## What each action set can carry: the held-torque oscillator (resets 0-4)", ""]
        probe = result["action_set_probe_resets_0_4"]
        rows = [
            [name, v["return"], ", ".join(f"{x:.3g}" for x in v["oscillator"])] for name, v in probe.items()
        ]
        lines.append(markdown_table(["action set", "best return", "amplitude, period, lag"], rows, digits=4))
    for name, table in result.get(CHOICE_KEY, {}).items():
        resets = f"{CHOOSING_RESETS[0]}-{CHOOSING_RESETS[-1]}"
        lines += ["", f"## The torque configs tried on training seeds: {name} (resets {resets})", ""]
        lines += [choice_table(name, table, last_only=True), "", "Every evaluation:", ""]
        lines.append(choice_table(name, table))
    write_markdown(out / "swimmer_v5.md", lines)


def choice_table(name: str, choice: dict, last_only: bool = False) -> str:
    """A round of the `choose` part (`name` as choice_round makes it): each candidate's greedy
    return per training seed (mean over resets 0-9) at each evaluation (`last_only`: at its last), and
    the mean over the seeds."""
    from snake_dqn.common.tables import markdown_table

    first, last = (int(x) for x in re.match(r"seeds (\d+)-(\d+)", name).groups())
    header = ["config", "env steps a seed", "mean over seeds", *[f"seed {s}" for s in range(first, last + 1)]]
    budget = int(re.search(r"([\d,]+) env steps", name).group(1).replace(",", ""))
    label = {c: c if p and int(list(p)[-1]) >= budget else f"{c} (stopped)" for c, p in choice.items()}
    rows = [
        [label[config], f"{int(k):,}", np.mean(v), *v]
        for config, points in choice.items()
        for k, v in (list(points.items())[-1:] if last_only else points.items())
    ]
    return markdown_table(header, rows, digits=4)


PARTS = ("gait", "open_loop", "action_sets", "velocity_dqn", "torque_dqn", "choose")


def _seed_range(text: str, choosing: bool = True) -> list[int]:
    """FIRST-LAST as a list of seeds, refused by name if it is not one or (`choosing`) if it meets
    the reported seeds."""
    key = "--choose-seeds" if choosing else "--seeds"
    try:
        first, last = (int(x) for x in text.split("-"))
    except ValueError:
        raise SystemExit(f"{key}={text!r}: need FIRST-LAST, e.g. 0-3") from None
    seeds = list(range(first, last + 1))
    if not seeds:
        raise SystemExit(f"{key}={text!r}: need FIRST <= LAST")
    if not choosing and (len(seeds) < 2 or first < REPORTED_SEEDS[0]):
        raise SystemExit(
            f"{key}={text!r}: need two seeds or more (a spread over seeds), none below "
            f"{REPORTED_SEEDS[0]} (0-{REPORTED_SEEDS[0] - 1} are the seeds configs are chosen on)"
        )
    if choosing and set(seeds) & set(REPORTED_SEEDS):
        reported = f"{REPORTED_SEEDS[0]}-{REPORTED_SEEDS[-1]}"
        raise SystemExit(f"{key}={text!r}: the reported seeds {reported} are never chosen on")
    return seeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, default=Path("results/reliable/runs/swimmer-forward"))
    parser.add_argument("--out", type=Path, default=Path("results/swimmer_v5"))
    parser.add_argument(
        "--parts",
        default=",".join(p for p in PARTS if p != "choose"),
        help=f"comma-separated, of {PARTS}; the others are kept from --out",
    )
    parser.add_argument(
        "--config",
        default=TORQUE_CONFIG,
        help=f"the torque_dqn part's config of conf/swimmer_v5/ (default {TORQUE_CONFIG}, the chosen one)",
    )
    parser.add_argument(
        "--seeds",
        default=f"{TORQUE_SEEDS[0]}-{TORQUE_SEEDS[-1]}",
        help="the torque_dqn part's training seeds, FIRST-LAST (default: the reported TORQUE_SEEDS)",
    )
    parser.add_argument(
        "--keep-earlier",
        metavar="WHY",
        default="",
        help="keep --out's torque DQN as a row of the table, saying WHY, instead of dropping it",
    )
    parser.add_argument(
        "--candidates",
        default="",
        help="the `choose` part's configs of conf/swimmer_v5/, comma-separated (not in the default parts)",
    )
    parser.add_argument(
        "--choose-seeds",
        default=f"{CHOOSING_SEEDS[0]}-{CHOOSING_SEEDS[-1]}",
        help="the `choose` part's training seeds, FIRST-LAST (default 0-1; never the reported 100-114)",
    )
    parser.add_argument(
        "--choose-steps",
        type=int,
        default=CHOOSING_STEPS,
        help=f"env steps a seed for each `choose` candidate (default {CHOOSING_STEPS:,})",
    )
    args = parser.parse_args()
    parts = args.parts.split(",")
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise SystemExit(f"--parts: unknown part {unknown[0]!r} (known: {', '.join(PARTS)})")
    path = args.out / "swimmer_v5.json"
    if args.out.exists() and not args.out.is_dir():
        raise SystemExit(f"--out={args.out}: is a file, not a folder")
    try:
        result = json.loads(path.read_text()) if path.is_file() else {}
    except json.JSONDecodeError as error:
        raise SystemExit(
            f"--out={args.out}: its swimmer_v5.json does not parse ({error}): move it away"
        ) from None
    if "velocity_dqn" in parts and "gait" not in parts and "stroke_seconds" not in result:
        raise SystemExit(f"--parts velocity_dqn needs the gait part's stroke: run it too or keep {path}")
    # the choose and torque_dqn parts' inputs refused before any part runs
    candidates = [c.strip() for c in args.candidates.split(",") if c.strip()]
    if "choose" in parts and not candidates:
        raise SystemExit("--parts choose needs --candidates A,B,... (configs of conf/swimmer_v5/)")
    twice = sorted({c for c in candidates if candidates.count(c) > 1})
    if "choose" in parts and twice:
        raise SystemExit(
            f"--candidates={args.candidates!r}: {twice[0]} is named twice "
            "(its second run would replace the first's row)"
        )
    seeds = _seed_range(args.choose_seeds) if "choose" in parts else []
    report_seeds = _seed_range(args.seeds, choosing=False)
    if args.keep_earlier and ("torque_dqn" not in parts or "dqn_config" not in result):
        raise SystemExit(
            f"--keep-earlier={args.keep_earlier!r}: needs --parts torque_dqn and a torque DQN in {path}"
        )
    if "choose" in parts and not _whole_episodes(args.choose_steps):
        raise SystemExit(f"--choose-steps={args.choose_steps}: need whole episodes of 1,000, at most 1M")
    for flag, name in [
        *(("--candidates", c) for c in candidates if "choose" in parts),
        ("--config", args.config),
    ]:
        try:
            _check_composes(name)
        except SystemExit as refused:  # the line names the option the name came from
            raise SystemExit(f"{flag}: {refused.code}") from None
    if "gait" in parts:
        result.update(gait_part(args.run))
        write_result(args.out, result)
    if "open_loop" in parts:
        result["open_loop"] = open_loop_reference()
        write_result(args.out, result)
    if "action_sets" in parts:
        result["action_set_probe_resets_0_4"] = action_set_probe()
        write_result(args.out, result)
    if "velocity_dqn" in parts:
        result.update(velocity_dqn_part(result["stroke_seconds"]))
        write_result(args.out, result)
    if "choose" in parts:  # the candidates on the choosing seeds, before any reported seed is trained
        result[CHOICE_KEY] = choose_into(args.out, result, candidates, seeds, args.choose_steps)
    if "torque_dqn" in parts:  # the torque DQN's fields of a run before are dropped, not mixed in
        if args.keep_earlier and "dqn_config" in result:  # ... or kept as a row, with why
            result[EARLIER_KEY] = [*result.get(EARLIER_KEY, []), earlier_row(result, args.keep_earlier)]
        result = {k: v for k, v in result.items() if not k.startswith("dqn_") or k.startswith("dqn_velocity")}
        result.update(
            torque_dqn_part(
                args.config,
                report_seeds,
                on_eval=lambda partial: write_result(args.out, {**result, **partial}),
            )
        )
        write_result(args.out, result)
    with _locked(args.out):  # the table of what OUT holds now: another `choose` process's rows too
        result = json.loads(path.read_text()) if path.is_file() else result
    write_table(args.out, result)
    scalars = {k: v for k, v in result.items() if not isinstance(v, (list, dict))}
    if scalars:  # a `choose`-only run has none to show
        print(json.dumps(scalars, indent=1))
    print(f"wrote {path} and {args.out / 'swimmer_v5.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
