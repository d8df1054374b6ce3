"""A saved run read back: its checkpoint, its trained Q-network and the greedy policy of one seed.

From Python, `snake_dqn.load_policy(run_dir)` gives the trained greedy policy as a callable.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np
import torch
from omegaconf import OmegaConf

from ..common.errors import UsageError
from ..common.files import CHECKPOINT
from ..dqn import QNetwork
from ..dqn.agent import input_scale
from ..dqn.fast_engine import q_function
from ..dqn.learner import learner_state, make_learner
from ..dqn.torch_engine import NetworkError, build_q
from ..envs import SnakeEnv
from ..envs.delay import masked_at_execution
from .backends import make_backend_env
from .config import env_kwargs, perturbed
from .evaluate_args import checked_run_dir


def seed_dirs(run_dir: Path, seeds: list[int]) -> list[Path]:
    """Each seed's output folder: the run directory itself for one seed, else run_dir/seed_<s>."""
    return [run_dir] if len(seeds) == 1 else [run_dir / f"seed_{s}" for s in seeds]


def load_checkpoint(run_dir: str | Path) -> dict:
    path = checked_run_dir(run_dir) / CHECKPOINT
    try:
        checkpoint = torch.load(path, weights_only=False)
        checkpoint["agent"]["memory"], checkpoint["config"], checkpoint["seeds"]
    except Exception as error:  # truncated zip, pickle garbage, another program's file
        raise UsageError(
            f"{path} is not a checkpoint of this package, or is damaged ({type(error).__name__})"
        ) from error
    return checkpoint


class Latency(NamedTuple):
    """A run's latency as snake_dqn.envs.delay.wrap_latency takes it: its evaluations' actions of
    latency, whether the observation carries the pending actions, and with task.latency_choices the
    largest choice (the observation's slots; None: the latency is fixed)."""

    actions: int
    aware: bool = True
    max_latency: Optional[int] = None  # noqa: UP045


def latency_of(cfg) -> Latency:
    """The Latency of a run's config (a run from before the options: none, fixed)."""
    latency = int(OmegaConf.select(cfg, "task.latency", default=0) or 0)
    choices = list(OmegaConf.select(cfg, "task.latency_choices", default=None) or [])
    aware = bool(OmegaConf.select(cfg, "task.latency_aware", default=True))
    return Latency(latency, aware, max(int(k) for k in choices) if choices else None)


def latency_choices(cfg) -> list[int]:
    """task.latency_choices of a run's config ([]: the latency is fixed)."""
    return [int(k) for k in (OmegaConf.select(cfg, "task.latency_choices", default=None) or [])]


def observation_size(cfg, env) -> int:
    """What the network of a run sees: the env's observation, and with an aware latency the
    pending actions' joint velocities (with task.latency_choices: the largest choice's slots and the
    episode's latency)."""
    latency, aware, most = latency_of(cfg)
    if not aware:
        return env.observation_space.shape[0]
    if most is None:
        return env.observation_space.shape[0] + latency * env.robot.n_joints
    return env.observation_space.shape[0] + most * env.robot.n_joints + 1


