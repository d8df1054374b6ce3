"""Latency as a task: the action chosen at step t runs at step t + k (task.latency=k).

With `aware=True` the observation carries the k pending actions (their joint velocities, oldest
first), which makes the delayed task a Markov decision process again: the constant-delay MDP of
Katsikopoulos & Engelbrecht (2003), whose state is the robot's and the actions already chosen. With
`aware=False` the policy sees the robot alone (a delay-unaware learner, the comparison).

At every episode start the pending actions hold the joints still, so the first k actions of an
episode move nothing. The wrapper works on either backend and beside a perturbation wrapper (it
composes with the env's velocity hook).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

#: a pending slot that holds the joints still (no action chosen yet this episode)
HOLD = -1


class DelayedVectorEnv:
    """`env` (a SnakeVectorEnv, or a wrapper of one) whose actions run `latency` steps late."""

    def __init__(self, env, latency: int, aware: bool = True):
        if isinstance(latency, bool) or not isinstance(latency, (int, np.integer)) or latency < 0:
            raise ValueError(f"task.latency={latency!r} is invalid: a whole number of actions >= 0")
        self.env, self.latency, self.aware = env, int(latency), bool(aware)
        self.pending = np.full((env.num_envs, self.latency), HOLD, dtype=np.int64)
        self._hold = np.zeros(env.num_envs, dtype=bool)
        base = env
        while hasattr(base, "env"):  # the hook is the innermost env's (a perturbation may wrap it)
            base = base.env
        self._inner_hook = base.velocity_hook
        base.velocity_hook = self._executed
        n = env.robot.n_joints
        a_max = float(np.abs(env.action_values).max())
        base = env.single_observation_space
        extra = self.latency * n if self.aware else 0
        low = np.concatenate([base.low, np.full(extra, -a_max, dtype=np.float32)])
        high = np.concatenate([base.high, np.full(extra, a_max, dtype=np.float32)])
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observation_space = spaces.Box(
            np.tile(low, (env.num_envs, 1)), np.tile(high, (env.num_envs, 1)), dtype=np.float32
        )
        #: what input scaling divides the observation by: the robot's, then a_max for the pending ones
        self.observation_scale = np.concatenate([env.observation_scale, np.full(extra, 1.0 / a_max)])

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _executed(self, commanded: np.ndarray) -> np.ndarray:
        executed = np.where(self._hold[:, None], 0.0, commanded)
        return executed if self._inner_hook is None else self._inner_hook(executed)

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        if not self.aware or self.latency == 0:
            return np.asarray(obs, dtype=np.float32)
        values = np.where(
            (self.pending == HOLD)[..., None], 0.0, self.env.action_values[np.maximum(self.pending, 0)]
        )
        return np.concatenate([obs, values.reshape(len(obs), -1)], axis=1).astype(np.float32)

    def reset(self, **kwargs):
        self.pending[:] = HOLD
        obs, info = self.env.reset(**kwargs)
        return self._observe(obs), info

    def step(self, actions):
        actions = np.asarray(actions)
        if self.latency == 0:
            obs, rewards, terminated, truncated, info = self.env.step(actions)
            return self._observe(obs), rewards, terminated, truncated, info
        executed = self.pending[:, 0].copy()
        self._hold = executed == HOLD
        self.pending = np.concatenate([self.pending[:, 1:], actions[:, None]], axis=1)
        obs, rewards, terminated, truncated, info = self.env.step(np.where(self._hold, 0, executed))
        self._hold[:] = False
        restarted = np.asarray(info["time"]) == 0  # the copies the env reset this step (autoreset)
        self.pending[restarted] = HOLD
        info = {**info, "executed": np.where(restarted, HOLD, executed)}
        return self._observe(obs), rewards, terminated, truncated, info

    def get_state(self) -> dict:
        return {"env": self.env.get_state(), "pending": self.pending.copy()}

    def set_state(self, state: dict) -> None:
        self.env.set_state(state["env"])
        self.pending = np.asarray(state["pending"]).copy()
