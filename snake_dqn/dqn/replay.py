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
    discounts: np.ndarray  #: the factor of the bootstrapped value: gamma, or gamma^n for an n-step return
    #: (n_seeds, batch, n_actions) the actions allowed at s' (agent.mask_null_actions), else None
    next_masks: np.ndarray | None = None


class ReplayMemory:
    """Capacity-N ring buffer of (s, a, r, s') for `n_seeds` independent learners trained in lockstep.

    Each seed has its own write position and size (a `mask` in `add` stores for some seeds only, as
    symmetry augmentation does when a map does not apply) and samples its own uniform minibatch with
    its own generator, so seed k of a K-seed memory draws exactly what a one-seed memory seeded with
    `seeds[k]` draws. The storage is
    preallocated torch tensors, read and written through numpy views of the same memory (the training
    loop works in numpy; see FastQ).
    """

    def __init__(self, capacity: int, obs_dim: int, seeds: list[int], n_actions: int | None = None):
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity!r}")
        self.capacity, self.obs_dim = int(capacity), int(obs_dim)
        k = len(seeds)
        self.tensors = {
            "observations": torch.zeros(k, capacity, obs_dim),
            "next_observations": torch.zeros(k, capacity, obs_dim),
            "actions": torch.zeros(k, capacity, dtype=torch.long),
            "rewards": torch.zeros(k, capacity),
            "discounts": torch.zeros(k, capacity),
        }
        if n_actions is not None:  # the allowed actions at s', stored with each transition
            self.tensors["next_masks"] = torch.zeros(k, capacity, n_actions, dtype=torch.bool)
        self.next_masks = self.tensors["next_masks"].numpy() if n_actions is not None else None
        self.observations = self.tensors["observations"].numpy()
        self.next_observations = self.tensors["next_observations"].numpy()
        self.actions = self.tensors["actions"].numpy()
        self.rewards = self.tensors["rewards"].numpy()
        self.discounts = self.tensors["discounts"].numpy()
        self._rows = np.arange(k)[:, None]
        self._all_rows = np.arange(k)
        self.position = np.zeros(k, dtype=np.int64)
        self.size = np.zeros(k, dtype=np.int64)
        self.generators = [np.random.default_rng([int(s), 0x5EED]) for s in seeds]
        # uniforms drawn per seed BLOCK at a time; a minibatch takes the next batch_size of them
        self._uniforms = np.empty((k, 0))
        self._cursor = 0

    #: uniforms each seed's generator draws at a time for sampling with replacement
    BLOCK = 4096

    def __len__(self) -> int:
        """Transitions stored by the seed that has stored the fewest."""
        return int(self.size.min())

    def add(self, obs, actions, rewards, next_obs, discounts=0.99, mask=None, next_masks=None) -> None:
        """Store one transition per seed: obs (K, obs_dim), actions (K,), rewards (K,), discounts (K,)
        or a scalar; with `mask` (K,) only for the seeds where it is True; `next_masks` (K, n_actions)
        the actions allowed at s' (a memory made with n_actions needs them)."""
        if mask is None:  # every seed: the arrays as they come, no row taken out of them
            self._add_all(obs, actions, rewards, next_obs, discounts, next_masks)
            return
        rows = np.flatnonzero(mask)
        p = self.position[rows]
        self.observations[rows, p] = np.asarray(obs)[rows]
        self.next_observations[rows, p] = np.asarray(next_obs)[rows]
        self.actions[rows, p] = np.asarray(actions)[rows]
        self.rewards[rows, p] = np.asarray(rewards)[rows]
        self.discounts[rows, p] = np.broadcast_to(discounts, (len(self.generators),))[rows]
        if self.next_masks is not None:
            self.next_masks[rows, p] = np.asarray(next_masks)[rows]
        self.position[rows] = (p + 1) % self.capacity
        self.size[rows] = np.minimum(self.size[rows] + 1, self.capacity)

    def _add_all(self, obs, actions, rewards, next_obs, discounts, next_masks) -> None:
        """`add` for every seed: the same values written, one row per seed."""
        rows, p = self._all_rows, self.position
        self.observations[rows, p] = obs
        self.next_observations[rows, p] = next_obs
        self.actions[rows, p] = actions
        self.rewards[rows, p] = rewards
        self.discounts[rows, p] = discounts
        if self.next_masks is not None:
            if next_masks is None:
                raise ValueError("this replay memory stores the allowed actions at s': give next_masks")
            self.next_masks[rows, p] = next_masks
        np.remainder(p + 1, self.capacity, out=p)
        np.minimum(self.size + 1, self.capacity, out=self.size)

    def sample(self, batch_size: int, replacement: bool = True) -> Transitions:
        """A uniform minibatch per seed from its stored transitions, with replacement (or without, as
        the released code's random.sample)."""
        return self.gather(self.indices(batch_size, replacement))

    def gather(self, index: np.ndarray) -> Transitions:
        """The transitions at positions `index` (K, B): seed k's row j is its position index[k, j]."""
        # Seed k's row j of every field: one flat index into the (K * capacity) rows, gathered with
        # np.take (a copy, as advanced indexing makes, at half its cost).
        flat = (index + self._rows * self.capacity).ravel()

        def gather(array: np.ndarray) -> np.ndarray:
            rows = array.reshape(-1, *array.shape[2:])
            return np.take(rows, flat, axis=0).reshape(*index.shape, *array.shape[2:])

        return Transitions(
            gather(self.observations),
            gather(self.actions),
            gather(self.rewards),
            gather(self.next_observations),
            gather(self.discounts),
            gather(self.next_masks) if self.next_masks is not None else None,
        )

    def indices(self, batch_size: int, replacement: bool = True) -> np.ndarray:
        """(K, batch_size) positions of each seed's minibatch, drawn with its own generator."""
        if self.size.min() == 0:
            raise ValueError("cannot sample from an empty replay memory")
        if replacement:
            # index = floor(u * size) from the seed's next uniforms, drawn in blocks (one generator
            # call per seed every BLOCK / batch_size minibatches); the same draws whatever K is
            if self._cursor + batch_size > self._uniforms.shape[1]:
                width = max(self.BLOCK, batch_size)
                self._uniforms = np.stack([g.random(width) for g in self.generators])
                self._cursor = 0
            u = self._uniforms[:, self._cursor : self._cursor + batch_size]
            self._cursor += batch_size
            index = (u * self.size[:, None]).astype(np.int64)
            return np.minimum(index, self.size[:, None] - 1, out=index)  # u * size may round up to size
        sizes = self.size.tolist()
        if batch_size > min(sizes):
            raise ValueError(f"cannot draw {batch_size} distinct transitions from {min(sizes)}")
        return np.array([g.choice(n, size=batch_size, replace=False) for g, n in zip(self.generators, sizes)])

    def state_dict(self) -> dict:
        return {
            **{name: tensor.clone() for name, tensor in self.tensors.items()},
            "position": self.position.copy(),
            "size": self.size.copy(),
            "generators": [g.bit_generator.state for g in self.generators],
            "uniforms": self._uniforms.copy(),
            "cursor": self._cursor,
        }

    def load_state_dict(self, state: dict) -> None:
        if state["observations"].shape != self.tensors["observations"].shape:
            raise ValueError(
                f"replay memory shape {tuple(state['observations'].shape)} does not match "
                f"{tuple(self.observations.shape)}"
            )
        for name, tensor in self.tensors.items():
            tensor.copy_(state[name])
        self.position[:] = state["position"]
        self.size[:] = state["size"]
        for g, s in zip(self.generators, state["generators"]):
            g.bit_generator.state = s
        # a checkpoint from before block draws: the next minibatch starts a new block
        self._uniforms = np.array(state.get("uniforms", np.empty((len(self.generators), 0))))
        self._cursor = int(state.get("cursor", 0))


