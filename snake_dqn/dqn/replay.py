"""Replay memory D of Algorithm 1: a ring buffer over preallocated tensors, one per seed."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch


class Transitions(NamedTuple):
    """A minibatch, every field with a leading (n_seeds, batch) shape."""

    observations: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_observations: torch.Tensor


class ReplayMemory:
    """Capacity-N ring buffer of (s, a, r, s') for `n_seeds` independent learners trained in lockstep.

    Every seed writes one transition per iteration, so all seeds share the write position and size;
    each samples its own uniform minibatch from what is stored with its own generator, so seed k of a
    K-seed memory draws exactly what a one-seed memory seeded with `seeds[k]` draws.
    """

    def __init__(self, capacity: int, obs_dim: int, seeds: list[int]):
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity!r}")
        self.capacity, self.obs_dim = int(capacity), int(obs_dim)
        k = len(seeds)
        self.observations = torch.zeros(k, capacity, obs_dim)
        self.next_observations = torch.zeros(k, capacity, obs_dim)
        self.actions = torch.zeros(k, capacity, dtype=torch.long)
        self.rewards = torch.zeros(k, capacity)
        self.position = 0
        self.size = 0
        self.generators = [np.random.default_rng([int(s), 0x5EED]) for s in seeds]

    def __len__(self) -> int:
        return self.size

    def add(self, obs, actions, rewards, next_obs) -> None:
        """Store one transition per seed: obs (K, obs_dim), actions (K,), rewards (K,)."""
        p = self.position
        self.observations[:, p] = torch.as_tensor(obs, dtype=torch.float32)
        self.next_observations[:, p] = torch.as_tensor(next_obs, dtype=torch.float32)
        self.actions[:, p] = torch.as_tensor(actions, dtype=torch.long)
        self.rewards[:, p] = torch.as_tensor(rewards, dtype=torch.float32)
        self.position = (p + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> Transitions:
        """A uniform minibatch (with replacement) per seed from the stored transitions."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        index = torch.as_tensor(
            np.stack([g.integers(0, self.size, size=batch_size) for g in self.generators])
        )
        rows = torch.arange(len(self.generators))[:, None]
        return Transitions(
            self.observations[rows, index],
            self.actions[rows, index],
            self.rewards[rows, index],
            self.next_observations[rows, index],
        )

    def state_dict(self) -> dict:
        return {
            "observations": self.observations.clone(),
            "next_observations": self.next_observations.clone(),
            "actions": self.actions.clone(),
            "rewards": self.rewards.clone(),
            "position": self.position,
            "size": self.size,
            "generators": [g.bit_generator.state for g in self.generators],
        }

    def load_state_dict(self, state: dict) -> None:
        if state["observations"].shape != self.observations.shape:
            raise ValueError(
                f"replay memory shape {tuple(state['observations'].shape)} does not match "
                f"{tuple(self.observations.shape)}"
            )
        for name in ("observations", "next_observations", "actions", "rewards"):
            getattr(self, name).copy_(state[name])
        self.position, self.size = int(state["position"]), int(state["size"])
        for g, s in zip(self.generators, state["generators"]):
            g.bit_generator.state = s
