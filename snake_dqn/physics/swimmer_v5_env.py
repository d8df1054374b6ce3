"""Gymnasium's Swimmer-v5 as it is, for the package's DQN: its own observation (8 numbers: the
torso's angle, the two joint angles, and the five velocities), its own reward (forward velocity minus
1e-4 |u|^2 a step) and its own 1,000-step episode; the action is one of `bins`^2 torque pairs held for
`repeat` of its 0.04 s steps. With `previous_action`, the observation is Swimmer-v5's followed by
the torque pair the last action held (zeros after a reset), as is usual under action repeat: the
8 numbers do not say which torque is acting.

`SwimmerV5TorqueEnv` is a vector env of K Swimmer-v5 simulations in lockstep with what the learner
reads from an env (snake_dqn.common.interfaces.LearnerEnv: single_observation_space, action_values,
action_masks, and observation_scale), so `algorithm1` trains on it unchanged; `policy_returns`
scores a policy per seed (the agent's greedy one, say) by Swimmer-v5's own episodic return from given
resets.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

EPISODE_STEPS = 1000  #: Swimmer-v5's episode (its TimeLimit), in 0.04 s steps
#: the observation's factors to order 1: angles by 2 rad, the torso's speeds by 1 and 2,
#: its turn rate and the joint rates by 2, 4 and 4 (the spread of an oscillator that swims at ~340)
OBSERVATION_SCALE = np.array([0.5, 0.5, 0.5, 1.0, 0.5, 0.5, 0.25, 0.25])


def torque_bins(bins: int) -> np.ndarray:
    """(bins^2, 2) every pair of `bins` evenly spaced torques in [-1, 1] (Swimmer-v5's control range)."""
    if not isinstance(bins, (int, np.integer)) or bins < 2:
        raise ValueError(f"swimmer_v5.bins: need an integer >= 2, got {bins!r}")
    levels = np.linspace(-1.0, 1.0, int(bins))
    return np.array([[a, b] for a in levels for b in levels])


class SwimmerV5TorqueEnv:
    """K Swimmer-v5 simulations; step(actions) holds torque pair action_values[a_k] for `repeat`
    steps on sim k and returns the sum of its rewards. Episodes are the loop's T iterations
    (EPISODE_STEPS / repeat of them): reset(seed=list) seeds sim k's reset with seed[k], a later
    reset(seed=None) draws from each sim's own generator."""

    def __init__(self, num_envs: int, bins: int = 3, repeat: int = 4, previous_action: bool = False):
        if not isinstance(repeat, (int, np.integer)) or repeat < 1 or EPISODE_STEPS % repeat:
            raise ValueError(f"swimmer_v5.repeat: need a divisor of {EPISODE_STEPS}, got {repeat!r}")
        if not isinstance(previous_action, bool):
            raise ValueError(f"swimmer_v5.previous_action: need true or false, got {previous_action!r}")
        self.action_values = torque_bins(bins)
        self.repeat = int(repeat)
        self.previous_action = previous_action
        self.envs = [gym.make("Swimmer-v5") for _ in range(num_envs)]
        self.sims = [env.unwrapped for env in self.envs]
        self.num_envs = num_envs
        space = self.envs[0].observation_space
        self.n_own = space.shape[0]  #: Swimmer-v5's own numbers, first in the observation
        self.n_obs = self.n_own + (2 if previous_action else 0)
        if previous_action:  # the torques lie in [-1, 1]
            low, high = np.append(space.low, [-1.0, -1.0]), np.append(space.high, [1.0, 1.0])
            space = gym.spaces.Box(low.astype(space.dtype), high.astype(space.dtype), dtype=space.dtype)
        self.single_observation_space = space
        self.t_interval = self.repeat * self.sims[0].dt
        self.observation_scale = np.append(OBSERVATION_SCALE, np.ones(self.n_obs - self.n_own))
        self.decisions_per_episode = EPISODE_STEPS // self.repeat

    def action_masks(self, observations: np.ndarray | None = None) -> np.ndarray:
        """(K, n_actions) bool, all True: every torque pair acts (there is no joint limit to pin at)."""
        shape = (self.num_envs,) if observations is None else np.shape(observations)[:-1]
        return np.ones((*shape, len(self.action_values)), dtype=bool)

    def reset(self, seed=None, options=None):
        seeds = [None] * self.num_envs if seed is None else [int(s) for s in np.atleast_1d(seed)]
        obs = np.zeros((self.num_envs, self.n_obs), dtype=np.float32)
        obs[:, : self.n_own] = [env.reset(seed=s)[0] for env, s in zip(self.envs, seeds)]
        return obs, {}

    def step(self, actions):
        obs = np.empty((self.num_envs, self.n_obs), dtype=np.float32)
        rewards = np.zeros(self.num_envs)
        for k, sim in enumerate(self.sims):
            torque = self.action_values[int(actions[k])]
            for _ in range(self.repeat):
                o, r, _, _, _ = sim.step(torque)
                rewards[k] += r
            obs[k, : self.n_own] = o
            if self.previous_action:
                obs[k, self.n_own :] = torque
        none = np.zeros(self.num_envs, dtype=bool)
        return obs, rewards, none, none, {}

    def close(self) -> None:
        for env in self.envs:
            env.close()


def policy_returns(policy, env: SwimmerV5TorqueEnv, resets) -> np.ndarray:
    """(K, len(resets)) Swimmer-v5's episodic return of `policy` (obs (K, 8) -> K action indices, one
    per seed), every seed's sim reset with the same seed `r` for each r in resets."""
    out = np.zeros((env.num_envs, len(resets)))
    for j, r in enumerate(resets):
        obs, _ = env.reset(seed=[r] * env.num_envs)
        for _ in range(env.decisions_per_episode):
            obs, rewards, _, _, _ = env.step(policy(obs))
            out[:, j] += rewards
    return out
