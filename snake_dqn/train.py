"""Deep Q-learning for snake robots: Algorithm 1 of the paper as a Hydra app.

    python -m snake_dqn.train robot=swimmer task=forward seed=0
    python -m snake_dqn.train robot=wheeled task=rotate_left seeds=[0,1,2]   # three seeds in lockstep
    python -m snake_dqn.train hydra.run.dir=outputs/my-run resume=true      # continue from checkpoint.pt

`train(cfg, run_dir)` is the whole algorithm, top to bottom, and can be called from Python.
Seeds train in lockstep: every tensor has a leading seed axis K, and seed k of a K-seed run is the
one-seed run with that seed (each has its own generators for the environment, exploration,
replay sampling and initial weights).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import time
from pathlib import Path

import hydra
import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from .config import CONFIG_DIR, AgentConfig, ConfigError, env_kwargs, register_configs, run_seeds, validate
from .dqn import FastQ, QNetwork, ReplayMemory, RMSprop, epsilon_at
from .envs import SnakeVectorEnv
from .evaluation import displacement, greedy_actions, greedy_rollout, write_gait_figure, write_rollout_csv
from .io import atomic_write, write_json

CHECKPOINT = "checkpoint.pt"


def select_actions(q: FastQ, obs: np.ndarray, epsilon: float, rngs: list[np.random.Generator]) -> np.ndarray:
    """Epsilon-greedy per seed: each seed draws from its own generator, in the same order every time."""
    greedy = greedy_actions(q, obs)
    explore = np.array([rng.random() < epsilon for rng in rngs])
    random = np.array([rng.integers(len(q.action_values)) if e else -1 for rng, e in zip(rngs, explore)])
    return np.where(explore, random, greedy)


def seed_dirs(run_dir: Path, seeds: list[int]) -> list[Path]:
    """Each seed's output folder: the run directory itself for one seed, else run_dir/seed_<s>."""
    return [run_dir] if len(seeds) == 1 else [run_dir / f"seed_{s}" for s in seeds]


