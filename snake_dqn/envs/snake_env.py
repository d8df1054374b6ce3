"""The learning setup of paper §4.1 as a Gymnasium environment: state, actions and rewards (Eqs. 8-10)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..common.paper import REWARD_WEIGHTS
from ..robots import KinematicRobot, StepMemo, Swimmer, WheeledSnake, wrap_angle
from ..robots.base import StepResult

TASKS = ("forward", "backward", "rotate_left", "rotate_right")
ROBOTS = {"wheeled": WheeledSnake, "swimmer": Swimmer}

#: A step's displacement in the task's direction counts as zero (P0 = 1, Eqs. 8 and 10) below this,
#: in the robot's length units or radians. The exact step gives exactly 0.0 for a rejected step or
#: one with every moving joint pinned, so this only absorbs rounding.
ZERO_DISPLACEMENT = 1e-9

#: The action types SnakeEnv.step takes without going through `Discrete.contains` (bool is not one:
#: it goes the long way, with the same outcome).
_INDEX_TYPES = frozenset({int, *(np.dtype(c).type for c in np.typecodes["AllInteger"])})


def _wrap(theta: float) -> float:
    """`wrap_angle` for one Python float, to the bit: Python's float % is numpy's remainder (fmod,
    then the divisor's sign), and the same rule maps -pi to pi."""
    wrapped = (theta + math.pi) % (2.0 * math.pi) - math.pi
    return math.pi if wrapped == -math.pi else wrapped


def make_robot(robot: str | KinematicRobot, **robot_kwargs) -> KinematicRobot:
    """A robot from its name ("wheeled", "swimmer") and constructor arguments, or the instance given."""
    if isinstance(robot, KinematicRobot):
        if robot_kwargs:
            raise ValueError(f"robot_kwargs {robot_kwargs!r} given with a robot instance {robot!r}")
        return robot
    if robot not in ROBOTS:
        raise ValueError(f"robot must be one of {sorted(ROBOTS)} or a KinematicRobot, got {robot!r}")
    return ROBOTS[robot](**robot_kwargs)


def action_grid(n_joints: int, a_max: float, a_interval: float) -> np.ndarray:
    """§4.1's discrete actions: per joint {-a_max, ..., -a_interval, 0, a_interval, ..., a_max}, every
    combination except all-zero, as an (n_actions, n_joints) array in lexicographic order."""
    if not np.isfinite(a_interval) or a_interval <= 0:
        raise ValueError(f"a_interval must be positive, got {a_interval!r}")
    if not np.isfinite(a_max) or a_max <= 0:
        raise ValueError(f"a_max must be positive, got {a_max!r}")
    ratio = a_max / a_interval
    levels = round(ratio)
    if levels < 1 or abs(ratio - levels) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"a_max must be a whole multiple of a_interval, got a_max={a_max!r}, a_interval={a_interval!r}"
        )
    per_joint = np.arange(-levels, levels + 1) * a_interval
    grid = np.array(list(itertools.product(per_joint, repeat=n_joints)))
    return grid[np.any(grid != 0, axis=1)]