def load_network(checkpoint: dict):
    """The trained Q of a checkpoint: the paper's seed-stacked QNetwork, or (agent.network, torch
    engine) the torch engine's Q of that network. Returns it with the env's arguments."""
    cfg = OmegaConf.create(checkpoint["config"])
    kwargs = env_kwargs(cfg)
    env = SnakeEnv(**kwargs)
    if OmegaConf.select(cfg, "agent.learner"):  # a learner of its own: rebuilt, its state loaded
        a = cfg.agent
        scale = input_scale(make_backend_env(1, **kwargs), a.a_max) if a.scale_inputs else None
        size = observation_size(cfg, env)
        target = OmegaConf.select(cfg, "agent.learner._target_")
        try:
            learner = make_learner(a, size, env.action_values, list(checkpoint["seeds"]), scale)
            learner.load_state_dict(learner_state(checkpoint["agent"]))
        except Exception as error:  # not importable here, or changed since training
            first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            first = first.replace(", set env var HYDRA_FULL_ERROR=1 to see chained exception", "")
            raise UsageError(
                f"agent.learner._target_={target!r} cannot be rebuilt as this run trained it: {first}"
            ) from None
        return learner.q, kwargs
    if OmegaConf.select(cfg, "agent.network"):
        a = cfg.agent
        scale = input_scale(make_backend_env(1, **kwargs), a.a_max) if a.scale_inputs else None
        target = OmegaConf.select(cfg, "agent.network._target_")
        try:
            q = build_q(a, observation_size(cfg, env), env.action_values, list(checkpoint["seeds"]), scale)
        except NetworkError as error:
            raise UsageError(f"{error} (this run's network; is its module on PYTHONPATH?)") from None
        try:
            q.module.load_state_dict(checkpoint["agent"]["q"])
        except RuntimeError as error:  # the module changed since training: a size mismatch
            first = next((line.strip() for line in str(error).splitlines()[1:] if line.strip()), str(error))
            raise UsageError(
                f"agent.network._target_={target!r} no longer matches the weights this run trained ({first})"
            ) from None
        return q, kwargs
    network = QNetwork(
        observation_size(cfg, env),
        torch.as_tensor(env.action_values),
        tuple(cfg.agent.hidden),
        checkpoint["seeds"],
    )
    network.load_state_dict(checkpoint["agent"]["q"])  # includes input_scale
    return network, kwargs


class Policy:
    """The greedy policy argmax_a Q(s, a) of one seed of a trained run, for any Gymnasium loop.

    `policy(obs)` takes one observation of shape `(n_obs,)` and returns an int, or a batch of shape
    `(B, n_obs)` and returns `B` actions. Made by `load_policy`.

    Args:
        network: the run's trained Q-network (`load_network`'s).
        env_kwargs: the settings it was trained with (`SnakeEnv`'s arguments).
        seed_index: which of the network's stacked seeds this policy is.
        seed: that seed's number.
        masked: choose only among the actions that move the joints.
        pending_slots: the delay-aware observation's pending actions (a run trained with an aware
            latency): the mask is then of the joint state where the action will run, after them.
        exact_box: training saw only observations inside the env's box (not a perturbed robot).

    Attributes:
        env_kwargs: the settings it was trained with (`SnakeEnv`'s arguments).
        seed: the training seed whose network this is.
        n_obs: the length of one observation.
        masked: trained with `agent.mask_null_actions`: the argmax runs over the actions that move
            the joints.
        observation_space: the Box of the observations it was trained on (None where not known).
    """

    def __init__(
        self,
        network: QNetwork,
        env_kwargs: dict,
        seed_index: int,
        seed: int,
        masked: bool = False,
        pending_slots: int = 0,
        exact_box: bool = True,
    ):
        self.q = q_function(network)  # FastQ, or the torch engine's Q
        self.env_kwargs, self.seed = env_kwargs, seed
        self.n_obs = int(self.q.n_state)
        self._k = seed_index
        self.masked = bool(masked)
        self._env = SnakeEnv(**env_kwargs)
        self._slots = int(pending_slots)
        box = self._env.observation_space
        #: the plain env's box, when the network's observation is that env's (not with pending actions
        #: or goal features) and training saw only it (a perturbed robot's noisy theta leaves it)
        self._box = box if exact_box and box.shape == (self.n_obs,) else None
        self._warned = False

    def __call__(self, obs):
        """The greedy action of each observation.

        Args:
            obs: one observation `(n_obs,)` or a batch `(B, n_obs)` of finite numbers.

        Returns:
            An int for one observation, an int array of `B` actions for a batch.

        Raises:
            ValueError: `obs` has another shape, or holds NaN or infinity.
        """
        batch = self._checked(obs)
        q = self._q(batch)
        if self.masked:
            env = self._env
            base = env.observation_space.shape[0]
            allowed = masked_at_execution(
                env.robot, env.action_values, env.t_interval, batch, base, self._slots
            )
            q = np.where(allowed, q, -np.inf)
        actions = q.argmax(axis=-1)
        return int(actions[0]) if np.ndim(obs) == 1 else actions

    def q_values(self, obs) -> np.ndarray:
        """Q(s, a) of every action.

        Args:
            obs: a batch of observations `(B, n_obs)` (or one, `(n_obs,)`, read as a batch of one).

        Returns:
            A float array `(B, n_actions)`.

        Raises:
            ValueError: `obs` has another shape, or holds NaN or infinity.
        """
        return self._q(self._checked(obs))

    def _checked(self, obs) -> np.ndarray:
        """`obs` as a float32 batch (B, n_obs), or ValueError naming the expected shape: the compiled
        kernels read exactly n_obs numbers a row, so nothing else may reach them."""
        try:
            array = np.asarray(obs, dtype=np.float32)
        except (TypeError, ValueError) as error:
            raise ValueError(
                f"obs is invalid: expected numbers of shape ({self.n_obs},) or (batch, {self.n_obs}) "
                f"({error})"
            ) from None
        if array.ndim not in (1, 2) or array.shape[-1] != self.n_obs or array.size == 0:
            raise ValueError(
                f"obs of shape {array.shape} is invalid: expected ({self.n_obs},) or (batch, {self.n_obs})"
            )
        finite = np.isfinite(array)
        if not finite.all():
            row = np.argwhere(~finite)[0]
            where = f"obs[{', '.join(map(str, row))}]"
            raise ValueError(f"{where}={array[tuple(row)]} is invalid: obs must not hold NaN or infinity")
        self._warn_outside_the_box(array)
        return np.ascontiguousarray(array[None] if array.ndim == 1 else array)

    @property
    def observation_space(self):
        """The Gymnasium Box of the observations the network was trained on (the joint limits, theta
        in [-pi, pi]), or None where the package does not know it exactly: a delay-aware or
        goal-conditioned run (more inputs than the env's), or a run on a perturbed or randomised
        robot (its noisy readings leave the box). `policy(obs)` warns, once per policy, for an
        observation outside it."""
        return self._box

    def _warn_outside_the_box(self, array: np.ndarray) -> None:
        """A warning (not an error: a researcher may probe there on purpose), the first time an
        observation is outside the box the network was trained on, its first such number named. The
        action there is the network's extrapolation."""
        if self._box is None or self._warned:
            return
        low, high = self._box.low, self._box.high
        tolerance = 1e-5
        outside = (array < low - tolerance) | (array > high + tolerance)
        if outside.any():
            self._warned = True
            row = tuple(np.argwhere(outside)[0])
            j = row[-1]
            where = f"obs[{', '.join(map(str, row))}]={float(array[row]):.6g}"
            warnings.warn(
                f"{where} is outside the observation space the policy was trained on "
                f"([{low[j]:.6g}, {high[j]:.6g}] for that entry): its action there is the network's "
                "extrapolation (warned once per policy)",
                stacklevel=4,
            )

    def _q(self, batch: np.ndarray) -> np.ndarray:
        stacked = np.zeros((self.q.n_seeds, *batch.shape), dtype=np.float32)
        stacked[self._k] = batch
        return self.q.all_q_values(stacked)[self._k]