def train(cfg: DictConfig, run_dir: str | Path) -> list[dict]:
    """Train every seed of `cfg` (Algorithm 1) and write the run's outputs to `run_dir`.

    Returns one metrics dict per seed (also written as metrics.json)."""
    validate(cfg)
    run_dir = Path(run_dir)
    agent: AgentConfig = OmegaConf.to_object(cfg.agent)  # plain attributes: no config lookups in the loop
    seeds = run_seeds(cfg)
    torch.set_num_threads(cfg.torch_threads)
    kwargs = env_kwargs(cfg)
    env = SnakeVectorEnv(len(seeds), max_episode_steps=None, **kwargs)
    obs_dim = env.single_observation_space.shape[0]
    M, T = agent.episodes, agent.iterations_per_episode
    log_every, eval_every, checkpoint_every = cfg.log_every, cfg.eval_every, cfg.checkpoint_every
    eval_duration = float(cfg.task.eval_duration)

    # Initialise replay memory D to capacity N_memory; Q and Q-hat with random weights, theta- = theta.
    memory = ReplayMemory(agent.memory_size, obs_dim, seeds)
    q = QNetwork(obs_dim, torch.as_tensor(env.action_values), tuple(agent.hidden), seeds)
    q_target = QNetwork(obs_dim, torch.as_tensor(env.action_values), tuple(agent.hidden), seeds)
    q_target.load_state_dict(q.state_dict())
    # The loop works on numpy views of both networks' parameters (FastQ): same weights, less overhead.
    online, target_net = FastQ(q), FastQ(q_target)
    optimizer = RMSprop(online.flat, lr=agent.lr, alpha=agent.rmsprop_alpha, eps=agent.rmsprop_eps)
    explore_rngs = [np.random.default_rng([s, 0xE95]) for s in seeds]
    progress = {"iteration": 0, "wall_seconds": 0.0, "episode_returns": [], "eval_history": []}
    episode_return = np.zeros(len(seeds))
    obs = None

    checkpoint_path = run_dir / CHECKPOINT
    if cfg.resume:
        if not checkpoint_path.exists():
            raise ConfigError(f"resume=true but there is no {checkpoint_path}")
        saved = torch.load(checkpoint_path, weights_only=False)
        q.load_state_dict(saved["q"])
        q_target.load_state_dict(saved["q_target"])
        optimizer.load_state_dict(saved["optimizer"])
        memory.load_state_dict(saved["memory"])
        env.set_state(saved["env"])
        for rng, state in zip(explore_rngs, saved["explore_rngs"]):
            rng.bit_generator.state = state
        progress, obs, episode_return = saved["progress"], saved["obs"], saved["episode_return"]
    start = progress["iteration"]

    dirs = seed_dirs(run_dir, seeds)
    # On resume, TensorBoard drops what the interrupted run logged after its checkpoint.
    writers = [SummaryWriter(str(d / "tb"), purge_step=start + 1 if cfg.resume else None) for d in dirs]
    if start == 0:
        text = "```yaml\n" + OmegaConf.to_yaml(cfg) + "```"
        for writer, seed in zip(writers, seeds):
            writer.add_text("hyperparameters", f"This learner's seed: {seed}\n\n{text}")

    def save_checkpoint(iteration: int) -> None:
        state = {
            "q": q.state_dict(),
            "q_target": q_target.state_dict(),
            "optimizer": optimizer.state_dict(),
            "memory": memory.state_dict(),
            "env": env.get_state(),
            "explore_rngs": [rng.bit_generator.state for rng in explore_rngs],
            "progress": {**progress, "iteration": iteration, "wall_seconds": wall_seconds()},
            "obs": obs,
            "episode_return": episode_return,
            "seeds": seeds,
            "config": OmegaConf.to_container(cfg, resolve=True),
        }
        atomic_write(checkpoint_path, lambda tmp: torch.save(state, tmp))

    def evaluate(iteration: int, duration: float, log: bool = True) -> tuple[dict, list[dict]]:
        rollout = greedy_rollout(online, kwargs, duration)
        results = [displacement(rollout, k) for k in range(len(seeds))]
        for writer, result in zip(writers, results if log else []):
            for key in ("dx", "dy", "dtheta"):
                writer.add_scalar(f"eval/{key}", result[key], iteration)
        return rollout, results

    started = time.perf_counter()
    wall_before = progress["wall_seconds"]

    def wall_seconds() -> float:
        return wall_before + time.perf_counter() - started

    bar = tqdm(
        total=M * T, initial=start, disable=not (cfg.progress and sys.stderr.isatty()), desc="iterations"
    )
    sps_clock, sps_iteration = time.perf_counter(), start
    for episode in range(start // T, M):
        if episode * T >= start:  # a new episode: randomly initialise s_1
            obs, _ = env.reset(seed=seeds if episode == 0 else None)
            episode_return = np.zeros(len(seeds))
        for i in range(max(0, start - episode * T), T):
            t = episode * T + i
            # Select a_t by epsilon-greedy; execute it; observe r_t and s_t+1; store the transition in D.
            epsilon = epsilon_at(t, agent.epsilon_start, agent.epsilon_decay, agent.epsilon_min)
            actions = select_actions(online, obs, epsilon, explore_rngs)
            next_obs, rewards, _, _, _ = env.step(actions)
            memory.add(obs, actions, rewards, next_obs)
            episode_return = episode_return + rewards
            obs = next_obs

            # Sample a minibatch from D; one gradient step on (y_j - Q(s_j, a_j))^2, with
            # y_j = r_j + gamma max_a' Q-hat(s_j+1, a'). No state is terminal: truncation at T bootstraps.
            if len(memory) >= agent.replay_start:
                batch = memory.sample(agent.minibatch_size)
                next_q = target_net.all_q_values(batch.next_observations).max(axis=-1)
                target = batch.rewards + agent.gamma * next_q
                state_action = online.state_action(batch.observations, batch.actions)
                q_values, layer_inputs = online.forward(state_action)
                td_error = target - q_values
                # The gradient of each seed's loss mean_j (y_j - Q(s_j, a_j))^2 with respect to its Q
                # values; seeds share no parameter, so this is K separate gradient steps.
                optimizer.step(online.backward(layer_inputs, -2.0 * td_error / agent.minibatch_size))
                if (t + 1) % log_every == 0:
                    td_loss = (td_error**2).mean(axis=1)  # (K,): each seed's own loss
                    for k, writer in enumerate(writers):
                        writer.add_scalar("losses/td_loss", td_loss[k], t + 1)
                        writer.add_scalar("losses/q_values", q_values[k].mean(), t + 1)

            # Every C_update steps reset Q-hat = Q.
            if (t + 1) % agent.target_update == 0:
                target_net.copy_from(online)

            if (t + 1) % log_every == 0:
                now = time.perf_counter()
                sps = (t + 1 - sps_iteration) / max(now - sps_clock, 1e-9)
                sps_clock, sps_iteration = now, t + 1
                for writer in writers:
                    writer.add_scalar("charts/epsilon", epsilon, t + 1)
                    writer.add_scalar("charts/SPS", sps, t + 1)
            if eval_every and (t + 1) % eval_every == 0:
                _, results = evaluate(t + 1, eval_duration)
                progress["eval_history"].append({"iteration": t + 1, "seeds": results})
            if i == T - 1:
                progress["episode_returns"].append(episode_return.tolist())
                for k, writer in enumerate(writers):
                    writer.add_scalar("charts/episodic_return", episode_return[k], t + 1)
            if checkpoint_every and (t + 1) % checkpoint_every == 0:
                save_checkpoint(t + 1)
            bar.update(1)
    bar.close()

    total = M * T
    save_checkpoint(total)
    elapsed = wall_seconds()
    already_logged = bool(eval_every) and total % eval_every == 0
    rollout, results = evaluate(total, eval_duration, log=not already_logged)
    final_epsilon = epsilon_at(total - 1, agent.epsilon_start, agent.epsilon_decay, agent.epsilon_min)
    all_metrics = []
    for k, (seed, directory, writer) in enumerate(zip(seeds, dirs, writers)):
        metrics = {
            "robot": cfg.robot.name,
            "task": cfg.task.name,
            "seed": seed,
            "t_interval": cfg.robot.t_interval,
            "iterations": total,
            "wall_seconds": elapsed,
            "iterations_per_second": total / max(elapsed, 1e-9),
            "n_seeds_in_process": len(seeds),
            "final_epsilon": final_epsilon,
            "eval": results[k],
            "eval_history": [
                {"iteration": e["iteration"], **e["seeds"][k]} for e in progress["eval_history"]
            ],
            "episode_returns": [r[k] for r in progress["episode_returns"]],
        }
        write_json(directory / "metrics.json", metrics)
        write_rollout_csv(directory / "rollout.csv", rollout, k, env.action_values)
        if cfg.write_gait_figure:
            title = f"{cfg.robot.name} {cfg.task.name}, seed {seed}: greedy gait after {total} iterations"
            write_gait_figure(directory / "gait.png", rollout, k, title)
        hparams = {
            f"agent/{key}": value
            for key, value in dataclasses.asdict(agent).items()
            if not isinstance(value, list)
        }
        hparams.update(
            {
                "robot": cfg.robot.name,
                "task": cfg.task.name,
                "t_interval": cfg.robot.t_interval,
                "seed": seed,
                "agent/hidden": str(list(agent.hidden)),
            }
        )
        writer.add_hparams(
            hparams, {f"hparam/eval_{key}": results[k][key] for key in ("dx", "dy", "dtheta")}, run_name="."
        )
        writer.close()
        all_metrics.append(metrics)
    return all_metrics


register_configs()


def _after_config_error(run_dir: Path, error: ConfigError, multirun: bool) -> None:
    """A single run leaves no directory behind (it holds only Hydra's own files); a job of a sweep
    keeps its directory with error.txt, so the sweep's report can say which job failed and why."""
    if multirun:
        atomic_write(run_dir / "error.txt", lambda tmp: tmp.write_text(f"{error}\n"))
        return
    if run_dir.exists() and all(p.name == ".hydra" or p.suffix == ".log" for p in run_dir.iterdir()):
        shutil.rmtree(run_dir)


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train")
def main(cfg: DictConfig) -> None:
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    try:
        metrics = train(cfg, run_dir)  # validates before it writes anything
    except ConfigError as error:
        _after_config_error(run_dir, error, multirun=hydra_cfg.mode == RunMode.MULTIRUN)
        raise
    summary = [
        {key: m[key] for key in ("robot", "task", "seed", "wall_seconds")} | m["eval"] for m in metrics
    ]
    print(json.dumps(summary if len(summary) > 1 else summary[0]))


if __name__ == "__main__":
    main()
