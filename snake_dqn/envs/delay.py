"""Latency as a task: the action chosen at step t runs at step t + k (task.latency=k).

With `aware=True` the observation carries the k pending actions (their joint velocities, oldest
first), which makes the delayed task a Markov decision process again: the constant-delay MDP of
Katsikopoulos & Engelbrecht (2003), whose state is the robot's and the actions already chosen. With
`aware=False` the policy sees the robot alone (a delay-unaware learner, the comparison).

With `max_latency` (task.latency_choices: a delay drawn per episode), each copy has a latency of its
own, set at a reset (`options={"latency": ks}`), and one observation serves every latency up to
`max_latency`: `max_latency` slots of pending actions, slot j the action that runs j steps after the
next one (slots past the copy's latency hold zeros), then the copy's latency itself, without which
the same pending actions under two latencies would look alike.

At every episode start the pending actions hold the joints still, so the first k actions of an
episode move nothing. The wrapper works on either backend and beside a perturbation wrapper (it
composes with the env's velocity hook).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

#: a pending slot that holds the joints still (no action chosen yet this episode)
HOLD = -1
#: a slot past the copy's latency (with max_latency): no action goes there
UNUSED = -2


def _whole(value, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{key}={value!r} is invalid: a whole number of actions >= 0")
    return int(value)


class DelayedVectorEnv:
    """`env` (a SnakeVectorEnv, or a wrapper of one) whose actions run `latency` steps late.

    `max_latency` (None: the latency is fixed, the observation carries `latency` pending actions):
    every copy's latency may be set at a reset to any whole number up to it (reset's option
    "latency", one for all copies or one per copy), and the observation carries `max_latency`
    pending slots and the copy's latency."""

    def __init__(self, env, latency: int, aware: bool = True, max_latency: int | None = None):
        latency = _whole(latency, "task.latency")
        self.varied = max_latency is not None
        if self.varied:
            max_latency = _whole(max_latency, "max_latency")
            if latency > max_latency:
                raise ValueError(
                    f"task.latency={latency!r} is invalid: must not exceed max_latency={max_latency}"
                )
        self.env, self.latency, self.aware = env, latency, bool(aware)
        #: the observation's pending slots: the largest latency a copy can have
        self.slots = max_latency if self.varied else latency
        #: (K,) each copy's latency
        self.latencies = np.full(env.num_envs, latency, dtype=np.int64)
        self.pending = self._held(
            np.ones(env.num_envs, dtype=bool), np.empty((env.num_envs, self.slots), np.int64)
        )
        self._hold = np.zeros(env.num_envs, dtype=bool)
        base = env
        while hasattr(base, "env"):  # the hook is the innermost env's (a perturbation may wrap it)
            base = base.env
        self._inner_hook = base.velocity_hook
        base.velocity_hook = self._executed
        n = env.robot.n_joints
        a_max = float(np.abs(env.action_values).max())
        base = env.single_observation_space
        extra = self.slots * n if self.aware else 0
        shown = self.aware and self.varied  # the copy's latency, after the pending actions
        low = np.concatenate([base.low, np.full(extra, -a_max), np.zeros(int(shown))]).astype(np.float32)
        high = np.concatenate([base.high, np.full(extra, a_max), np.full(int(shown), self.slots)])
        high = high.astype(np.float32)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.observation_space = spaces.Box(
            np.tile(low, (env.num_envs, 1)), np.tile(high, (env.num_envs, 1)), dtype=np.float32
        )
        #: what input scaling divides the observation by: the robot's, then a_max for the pending
        #: ones, then the largest latency for the copy's own
        self.observation_scale = np.concatenate(
            [
                env.observation_scale,
                np.full(extra, 1.0 / a_max),
                np.full(int(shown), 1.0 / max(self.slots, 1)),
            ]
        )

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _held(self, copies: np.ndarray, pending: np.ndarray) -> np.ndarray:
        """`pending` with the copies `copies` as at an episode's start: their latency's slots HOLD,
        the rest UNUSED."""
        layout = np.where(np.arange(self.slots)[None, :] < self.latencies[:, None], HOLD, UNUSED)
        return np.where(copies[:, None], layout, pending)

    def _executed(self, commanded: np.ndarray) -> np.ndarray:
        executed = np.where(self._hold[:, None], 0.0, commanded)
        return executed if self._inner_hook is None else self._inner_hook(executed)

    def _observe(self, obs: np.ndarray) -> np.ndarray:
        if not self.aware or (self.slots == 0 and not self.varied):
            return np.asarray(obs, dtype=np.float32)
        parts = [obs, self._pending_velocities().reshape(len(obs), -1)]
        if self.varied:
            parts.append(self.latencies[:, None])
        return np.concatenate(parts, axis=1).astype(np.float32)

    def reset(self, *, options=None, **kwargs):
        if options is not None and "latency" in options:
            options = dict(options)
            self.latencies = self._latencies(options.pop("latency"))
        self.pending = self._held(np.ones(self.num_envs, dtype=bool), self.pending)
        obs, info = self.env.reset(options=options, **kwargs)
        return self._observe(obs), info

    def _latencies(self, value) -> np.ndarray:
        if not self.varied:
            raise ValueError("the reset option latency needs a DelayedVectorEnv with max_latency")
        ks = np.broadcast_to(np.asarray(value), (self.num_envs,))
        if not np.issubdtype(ks.dtype, np.integer) or ks.min() < 0 or ks.max() > self.slots:
            raise ValueError(
                f"latency={np.asarray(value).tolist()!r} is invalid: whole numbers in [0, {self.slots}]"
            )
        return ks.astype(np.int64)

    def step(self, actions):
        actions = np.asarray(actions)
        if self.slots == 0:
            obs, rewards, terminated, truncated, info = self.env.step(actions)
            return self._observe(obs), rewards, terminated, truncated, info
        delayed = self.latencies > 0
        executed = np.where(delayed, self.pending[:, 0], actions)
        self._hold = executed == HOLD
        shifted = np.concatenate([self.pending[:, 1:], np.full((self.num_envs, 1), UNUSED)], axis=1)
        rows = np.flatnonzero(delayed)
        shifted[rows, self.latencies[rows] - 1] = actions[rows]  # the choice joins its copy's queue
        self.pending = shifted
        obs, rewards, terminated, truncated, info = self.env.step(np.where(self._hold, 0, executed))
        self._hold[:] = False
        restarted = np.asarray(info["time"]) == 0  # the copies the env reset this step (autoreset)
        self.pending = self._held(restarted, self.pending)
        info = {**info, "executed": np.where(restarted, HOLD, executed)}
        return self._observe(obs), rewards, terminated, truncated, info

    def action_masks(self, observations: np.ndarray | None = None) -> np.ndarray:
        """(..., n_actions) bool: the actions that move the joints at the joint state where they
        will run, after the pending ones: the nominal robot's `moving_actions` at that state. Each
        pending action is replayed on the joint state alone: its joint path, each joint stopping at
        its limit, and the singularity guard, which keeps a rejected step where it was (a
        perturbation of the joints is not replayed). Without `observations`, the copies' own joint
        states and pending actions; with them (..., n_obs), those the observations carry.

        A delay-unaware env (`aware=False`) masks at what its observation shows, the robot's
        current state, as the policy it trains sees it."""
        if not self.aware:
            return self.env.action_masks(observations)
        robot = self.env.robot
        if observations is not None:
            base = self.env.single_observation_space.shape[0]
            return masked_at_execution(
                robot, self.env.action_values, self.env.t_interval, observations, base, self.slots
            )
        alpha = self.execution_alpha(self.env.alpha, self._pending_velocities())
        return robot.moving_actions(alpha, self.env.action_values, self.env.t_interval)

    def _pending_velocities(self) -> np.ndarray:
        """(K, slots, n_joints): the joint velocities of each copy's pending actions, oldest first
        (zeros where a slot holds the joints still or is past the copy's latency)."""
        return np.where(
            (self.pending < 0)[..., None], 0.0, self.env.action_values[np.maximum(self.pending, 0)]
        )

    def execution_alpha(self, alpha: np.ndarray, pending_velocities: np.ndarray) -> np.ndarray:
        """`execution_alpha` on this env's robot and t_interval."""
        return execution_alpha(self.env.robot, self.env.t_interval, alpha, pending_velocities)

    def get_state(self) -> dict:
        return {
            "env": self.env.get_state(),
            "pending": self.pending.copy(),
            "latencies": self.latencies.copy(),
        }

    def set_state(self, state: dict) -> None:
        self.env.set_state(state["env"])
        self.pending = np.asarray(state["pending"]).copy()
        if "latencies" in state:  # a checkpoint from before per-copy latencies: the fixed one
            self.latencies = np.asarray(state["latencies"]).copy()