def load_policy(run_dir: str | Path, seed: int | None = None) -> Policy:
    """The greedy policy of one seed of a saved training run.

    Args:
        run_dir: the run's folder (it holds checkpoint.pt).
        seed: which of the run's seeds; its first when None.

    Returns:
        The `Policy`: `action = policy(obs)`.

    Raises:
        UsageError: `run_dir` holds no readable checkpoint, `seed` is not one of the run's seeds, or
            the run's own network (`agent.network`) cannot be built as it was trained.
    """
    checkpoint = load_checkpoint(run_dir)
    network, kwargs = load_network(checkpoint)
    seeds = list(checkpoint["seeds"])
    if seed is not None and seed not in seeds:
        raise UsageError(f"seed={seed!r} is not one of this run's seeds {seeds}")
    index = 0 if seed is None else seeds.index(seed)
    cfg = OmegaConf.create(checkpoint["config"])
    latency, aware, most = latency_of(cfg)
    slots = (latency if most is None else most) if aware else 0
    # a perturbed or randomised robot's readings (pose noise, quantised angles) leave the box
    exact_box = not perturbed(cfg)
    return Policy(network, kwargs, index, seeds[index], trained_with_mask(cfg), slots, exact_box)


def trained_with_mask(cfg) -> bool:
    """Whether the run chose among the actions that move the joints (a run from before the option: no)."""
    return bool(OmegaConf.select(cfg, "agent.mask_null_actions", default=False))
