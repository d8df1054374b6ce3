"""The learner of agent.engine: the fast engine or the torch engine."""

from __future__ import annotations

import torch

from .agent import DQNAgent


def make_agent(agent, env, seeds: list[int], augmenter=None) -> DQNAgent:
    """The learner of agent.engine: the fast engine (DQNAgent) or the torch engine (TorchDQNAgent).

    Args:
        agent: The agent settings (`AgentConfig`, e.g. `OmegaConf.to_object(cfg.agent)`).
        env: The training env, a `SnakeVectorEnv` with one copy per seed.
        seeds: The seeds trained in lockstep, one per copy of `env`.
        augmenter: Extra transitions per stored one (heading relabels, time reversal), or None.

    Returns:
        A `DQNAgent` (agent.engine=fast) or a `TorchDQNAgent` (agent.engine=torch).

    Either runs with subnormal floats flushed to zero (torch.set_flush_denormal, the process's
    floating-point mode): the optimizer's second moments of units that stopped learning decay into
    the subnormal range (below 1.2e-38), where x86 arithmetic is 10x slower, and a value there
    cannot change a step (it enters as sqrt(v) beside eps = 1e-8 or 1e-7)."""
    torch.set_flush_denormal(True)
    if getattr(agent, "engine", "fast") == "torch":
        from .torch_engine_agent import TorchDQNAgent

        return TorchDQNAgent(agent, env, seeds, augmenter)
    return DQNAgent(agent, env, seeds, augmenter)
