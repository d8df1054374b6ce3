"""The paper's tasks with MuJoCo as the robot: `snake_dqn/MujocoSwimmer-v0`,
`snake_dqn/MujocoWheeledSnake-v0` and their vector envs.

Same observation (joint angles and the reference link's angle, measured from the simulated bodies),
actions (joint velocities held for t_interval), tasks and rewards (Eqs. 8-10 of the measured motion)
as the kinematic envs; only the motion comes from the simulation. `physics` holds the fields of
the robot's parameter set (PhysicsParams; WheeledPhysicsParams for the wheeled snake). The measured
joint angles are read within the joint limits, as a joint encoder reads them.
"""

from __future__ import annotations

import numpy as np

from ..envs.snake_env import SnakeEnv
from ..envs.vector_env import SnakeVectorEnv
from ..robots import Swimmer, WheeledSnake
from ..robots.base import StepResult, wrap_angle
from .model import PhysicsParams
from .sim import MujocoSnakes, simulator_for


def physics_params(robot, physics: dict | PhysicsParams | None) -> PhysicsParams:
    """The robot's MuJoCo parameters from a dict of overrides (unknown keys named)."""
    cls = simulator_for(robot).params_class
    if isinstance(physics, PhysicsParams):
        if type(physics) is not cls:
            raise ValueError(f"{type(robot).__name__} takes {cls.__name__}, got {type(physics).__name__}")
        return physics
    physics = dict(physics or {})
    unknown = set(physics) - set(cls.__dataclass_fields__)
    if unknown:
        raise ValueError(
            f"unknown physics keys {sorted(unknown)} (known: {sorted(cls.__dataclass_fields__)})"
        )
    return cls(**physics)


def _require(robot, kind: type | None) -> None:
    if kind is not None and not isinstance(robot, kind):
        raise ValueError(f"this env simulates the {kind.__name__}, got robot={type(robot).__name__}")


def _measured(sims: MujocoSnakes, before: np.ndarray, alpha_dot, dtheta, refused) -> StepResult:
    robot = sims.robot
    lower, upper = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    pose = sims.pose()
    pose[:, 2] = wrap_angle(pose[:, 2])
    alpha = np.minimum(np.maximum(sims.alpha(), lower), upper)
    # a joint whose command stopped at its limit during the action, as the kinematic step reports it
    at_limit = (
        (alpha_dot != 0) & ((sims.command <= lower) | (sims.command >= upper)) & (sims.command != before)
    )
    return StepResult(pose, alpha, np.where(refused, 0.0, dtheta), refused, at_limit)


class MujocoSnakeEnv(SnakeEnv):
    """SnakeEnv with the motion simulated in MuJoCo (snake_dqn.physics.sim), either robot."""

    robot_kind: type | None = None

    def __init__(self, *args, physics: dict | PhysicsParams | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        _require(self.robot, self.robot_kind)
        self.sim = simulator_for(self.robot)(self.robot, 1, physics_params(self.robot, physics))
        self._placed()

    def _placed(self) -> None:
        if hasattr(self, "sim"):
            self.sim.reset(self.alpha[None], self.pose[None])

    def _advance(self, alpha_dot: np.ndarray) -> StepResult:
        before = self.sim.command.copy()
        dtheta, refused = self.sim.act(alpha_dot[None], self.t_interval)
        r = _measured(self.sim, before, alpha_dot[None], dtheta, refused)
        return StepResult(r.pose[0], r.alpha[0], r.dtheta[0], r.rejected[0], r.at_limit[0])


class MujocoSwimmerEnv(MujocoSnakeEnv):
    """`snake_dqn/MujocoSwimmer-v0`: the swimmer in a simulated resistive fluid."""

    robot_kind = Swimmer

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("robot", "swimmer")
        super().__init__(*args, **kwargs)


class MujocoWheeledSnakeEnv(MujocoSnakeEnv):
    """`snake_dqn/MujocoWheeledSnake-v0`: the wheeled snake on simulated passive wheel pairs."""

    robot_kind = WheeledSnake

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("robot", "wheeled")
        super().__init__(*args, **kwargs)


class MujocoVectorEnv(SnakeVectorEnv):
    """SnakeVectorEnv with every copy simulated in MuJoCo, either robot (snake_dqn.physics.sim: the
    swimmers in one model, the wheeled snakes as one rollout of K one-snake states)."""

    robot_kind: type | None = None

    def __init__(self, num_envs: int, max_episode_steps: int | None = 500, physics=None, **env_kwargs):
        super().__init__(num_envs, max_episode_steps, **env_kwargs)
        _require(self.robot, self.robot_kind)
        self.sim = simulator_for(self.robot)(self.robot, self.num_envs, physics_params(self.robot, physics))
        self.sim.reset(self.alpha, self.pose)

    def _placed(self, mask: np.ndarray) -> None:
        if hasattr(self, "sim"):
            self.sim.reset(self.alpha, self.pose, mask)

    def _advance(self, alpha_dot: np.ndarray) -> StepResult:
        before = self.sim.command.copy()
        dtheta, refused = self.sim.act(alpha_dot, self.t_interval)
        return _measured(self.sim, before, alpha_dot, dtheta, refused)


class MujocoSwimmerVectorEnv(MujocoVectorEnv):
    robot_kind = Swimmer

    def __init__(self, num_envs: int, max_episode_steps: int | None = 500, physics=None, **env_kwargs):
        env_kwargs.setdefault("robot", "swimmer")
        super().__init__(num_envs, max_episode_steps, physics, **env_kwargs)


class MujocoSteps:
    """K simulated robots stepped like the kinematic `StepMemo.step(pose, alpha, alpha_dot, duration)`,
    for a controller that plans from the robot's state (navigation's switching rule): the pose is
    measured from the simulation (theta wrapped), as a motion-capture system reads it; the joint
    angles returned are the servos' commands, the joint state the controller asked for (on the
    action lattice, where the measured angles lag it slightly). The simulation holds the state: the
    pose and alpha passed in are those it returned last."""

    def __init__(self, robot, n: int, physics: dict | PhysicsParams | None = None):
        self.sim = simulator_for(robot)(robot, n, physics_params(robot, physics))
        self.sim.reset(np.tile(robot.start_shape(), (n, 1)), np.zeros((n, 3)))

    def step(self, pose, alpha, alpha_dot, duration) -> StepResult:
        before = self.sim.command.copy()
        dtheta, refused = self.sim.act(alpha_dot, float(duration))
        measured = _measured(self.sim, before, alpha_dot, dtheta, refused)
        command = self.sim.command.copy()
        return StepResult(measured.pose, command, measured.dtheta, measured.rejected, measured.at_limit)
