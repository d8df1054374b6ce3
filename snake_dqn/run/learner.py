"""The learner of a run: the engine's agent with the symmetry maps of agent.symmetry."""

from __future__ import annotations

from ..dqn import make_agent
from ..envs.symmetry import Augmenter


def build_agent(agent, env, seeds: list[int]):
    """make_agent's learner for `env`, storing each transition's images under agent.symmetry's maps
    and at agent.heading_relabels other headings."""
    headings = int(getattr(agent, "heading_relabels", 0))
    augmenter = (
        Augmenter(agent.symmetry, env, env.reward_fn, agent.reward_scale, headings)
        if agent.symmetry or headings
        else None
    )
    return make_agent(agent, env, seeds, augmenter)
