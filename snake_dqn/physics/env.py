"""The swimmer tasks with MuJoCo as the robot: `snake_dqn/MujocoSwimmer-v0` and its vector env.

Same observation (joint angles and the reference link's angle, measured from the simulated bodies),
actions (joint velocities held for t_interval), tasks and rewards (Eqs. 8-10 of the measured motion)
as the kinematic envs; only the motion comes from the simulation. `physics` holds PhysicsParams'
fields. The measured joint angles are read within the joint limits, as a joint encoder reads them.
"""

from __future__ import annotations

import numpy as np

from ..envs.snake_env import SnakeEnv
from ..envs.vector_env import SnakeVectorEnv
from ..robots import Swimmer
from ..robots.base import StepResult, wrap_angle
from .model import PhysicsParams
from .sim import MujocoSwimmers


def _params(physics: dict | PhysicsParams | None) -> PhysicsParams:
    if isinstance(physics, PhysicsParams):
        return physics
    physics = dict(physics or {})
    unknown = set(physics) - set(PhysicsParams.__dataclass_fields__)
    if unknown:
        raise ValueError(
            f"unknown physics keys {sorted(unknown)} (known: {sorted(PhysicsParams.__dataclass_fields__)})"
        )
    return PhysicsParams(**physics)


def _require_swimmer(robot) -> None:
    if not isinstance(robot, Swimmer):
        raise ValueError(f"the MuJoCo backend simulates the swimmer, got robot={type(robot).__name__}")


def _measured(sims: MujocoSwimmers, command_before: np.ndarray, alpha_dot: np.ndarray, dtheta: np.ndarray):
    robot = sims.robot
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    pose = sims.pose()
    pose[:, 2] = wrap_angle(pose[:, 2])
    alpha = np.minimum(np.maximum(sims.alpha(), lower), upper)
    # a joint whose command stopped at its limit during the action, as the kinematic step reports it
    at_limit = (
        (alpha_dot != 0)
        & ((sims.command <= lower) | (sims.command >= upper))
        & (sims.command != command_before)
    )
    return StepResult(pose, alpha, dtheta, np.zeros(len(pose), dtype=bool), at_limit)


class MujocoSwimmerEnv(SnakeEnv):
    """SnakeEnv for the swimmer, the motion simulated in MuJoCo (snake_dqn.physics.sim)."""

    def __init__(self, *args, physics: dict | PhysicsParams | None = None, **kwargs):
        kwargs.setdefault("robot", "swimmer")
        super().__init__(*args, **kwargs)
        _require_swimmer(self.robot)
        self.sim = MujocoSwimmers(self.robot, 1, _params(physics))
        self._placed()

    def _placed(self) -> None:
        if hasattr(self, "sim"):
            self.sim.reset(self.alpha[None], self.pose[None])

    def _advance(self, alpha_dot: np.ndarray) -> StepResult:
        before = self.sim.command.copy()
        dtheta = self.sim.act(alpha_dot[None], self.t_interval)
        r = _measured(self.sim, before, alpha_dot[None], dtheta)
        return StepResult(r.pose[0], r.alpha[0], r.dtheta[0], r.rejected[0], r.at_limit[0])


class MujocoSwimmerVectorEnv(SnakeVectorEnv):
    """SnakeVectorEnv for the swimmer with all copies simulated in one MuJoCo model."""

    def __init__(self, num_envs: int, max_episode_steps: int | None = 500, physics=None, **env_kwargs):
        env_kwargs.setdefault("robot", "swimmer")
        super().__init__(num_envs, max_episode_steps, **env_kwargs)
        _require_swimmer(self.robot)
        self.sim = MujocoSwimmers(self.robot, self.num_envs, _params(physics))
        self.sim.reset(self.alpha, self.pose)

    def _placed(self, mask: np.ndarray) -> None:
        if hasattr(self, "sim"):
            self.sim.reset(self.alpha, self.pose, mask)

    def _advance(self, alpha_dot: np.ndarray) -> StepResult:
        before = self.sim.command.copy()
        dtheta = self.sim.act(alpha_dot, self.t_interval)
        return _measured(self.sim, before, alpha_dot, dtheta)
