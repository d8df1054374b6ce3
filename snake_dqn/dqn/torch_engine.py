"""The torch engine (agent.engine=torch): Algorithm 1's learner with autograd and torch.optim, the
reference the fast engine (snake_dqn/dqn/fast_engine.py's compiled kernels) is checked against.

`TorchLearner` is this engine behind snake_dqn.dqn.learner.Learner. Its update reads as CleanRL's
does (`TorchLearner.update`): the TD target under torch.no_grad() (`td_target`: max, Double DQN,
n-step discounts), the loss as a function (`loss`, by default `td_loss`: MSE, or Huber from
torch.nn.functional), then `optimizer.zero_grad(); loss.backward(); optimizer.step()`. RMSprop is
torch.optim.RMSprop with Keras' rho 0.9 and eps 1e-7 (AgentConfig's rmsprop_alpha, rmsprop_eps), Adam
is torch.optim.Adam; the learning rate of each update is the agent's (its linear decay).
An algorithm on this engine is a subclass that overrides `build_q`, `td_target` or `loss`.

Any network: `agent.network` is a Hydra `_target_` node naming a callable, called with keyword
arguments n_inputs (state plus action inputs), n_state and n_actions, that returns a torch.nn.Module
for one seed. By default that module maps (N, n_inputs) state-action rows to (N,) or (N, 1); with the
attribute `per_action = True` it maps (N, n_state) states to (N, n_actions). The engine builds one
module per seed (each under torch's generator seeded with that seed) and trains the K copies as one
with torch.func: stack_module_state, functional_call and vmap. Without agent.network, the paper's
50/10 ReLU state-action network is the seed-stacked QNetwork (batched matmuls), initialised exactly
as the fast engine's, so both engines start from the same weights.
"""

from __future__ import annotations

import copy
from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from .network import QNetwork


class NetworkError(ValueError):
    """agent.network cannot be used; the message names the key and the value."""


def td_loss(q: torch.Tensor, target: torch.Tensor, kind: str) -> torch.Tensor:
    """Each seed's minibatch mean of (y - Q)^2 (mse) or Huber(y - Q) with delta 1, summed over the
    seeds: seeds share no parameter, so the gradient of seed k is that of its own mean loss."""
    if kind == "huber":
        per_sample = F.huber_loss(q, target, reduction="none", delta=1.0)
    else:
        per_sample = F.mse_loss(q, target, reduction="none")
    return per_sample.mean(dim=1).sum()


class SeedStack(nn.Module):
    """K copies of a one-seed module as one: parameters stacked on a leading seed axis
    (torch.func.stack_module_state), the forward pass vmapped over it (functional_call)."""

    def __init__(self, modules: list[nn.Module]):
        super().__init__()
        params, buffers = torch.func.stack_module_state(modules)
        self.names = list(params)
        self.stacked = nn.ParameterList([nn.Parameter(params[n]) for n in self.names])
        self.buffer_names = list(buffers)
        for i, name in enumerate(self.buffer_names):
            self.register_buffer(f"buffer_{i}", buffers[name])
        base = copy.deepcopy(modules[0]).to("meta")
        object.__setattr__(self, "_base", base)  # a template only: not a submodule, no state of its own
        self.per_action = bool(getattr(modules[0], "per_action", False))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        params = dict(zip(self.names, self.stacked))
        buffers = {n: getattr(self, f"buffer_{i}") for i, n in enumerate(self.buffer_names)}

        def one(p, b, xi):
            return torch.func.functional_call(self._base, (p, b), (xi,))

        return torch.vmap(one)(params, buffers, x)


def _instantiate(node, seed: int, n_inputs: int, n_state: int, n_actions: int) -> nn.Module:
    from hydra.utils import instantiate

    target = node.get("_target_") if hasattr(node, "get") else None
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        try:
            module = instantiate(node, n_inputs=n_inputs, n_state=n_state, n_actions=n_actions)
        except Exception as error:  # an import that fails, a bad argument: Hydra wraps them all
            first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
            first = first.replace(", set env var HYDRA_FULL_ERROR=1 to see chained exception", "")
            raise NetworkError(f"agent.network._target_={target!r} cannot be built: {first}") from None
    if not isinstance(module, nn.Module):
        raise NetworkError(
            f"agent.network._target_={target!r} returned {type(module).__name__}, not a torch.nn.Module"
        )
    return module


