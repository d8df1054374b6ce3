"""Gymnasium environments for the paper's learning setup (§4.1)."""

from gymnasium.envs.registration import register, registry

from ..common.paper import REWARD_WEIGHTS, T_INTERVAL, TABLE1
from .snake_env import TASKS, RewardConfig, SnakeEnv, action_grid, make_robot, sample_alpha
from .vector_env import SnakeVectorEnv, make_vector_env

#: Table 1's episode length T (snake_dqn.common.paper holds the paper's constants).
MAX_EPISODE_STEPS = TABLE1["iterations_per_episode"]
REGISTERED = {
    "snake_dqn/WheeledSnake-v0": {"robot": "wheeled", "t_interval": T_INTERVAL["wheeled"]},
    "snake_dqn/Swimmer-v0": {"robot": "swimmer", "t_interval": T_INTERVAL["swimmer"]},
}

for _env_id, _kwargs in REGISTERED.items():
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point="snake_dqn.envs.snake_env:SnakeEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={
                **_kwargs,
                "a_max": TABLE1["a_max"],
                "a_interval": TABLE1["a_interval"],
                **REWARD_WEIGHTS,
            },
        )

#: MuJoCo as the robot (snake_dqn.physics; needs the `physics` extra): same tasks, simulated motion.
for _env_id, _entry, _kinematic in (
    ("snake_dqn/MujocoSwimmer-v0", "MujocoSwimmerEnv", "snake_dqn/Swimmer-v0"),
    ("snake_dqn/MujocoWheeledSnake-v0", "MujocoWheeledSnakeEnv", "snake_dqn/WheeledSnake-v0"),
):
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point=f"snake_dqn.physics.env:{_entry}",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={**REGISTERED[_kinematic], "a_max": TABLE1["a_max"], "a_interval": TABLE1["a_interval"]},
        )

__all__ = [
    "MAX_EPISODE_STEPS",
    "TASKS",
    "RewardConfig",
    "SnakeEnv",
    "SnakeVectorEnv",
    "action_grid",
    "make_robot",
    "make_vector_env",
    "sample_alpha",
]
