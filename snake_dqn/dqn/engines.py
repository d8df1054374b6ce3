"""The agent of a run: the engine-neutral DQNAgent on the learner the config chooses."""

from __future__ import annotations

import torch

from .agent import DQNAgent


def make_agent(agent, env, seeds: list[int], augmenter=None) -> DQNAgent:
    """The agent of the config, on its learner (snake_dqn.dqn.learner.make_learner).

    The learner is `agent.learner._target_`'s when set (any importable class or factory, from
    outside the package too), else the one of agent.engine: the fast engine (FastLearner: the
    paper's MLP through compiled kernels) or the torch engine (TorchLearner: autograd, torch.optim,
    any network). Either runs with subnormal floats flushed to zero (torch.set_flush_denormal, the
    process's floating-point mode): the optimizer's second moments of units that stopped learning
    decay into the subnormal range (below 1.2e-38), where x86 arithmetic is 10x slower, and a value
    there cannot change a step (it enters as sqrt(v) beside eps = 1e-8 or 1e-7).

    Args:
        agent: the AgentConfig.
        env: the vector env (snake_dqn.common.interfaces.LearnerEnv).
        seeds: one learner per seed, in lockstep.
        augmenter: agent.symmetry's maps (snake_dqn.envs.symmetry.Augmenter), or None.

    Returns:
        The DQNAgent.
    """
    torch.set_flush_denormal(True)
    return DQNAgent(agent, env, seeds, augmenter)
