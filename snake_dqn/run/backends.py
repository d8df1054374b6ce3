"""The backends a run's robot can be: the exact kinematic step (snake_dqn.envs) or a MuJoCo
simulation (snake_dqn.physics). Here, above both, so that neither layer imports the other."""

from __future__ import annotations

from ..envs import SnakeVectorEnv


def make_backend_env(
    num_envs: int,
    backend: str = "kinematic",
    physics: dict | None = None,
    max_episode_steps=None,
    **env_kwargs,
) -> SnakeVectorEnv:
    """K envs of SnakeEnv's settings whose motion is the exact kinematic step ("kinematic") or a
    MuJoCo simulation ("mujoco"; snake_dqn.physics, `physics` the fields of the robot's PhysicsParams)."""
    if backend == "kinematic":
        return SnakeVectorEnv(num_envs, max_episode_steps=max_episode_steps, **env_kwargs)
    if backend == "mujoco":
        from ..physics.env import MujocoVectorEnv  # the physics extra: imported when asked for

        return MujocoVectorEnv(num_envs, max_episode_steps, physics=physics, **env_kwargs)
    raise ValueError(f"backend must be 'kinematic' or 'mujoco', got {backend!r}")