class DeviceReplayMemory(ReplayMemory):
    """The replay memory of the torch engine on a device (agent.device): every field mirrored in a
    tensor there, written as transitions arrive (host to device), and minibatches gathered there, so
    that sampling sends only the indices across. The host arrays stay the memory's own record (its
    state_dict, the same draws as ReplayMemory's)."""

    def __init__(self, capacity: int, obs_dim: int, seeds: list[int], n_actions=None, device="cpu"):
        super().__init__(capacity, obs_dim, seeds, n_actions)
        self.device = torch.device(device)
        self.mirror = {name: t.to(self.device, copy=True) for name, t in self.tensors.items()}
        self._rows_t = torch.arange(len(seeds), device=self.device)[:, None]

    def add(self, obs, actions, rewards, next_obs, discounts=0.99, mask=None, next_masks=None) -> None:
        rows = np.arange(len(self.generators)) if mask is None else np.flatnonzero(mask)
        positions = self.position[rows].copy()
        super().add(obs, actions, rewards, next_obs, discounts, mask, next_masks)
        r, p = torch.as_tensor(rows, device=self.device), torch.as_tensor(positions, device=self.device)
        for name, tensor in self.tensors.items():
            self.mirror[name][r, p] = tensor[rows, positions].to(self.device)

    def sample_on_device(self, batch_size: int, replacement: bool = True) -> dict[str, torch.Tensor]:
        return self.gather_on_device(self.indices(batch_size, replacement))

    def gather_on_device(self, index: np.ndarray) -> dict[str, torch.Tensor]:
        """`gather` on the device: every field's rows at `index` (K, B), as tensors there."""
        index = torch.as_tensor(index, device=self.device)
        flat = (index + self._rows_t * self.capacity).reshape(-1)
        return {
            name: t.reshape(-1, *t.shape[2:])[flat].reshape(*index.shape, *t.shape[2:])
            for name, t in self.mirror.items()
        }

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        for name, tensor in self.tensors.items():
            self.mirror[name].copy_(tensor)