def _check_shape(module: nn.Module, target, n_inputs: int, n_state: int, n_actions: int) -> None:
    per_action = bool(getattr(module, "per_action", False))
    width = n_state if per_action else n_inputs
    with torch.no_grad():
        try:
            out = module(torch.zeros(3, width))
        except Exception as error:
            raise NetworkError(
                f"agent.network._target_={target!r} fails on a (3, {width}) input: {error}"
            ) from None
    expected = [(3, n_actions)] if per_action else [(3,), (3, 1)]
    if tuple(out.shape) not in expected:
        kind = "per-action (per_action = True)" if per_action else "state-action"
        raise NetworkError(
            f"agent.network._target_={target!r} maps (3, {width}) to {tuple(out.shape)}; a {kind} "
            f"network must give {' or '.join(map(str, expected))}"
        )


class TorchQ:
    """Q of K seeds on the torch engine, for the loop, the harness and the yardstick: Q(s_j, a_j)
    with autograd, every action's Q, and `all_q_values` on numpy arrays as FastQ has it."""

    def __init__(
        self, module: nn.Module, action_values, n_state: int, input_scale=None, per_action=False, device="cpu"
    ):
        self.device = torch.device(device)
        self.module = module.to(self.device)
        self.action_values = np.asarray(action_values, dtype=np.float32)
        self._actions = torch.as_tensor(self.action_values, device=self.device)
        self.n_state, self.per_action = int(n_state), bool(per_action)
        self.n_inputs = self.n_state + self.action_values.shape[1]
        # A QNetwork scales its own inputs; any other module gets them scaled here.
        self._scale = (
            None if input_scale is None else torch.as_tensor(input_scale, dtype=torch.float32, device=device)
        )
        self.n_seeds = next(iter(module.parameters())).shape[0]
        self.expensive = False  #: snake_dqn.common.interfaces.QFunction's flag

    def _run(self, x: torch.Tensor) -> torch.Tensor:
        if self._scale is not None:
            x = x * (self._scale[: self.n_state] if self.per_action else self._scale)
        out = self.module(x)
        return out if self.per_action else out.reshape(x.shape[0], x.shape[1])

    def q_taken(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Q(s_j, a_j): obs (K, B, n_state), action indices (K, B) -> (K, B)."""
        if self.per_action:
            return self._run(obs).gather(-1, actions[..., None])[..., 0]
        return self._run(torch.cat([obs, self._actions[actions]], dim=-1))

    def all_q(self, obs: torch.Tensor) -> torch.Tensor:
        """Q(s, a) of every action: obs (K, B, n_state) -> (K, B, n_actions)."""
        if self.per_action:
            return self._run(obs)
        k, b, d = obs.shape
        n = len(self.action_values)
        pairs = torch.cat([obs[:, :, None, :].expand(k, b, n, d), self._actions.expand(k, b, n, -1)], dim=-1)
        return self._run(pairs.reshape(k, b * n, -1)).reshape(k, b, n)

    def all_q_values(self, obs: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return self.all_q(self._tensor(obs)).cpu().numpy()

    def greedy(self, obs: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
        """argmax_a Q(s, a) per seed for obs (K, n_state), on the device; the actions come back."""
        with torch.inference_mode():
            q = self.all_q(self._tensor(obs)[:, None, :])[:, 0]
            if allowed is not None:
                q = q.masked_fill(~torch.as_tensor(allowed, device=self.device), -torch.inf)
            return q.argmax(dim=-1).cpu().numpy()

    def _tensor(self, array) -> torch.Tensor:
        return torch.tensor(np.asarray(array), dtype=torch.float32, device=self.device)


def build_q(agent, obs_dim: int, action_values, seeds: list[int], scale, device="cpu") -> TorchQ:
    """The torch engine's Q for `seeds`: agent.network's module (one per seed, stacked), or the
    paper's seed-stacked state-action network (agent.hidden, agent.init) when it is not set."""
    n_actions, n_joints = np.shape(action_values)
    n_inputs = obs_dim + n_joints
    node = getattr(agent, "network", None)
    if not node:
        values = torch.as_tensor(action_values)
        network = QNetwork(obs_dim, values, tuple(agent.hidden), seeds, scale, agent.init)
        # its own parameters, not views of one flat buffer (that layout is the fast engine's)
        network.weights = nn.ParameterList([nn.Parameter(w.detach().clone()) for w in network.weights])
        network.biases = nn.ParameterList([nn.Parameter(b.detach().clone()) for b in network.biases])
        return TorchQ(network, action_values, obs_dim, device=device)
    from omegaconf import OmegaConf

    node = OmegaConf.create(OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node)
    if "_target_" not in node:
        raise NetworkError(f"agent.network={OmegaConf.to_container(node)!r} has no _target_")
    modules = [_instantiate(node, s, n_inputs, obs_dim, n_actions) for s in seeds]
    _check_shape(modules[0], node._target_, n_inputs, obs_dim, n_actions)
    stack = SeedStack(modules)
    return TorchQ(stack, action_values, obs_dim, scale, stack.per_action, device)


class Batch(NamedTuple):
    """A minibatch as torch tensors (K, B, ...) on the learner's device."""

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    discounts: torch.Tensor
    next_masks: torch.Tensor | None


class TorchLearner:
    """The torch engine behind snake_dqn.dqn.learner.Learner: Q and Q-hat as TorchQ (any network of
    agent.network, or the paper's), autograd and torch.optim.

    Args:
        agent: the AgentConfig (network or hidden/init, optimizer and its settings, double, loss,
            update, device).
        n_state: the observation's length.
        action_values: (n_actions, n_joints) the actions' joint velocities.
        seeds: one learner per seed, seed k initialised with seeds[k].
        input_scale: (n_state + n_joints,) factors of the network's inputs, or None.
    """

    engine = "torch"

    def __init__(self, agent, n_state: int, action_values, seeds: list[int], input_scale=None):
        self.cfg = agent
        self.device = torch.device(getattr(agent, "device", "cpu"))
        self.online = self.build_q(agent, n_state, action_values, list(seeds), input_scale)
        self.target = self.build_q(agent, n_state, action_values, list(seeds), input_scale)
        self.q = self.online  #: the Learner's Q function
        self.network, self.target_network = self.online.module, self.target.module
        self.target_network.load_state_dict(self.network.state_dict())  # theta- = theta
        for p in self.target_network.parameters():
            p.requires_grad_(False)
        params = list(self.network.parameters())
        if agent.optimizer == "adam":
            self.optimizer = torch.optim.Adam(params, lr=agent.lr, eps=agent.adam_eps, foreach=True)
        else:  # Keras' RMSprop: rho 0.9, eps 1e-7 by default (AgentConfig)
            self.optimizer = torch.optim.RMSprop(
                params, lr=agent.lr, alpha=agent.rmsprop_alpha, eps=agent.rmsprop_eps, foreach=True
            )

    def build_q(self, agent, n_state: int, action_values, seeds: list[int], input_scale) -> TorchQ:
        """Q (and, called again, Q-hat) for `seeds`: build_q's, the paper's or agent.network's."""
        return build_q(agent, n_state, action_values, seeds, input_scale, self.device)

    def batch(self, memory, index: np.ndarray) -> Batch:
        """The minibatch `index` (K, B) of `memory` as tensors: gathered on the device for a
        DeviceReplayMemory (only the indices go across), else torch views of the gathered arrays."""
        if hasattr(memory, "gather_on_device"):
            m = memory.gather_on_device(index)
            fields = ("observations", "actions", "rewards", "next_observations", "discounts")
            return Batch(*(m[f] for f in fields), m.get("next_masks"))
        t = memory.gather(index)
        masks = torch.from_numpy(t.next_masks) if t.next_masks is not None else None
        return Batch(*(torch.from_numpy(np.ascontiguousarray(x)) for x in t[:5]), masks)

    def td_target(self, b: Batch) -> torch.Tensor:
        """y_j = r_j + discount_j max_a' Q-hat(s_j+1, a') (discount gamma, or gamma^n for n-step), or
        with double: Q-hat at argmax_a' Q(s_j+1, a'); a' over the allowed actions when masking."""
        if self.cfg.double:
            online_q = self.online.all_q(b.next_obs)
            if b.next_masks is not None:
                online_q = online_q.masked_fill(~b.next_masks, -torch.inf)
            chosen = online_q.argmax(dim=-1)
            next_value = self.target.q_taken(b.next_obs, chosen)
            if b.next_masks is not None:
                allowed = b.next_masks.gather(-1, chosen[..., None])[..., 0]
                next_value = next_value.masked_fill(~allowed, -torch.inf)
        else:
            next_q = self.target.all_q(b.next_obs)
            if b.next_masks is not None:
                next_q = next_q.masked_fill(~b.next_masks, -torch.inf)
            next_value = next_q.max(dim=-1).values
        return b.rewards + b.discounts * next_value

    def q_taken(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """The prediction the loss compares with the target: Q(s_j, a_j), (K, B)."""
        return self.online.q_taken(obs, actions)

    def loss(self, prediction: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """The loss of one step (td_loss: agent.loss, each seed's minibatch mean, summed)."""
        return td_loss(prediction, target, self.cfg.loss)

    def _step(self, loss: torch.Tensor) -> None:
        self.optimizer.zero_grad()
        loss.backward()
        self.optimizer.step()

    def update(self, memory, index: np.ndarray, lr: float) -> tuple[np.ndarray, np.ndarray]:
        """One update on the minibatch `index` (K, B) of `memory` at learning rate lr (one step on
        the mean loss, or agent.update=per_sample one step per transition). Returns (y - Q, Q) as
        numpy (K, B): Q before the step (minibatch) or after the last (per_sample)."""
        for group in self.optimizer.param_groups:
            group["lr"] = lr
        b = self.batch(memory, index)
        with torch.no_grad():
            target = self.td_target(b)
        if self.cfg.update == "per_sample":  # the released code: one step per transition
            for j in range(target.shape[1]):
                prediction = self.q_taken(b.obs[:, j : j + 1], b.actions[:, j : j + 1])
                self._step(self.loss(prediction, target[:, j : j + 1]))
            with torch.no_grad():
                prediction = self.q_taken(b.obs, b.actions)
        else:
            prediction = self.q_taken(b.obs, b.actions)
            self._step(self.loss(prediction, target))
        # The one crossing to the CPU besides the actions: the harness's divergence check and logging.
        with torch.no_grad():
            q = self.expected(prediction).detach().cpu().numpy()
            y = self.expected(target).cpu().numpy()
        return y - q, q

    def expected(self, values: torch.Tensor) -> torch.Tensor:
        """(K, B) the Q values of a prediction or a target, for the harness's logs: the values
        themselves here (a distributional learner gives their means)."""
        return values

    def sync_target(self, tau: float = 1.0) -> None:
        """Q-hat = Q (tau = 1), or the soft update Q-hat <- tau Q + (1 - tau) Q-hat."""
        with torch.no_grad():
            for p_target, p in zip(self.target_network.parameters(), self.network.parameters()):
                if tau == 1.0:
                    p_target.copy_(p)
                else:
                    p_target.mul_(1.0 - tau)
                    p_target.add_(tau * p)

    def state_dict(self) -> dict:
        """The state on the CPU (a checkpoint loads on a machine without the training's GPU)."""
        return _on_cpu(
            {
                "q": self.network.state_dict(),
                "q_target": self.target_network.state_dict(),
                "optimizer": self.optimizer.state_dict(),
            }
        )

    def load_state_dict(self, state: dict) -> None:
        self.network.load_state_dict(state["q"])
        self.target_network.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])


def _on_cpu(value):
    """Every tensor of a nested state (dicts, lists, tuples) copied to the CPU."""
    if isinstance(value, torch.Tensor):
        return value.cpu()
    if isinstance(value, dict):
        return {k: _on_cpu(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_on_cpu(v) for v in value)
    return value