@dataclass(frozen=True)
class RewardConfig:
    """The task and the weights of Eqs. 8-10 (Table 1: c1 = 10, c2 = 10, c3 = 1)."""

    task: str = "forward"
    c1: float = REWARD_WEIGHTS["c1"]
    c2: float = REWARD_WEIGHTS["c2"]
    c3: float = REWARD_WEIGHTS["c3"]

    def __post_init__(self):
        if self.task not in TASKS:
            raise ValueError(f"task must be one of {list(TASKS)}, got {self.task!r}")
        for name in ("c1", "c2", "c3"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a non-negative number, got {value!r}")

    @property
    def rotation(self) -> bool:
        return self.task.startswith("rotate")

    def progress(self, dx: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
        """Displacement in the desired direction: +x forward, -x backward, +theta left, -theta right."""
        sign = 1.0 if self.task in ("forward", "rotate_left") else -1.0
        return sign * (dtheta if self.rotation else dx)

    def __call__(self, dx: np.ndarray, dtheta: np.ndarray, theta_new: np.ndarray) -> np.ndarray:
        """Eq. 8 (translation, with R_theta of Eq. 9) or Eq. 10 (rotation), batched."""
        progress = self.progress(dx, dtheta)
        p0 = (np.abs(progress) < ZERO_DISPLACEMENT).astype(float)
        if self.rotation:
            return self.c1 * progress - self.c2 * p0
        theta_new = wrap_angle(theta_new)
        r_theta = np.where(np.abs(theta_new) <= np.pi / 4, 1.0, np.pi / 4 - np.abs(theta_new))
        return self.c1 * progress - self.c2 * p0 + self.c3 * r_theta


class _JointState:
    """A joint state SnakeEnv has been in: its angles (read-only), its observation with theta left
    at 0, and per action the step from it once taken: (motion x, y, theta in the frame at the step's
    start, rejected, at_limit (read-only), the joint state it ends in)."""

    __slots__ = ("alpha", "observation", "steps")

    def __init__(self, alpha: np.ndarray, observation: np.ndarray, n_actions: int):
        self.alpha, self.observation, self.steps = alpha, observation, [None] * n_actions


class SnakeEnv(gym.Env):
    """A kinematic snake robot learning one locomotion task (paper §4.1).

    Observation: (alpha_1, ..., alpha_n, theta), theta the reference frame's wrapped orientation; x and y
    are left out by the symmetry argument of §4.1. With `observe_theta=False`, the joint angles alone.
    Actions: `Discrete(n)`; `action_values[a]` are the joint velocities of action a.
    Reward: Eq. 8 for forward/backward, Eq. 10 for rotate_left/rotate_right.
    Episodes never terminate; truncation after T steps comes from the registered TimeLimit.

    `pose` is a new (3,) array at every read (set it whole); `alpha` after a step is shared with the
    env's memory of joint states and read-only (set it whole, e.g. through reset's options). A step
    from a joint state and action seen before is Python floats around one remembered value: the
    same numbers, to the bit, as composing the exact step (`StepMemo`) with numpy.

    Args:
        robot: `"wheeled"`, `"swimmer"` or a `KinematicRobot` instance.
        task: `"forward"`, `"backward"`, `"rotate_left"` or `"rotate_right"`.
        t_interval: Seconds each action runs (§5.1: 2 wheeled, 4 swimmer).
        a_max: Largest joint velocity of an action.
        a_interval: Spacing of the joint-velocity grid the actions are drawn from.
        c1: Weight of the task's progress in the reward.
        c2: Weight of the penalty P0 for not moving.
        c3: Weight of the heading term (forward and backward).
        observe_theta: Observe theta after the joint angles.
        randomize_theta: Start each episode at a uniformly random theta.
        robot_kwargs: Constructor arguments of the named robot (not with an instance).
        render_mode: None or `"rgb_array"`.

    Raises:
        ValueError: An unknown robot, task or render mode, a negative reward weight, a
            non-positive `t_interval`, `a_max` or `a_interval`, or `robot_kwargs` given with a
            robot instance.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        robot: str | KinematicRobot = "swimmer",
        task: str = "forward",
        t_interval: float = 4.0,
        a_max: float = np.pi / 8,
        a_interval: float = np.pi / 8,
        c1: float = REWARD_WEIGHTS["c1"],
        c2: float = REWARD_WEIGHTS["c2"],
        c3: float = REWARD_WEIGHTS["c3"],
        observe_theta: bool = True,
        randomize_theta: bool = False,
        robot_kwargs: dict | None = None,
        render_mode: str | None = None,
    ):
        self.robot = make_robot(robot, **(robot_kwargs or {}))
        #: (joint state, action) pairs seen before cost one SE(2) composition (the vector env's memo)
        self.step_memo = StepMemo(self.robot)
        self.reward_fn = RewardConfig(task, c1, c2, c3)
        if not np.isfinite(t_interval) or t_interval <= 0:
            raise ValueError(f"t_interval must be positive, got {t_interval!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.task = task
        self.t_interval = float(t_interval)
        self.observe_theta = bool(observe_theta)
        self.randomize_theta = bool(randomize_theta)
        self.render_mode = render_mode
        self.action_values = action_grid(self.robot.n_joints, a_max, a_interval)
        self.action_space = spaces.Discrete(len(self.action_values))
        limits = self.robot.joint_limits
        low, high = limits[:, 0], limits[:, 1]
        if self.observe_theta:
            low, high = np.append(low, -np.pi), np.append(high, np.pi)
        self.observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        #: the joint states met so far (by their bytes), bounded like the memo underneath
        self._joint_states: dict[bytes, _JointState] = {}
        self._n_actions = int(self.action_space.n)
        self._max_joint_states = max(1, self.step_memo.max_entries // self._n_actions)
        #: the step below is the exact kinematic one only where `_advance` is (not for a simulator)
        self._remembers = type(self)._advance is SnakeEnv._advance
        self._reward_terms: tuple | None = None
        self.pose = np.zeros(3)
        self.alpha = self.robot.start_shape()
        self.theta_unwrapped = 0.0
        self.time = 0.0
        self._path: list[tuple[float, float]] = []

    @property
    def pose(self) -> np.ndarray:
        """(3,) world (x, y, theta) of the reference frame, theta wrapped: a new array each read."""
        return np.array((self._x, self._y, self._theta))

    @pose.setter
    def pose(self, value) -> None:
        x, y, theta = np.asarray(value, dtype=float).reshape(3)
        self._x, self._y, self._theta = float(x), float(y), float(theta)

    @property
    def alpha(self) -> np.ndarray:
        """(n_joints,) joint angles (after a step: read-only, shared with the env's memory)."""
        return self._alpha

    @alpha.setter
    def alpha(self, value) -> None:
        self._alpha, self._joint_state = value, None

    # ------------------------------------------------------------------------------------ API

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"alpha", "theta"}
        if unknown:
            raise ValueError(
                f"reset options may hold 'alpha' and 'theta', got unknown keys {sorted(unknown)}"
            )
        self.alpha = (
            self._checked_start_alpha(options["alpha"])
            if "alpha" in options
            else sample_alpha(self.robot, self.np_random)
        )
        if "theta" in options:
            theta = float(options["theta"])
            if not np.isfinite(theta):
                raise ValueError(f"reset option theta must be finite, got {options['theta']!r}")
        else:
            theta = self.np_random.uniform(-np.pi, np.pi) if self.randomize_theta else 0.0
        self.pose = np.array([0.0, 0.0, wrap_angle(theta)])
        self.theta_unwrapped = theta
        self.time = 0.0
        self._path = [(self._x, self._y)]
        self._placed()
        info = self._info(dx=0.0, dtheta=0.0, rejected=False, at_limit=np.zeros(self.robot.n_joints, bool))
        return self._observation(), info

    def step(self, action):
        if action.__class__ not in _INDEX_TYPES or not 0 <= action < self._n_actions:
            if not self.action_space.contains(action):
                raise ValueError(f"action must be an integer in [0, {self.action_space.n}), got {action!r}")
            action = int(action)
        if not self._remembers:
            return self._step_advanced(action)
        state = self._joint_state
        if state is None:
            state = self._joint_state = self._joint_state_of(self._alpha)
        step = state.steps[action]
        if step is None:
            step = self._remember_step(state, action)
        else:
            self.step_memo.hits += 1
        mx, my, mtheta, rejected, at_limit, after = step
        x, y, theta = self._x, self._y, self._theta
        if rejected:  # the robot stays put
            new_x, new_y, new_theta, dtheta = x, y, theta, 0.0
        else:  # KinematicRobot.compose_step (se2_compose, wrap_angle) in floats: the same operations
            c, s = math.cos(theta), math.sin(theta)
            new_x, new_y = x + c * mx - s * my, y + s * mx + c * my
            new_theta, dtheta = _wrap(theta + mtheta), mtheta
        dx = new_x - x
        terms = self._reward_terms
        if terms is None or terms[0] is not self.reward_fn:
            terms = self._reward_terms = self._reward_terms_of(self.reward_fn)
        if terms[1]:  # RewardConfig.__call__ (Eqs. 8-10) in floats: the same operations
            _, _, rotation, sign, c1, c2, c3 = terms
            progress = sign * (dtheta if rotation else dx)
            p0 = 1.0 if abs(progress) < ZERO_DISPLACEMENT else 0.0
            if rotation:
                reward = c1 * progress - c2 * p0
            else:
                heading = abs(_wrap(new_theta))
                r_theta = 1.0 if heading <= math.pi / 4 else math.pi / 4 - heading
                reward = c1 * progress - c2 * p0 + c3 * r_theta
        else:  # a reward of one's own
            reward = float(self.reward_fn(dx, dtheta, new_theta))
        self._x, self._y, self._theta = new_x, new_y, new_theta
        self._alpha, self._joint_state = after.alpha, after
        self.theta_unwrapped += dtheta
        self.time += self.t_interval
        self._path.append((new_x, new_y))
        observation = after.observation.copy()
        if self.observe_theta:
            observation[-1] = new_theta
        info = {
            "x": new_x,
            "y": new_y,
            "theta": new_theta,
            "theta_unwrapped": self.theta_unwrapped,
            "dx": dx,
            "dtheta": dtheta,
            "rejected": rejected,
            "at_limit": at_limit,
            "time": self.time,
        }
        return observation, reward, False, False, info

    def _step_advanced(self, action: int):
        """The step through `_advance` (a simulator's motion, snake_dqn.physics)."""
        pose = self.pose
        result = self._advance(self.action_values[action])
        dx, dtheta = result.pose[0] - pose[0], float(result.dtheta)
        reward = float(self.reward_fn(dx, dtheta, result.pose[2]))
        self.pose, self.alpha = result.pose, result.alpha
        self.theta_unwrapped += dtheta
        self.time += self.t_interval
        self._path.append((self._x, self._y))
        info = self._info(
            dx=float(dx), dtheta=dtheta, rejected=bool(result.rejected), at_limit=result.at_limit
        )
        return self._observation(), reward, False, False, info

    def _joint_state_of(self, alpha) -> _JointState:
        """The joint state at `alpha`, met before or new (the table starts again empty when full)."""
        alpha = np.array(alpha, dtype=float)
        key = alpha.tobytes()
        state = self._joint_states.get(key)
        if state is None:
            if len(self._joint_states) >= self._max_joint_states:
                self._joint_states.clear()
            alpha.flags.writeable = False
            observation = np.append(alpha, 0.0) if self.observe_theta else alpha
            state = _JointState(alpha, observation.astype(np.float32), self.action_space.n)
            self._joint_states[key] = state
        return state

    def _remember_step(self, state: _JointState, action: int) -> tuple:
        """The step of `action` from `state`: the memo's exact relative step (the one `_advance`
        composes), kept as floats beside the joint state it ends in."""
        _, alpha, alpha_dot, duration = self.robot.prepare_step(
            np.zeros((1, 3)), state.alpha[None], self.action_values[action][None], np.array([self.t_interval])
        )
        relative = self.step_memo.relative(alpha, alpha_dot, duration)
        at_limit = relative.at_limit[0].copy()
        at_limit.flags.writeable = False
        mx, my, mtheta = (float(v) for v in relative.motion[0])
        step = (mx, my, mtheta, bool(relative.rejected[0]), at_limit, self._joint_state_of(relative.alpha[0]))
        state.steps[action] = step
        return step

    @staticmethod
    def _reward_terms_of(reward_fn) -> tuple:
        """(reward_fn, is it RewardConfig's own, rotation, sign of progress, c1, c2, c3)."""
        if type(reward_fn) is not RewardConfig:
            return (reward_fn, False, None, None, None, None, None)
        sign = 1.0 if reward_fn.task in ("forward", "rotate_left") else -1.0
        return (reward_fn, True, reward_fn.rotation, sign, reward_fn.c1, reward_fn.c2, reward_fn.c3)

    def _advance(self, alpha_dot: np.ndarray):
        """The motion over one action (a StepResult): the exact kinematic step. A backend that
        simulates the robot instead (snake_dqn.physics) overrides this and `_placed`."""
        r = self.step_memo.step(
            self.pose[None], self.alpha[None], alpha_dot[None], np.array([self.t_interval])
        )  # SnakeEnv.step itself composes the same remembered step in floats
        return StepResult(r.pose[0], r.alpha[0], r.dtheta[0], r.rejected[0], r.at_limit[0])

    def _placed(self) -> None:
        """Called when reset has set pose and alpha."""

    def action_masks(self) -> np.ndarray:
        """(n_actions,) bool: the actions that change the joint state from here (the others are
        pinned at a joint limit or rejected by the singularity guard: the robot stays put). The
        method name is sb3-contrib's MaskablePPO convention."""
        return self.robot.moving_actions(self.alpha, self.action_values, self.t_interval)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import draw_robot

        return draw_robot(self.robot, self.pose, self.alpha, np.array(self._path))

    # -------------------------------------------------------------------------------- helpers

    def _observation(self) -> np.ndarray:
        obs = np.append(self.alpha, self._theta) if self.observe_theta else self.alpha
        return np.asarray(obs).astype(np.float32)

    def _info(self, dx, dtheta, rejected, at_limit) -> dict[str, Any]:
        return {
            "x": self._x,
            "y": self._y,
            "theta": self._theta,
            "theta_unwrapped": float(self.theta_unwrapped),
            "dx": dx,
            "dtheta": dtheta,
            "rejected": rejected,
            "at_limit": np.array(at_limit, dtype=bool),
            "time": self.time,
        }

    def _checked_start_alpha(self, alpha) -> np.ndarray:
        alpha = np.array(alpha, dtype=float).reshape(-1)
        limits = self.robot.joint_limits
        if alpha.shape != (self.robot.n_joints,) or not np.all(np.isfinite(alpha)):
            raise ValueError(
                f"reset option alpha must be {self.robot.n_joints} finite joint angles, got {alpha!r}"
            )
        if np.any(alpha < limits[:, 0]) or np.any(alpha > limits[:, 1]):
            raise ValueError(
                f"reset option alpha must lie inside joint_limits {limits.tolist()}, got {alpha!r}"
            )
        if self.robot.singularity_distance(alpha) < self.robot.singularity_margin:
            raise ValueError(f"reset option alpha lies within the singularity margin, got {alpha!r}")
        return alpha


def sample_alpha(robot: KinematicRobot, rng: np.random.Generator) -> np.ndarray:
    """Joint angles uniform over the joint box, outside the singularity margin (rejection sampling)."""
    limits = robot.joint_limits
    for _ in range(10_000):
        alpha = rng.uniform(limits[:, 0], limits[:, 1])
        if robot.singularity_distance(alpha) >= robot.singularity_margin:
            return alpha
    raise RuntimeError(f"no joint angles outside the singularity margin found in {limits.tolist()}")
