"""K snake environments stepped in one vectorized call (Gymnasium 1.x VectorEnv, next-step autoreset)."""

from __future__ import annotations

import sys
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..robots.base import RelativeStep
from ..robots.memo import StepMemo
from .snake_env import ZERO_DISPLACEMENT, RewardConfig, SnakeEnv, sample_alpha


def observation_scale(robot, n_observed: int) -> np.ndarray:
    """The factors that bring a snake observation to [-1, 1]: joint angles by their largest limit,
    then theta by pi when the observation has it (n_observed > robot.n_joints)."""
    parts = [1.0 / np.abs(robot.joint_limits).max(axis=1)]
    if n_observed > robot.n_joints:
        parts.append([1.0 / np.pi])
    return np.concatenate(parts)


class SnakeVectorEnv(VectorEnv):
    """`num_envs` copies of one SnakeEnv configuration, all stepped by a single `robot.step` call
    (through `StepMemo`: a joint state and action seen before costs one SE(2) composition).

    With the same seeds it gives exactly the trajectories of gymnasium's SyncVectorEnv over
    `num_envs` registered single envs: each copy keeps its own random generator, episodes are
    truncated after `max_episode_steps`, and the step after a truncation resets that copy (its
    action is ignored, its reward is 0), as Gymnasium's NEXT_STEP autoreset does.

    The exact kinematic step of all copies is one compiled call (snake_dqn.envs.kernels: the table
    lookup, the SE(2) composition, the reward, the observation and the episode bookkeeping) where
    nothing replaces a part of it: no velocity hook, the package's own reward (RewardConfig), motion
    and observation. Everywhere else, and with `compiled=False`, the same step in numpy.

    Args:
        num_envs: Copies stepped together (one per seed in training).
        max_episode_steps: Steps before a copy is truncated; None never truncates.
        compiled: Step through the compiled kernel (True), never (False), or (None, the default)
            once numba is loaded in the process (the fast engine loads it; a torch-engine run,
            which never does, keeps its memory without numba's).
        **env_kwargs: The arguments of `SnakeEnv` (robot, task, t_interval, ...), shared by every copy.

    Raises:
        ValueError: `num_envs` or `max_episode_steps` is not a positive integer, or `env_kwargs`
            is not a valid `SnakeEnv` configuration.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self, num_envs: int, max_episode_steps: int | None = 500, compiled: bool | None = None, **env_kwargs
    ):
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if compiled not in (None, True, False):
            raise ValueError(f"compiled must be True, False or None, got {compiled!r}")
        if max_episode_steps is not None and (
            int(max_episode_steps) != max_episode_steps or max_episode_steps < 1
        ):
            raise ValueError(
                f"max_episode_steps must be a positive integer or None, got {max_episode_steps!r}"
            )
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        self.template = SnakeEnv(**env_kwargs)  # validates the configuration once
        self.robot, self.reward_fn = self.template.robot, self.template.reward_fn
        #: exact steps remembered per (joint state, action): bit for bit the computed ones
        self.step_memo = StepMemo(self.robot)
        self.action_values = self.template.action_values
        self.t_interval = self.template.t_interval
        self.single_observation_space = self.template.observation_space
        self.single_action_space = self.template.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        #: input scaling of the Q-network (agent.scale_inputs): every observation to [-1, 1],
        #: joint angles by their largest limit, theta (when observed) by pi
        self.observation_scale = observation_scale(self.robot, self.single_observation_space.shape[0])
        n = self.num_envs
        self.pose = np.zeros((n, 3))
        self.alpha = np.tile(self.robot.start_shape(), (n, 1))
        self.theta_unwrapped = np.zeros(n)
        #: each copy's joint state in the table (-1: look it up), a hint the compiled step checks
        self._state_ids = np.full(n, -1, dtype=np.int64)
        self.elapsed = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._all_envs = np.ones(n, dtype=bool)
        self._all_envs.flags.writeable = False
        self._generators = [seeding.np_random()[0] for _ in range(n)]
        #: None, or a function from the commanded joint velocities (K, n_joints) to the executed ones:
        #: the seam a perturbation wrapper (snake_dqn.envs.perturb) uses, on either backend
        self.velocity_hook = None
        #: the step below is the exact kinematic one only where `_advance` is (not for a simulator)
        self._remembers = type(self)._advance is SnakeVectorEnv._advance
        self._joint_states = JointStateTable(self.step_memo, self.action_values, self.t_interval)
        #: the compiled step can stand for this class's: motion, observation and info are the base's
        self._compiles = compiled is not False and all(
            getattr(type(self), name) is getattr(SnakeVectorEnv, name)
            for name in ("_advance", "_observation", "_info", "_placed")
        )
        self.compiled = compiled
        self._kernel_parameters: tuple | None = None  # (reward_fn, its parameter vector)
        self._kernel_module = None
        self._n_observed = self.single_observation_space.shape[0]
        self._never = np.zeros(n, dtype=bool)  # terminated: episodes never terminate
        self._never.flags.writeable = False

    # The state arrays are the env's own (set whole: copied to float64; read: the array itself, which
    # the step advances in place).

    @property
    def pose(self) -> np.ndarray:
        """(num_envs, 3) world (x, y, theta) of every copy's reference frame, theta wrapped."""
        return self._pose

    @pose.setter
    def pose(self, value) -> None:
        self._pose = self._own(value, (self.num_envs, 3), "pose")

    @property
    def alpha(self) -> np.ndarray:
        """(num_envs, n_joints) every copy's joint angles."""
        return self._alpha

    @alpha.setter
    def alpha(self, value) -> None:
        self._alpha = self._own(value, (self.num_envs, self.robot.n_joints), "alpha")

    @property
    def theta_unwrapped(self) -> np.ndarray:
        """(num_envs,) every copy's heading, not wrapped."""
        return self._theta_unwrapped

    @theta_unwrapped.setter
    def theta_unwrapped(self, value) -> None:
        self._theta_unwrapped = self._own(value, (self.num_envs,), "theta_unwrapped")

    @staticmethod
    def _own(value, shape: tuple, name: str) -> np.ndarray:
        array = np.array(value, dtype=float)
        if array.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
        return array

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or a list of {self.num_envs} seeds, got {seed!r}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._generators[i] = seeding.np_random(s)[0]
        self._reset_envs(np.ones(self.num_envs, dtype=bool), options)
        return self._observation(), self._info(
            np.zeros(self.num_envs),
            np.zeros(self.num_envs),
            np.zeros(self.num_envs, bool),
            np.zeros((self.num_envs, self.robot.n_joints), bool),
        )

    def step(self, actions):
        if self._compiles and self.velocity_hook is None and type(self.reward_fn) is RewardConfig:
            kernels = self._kernels()
            if kernels is not None:
                return self._step_compiled(kernels, np.asarray(actions))
        actions = np.asarray(actions)
        valid = np.issubdtype(actions.dtype, np.integer) and np.all(
            (actions >= 0) & (actions < len(self.action_values))
        )
        if actions.shape != (self.num_envs,) or not valid:
            raise ValueError(
                f"actions must be {self.num_envs} integers in [0, {len(self.action_values)}), got {actions!r}"
            )
        resetting = self._autoreset.copy()
        if self._remembers and self.velocity_hook is None:  # the joint velocities of action_values
            result = self.robot.compose_step(self.pose, self._joint_states.relative(self.alpha, actions))
        else:
            alpha_dot = self.action_values[actions]
            if self.velocity_hook is not None:  # what the joints execute (snake_dqn.envs.perturb)
                alpha_dot = self.velocity_hook(alpha_dot)
            result = self._advance(alpha_dot)
        dx, dy = result.pose[:, 0] - self.pose[:, 0], result.pose[:, 1] - self.pose[:, 1]
        rewards = self.reward_fn(dx, result.dtheta, result.pose[:, 2])
        self.pose, self.alpha = result.pose, result.alpha
        self.theta_unwrapped = self.theta_unwrapped + result.dtheta
        self.elapsed += 1
        if resetting.any():
            self._reset_envs(resetting, None)
            rewards = np.where(resetting, 0.0, rewards)
            dx, dtheta = np.where(resetting, 0.0, dx), np.where(resetting, 0.0, result.dtheta)
            dy = np.where(resetting, 0.0, dy)
        else:
            dtheta = result.dtheta
        truncated = np.zeros(self.num_envs, dtype=bool)
        if self.max_episode_steps is not None:
            truncated = ~resetting & (self.elapsed >= self.max_episode_steps)
        self._autoreset = truncated.copy()
        rejected = result.rejected & ~resetting
        at_limit = result.at_limit & ~resetting[:, None]
        info = self._info(dx, dtheta, rejected, at_limit)
        info["dy"] = np.asarray(dy, dtype=float)  # the world displacement's y (heading relabels use it)
        info["_dy"] = self._all_envs
        return self._observation(), rewards, np.zeros(self.num_envs, dtype=bool), truncated, info

    def _kernels(self):
        """snake_dqn.envs.kernels, or None where this env steps in numpy (compiled=False, or None
        and numba not loaded)."""
        kernels = self._kernel_module
        if kernels is None:
            if self.compiled is False or (self.compiled is None and "numba" not in sys.modules):
                return None
            from . import kernels  # numba: only where it runs

            self._kernel_module = kernels
        return kernels

    def _bad_actions(self, actions) -> ValueError:
        return ValueError(
            f"actions must be {self.num_envs} integers in [0, {len(self.action_values)}), got {actions!r}"
        )

    def _step_compiled(self, kernels, actions: np.ndarray):
        """`step` as one call of kernels.vector_step: the same numbers, to the bit."""
        n, n_joints = self.num_envs, self.robot.n_joints
        if actions.shape != (n,) or actions.dtype.kind not in "iu":
            raise self._bad_actions(actions)
        actions = np.ascontiguousarray(actions, dtype=np.int64)  # one kernel for every integer type
        parameters = self._kernel_parameters
        if parameters is None or parameters[0] is not self.reward_fn:
            parameters = self._kernel_parameters = (
                self.reward_fn,
                kernels.reward_parameters(
                    self.reward_fn, self.t_interval, self.max_episode_steps, self.template.observe_theta,
                    ZERO_DISPLACEMENT,
                ),
            )  # fmt: skip
        table = self._joint_states
        table.make_room(n)
        obs = np.empty((n, self._n_observed), dtype=np.float32)
        floats, flags = np.empty((9, n)), np.empty((3 + n_joints, n), dtype=bool)
        state = (self._pose, self._alpha, self._theta_unwrapped, self.elapsed, self._autoreset)
        outputs = (parameters[1], obs, floats, flags)
        resets = kernels.vector_step(
            actions, *state, self._state_ids, table._alpha, len(table), table._steps, *outputs
        )
        if resets == kernels.NOT_IN_TABLE:  # a state or step not seen before: the exact one, remembered
            self._state_ids[:] = table.resolve(self._alpha, actions)  # (the table may have grown)
            resets = kernels.vector_step(
                actions, *state, self._state_ids, table._alpha, len(table), table._steps, *outputs
            )
        elif resets >= 0:
            self.step_memo.hits += n
        if resets == kernels.BAD_ACTION:
            raise self._bad_actions(actions)
        if resets:  # the copies truncated at the last step start again
            self._reset_envs(flags[kernels.RESETTING].copy(), None)
            obs = self._observation()
            floats[kernels.X], floats[kernels.Y] = self._pose[:, 0], self._pose[:, 1]
            floats[kernels.THETA], floats[kernels.THETA_UNWRAPPED] = self._pose[:, 2], self._theta_unwrapped
            floats[kernels.TIME] = self.elapsed * self.t_interval
        everywhere = self._all_envs
        info = {
            "x": floats[kernels.X],
            "y": floats[kernels.Y],
            "theta": floats[kernels.THETA],
            "theta_unwrapped": floats[kernels.THETA_UNWRAPPED],
            "dx": floats[kernels.DX],
            "dtheta": floats[kernels.DTHETA],
            "rejected": flags[kernels.REJECTED],
            "at_limit": flags[kernels.AT_LIMIT :].T,
            "time": floats[kernels.TIME],
            "_x": everywhere, "_y": everywhere, "_theta": everywhere, "_theta_unwrapped": everywhere,
            "_dx": everywhere, "_dtheta": everywhere, "_rejected": everywhere, "_at_limit": everywhere,
            "_time": everywhere,
            "dy": floats[kernels.DY],
            "_dy": everywhere,
        }  # fmt: skip
        return obs, floats[kernels.REWARD], self._never, flags[kernels.TRUNCATED], info

    def action_masks(self, observations: np.ndarray | None = None) -> np.ndarray:
        """(num_envs, n_actions) bool: SnakeEnv.action_masks for every env; with `observations`
        (..., n_obs), the same mask at their joint angles (the observation's first n_joints)
        instead of the envs' own (snake_dqn.common.interfaces.LearnerEnv)."""
        if observations is None:
            return self.robot.moving_actions(self.alpha, self.action_values, self.t_interval)
        alpha = np.asarray(observations, dtype=float)[..., : self.robot.n_joints]
        return self.robot.moving_actions(alpha, self.action_values, self.t_interval)

    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue exactly where this env is (for checkpoints)."""
        return {
            "pose": self.pose.copy(),
            "alpha": self.alpha.copy(),
            "theta_unwrapped": self.theta_unwrapped.copy(),
            "elapsed": self.elapsed.copy(),
            "autoreset": self._autoreset.copy(),
            "generators": [g.bit_generator.state for g in self._generators],
        }

    def set_state(self, state: dict[str, Any]) -> None:
        if len(state["generators"]) != self.num_envs:
            raise ValueError(
                f"state holds {len(state['generators'])} envs, this vector env has {self.num_envs}"
            )
        self.pose, self.alpha = state["pose"], state["alpha"]  # copied by their setters
        self.theta_unwrapped = state["theta_unwrapped"]
        self.elapsed = np.array(state["elapsed"], dtype=np.int64)
        self._autoreset = np.array(state["autoreset"], dtype=bool)
        self._state_ids[:] = -1
        for g, s in zip(self._generators, state["generators"]):
            g.bit_generator.state = s

    def _reset_envs(self, mask: np.ndarray, options: dict[str, Any] | None) -> None:
        options = options or {}
        alpha = np.asarray(options["alpha"], dtype=float) if "alpha" in options else None
        per_copy = alpha is not None and alpha.ndim == 2  # one start per copy: (K, n_joints)
        if per_copy and alpha.shape != (self.num_envs, self.robot.n_joints):
            raise ValueError(
                f"reset option alpha must be ({self.robot.n_joints},) or ({self.num_envs}, "
                f"{self.robot.n_joints}), got shape {alpha.shape}"
            )
        for i in np.flatnonzero(mask):
            # The same draws, in the same order, as SnakeEnv.reset on this copy's generator.
            self.template._np_random = self._generators[i]
            if per_copy:  # a row of NaN: this copy draws its start as without the option
                copy = {k: v for k, v in options.items() if k != "alpha"}
                if not np.isnan(alpha[i]).all():
                    copy["alpha"] = alpha[i]
                self.template.reset(options=copy)
            else:
                self.template.reset(options=options)
            self.alpha[i] = self.template.alpha
            self.pose[i] = self.template.pose
            self.theta_unwrapped[i] = self.template.theta_unwrapped
        self.elapsed[mask] = 0
        self._autoreset[mask] = False
        self._state_ids[mask] = -1
        self._placed(mask)

    def _advance(self, alpha_dot: np.ndarray):
        """Every copy's motion over one action (a StepResult): the exact kinematic step, remembered.
        A backend that simulates the robot instead (snake_dqn.physics) overrides this and `_placed`."""
        return self.step_memo.step(self.pose, self.alpha, alpha_dot, self.t_interval)

    def _placed(self, mask: np.ndarray) -> None:
        """Called when the copies in `mask` have been reset (pose and alpha set)."""

    def _observation(self) -> np.ndarray:
        if self.template.observe_theta:
            return np.concatenate([self.alpha, self.pose[:, 2:]], axis=1).astype(np.float32)
        return self.alpha.astype(np.float32)

    def _info(self, dx, dtheta, rejected, at_limit) -> dict[str, Any]:
        info = {
            "x": self.pose[:, 0].copy(),
            "y": self.pose[:, 1].copy(),
            "theta": self.pose[:, 2].copy(),  # already wrapped by reset and step
            "theta_unwrapped": self.theta_unwrapped.copy(),
            "dx": np.asarray(dx, dtype=float),
            "dtheta": np.asarray(dtheta, dtype=float),
            "rejected": np.asarray(rejected),
            "at_limit": np.asarray(at_limit),
            "time": self.elapsed * self.t_interval,
        }
        # Every key is present for every env (Gymnasium's "_key" masks), so one read-only mask serves all.
        info.update({f"_{key}": self._all_envs for key in list(info)})
        return info


class JointStateTable:
    """The joint states K copies have been in, each with the step of every action taken from it:
    `StepMemo.relative` for whole rows of a vector env's step, by one lookup per copy (its joint
    angles' bytes) and array indexing instead of a key per (joint state, action, duration). The
    values are the memo's own, computed from the same prepared arguments, so a step composed from
    them is the memo's step to the bit. Bounded like the memo (when full it starts again empty): at
    most `memo.max_entries // n_actions` states, or the 2K one step can need where that is more.

    Its two arrays are what the compiled step reads (snake_dqn.envs.kernels.vector_step): `_alpha`
    (S, n_joints) the states' angles and `_steps` (S, n_actions, 5 + n_joints): the state each action
    ends in (-1: not taken yet; a float, exact for any table's size), the relative motion x, y,
    theta, rejected (0 or 1) and at_limit per joint (0 or 1)."""

    def __init__(self, memo: StepMemo, action_values: np.ndarray, t_interval: float):
        self.memo, self.action_values, self.t_interval = memo, np.asarray(action_values), float(t_interval)
        self.n_actions, self.n_joints = self.action_values.shape
        self.max_states = max(1, memo.max_entries // self.n_actions)
        self._index: dict[bytes, int] = {}
        self._grow(64)

    def _grow(self, capacity: int) -> None:
        old = getattr(self, "_steps", None)
        a, n = self.n_actions, self.n_joints
        tables = {"_alpha": np.zeros((capacity, n)), "_steps": np.zeros((capacity, a, 5 + n))}
        tables["_steps"][..., 0] = -1
        for name, table in tables.items():
            if old is not None:
                table[: len(old)] = getattr(self, name)
            setattr(self, name, table)

    def __len__(self) -> int:
        return len(self._index)

    def make_room(self, n_copies: int) -> None:
        """Starts again empty unless there is room for the 2 n_copies states one step can add."""
        if len(self._index) + 2 * n_copies > self.max_states:
            self._index.clear()
            self._steps[..., 0] = -1

    def _ids(self, alpha: np.ndarray) -> np.ndarray:
        """(K,) the state ids of the rows of alpha (K, n_joints), new states added."""
        raw, width = alpha.tobytes(), self.n_joints * 8
        index = self._index
        rows = [raw[i * width : (i + 1) * width] for i in range(len(alpha))]
        ids = [index.get(row) for row in rows]
        for i, found in enumerate(ids):
            if found is None:
                found = index.get(rows[i])  # an earlier row of this batch may have added it
                if found is None:
                    found = index[rows[i]] = len(index)
                    if found >= len(self._alpha):
                        self._grow(2 * len(self._alpha))
                    self._alpha[found] = alpha[i]
                ids[i] = found
        return np.array(ids, dtype=np.int64)

    def resolve(self, alpha, actions: np.ndarray) -> np.ndarray:
        """(K,) the state ids of the rows of alpha (K, n_joints), with the step of `actions[k]` from
        each in the table afterwards (computed by the memo where not taken before). Counts one memo
        hit or miss per row, as `StepMemo.step` would."""
        alpha = np.ascontiguousarray(alpha, dtype=float)
        self.make_room(len(alpha))
        ids = self._ids(alpha)
        after = self._steps[..., 0].reshape(-1).take(ids * self.n_actions + actions)
        missing = np.flatnonzero(after < 0)
        self.memo.hits += len(ids) - len(missing)
        if len(missing):
            self._remember(ids[missing], actions[missing])
        return ids

    def relative(self, alpha, actions: np.ndarray) -> RelativeStep:
        """The relative step of action `actions[k]` from joint angles `alpha[k]` for every copy."""
        flat = self.resolve(alpha, actions) * self.n_actions + actions  # (state, action) as one index
        steps = self._steps.reshape(-1, 5 + self.n_joints).take(flat, axis=0)
        return RelativeStep(
            motion=steps[:, 1:4], alpha=self._alpha.take(steps[:, 0].astype(np.int64), axis=0),
            rejected=steps[:, 4] != 0, at_limit=steps[:, 5:] != 0,
        )  # fmt: skip

    def _remember(self, ids: np.ndarray, actions: np.ndarray) -> None:
        """The memo's relative steps for (state, action) pairs not taken before, with the arguments
        its own `step` prepares (KinematicRobot.prepare_step), and the states they end in."""
        robot = self.memo.robot
        _, alpha, alpha_dot, duration = robot.prepare_step(
            np.zeros((len(ids), 3)),
            self._alpha[ids],
            self.action_values[actions],
            np.full(len(ids), self.t_interval),
        )
        fresh = self.memo.relative(alpha, alpha_dot, duration)  # counts its own hits and misses
        ends = self._ids(np.ascontiguousarray(fresh.alpha))
        self._steps[ids, actions, 1:4] = fresh.motion
        self._steps[ids, actions, 4] = fresh.rejected
        self._steps[ids, actions, 5:] = fresh.at_limit
        self._steps[ids, actions, 0] = ends


def make_vector_env(num_envs: int, env_id: str = "snake_dqn/Swimmer-v0", **kwargs) -> SnakeVectorEnv:
    """A SnakeVectorEnv with a registered env's settings (and its TimeLimit), overridden by kwargs."""
    spec = gym.spec(env_id)
    return SnakeVectorEnv(num_envs, max_episode_steps=spec.max_episode_steps, **{**spec.kwargs, **kwargs})


__all__ = ["SnakeVectorEnv", "make_vector_env", "sample_alpha"]
