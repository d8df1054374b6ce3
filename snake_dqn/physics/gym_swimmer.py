"""Gymnasium's own Swimmer-v5 (MuJoCo's fluid model, torque actions) driven like this package's
swimmer: joint velocities held for t_interval, tracked by a PD controller on the joints.

`GymSwimmerVectorEnv` is a SnakeVectorEnv whose motion comes from K Swimmer-v5 simulations, so DQN
trains on it unchanged; the reference frame is Swimmer-v5's torso (its slide and hinge joints), so
"forward" is Swimmer-v5's rewarded +x. `swimmer_v5_return` rolls a policy out in a plain
gym.make("Swimmer-v5") from its own reset and sums its own reward over 1,000 steps.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..envs.vector_env import SnakeVectorEnv
from ..robots.base import StepResult, wrap_angle

KP, KD = 300.0, 10.0  #: the joint PD gains (N m / rad, N m s / rad), before the actuators' gear


def track(sim, start: np.ndarray, velocity: np.ndarray, duration: float, limits: np.ndarray) -> float:
    """Track the joint path start + velocity t (clipped to the limits) for `duration` seconds of
    Swimmer-v5 steps (sim: its MujocoEnv); returns the sum of Swimmer-v5's own rewards."""
    gear = sim.model.actuator_gear[:, 0]
    steps = max(1, int(round(duration / sim.dt)))
    total = 0.0
    for n in range(1, steps + 1):
        target = np.clip(start + velocity * n * sim.dt, limits[:, 0], limits[:, 1])
        moving = (target > limits[:, 0]) & (target < limits[:, 1])
        q, qd = sim.data.qpos[3:5], sim.data.qvel[3:5]
        action = np.clip((KP * (target - q) + KD * (np.where(moving, velocity, 0.0) - qd)) / gear, -1.0, 1.0)
        _, reward, _, _, _ = sim.step(action)
        total += float(reward)
    return total


class GymSwimmerVectorEnv(SnakeVectorEnv):
    """SnakeVectorEnv (swimmer tasks, actions, rewards of Eqs. 8-10) on K Swimmer-v5 simulations."""

    def __init__(self, num_envs: int, max_episode_steps: int | None = 500, **env_kwargs):
        env_kwargs = {**env_kwargs, "robot": "swimmer"}
        env_kwargs["robot_kwargs"] = {**dict(env_kwargs.get("robot_kwargs") or {}), "link_length": 1.0}
        super().__init__(num_envs, max_episode_steps, **env_kwargs)
        self.sims = [gym.make("Swimmer-v5").unwrapped for _ in range(self.num_envs)]
        for k, sim in enumerate(self.sims):
            sim.reset(seed=k)
        self._commands = self.alpha.copy()
        self._placed(np.ones(self.num_envs, dtype=bool))

    def _placed(self, mask: np.ndarray) -> None:
        if not hasattr(self, "sims"):
            return
        for k in np.flatnonzero(mask):
            qpos = np.concatenate([self.pose[k], self.alpha[k]])
            self.sims[k].set_state(qpos, np.zeros(5))
            self._commands[k] = self.alpha[k]

    def _advance(self, alpha_dot: np.ndarray) -> StepResult:
        limits = self.robot.joint_limits
        pose, alpha, dtheta = (
            np.empty((self.num_envs, 3)),
            np.empty((self.num_envs, 2)),
            np.empty(self.num_envs),
        )
        for k, sim in enumerate(self.sims):
            before = sim.data.qpos[2]
            track(sim, self._commands[k], alpha_dot[k], self.t_interval, limits)
            self._commands[k] = np.clip(
                self._commands[k] + alpha_dot[k] * self.t_interval, limits[:, 0], limits[:, 1]
            )
            pose[k] = [sim.data.qpos[0], sim.data.qpos[1], wrap_angle(sim.data.qpos[2])]
            alpha[k] = np.clip(sim.data.qpos[3:5], limits[:, 0], limits[:, 1])
            dtheta[k] = sim.data.qpos[2] - before
        none = np.zeros(self.num_envs, dtype=bool)
        return StepResult(pose, alpha, dtheta, none, np.zeros((self.num_envs, 2), dtype=bool))


def swimmer_v5_return(
    policy, action_values: np.ndarray, t_interval: float, seed: int, steps: int = 1000
) -> float:
    """Swimmer-v5's episodic return (its reset, its reward, `steps` steps of 0.04 s) of `policy`
    (obs (alpha1, alpha2, theta) -> action index), each action held for t_interval."""
    env = gym.make("Swimmer-v5")
    env.reset(seed=seed)
    sim = env.unwrapped
    limits = np.array([[-np.pi / 2, np.pi / 2]] * 2)
    command = np.clip(sim.data.qpos[3:5].copy(), limits[:, 0], limits[:, 1])
    total, taken = 0.0, 0
    per_action = max(1, int(round(t_interval / sim.dt)))
    while taken + per_action <= steps:
        obs = np.array(
            [*np.clip(sim.data.qpos[3:5], limits[:, 0], limits[:, 1]), wrap_angle(sim.data.qpos[2])]
        )
        velocity = action_values[int(policy(obs.astype(np.float32)))]
        total += track(sim, command, velocity, t_interval, limits)
        command = np.clip(command + velocity * t_interval, limits[:, 0], limits[:, 1])
        taken += per_action
    env.close()
    return total
