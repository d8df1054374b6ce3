"""The goal-conditioned task: reach goals drawn one after another (snake_dqn.apps.goal_nav trains DQN
on it and runs it on navigation's courses).

The observation is the joint angles and the goal seen from the robot: its distance (in body
lengths) and its bearing from the reference frame's heading; the reward is c1 times the distance
gained toward the goal in the step (Eq. 8's weight on progress), minus c2 when the robot did not move
(Eq. 8's P0). Within one body length of the goal a new one is drawn, a leg of 2-4 body lengths in a
random direction, so one episode is a course without end.

With `bearing_potential` w > 0 the reward is shaped by the potential Phi = w L cos(bearing) (L the
body length; Ng, Harada and Russell 1999): c1 (gained + gamma Phi(s') - Phi(s)) - c2 [still], which
pays for turning toward the goal and leaves the optimal policy of the discounted task as it was.

`goal_features` chooses how the goal is seen (GOAL_FEATURES): "bearing" (its distance and bearing
angle, the default), "cos_sin" (its distance and the bearing's cosine and sine: no jump where the
bearing wraps from pi to -pi, behind the robot) or "xy" (the goal's coordinates in the heading's
frame, in body lengths: a goal at the side is a large y, not an angle near pi/2).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from ..robots.base import wrap_angle
from .vector_env import SnakeVectorEnv

#: the goal's distance is observed in body lengths, clipped here (legs are at most 4)
MAX_DISTANCE = 8.0
#: how the observation shows the goal (GoalVectorEnv's goal_features): the bounds of its numbers
#: after the joints, and the numbers from the distance (body lengths) and the bearing (rad)
GOAL_FEATURES = {
    "bearing": ([0.0, -np.pi], [MAX_DISTANCE, np.pi], lambda d, b: [d, b]),
    "cos_sin": ([0.0, -1.0, -1.0], [MAX_DISTANCE, 1.0, 1.0], lambda d, b: [d, np.cos(b), np.sin(b)]),
    "xy": ([-MAX_DISTANCE] * 2, [MAX_DISTANCE] * 2, lambda d, b: [d * np.cos(b), d * np.sin(b)]),
}


class GoalVectorEnv(SnakeVectorEnv):
    """SnakeVectorEnv whose task is reaching goals: observation (alpha, the goal's features)."""

    def __init__(
        self,
        num_envs: int,
        max_episode_steps=None,
        goal_seed: int | list[int] = 0,
        bearing_potential: float = 0.0,
        gamma: float | None = None,
        goal_features: str = "bearing",
        **env_kwargs,
    ):
        if goal_features not in GOAL_FEATURES:
            raise ValueError(f"goal_features={goal_features!r} is invalid: one of {', '.join(GOAL_FEATURES)}")
        if bearing_potential and gamma is None:
            raise ValueError("bearing_potential needs the agent's gamma (shaping: gamma Phi(s') - Phi(s))")
        super().__init__(num_envs, max_episode_steps, **env_kwargs)
        self.bearing_potential = float(bearing_potential)
        self.gamma = None if gamma is None else float(gamma)
        self.goal_features = goal_features
        self.body_length = self.robot.n_links * self.robot.link_length
        seeds = (
            [goal_seed + k for k in range(self.num_envs)] if isinstance(goal_seed, int) else list(goal_seed)
        )
        self.goal_rngs = [np.random.default_rng([int(s), 0x60A1]) for s in seeds]
        self.goal = np.zeros((self.num_envs, 2))
        limits = self.robot.joint_limits
        goal_low, goal_high, _ = GOAL_FEATURES[goal_features]
        low = np.concatenate([limits[:, 0], goal_low]).astype(np.float32)
        high = np.concatenate([limits[:, 1], goal_high]).astype(np.float32)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        #: input scaling of the Q-network (agent.scale_inputs): every observation to [-1, 1]
        self.observation_scale = np.concatenate(
            [1.0 / np.abs(limits).max(axis=1), 1.0 / np.maximum(np.abs(goal_low), np.abs(goal_high))]
        )
        self.fixed_goals = None  # (K, 2) set by the courses: the goal the robot is sent to

    def _new_goals(self, which: np.ndarray) -> None:
        for k in np.flatnonzero(which):
            length = self.goal_rngs[k].uniform(2.0, 4.0) * self.body_length
            angle = self.goal_rngs[k].uniform(-np.pi, np.pi)
            self.goal[k] = self.pose[k, :2] + length * np.array([np.cos(angle), np.sin(angle)])

    def _distance(self) -> np.ndarray:
        return np.linalg.norm(self.goal - self.pose[:, :2], axis=1)

    def _bearing(self) -> np.ndarray:
        delta = self.goal - self.pose[:, :2]
        return wrap_angle(np.arctan2(delta[:, 1], delta[:, 0]) - self.pose[:, 2])

    def potential(self) -> np.ndarray:
        """Phi = bearing_potential x body length x cos(bearing to the goal): the shaping potential."""
        return self.bearing_potential * self.body_length * np.cos(self._bearing())

    def _goal_observation(self, obs: np.ndarray) -> np.ndarray:
        delta = self.goal - self.pose[:, :2]
        distance = np.minimum(np.linalg.norm(delta, axis=1) / self.body_length, MAX_DISTANCE)
        bearing = self._bearing()
        goal = GOAL_FEATURES[self.goal_features][2](distance, bearing)
        return np.concatenate([obs[:, : self.robot.n_joints], np.stack(goal, axis=1)], axis=1).astype(
            np.float32
        )

    def reset(self, *, seed=None, options=None):
        obs, info = super().reset(seed=seed, options=options)
        self._new_goals(np.ones(self.num_envs, dtype=bool))
        return self._goal_observation(obs), info

    def step(self, actions):
        before = self._distance()
        shaped_before = self.potential() if self.bearing_potential else None
        obs, _, terminated, truncated, info = super().step(actions)
        after = self._distance()
        gained = before - after
        rewards = self.reward_fn.c1 * gained - self.reward_fn.c2 * (np.abs(gained) < 1e-9)
        reached = after <= self.body_length
        info = {**info, "reached": reached}
        if self.fixed_goals is None:
            self._new_goals(reached)
        if self.bearing_potential:  # Phi of the state the agent sees next (its new goal, if drawn)
            rewards = rewards + self.reward_fn.c1 * (self.gamma * self.potential() - shaped_before)
        return self._goal_observation(obs), rewards, terminated, truncated, info
