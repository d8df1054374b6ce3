"""The learner's declared interface, and the choice of a learner from the config.

`DQNAgent` (agent.py) writes once what is not the learner: epsilon-greedy acting, the null-action
masks, the replay memory, n-step returns, symmetry images, the generators of each seed and the
checkpoint of all of it. What learns sits behind `Learner`: the fast engine's `FastLearner`
(fast_engine.py), the torch engine's `TorchLearner` (torch_engine.py), or any class named by
`agent.learner._target_`, from outside the package as well.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..common.interfaces import QFunction

#: the keys of an agent's checkpoint state that are the agent's own; a learner's state_dict sits
#: beside them and must not use them
AGENT_KEYS = ("engine", "memory", "explore_rngs", "n_step_pending", "updates")


@runtime_checkable
class Learner(Protocol):
    """Q, Q-hat, the loss and the optimizer of K seeds, as the agent drives them.

    A learner is built as `cls(agent=..., n_state=..., action_values=..., seeds=..., input_scale=...)`
    (the AgentConfig, the observation's length, the (n_actions, n_joints) action values, the seeds,
    and the network inputs' scale or None) plus the keys of its `agent.learner` node.

    Attributes:
        engine: its name, kept in checkpoints (a resume with another learner is refused).
        q: the online Q function (snake_dqn.common.interfaces.QFunction): the Q values of every
            action and the greedy action under a mask, for acting, evaluation and the yardstick.
    """

    engine: str
    q: QFunction

    def update(self, memory, index: np.ndarray, lr: float) -> tuple[np.ndarray, np.ndarray]:
        """One update on a minibatch.

        Args:
            memory: the agent's snake_dqn.dqn.replay.ReplayMemory (its arrays, `gather(index)`; a
                DeviceReplayMemory also has `gather_on_device(index)`).
            index: (K, B) each seed's positions in the memory, drawn by the agent.
            lr: the learning rate of this update (the agent's schedule).

        Returns:
            (td_error, q_values), (K, B) numpy arrays each: what the harness logs and checks for
            divergence.
        """
        ...

    def sync_target(self, tau: float = 1.0) -> None:
        """Q-hat = Q (tau = 1), or the soft (Polyak) update Q-hat <- tau Q + (1 - tau) Q-hat."""
        ...

    def state_dict(self) -> dict:
        """Everything to continue exactly (keys other than AGENT_KEYS); tensors on the CPU."""
        ...

    def load_state_dict(self, state: dict) -> None: ...


def make_learner(agent, n_state: int, action_values, seeds: list[int], input_scale=None) -> Learner:
    """The learner of the config.

    Args:
        agent: the AgentConfig: `agent.learner` (a Hydra `_target_` node) names a learner class or
            factory; without it `agent.engine` chooses the fast engine or the torch engine.
        n_state: the observation's length.
        action_values: (n_actions, n_joints) the actions' joint velocities.
        seeds: the seeds, one learner each.
        input_scale: the network inputs' factors, or None.

    Returns:
        The Learner.
    """
    kwargs = dict(n_state=n_state, action_values=np.asarray(action_values), seeds=list(seeds))
    kwargs["input_scale"] = input_scale
    node = getattr(agent, "learner", None)
    if node:
        from hydra.utils import instantiate
        from omegaconf import OmegaConf

        plain = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else dict(node)
        if "_target_" not in plain:
            raise ValueError(f"agent.learner={plain!r} has no _target_")
        # partial: the arguments (a dataclass, arrays) go to the call, not into an OmegaConf node
        factory = instantiate(OmegaConf.create(plain), _partial_=True, _convert_="all")
        learner = factory(agent=agent, **kwargs)
    elif getattr(agent, "engine", "fast") == "torch":
        from .torch_engine import TorchLearner

        learner = TorchLearner(agent, **kwargs)
    else:
        from .fast_engine import FastLearner

        learner = FastLearner(agent, **kwargs)
    if not isinstance(learner, Learner):
        raise TypeError(f"{type(learner).__name__} is not a Learner (snake_dqn.dqn.learner.Learner)")
    return learner


def learner_state(agent_state: dict) -> dict:
    """The learner's part of an agent's checkpoint state."""
    return {k: v for k, v in agent_state.items() if k not in AGENT_KEYS}