def execution_alpha(
    robot, t_interval: float, alpha: np.ndarray, pending_velocities: np.ndarray
) -> np.ndarray:
    """(..., n_joints): the joint state `alpha` after the pending joint velocities (..., slots,
    n_joints), oldest first, each held for one action's `t_interval` (zeros: held still), on the
    nominal robot: each joint stops at its limit, and a step the singularity guard rejects stays put."""
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    alpha = np.minimum(np.maximum(np.asarray(alpha, dtype=float), lower), upper)
    for j in range(np.shape(pending_velocities)[-2]):
        path = robot.joint_path(alpha, pending_velocities[..., j, :], float(t_interval))
        alpha = np.where(robot.path_rejected(path)[..., None], alpha, path.end[..., -1, :])
    return alpha


def masked_at_execution(robot, action_values, t_interval: float, observations, base: int, slots: int):
    """(..., n_actions): the actions that move the joints where they will run, from delay-aware
    observations (..., n_obs): joint angles first, the robot's observation `base` numbers long,
    then `slots` pending joint velocities (`DelayedVectorEnv.action_masks` from observations;
    `snake_dqn.load_policy` of a run trained so)."""
    observations = np.asarray(observations, dtype=float)
    n = robot.n_joints
    values = observations[..., base : base + slots * n].reshape(*observations.shape[:-1], slots, n)
    alpha = execution_alpha(robot, t_interval, observations[..., :n], values)
    return robot.moving_actions(alpha, action_values, t_interval)


def wrap_latency(env, latency):
    """`env` delayed as `latency` says, (actions, aware) or (actions, aware, max_latency), a run's
    `latency_of`; `env` itself when nothing is delayed and the observation has no pending slots."""
    latency = tuple(latency)
    most = latency[2] if len(latency) > 2 else None
    if not latency[0] and most is None:
        return env
    return DelayedVectorEnv(env, latency[0], latency[1] if len(latency) > 1 else True, most)
