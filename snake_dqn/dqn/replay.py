"""Replay memory D of Algorithm 1: a ring buffer over preallocated tensors, one per seed."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch


class Transitions(NamedTuple):
    """A minibatch, every field a numpy array with a leading (n_seeds, batch) shape."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: np.ndarray


class ReplayMemory:
    """Capacity-N ring buffer of (s, a, r, s') for `n_seeds` independent learners trained in lockstep.

    Every seed writes one transition per iteration, so all seeds share the write position and size;
    each samples its own uniform minibatch from what is stored with its own generator, so seed k of a
    K-seed memory draws exactly what a one-seed memory seeded with `seeds[k]` draws. The storage is
    preallocated torch tensors, read and written through numpy views of the same memory (the training
    loop works in numpy; see FastQ).
    """

    def __init__(self, capacity: int, obs_dim: int, seeds: list[int]):
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity!r}")
        self.capacity, self.obs_dim = int(capacity), int(obs_dim)
        k = len(seeds)
        self.tensors = {
            "observations": torch.zeros(k, capacity, obs_dim),
            "next_observations": torch.zeros(k, capacity, obs_dim),
            "actions": torch.zeros(k, capacity, dtype=torch.long),
            "rewards": torch.zeros(k, capacity),
        }
        self.observations = self.tensors["observations"].numpy()
        self.next_observations = self.tensors["next_observations"].numpy()
        self.actions = self.tensors["actions"].numpy()
        self.rewards = self.tensors["rewards"].numpy()
        self._rows = np.arange(k)[:, None]
        self.position = 0
        self.size = 0
        self.generators = [np.random.default_rng([int(s), 0x5EED]) for s in seeds]

    def __len__(self) -> int:
        return self.size

    def add(self, obs, actions, rewards, next_obs) -> None:
        """Store one transition per seed: obs (K, obs_dim), actions (K,), rewards (K,)."""
        p = self.position
        self.observations[:, p] = obs
        self.next_observations[:, p] = next_obs
        self.actions[:, p] = actions
        self.rewards[:, p] = rewards
        self.position = (p + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> Transitions:
        """A uniform minibatch (with replacement) per seed from the stored transitions."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        index = np.stack([g.integers(0, self.size, size=batch_size) for g in self.generators])
        rows = self._rows
        return Transitions(
            self.observations[rows, index],
            self.actions[rows, index],
            self.rewards[rows, index],
            self.next_observations[rows, index],
        )

    def state_dict(self) -> dict:
        return {
            **{name: tensor.clone() for name, tensor in self.tensors.items()},
            "position": self.position,
            "size": self.size,
            "generators": [g.bit_generator.state for g in self.generators],
        }

    def load_state_dict(self, state: dict) -> None:
        if state["observations"].shape != self.tensors["observations"].shape:
            raise ValueError(
                f"replay memory shape {tuple(state['observations'].shape)} does not match "
                f"{tuple(self.observations.shape)}"
            )
        for name, tensor in self.tensors.items():
            tensor.copy_(state[name])
        self.position, self.size = int(state["position"]), int(state["size"])
        for g, s in zip(self.generators, state["generators"]):
            g.bit_generator.state = s
