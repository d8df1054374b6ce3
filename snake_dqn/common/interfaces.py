"""The seams between the learner and the rest of the package, declared once.

- `QFunction`: what the loop, the harness, the evaluation and the yardstick (snake_dqn.analysis)
  call a learner's Q through, whatever engine made it.
- `LearnerEnv`: what the learner needs from an env: its spaces, its action values and its
  null-action mask as the env's own method (`action_masks`, the name sb3-contrib's MaskablePPO reads).

They live in `common`, the lowest layer, so the robot side (robots, envs, physics, analysis) can
name them without importing the learner (snake_dqn.dqn), as pyproject.toml's contracts require.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class QFunction(Protocol):
    """Q of K seeds trained in lockstep.

    Attributes:
        n_seeds: K, the leading axis of every array in and out.
        n_state: the length of the observation the Q function reads.
        action_values: (n_actions, n_joints) the joint velocities of the discrete actions.
        expensive: evaluating every action at many states is costly (the released code's
            15,050-unit layer): a consumer that sweeps many states (the yardstick's |Q - Q*|)
            takes fewer of them.
    """

    n_seeds: int
    n_state: int
    action_values: np.ndarray
    expensive: bool

    def all_q_values(self, obs: np.ndarray) -> np.ndarray:
        """Q(s, a) of every action.

        Args:
            obs: (K, B, n_state) observations.

        Returns:
            (K, B, n_actions) float32 values.
        """
        ...

    def greedy(self, obs: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
        """argmax_a Q(s, a) per seed, over the allowed actions only when a mask is given.

        Args:
            obs: (K, n_state) one observation per seed.
            allowed: (K, n_actions) bool, or None for every action.

        Returns:
            (K,) action indices.
        """
        ...


@runtime_checkable
class LearnerEnv(Protocol):
    """A vector env of K copies in lockstep, as the learner reads it.

    Attributes:
        num_envs: K.
        single_observation_space: one copy's observation space (a Box; its shape is (n_state,)).
        action_values: (n_actions, n_joints) what each discrete action commands.

    An env whose observation is not on the unit scale may also have `observation_scale`
    ((n_state,) factors that bring it to [-1, 1]), read when agent.scale_inputs is set.
    """

    num_envs: int
    single_observation_space: Any
    action_values: np.ndarray

    def reset(self, seed=None, options=None): ...

    def step(self, actions): ...

    def action_masks(self, observations: np.ndarray | None = None) -> np.ndarray:
        """The actions that do something: (K, n_actions) bool at the env's current state, or at
        `observations` (..., n_state) when given (the learner's stored images of a transition)."""
        ...
